"""The recorder's pieces that need no scene: geometry conversion, sampling rates, pose thinning,
joint series, camera frames."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
import rerun as rr

from teabot.recording import JointBuffer, PoseBuffer, RateLimiter, geometry_archetypes, jpeg_image, resolve, visible_geoms
from teabot.recording.remote import RemoteStream

MODEL = """
<mujoco>
  <worldbody>
    <body name="thing" pos="0 0 1">
      <freejoint/>
      <geom name="box" type="box" size="0.1 0.2 0.3" pos="0.5 0 0" rgba="1 0 0 1"/>
      <geom name="capsule" type="capsule" size="0.05 0.2" pos="0 0.5 0" euler="90 0 0"/>
      <geom name="cylinder" type="cylinder" size="0.04 0.1" pos="0 0 0.5"/>
      <geom name="sphere" type="sphere" size="0.07"/>
      <geom name="ghost" type="sphere" size="0.07" rgba="0 0 0 0"/>
      <geom name="collision_only" type="sphere" size="0.07" group="3"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(MODEL)


def component(archetype: object, name: str) -> np.ndarray:
    """The values of one component of an archetype (described, as the recorder makes them), as a numpy array."""
    batch = getattr(resolve(archetype, rr), name)
    return np.asarray(batch.as_arrow_array().to_pylist())


def test_only_drawable_geoms_are_visible(model: mujoco.MjModel) -> None:
    names = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in visible_geoms(model)}
    assert names == {"box", "capsule", "cylinder", "sphere"}


def test_each_shape_keeps_its_size_and_pose_in_the_body_frame(model: mujoco.MjModel) -> None:
    parts = geometry_archetypes(model, visible_geoms(model))
    assert set(parts) == {"boxes", "capsules", "cylinders", "spheres"}
    np.testing.assert_allclose(component(parts["boxes"], "half_sizes"), [[0.1, 0.2, 0.3]], rtol=1e-6)
    np.testing.assert_allclose(component(parts["boxes"], "centers"), [[0.5, 0, 0]], atol=1e-6)
    np.testing.assert_allclose(component(parts["cylinders"], "lengths"), [0.2], rtol=1e-6)
    np.testing.assert_allclose(component(parts["spheres"], "half_sizes"), [[0.07, 0.07, 0.07]], rtol=1e-6)


def test_a_capsule_starts_half_a_length_back_along_its_axis(model: mujoco.MjModel) -> None:
    # euler 90° about x turns the capsule's z axis onto -y: centre (0, .5, 0), half-length .2,
    # so Rerun's capsule (which runs from its origin along +z) must start at (0, .7, 0).
    capsule = geometry_archetypes(model, visible_geoms(model))["capsules"]
    np.testing.assert_allclose(component(capsule, "lengths"), [0.4], rtol=1e-6)
    np.testing.assert_allclose(component(capsule, "radii"), [0.05], rtol=1e-6)
    np.testing.assert_allclose(component(capsule, "translations"), [[0, 0.7, 0]], atol=1e-6)


def test_a_rate_limiter_keeps_its_rate_on_a_faster_tick() -> None:
    limiter = RateLimiter(25.0)
    ticks = np.arange(0, 2.0, 0.02)  # 50 Hz for two seconds
    assert sum(limiter.due(t) for t in ticks) == 50
    assert not any(RateLimiter(0.0).due(t) for t in ticks[1:])
    with pytest.raises(ValueError):
        RateLimiter(-1.0)


def test_a_resting_body_is_kept_once_and_a_moving_one_every_sample() -> None:
    buffer = PoseBuffer([0, 1])
    quat = np.tile([1.0, 0, 0, 0], (2, 1))
    for i in range(5):
        positions = np.array([[0.0, 0, 0], [0.01 * i, 0, 0]])
        buffer.sample(0.04 * i, positions, quat)
    times, positions, quaternions, moved = buffer.drain()
    assert moved[:, 0].tolist() == [True, False, False, False, False]
    assert moved[:, 1].all()
    assert positions.shape == (5, 2, 3) and len(buffer) == 0


def test_slow_drift_is_logged_once_it_adds_up() -> None:
    # Each step moves 4 µm, under the threshold; the drift since the last kept pose is what counts.
    buffer = PoseBuffer([0])
    for i in range(10):
        buffer.sample(float(i), np.array([[4e-6 * i, 0, 0]]), np.array([[1.0, 0, 0, 0]]))
    moved = buffer.drain()[3][:, 0]
    assert moved.tolist() == [True, False, False, True, False, False, True, False, False, True]


def test_joint_series_are_sent_per_group_with_fingers_summed(tmp_path: Path) -> None:
    from rerun.chunk import RrdReader

    path = tmp_path / "joints.rrd"
    stream = RemoteStream("test", path, learner=False)  # through the writer process, as the recorder sends them
    # qpos addresses: an "arm" plotting joints 0 and 2, a "gripper" whose opening is qpos[1] + qpos[3].
    joints = JointBuffer({"arm": np.array([[0], [2]]), "gripper": np.array([[1, 3]])})
    joints.sample(0.0, np.array([1.0, 2.0, 3.0, 4.0]))
    joints.sample(0.04, np.array([5.0, 6.0, 7.0, 8.0]))
    joints.send(stream)
    assert stream.close().error is None
    sent, rows = {}, {}
    for chunk in RrdReader(path).store().stream():
        batch = chunk.to_record_batch()
        if "Scalars:scalars" in batch.schema.names:
            sent[chunk.entity_path] = batch.column("Scalars:scalars").to_pylist()
            rows[chunk.entity_path] = len(batch.column("sim_time"))
    assert sent["/arm"] == [[1.0, 3.0], [5.0, 7.0]]
    assert sent["/gripper"] == [[6.0], [14.0]]
    assert rows == {"/arm": 2, "/gripper": 2} and len(joints.times) == 0


def test_a_camera_frame_is_a_jpeg_that_decodes_to_the_picture() -> None:
    import io

    from PIL import Image

    pixels = np.zeros((24, 32, 3), dtype=np.uint8)
    pixels[:, 16:] = (200, 40, 40)  # a red right half
    image = resolve(jpeg_image(pixels, quality=90), rr)
    assert component(image, "media_type").tolist() == ["image/jpeg"]
    blob = bytes(image.blob.as_arrow_array().to_pylist()[0])
    decoded = np.asarray(Image.open(io.BytesIO(blob)))
    assert decoded.shape == pixels.shape
    assert np.abs(decoded.astype(int) - pixels).mean() < 3
