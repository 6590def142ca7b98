"""Visual geometry of a compiled MuJoCo model: one triangle mesh per body, in the body's frame,
and the triangles of each cloth (a 2-D flex), whose vertices move on their own.

The browser UI and the headset page draw the robot and the scene from these meshes, so what they
show is what MuJoCo simulates and renders; a robot's meshes are thinned further for them
(:data:`BROWSER_FACES`): a page in software WebGL, or a phone, drawing 76k faces answered a click
after tens of seconds, where the camera renders those faces on the server in 36 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh

from studio.frames import matrix_from_quat_wxyz, pose

#: the faces the browser and the headset page draw of the meshes in a model, at most (about);
#: MuJoCo's camera draws the model's own
BROWSER_FACES = 25_000


@dataclass(frozen=True)
class BodyMesh:
    """A body's geoms merged into one mesh (body frame, metres) with per-face RGBA colours."""

    body: str
    body_id: int
    mesh: trimesh.Trimesh


@dataclass(frozen=True)
class FlexMesh:
    """A 2-D flex (a cloth): its vertices are ``data.flexvert_xpos[vert_adr : vert_adr + n]``
    (world frame), its triangles index them."""

    name: str
    vert_adr: int
    n_vertices: int
    faces: np.ndarray  # (m, 3) int32
    rgba: np.ndarray  # (4,) uint8


def flex_meshes(model: mujoco.MjModel) -> list[FlexMesh]:
    """The triangles of every 2-D flex of the model."""
    out = []
    for f in range(model.nflex):
        if int(model.flex_dim[f]) != 2:
            continue
        adr, n = int(model.flex_elemdataadr[f]), int(model.flex_elemnum[f])
        faces = np.asarray(model.flex_elem[adr : adr + 3 * n], dtype=np.int32).reshape(n, 3)
        rgba = (np.clip(model.flex_rgba[f], 0, 1) * 255).astype(np.uint8)
        out.append(
            FlexMesh(
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_FLEX, f) or f"flex{f}",
                int(model.flex_vertadr[f]),
                int(model.flex_vertnum[f]),
                faces,
                rgba,
            )
        )
    return out


def _primitive(model: mujoco.MjModel, g: int) -> trimesh.Trimesh | None:
    t, size = int(model.geom_type[g]), model.geom_size[g]
    G = mujoco.mjtGeom
    if t == G.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size)
    if t == G.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    if t == G.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[12, 12])
    if t == G.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=20)
    if t == G.mjGEOM_ELLIPSOID:
        m = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        m.apply_scale(size)
        return m
    if t == G.mjGEOM_MESH:
        mid = model.geom_dataid[g]
        va, vn = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
        fa, fn = model.mesh_faceadr[mid], model.mesh_facenum[mid]
        return trimesh.Trimesh(
            model.mesh_vert[va : va + vn].copy(), model.mesh_face[fa : fa + fn].copy(), process=False
        )
    return None  # planes, height fields: drawn by the viewer's own ground


def _rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    mat = model.geom_matid[g]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[g]
    return (np.clip(rgba, 0, 1) * 255).astype(np.uint8)


def body_meshes(
    model: mujoco.MjModel, *, groups: tuple[int, ...] = (0, 1, 2), faces: int | None = BROWSER_FACES
) -> list[BodyMesh]:
    """Meshes of every body that has visible geoms (world static geoms under body 0). Mesh geoms
    are decimated alike so that they draw about ``faces`` faces together (None: as they are)."""
    drawn = [
        g
        for g in range(model.ngeom)
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        and model.geom_group[g] in groups
        and model.geom_rgba[g][3] != 0
    ]
    total = int(sum(model.mesh_facenum[model.geom_dataid[g]] for g in drawn))
    scale = 1.0 if faces is None or total <= faces else faces / total
    out = []
    for b in range(model.nbody):
        parts = []
        for g in np.flatnonzero(model.geom_bodyid == b):
            if model.geom_group[g] not in groups or model.geom_rgba[g][3] == 0:
                continue
            m = _primitive(model, int(g))
            if m is None:
                continue
            if scale < 1.0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH and len(m.faces) > 60:
                m = m.simplify_quadric_decimation(face_count=max(60, int(scale * len(m.faces))))
            m.apply_transform(pose(matrix_from_quat_wxyz(model.geom_quat[g]), model.geom_pos[g]))
            m.visual = trimesh.visual.ColorVisuals(
                m, face_colors=np.tile(_rgba(model, int(g)), (len(m.faces), 1))
            )
            parts.append(m)
        if parts:
            mesh = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
            assert isinstance(mesh, trimesh.Trimesh)
            out.append(BodyMesh(model.body(b).name or "world", b, mesh))
    return out


def mesh_payload(meshes: list[BodyMesh], pos: np.ndarray, quat: np.ndarray) -> list[dict[str, object]]:
    """The bodies of ``/api/meshes``: each mesh in its body frame with the body's world pose."""
    out: list[dict[str, object]] = []
    for m, p, q in zip(meshes, pos, quat, strict=True):
        colors = m.mesh.visual.face_colors  # type: ignore[union-attr]
        out.append(
            {
                "body": m.body,
                "vertices": np.round(m.mesh.vertices, 5).reshape(-1).tolist(),
                "faces": m.mesh.faces.reshape(-1).tolist(),
                "face_colors": colors[:, :3].reshape(-1).tolist(),
                "position": p.tolist(),
                "wxyz": q.tolist(),
            }
        )
    return out
