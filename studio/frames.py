"""Frame conventions: WebXR (y up, -z forward, column-major) and robot world (z up, x forward, wxyz).

The basis change maps a WebXR point to robot coordinates as ``x_r = -z_xr, y_r = -x_xr, z_r = y_xr``.
Poses change as ``C T C^-1``: this also relabels the body axes, so a WebXR viewer (-Z forward,
+Y up) becomes a robot-convention head (x forward, z up), and a WebXR hand joint (-Z along the
bone, +Y out of the back of the hand) becomes a robot-convention hand frame (x toward the
fingers, z out of the back of the hand). Both robots' hand sites use that convention.
"""

from __future__ import annotations

import numpy as np

#: Rotation taking WebXR coordinates to robot coordinates (p_robot = C @ p_xr).
C_ROBOT_XR = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
_C4 = np.eye(4)
_C4[:3, :3] = C_ROBOT_XR


def xr_to_robot(T_xr: np.ndarray) -> np.ndarray:
    """WebXR pose(s) ``(..., 4, 4)`` in metres to robot-world poses (axes relabelled as above)."""
    return _C4 @ np.asarray(T_xr, dtype=float) @ _C4.T


def robot_to_xr(T_robot: np.ndarray) -> np.ndarray:
    """Inverse of :func:`xr_to_robot`."""
    return _C4.T @ np.asarray(T_robot, dtype=float) @ _C4


def matrix_from_column_major(values: np.ndarray) -> np.ndarray:
    """WebXR ``Float32Array(16)`` matrices ``(..., 16)`` (column-major) to ``(..., 4, 4)``."""
    a = np.asarray(values, dtype=float)
    return np.swapaxes(a.reshape(*a.shape[:-1], 4, 4), -1, -2)


def wrist_target(
    T_world_head: np.ndarray,
    T_world_wrist: np.ndarray,
    p_world_anchor: np.ndarray,
    offset: np.ndarray | tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """End-effector target from operator poses (all robot convention), as in the paper.

    The wrist position relative to the operator's head (in world axes) becomes the end-effector
    position relative to the robot's head anchor; the orientation is the absolute wrist
    orientation. Head motion alone therefore leaves the hands where they are.

    Returns:
        ``T_world_ee`` (4, 4), metres.
    """
    T = np.array(T_world_wrist, dtype=float, copy=True)
    p_head_wrist = T_world_wrist[:3, 3] - T_world_head[:3, 3]
    T[:3, 3] = np.asarray(p_world_anchor) + p_head_wrist + np.asarray(offset)
    return T


def quat_wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0 of a rotation matrix."""
    m = np.asarray(R, dtype=float)
    t = np.trace(m)
    if t > 0:
        s = np.sqrt(t + 1.0) * 2
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = np.array([(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s])
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = np.array([(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s])
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = np.array([(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def matrix_from_quat_wxyz(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a quaternion (w, x, y, z), or ``(..., 3, 3)`` of ``(..., 4)``; normalises
    the input."""
    a = np.asarray(q, dtype=float)
    w, x, y, z = np.moveaxis(a / np.linalg.norm(a, axis=-1, keepdims=True), -1, 0)
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def pose(R: np.ndarray | None = None, p: np.ndarray | tuple[float, float, float] | None = None) -> np.ndarray:
    """A 4x4 homogeneous transform from a rotation and a translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def rot(axis: str, angle: float) -> np.ndarray:
    """Rotation matrix about a principal axis ('x', 'y' or 'z') by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    raise ValueError(f"unknown axis {axis!r}; axes: x, y, z")
