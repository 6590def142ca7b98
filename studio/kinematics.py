"""Pinocchio models of a robot, built from the same MJCF that MuJoCo loads.

The chains the solvers use (both arms; one hand) are reduced models: every other joint is locked
at a reference configuration. Sites become Pinocchio frames of the same name.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pinocchio as pin

from studio.errors import RobotSpecError, unknown
from studio.robot import RobotSpec


def full_model(spec: RobotSpec) -> pin.Model:
    """The whole fixed-base robot as a Pinocchio model.

    Pinocchio (4.1) misplaces a site under joint-less bodies (it skips their offsets: a site on
    a torso welded above a pelvis, or on a hand fixed to a wrist link), so every site's frame is
    set from MuJoCo's pose of it at the zero configuration (``spec.site_poses``, taken when the
    robot loaded), relative to its parent joint.
    """
    model = pin.buildModelFromMJCF(str(spec.xml_path))
    data = model.createData()
    pin.forwardKinematics(model, data, configuration(model, spec.qpos0))
    for name, T in spec.site_poses.items():
        if model.existFrame(name):
            f = model.frames[model.getFrameId(name)]
            f.placement = data.oMi[f.parentJoint].inverse() * pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    return model


def configuration(model: pin.Model, positions: dict[str, float]) -> np.ndarray:
    """A Pinocchio configuration vector from joint positions by name (others at 0)."""
    q = pin.neutral(model)
    for name, value in positions.items():
        if model.existJointName(name):
            q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def reduced_model(
    spec: RobotSpec, keep: Iterable[str], reference: dict[str, float] | None = None
) -> pin.Model:
    """A model with only the ``keep`` joints free; the rest locked at ``reference`` (home by default)."""
    full = full_model(spec)
    keep = list(keep)
    names = [full.names[i] for i in range(1, full.njoints)]
    for n in keep:
        if n not in names:
            raise RobotSpecError(unknown("joint", n, names))
    ref = reference if reference is not None else spec.joint_positions(spec.home)
    lock = [full.getJointId(n) for n in names if n not in keep]
    return pin.buildReducedModel(full, lock, configuration(full, ref))


def frame_id(model: pin.Model, name: str) -> int:
    """Id of a frame (site) by name, with a helpful error."""
    if not model.existFrame(name):
        raise RobotSpecError(unknown("frame", name, [f.name for f in model.frames]))
    return int(model.getFrameId(name))


def joint_q_indices(model: pin.Model, names: Iterable[str]) -> np.ndarray:
    """Indices in ``q`` of 1-DoF joints, in the order given."""
    return np.array([model.joints[model.getJointId(n)].idx_q for n in names], dtype=int)
