"""The 25-joint WebXR hand skeleton: names, keypoints in the wrist frame, pinch, a synthetic hand.

Keypoints are expressed in the robot-convention wrist frame (x toward the fingers, z out of the
back of the hand; see :mod:`studio.frames`), the same convention as the robots' hand sites.
"""

from __future__ import annotations

import functools

import numpy as np

from studio.frames import pose, rot

JOINT_NAMES: tuple[str, ...] = (
    "wrist",
    "thumb-metacarpal",
    "thumb-phalanx-proximal",
    "thumb-phalanx-distal",
    "thumb-tip",
    *(
        f"{f}-finger-{b}"
        for f in ("index", "middle", "ring", "pinky")
        for b in ("metacarpal", "phalanx-proximal", "phalanx-intermediate", "phalanx-distal", "tip")
    ),
)
NUM_JOINTS = 25
WRIST = 0
TIPS = (4, 9, 14, 19, 24)
THUMB_TIP, INDEX_TIP = 4, 9


def keypoints_in_wrist(p_world_joints: np.ndarray, T_world_wrist: np.ndarray) -> np.ndarray:
    """Joint positions ``(25, 3)`` in world coordinates to the wrist frame ``(25, 3)``, metres."""
    R, p = T_world_wrist[:3, :3], T_world_wrist[:3, 3]
    return (np.asarray(p_world_joints) - p) @ R


def pinch_distance(p_joints: np.ndarray) -> float:
    """Distance from the thumb tip to the index tip, metres (any common frame)."""
    return float(np.linalg.norm(p_joints[THUMB_TIP] - p_joints[INDEX_TIP]))


# A mid-sized adult hand: knuckle positions (x, y toward the thumb) and phalanx lengths, metres.
_FINGERS = (
    ("index", 0.088, 0.022, (0.040, 0.024, 0.020)),
    ("middle", 0.090, 0.003, (0.045, 0.028, 0.021)),
    ("ring", 0.085, -0.016, (0.042, 0.027, 0.021)),
    ("pinky", 0.078, -0.032, (0.033, 0.019, 0.019)),
)


def _frame(direction: np.ndarray, dorsal: np.ndarray) -> np.ndarray:
    x = direction / np.linalg.norm(direction)
    z = dorsal - (dorsal @ x) * x
    z /= np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def synthetic_hand(side: str, curl: float = 0.0, pinch: float = 0.0) -> np.ndarray:
    """A plausible human hand pose in its own wrist frame (robot convention).

    Args:
        side: "left" or "right" (the thumb lies toward -y on the left hand, +y on the right).
        curl: 0 open, 1 fist: flexion of every finger.
        pinch: 0 none, 1 thumb tip on the index tip.

    Returns:
        ``(25, 4, 4)`` joint poses in the wrist frame: x along the bone toward the tip, z dorsal
        (a new array: the caller may change it).
    """
    if side not in ("left", "right"):
        raise ValueError(f"unknown side {side!r}; sides: left, right")
    return _synthetic_hand(side, float(curl), float(pinch)).copy()


@functools.lru_cache(maxsize=512)
def _synthetic_hand(side: str, curl: float, pinch: float) -> np.ndarray:
    """:func:`synthetic_hand`, kept for the exact inputs seen last: a scripted operator holds a
    hand's curl and pinch for most of its plan, and building the pose took a third of a
    scripted episode's time."""
    t = 1.0 if side == "right" else -1.0
    out = np.tile(np.eye(4), (NUM_JOINTS, 1, 1))
    z_up = np.array([0.0, 0.0, 1.0])
    for k, (_, knuckle_x, y, lengths) in enumerate(_FINGERS):
        flex = (curl + (0.45 * pinch if k == 0 else 0.0)) * np.array([1.3, 1.6, 1.0])
        base = np.array([0.012, t * y * 0.6, 0.0])
        knuckle = np.array([knuckle_x, t * y, 0.0])
        pts = [base, knuckle]
        R = np.eye(3)
        for L, a in zip(lengths, flex, strict=True):
            R = R @ rot("y", a)
            pts.append(pts[-1] + R @ np.array([L, 0.0, 0.0]))
        j0 = 5 + 5 * k
        dirs = [pts[1] - pts[0], pts[2] - pts[1], pts[3] - pts[2], pts[4] - pts[3], pts[4] - pts[3]]
        R = np.eye(3)
        for i in range(5):
            if i >= 2:
                R = R @ rot("y", flex[i - 2])
            out[j0 + i] = pose(_frame(dirs[i], R @ z_up), pts[i])
    # thumb: metacarpal from the base of the palm, opposing as it curls
    opp = 0.6 + 0.6 * max(curl, pinch)
    d0 = rot("x", -t * opp) @ np.array([np.cos(0.75), t * np.sin(0.75), 0.0])
    pts = [np.array([0.025, t * 0.022, -0.012])]
    R = np.eye(3)
    for L, a in zip((0.045, 0.032, 0.028), np.array([0.2, 0.5, 0.5]) * curl, strict=True):
        R = R @ rot("z", -t * a)
        pts.append(pts[-1] + R @ d0 * L)
    if pinch > 0:  # pull the chain toward the index tip, more toward the tip
        delta = out[9, :3, 3] - pts[3]
        for i, w in enumerate((0.0, 0.25, 0.6, 1.0)):
            pts[i] = pts[i] + pinch * w * delta
    dirs = [pts[1] - pts[0], pts[2] - pts[1], pts[3] - pts[2], pts[3] - pts[2]]
    dorsal = rot("x", -t * opp) @ np.array([0.0, -t * 0.3, 1.0])
    for i in range(4):
        out[1 + i] = pose(_frame(dirs[i], dorsal), pts[i])
    out.flags.writeable = False  # shared by every call with these inputs
    return out
