"""``teabot render``: a PNG of the scene, and one-line errors for bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from teabot import TeaEnv
from teabot.cli import main


def test_render_writes_a_png_of_the_scene(tmp_path: Path) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), "--camera", "top", "--width", "160", "--height", "120", "--settle", "0"]) == 0
    pixels = np.asarray(Image.open(out))
    assert pixels.shape[:2] == (120, 160)
    assert list(tmp_path.iterdir()) == [out]
    # What is in the picture: where the cup and the kettle project (seed 0, nothing moved),
    # their colours; elsewhere the wooden table.
    env = TeaEnv(seed=0)
    cup, kettle = (_patch(pixels, _project(env, "top", env.body_pose(name)[0], 160, 120)) for name in ("cup", "kettle"))
    table = _patch(pixels, _project(env, "top", np.array([0.25, -0.05, 0.0]), 160, 120))
    assert cup.min() > 200 and 0 <= cup[0] - cup[2] < 20, f"the white cup at the centre, got {cup}"
    assert 150 < kettle.min() and kettle.max() < 230 and kettle[2] - kettle[0] > 5, f"the bluish steel lid, got {kettle}"
    assert table[0] - table[2] > 50, f"the wooden table around them, got {table}"


def _project(env: TeaEnv, camera: str, point: np.ndarray, width: int, height: int) -> tuple[int, int]:
    """The (row, column) of the pixel where a world ``point`` appears in ``camera`` (pinhole, fovy)."""
    cam = env.model.camera(camera).id
    local = env.data.cam_xmat[cam].reshape(3, 3).T @ (point - env.data.cam_xpos[cam])  # camera looks along -z
    focal = (height / 2) / np.tan(np.radians(env.model.cam_fovy[cam]) / 2)
    return round(height / 2 - focal * local[1] / -local[2]), round(width / 2 + focal * local[0] / -local[2])


def _patch(pixels: np.ndarray, at: tuple[int, int]) -> np.ndarray:
    """Mean RGB of the 3 x 3 pixels around ``at``."""
    row, col = at
    return pixels[row - 1 : row + 2, col - 1 : col + 2, :3].reshape(-1, 3).mean(axis=0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--camera", "ceiling"], "unknown camera 'ceiling'"),
        (["--width", "5000"], "--width"),
        (["--settle", "-1"], "--settle"),
    ],
)
def test_render_rejects_bad_input_without_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), *args]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_render_wants_a_png_in_an_existing_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "--out", str(tmp_path / "scene.jpg")]) == 2
    assert main(["render", "--out", str(tmp_path / "missing" / "scene.png")]) == 2
    assert capsys.readouterr().err.count("error") == 2
