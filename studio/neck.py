"""The active neck: the operator's head orientation to neck joint angles, within limits.

The neck joints' axes (principal axes, in chain order) pick the Euler sequence: a yaw-pitch neck
uses the z-y-x decomposition and drops roll; a yaw-roll-pitch neck uses z-x-y. The head orientation
is taken relative to the robot's torso, which is fixed and aligned with the world.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from studio.robot import RobotSpec

_AXES = "xyz"


class NeckMapper:
    """Head orientation (robot convention: x forward, z up) to neck joints for one robot."""

    def __init__(self, spec: RobotSpec) -> None:
        model = mujoco.MjModel.from_xml_path(str(spec.xml_path))
        axes = [model.jnt_axis[model.joint(n).id] for n in spec.neck.joints]
        self._letters = "".join(_AXES[int(np.argmax(np.abs(a)))] for a in axes)
        self._signs = np.array([float(np.sign(a[np.argmax(np.abs(a))])) for a in axes])
        if len(set(self._letters)) != len(self._letters):
            raise ValueError(f"neck joints repeat an axis ({self._letters}); need distinct principal axes")
        seq = self._letters + "".join(c for c in _AXES if c not in self._letters)
        self._seq = seq.upper()  # intrinsic rotations, chain order
        idx = spec.indices("neck")
        self.lower, self.upper = spec.lower[idx], spec.upper[idx]

    @property
    def sequence(self) -> str:
        return self._letters

    def __call__(self, R_world_head: np.ndarray) -> np.ndarray:
        """Neck angles (n,), rad, clipped to the joint limits."""
        angles = Rotation.from_matrix(np.asarray(R_world_head, dtype=float)).as_euler(self._seq)
        q = angles[: len(self._letters)] * self._signs
        return np.clip(q, self.lower, self.upper)

    def look(self, q: np.ndarray) -> tuple[float, float, float]:
        """The head's (yaw, pitch, roll), rad, that neck angles ``q`` (n,) point it to (yaw left,
        pitch down, roll positive; 0 about an axis the neck has no joint for): the inverse of
        :meth:`__call__` within the limits, whatever the neck's joints are named."""
        out = dict.fromkeys(_AXES, 0.0)
        for letter, sign, v in zip(self._letters, self._signs, np.asarray(q, dtype=float), strict=True):
            out[letter] = float(sign * v)
        return out["z"], out["y"], out["x"]
