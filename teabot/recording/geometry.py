"""The scene's geometry for Rerun: each visible geom of a body as an archetype in the body's frame."""

from __future__ import annotations

from typing import Any, Sequence

import mujoco
import numpy as np

from teabot.recording.remote import Call, RemoteStream, escape_entity_path_part, rerun_call

VISIBLE_GEOM_GROUPS = (0, 1, 2)  # MuJoCo's viewer shows groups 0-2 by default; collision-only geoms sit above
INFINITE_PLANE_HALF_SIZE = 1.5  # m; a plane of size 0 is infinite in MuJoCo, drawn this large


def entity_name(model: mujoco.MjModel, kind: mujoco.mjtObj, index: int, fallback: str) -> str:
    name = mujoco.mj_id2name(model, kind, index)
    return escape_entity_path_part(name) if name else f"{fallback}_{index}"


def xyzw(wxyz: np.ndarray) -> np.ndarray:
    """MuJoCo stores quaternions as (w, x, y, z); Rerun wants (x, y, z, w)."""
    return np.asarray(wxyz)[..., [1, 2, 3, 0]]


def _geom_rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    material = model.geom_matid[geom]
    rgba = model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom]
    return (np.clip(rgba, 0.0, 1.0) * 255).astype(np.uint8)


def visible_geoms(model: mujoco.MjModel) -> list[int]:
    """The geoms a viewer would draw: default-visible groups, not fully transparent."""
    return [
        g
        for g in range(model.ngeom)
        if model.geom_group[g] in VISIBLE_GEOM_GROUPS and _geom_rgba(model, g)[3] > 0
    ]


def geometry_archetypes(model: mujoco.MjModel, geoms: Sequence[int]) -> dict[str, Any]:
    """Rerun archetypes for ``geoms`` of one body, batched by shape, in the body's frame.

    MuJoCo's ``size`` conventions: sphere (r), capsule and cylinder (r, half-length) along
    the geom's z axis, box and ellipsoid (half-extents), plane (half-extents in x, y).
    Rerun's capsule runs from its origin along +z, so it is shifted by half a length.
    """
    by_type: dict[int, list[int]] = {}
    for g in geoms:
        by_type.setdefault(int(model.geom_type[g]), []).append(g)
    parts: dict[str, Any] = {}
    for geom_type, ids in by_type.items():
        pos = model.geom_pos[ids]
        quat = model.geom_quat[ids]
        size = model.geom_size[ids]
        colors = np.stack([_geom_rgba(model, g) for g in ids])
        if geom_type == mujoco.mjtGeom.mjGEOM_BOX:
            parts["boxes"] = rerun_call.Boxes3D(half_sizes=size, centers=pos, quaternions=xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type == mujoco.mjtGeom.mjGEOM_PLANE:
            half = np.where(size[:, :2] > 0, size[:, :2], INFINITE_PLANE_HALF_SIZE)
            half_sizes = np.column_stack([half, np.full(len(ids), 1e-3)])
            parts["planes"] = rerun_call.Boxes3D(half_sizes=half_sizes, centers=pos, quaternions=xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            half_sizes = size if geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID else np.repeat(size[:, :1], 3, axis=1)
            key = "ellipsoids" if geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID else "spheres"
            parts[key] = rerun_call.Ellipsoids3D(half_sizes=half_sizes, centers=pos, quaternions=xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE:
            rotations = np.stack([_rotation_matrix(q) for q in quat])
            start = pos - rotations[:, :, 2] * size[:, 1:2]
            parts["capsules"] = rerun_call.Capsules3D(
                lengths=2 * size[:, 1], radii=size[:, 0], translations=start, quaternions=xyzw(quat), colors=colors
            )
        elif geom_type == mujoco.mjtGeom.mjGEOM_CYLINDER:
            parts["cylinders"] = rerun_call.Cylinders3D(
                lengths=2 * size[:, 1], radii=size[:, 0], centers=pos, quaternions=xyzw(quat), colors=colors, fill_mode="solid"
            )
        elif geom_type == mujoco.mjtGeom.mjGEOM_MESH:
            for g in ids:
                parts[f"mesh_{g}"] = _mesh_archetype(model, g)
        # Height fields and SDFs are not in this project's scenes; they are left out of the drawing.
    return parts


def _rotation_matrix(wxyz: np.ndarray) -> np.ndarray:
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, np.asarray(wxyz, dtype=float))
    return matrix.reshape(3, 3)


def _mesh_archetype(model: mujoco.MjModel, geom: int) -> Call:
    """A mesh geom's triangles, placed by the geom's pose in its body (MuJoCo recentres meshes)."""
    mesh = model.geom_dataid[geom]
    first, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    face_first, face_count = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    vertices = model.mesh_vert[first : first + count] @ _rotation_matrix(model.geom_quat[geom]).T + model.geom_pos[geom]
    faces = model.mesh_face[face_first : face_first + face_count]
    return rerun_call.Mesh3D(vertex_positions=vertices, triangle_indices=faces, albedo_factor=_geom_rgba(model, geom))


def log_geometry(model: mujoco.MjModel, stream: RemoteStream) -> tuple[list[int], dict[int, str]]:
    """Log every visible geom of ``model`` once, in its body's frame; return the bodies that
    move and their entity paths.

    A body welded to the world (``body_weldid == 0``) never moves: it gets one static
    pose, from the model's rest configuration. A moving body's pose is logged per sample.
    """
    geoms_of_body: dict[int, list[int]] = {}
    for g in visible_geoms(model):
        geoms_of_body.setdefault(int(model.geom_bodyid[g]), []).append(g)
    rest = mujoco.MjData(model)
    mujoco.mj_kinematics(model, rest)
    moving, paths = [], {}
    for body, geoms in sorted(geoms_of_body.items()):
        name = "fixed" if body == 0 else entity_name(model, mujoco.mjtObj.mjOBJ_BODY, body, "body")
        path = f"world/{name}"  # the world body's own geoms (floor, table) are world/fixed
        for key, archetype in geometry_archetypes(model, geoms).items():
            stream.log(f"{path}/{key}", archetype, static=True)
        if model.body_weldid[body] == 0:
            pose = rerun_call.Transform3D(translation=rest.xpos[body], quaternion=xyzw(rest.xquat[body]))
            stream.log(path, pose, static=True)
        else:
            moving.append(body)
            paths[body] = path
    stream.log("world", rerun_call.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    return moving, paths
