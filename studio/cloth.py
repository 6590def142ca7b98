"""A cloth in a task: a MuJoCo 2-D flex whose vertices form a grid (a ``flexcomp`` of
``dim="2"``, ``type="grid"``, or ``type="direct"`` listing a grid's points in the same order),
its seeded placement and the measures its success detectors read from the vertex state.

The grid's vertices are addressed as (i, j): i along the cloth's x (0 at the edge nearest the
robot), j along its y (0 at the robot's right). A flexcomp with ``dof="full"`` gives every vertex
a body with three world-aligned slide joints, so a placement is a vertex position minus the
vertex's rest position. Positions in metres, world frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from studio.errors import StudioError, unknown


class ClothError(StudioError):
    """A cloth definition that does not fit its scene."""


@dataclass(frozen=True)
class ClothSpec:
    """Where a cloth lies and which of its vertices are named (``[cloth]`` of a task.toml).

    flex: the flexcomp's name. count: its grid (vertices along x, along y). x, y: the range of
    the shift of its centre from where the scene puts it (m), yaw: of its turn about z (deg),
    each drawn uniformly on reset. points: named vertices, name -> (i, j).
    """

    flex: str
    count: tuple[int, int]
    x: tuple[float, float] = (0.0, 0.0)
    y: tuple[float, float] = (0.0, 0.0)
    yaw: tuple[float, float] = (0.0, 0.0)
    points: dict[str, tuple[int, int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, (i, j) in self.points.items():
            if not (0 <= i < self.count[0] and 0 <= j < self.count[1]):
                raise ClothError(f"cloth point {name} {(i, j)} is outside the {self.count} grid")

    def index(self, name: str) -> int:
        """The vertex number of a named point (MuJoCo numbers a grid with y fastest)."""
        if name not in self.points:
            raise ClothError(unknown("cloth point", name, sorted(self.points)))
        i, j = self.points[name]
        return i * self.count[1] + j


class Cloth:
    """The flex of a :class:`ClothSpec` in a compiled model: read vertices, place the cloth."""

    def __init__(self, model: mujoco.MjModel, spec: ClothSpec) -> None:
        self.model, self.spec = model, spec
        fid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, spec.flex)
        if fid < 0:
            raise ClothError(f"the scene has no flex {spec.flex!r}")
        self.adr, self.n = int(model.flex_vertadr[fid]), int(model.flex_vertnum[fid])
        if self.n != spec.count[0] * spec.count[1]:
            raise ClothError(f"flex {spec.flex} has {self.n} vertices, not a {spec.count} grid")
        bodies = model.flex_vertbodyid[self.adr : self.adr + self.n]
        if np.any(model.body_jntnum[bodies] != 3):
            raise ClothError(f"flex {spec.flex}: every vertex needs its own 3 slide joints (dof='full')")
        self._qadr = model.jnt_qposadr[model.body_jntadr[bodies]]
        self._dadr = model.jnt_dofadr[model.body_jntadr[bodies]]
        self.rest = model.body_pos[bodies].copy()  # (n, 3) vertex positions at qpos = 0
        self.centre = self.rest.mean(axis=0)
        self.radius = float(model.flex_radius[fid])
        self.flat_area = hull_area(self.rest[:, :2])

    def vertices(self, data: mujoco.MjData) -> np.ndarray:
        """Vertex positions (n, 3), world, m."""
        return data.flexvert_xpos[self.adr : self.adr + self.n].copy()

    def point(self, data: mujoco.MjData, name: str) -> np.ndarray:
        """A named vertex's position (3,)."""
        return data.flexvert_xpos[self.adr + self.spec.index(name)].copy()

    def place(self, data: mujoco.MjData, p: np.ndarray) -> None:
        """Put the vertices at ``p`` (n, 3), at rest (then call mj_forward)."""
        p = np.asarray(p, dtype=float).reshape(self.n, 3)
        for k in range(3):
            data.qpos[self._qadr + k] = p[:, k] - self.rest[:, k]
            data.qvel[self._dadr + k] = 0.0

    def laid(self, dx: float, dy: float, yaw_deg: float) -> np.ndarray:
        """The rest layout turned by ``yaw_deg`` about its centre and shifted by (dx, dy) (n, 3)."""
        c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        v = self.rest - self.centre
        out = self.centre + np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]])
        out[:, 0] += dx
        out[:, 1] += dy
        return out

    def footprint(self, data: mujoco.MjData) -> float:
        """The area the cloth covers on the table, as a fraction of its flat area: the convex hull
        of its vertices seen from above (about 1/2 folded once, 1/4 twice)."""
        return hull_area(self.vertices(data)[:, :2]) / self.flat_area

    def speed(self, data: mujoco.MjData) -> float:
        """The fastest vertex's speed (m/s)."""
        v = np.stack([data.qvel[self._dadr + k] for k in range(3)], axis=1)
        return float(np.max(np.linalg.norm(v, axis=1)))


def hull_area(xy: np.ndarray) -> float:
    """The area of the convex hull of points (n, 2) (m^2; Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.asarray(xy, dtype=float)))
    if len(pts) < 3:
        return 0.0

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    hull = half(pts)[:-1] + half(pts[::-1])[:-1]
    x, y = np.array([p[0] for p in hull]), np.array([p[1] for p in hull])
    return float(0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
