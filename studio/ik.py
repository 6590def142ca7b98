"""Bimanual closed-loop IK on Pinocchio: damped least squares with joint limits, an SE(3) target
filter, and a nullspace posture correction that grows as manipulability falls.

Both arms are solved in one batched step (the arms share no joints, so the stacked 12 x 14 problem
is block diagonal): one code path for left and right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from studio.kinematics import frame_id, joint_q_indices, reduced_model
from studio.robot import SIDES, RobotSpec


@dataclass(frozen=True)
class IKConfig:
    """Solver settings. Units: damping in m (and rad), gains per iteration, manipulability as
    sqrt(det(J J^T)) of the 6 x 7 arm Jacobian."""

    damping: float = 1e-3
    max_step: float = 0.25  # rad per iteration per joint
    iterations: int = 3  # per control tick
    rotation_weight: float = 0.5  # metres per radian in the error norm
    posture_gain: float = 0.02  # always-on nullspace pull toward the rest posture
    singular_gain: float = 0.4  # extra pull when manipulability is below the threshold
    manipulability_threshold: float = 0.01
    filter_alpha: float = 0.35  # SE(3) target filter: fraction of the way to the new target per tick
    # An arm whose target has stayed this far away (m) for `restart_after` solves is stuck in a
    # local minimum (an elbow against its limit): try again from the rest posture, keep the better.
    restart_error: float = 0.02
    restart_after: int = 15
    restart_iterations: int = 30

    def __post_init__(self) -> None:
        if not (0.0 < self.filter_alpha <= 1.0):
            raise ValueError(f"filter_alpha {self.filter_alpha} must be in (0, 1]")
        if self.iterations < 1 or self.damping <= 0 or self.max_step <= 0:
            raise ValueError("iterations must be >= 1 and damping, max_step > 0")


@dataclass(frozen=True)
class IKResult:
    """q: both arms (14,) in action order (left then right), rad. position_error (2,) m and
    rotation_error (2,) rad per arm. manipulability (2,). converged: both under tolerance."""

    q: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    manipulability: np.ndarray
    iterations: int
    converged: bool


#: how far a target's rotation may be from a rotation matrix (largest entry of R^T R - I)
ROTATION_TOL = 1e-2
_I3 = np.eye(3)


def _nearest_rotations(T: np.ndarray) -> np.ndarray:
    """Poses ``(k, 4, 4)`` with each rotation replaced by its nearest rotation matrix.

    Pinocchio's log6 of a rotation shrunk by as little as 1e-5 near the identity is NaN (a
    rotation written with rounded components is), so an arm that reaches such a target would
    end its solve in NaNs. Matrices that are not nearly rotations are refused; the others take
    three Newton steps of the polar decomposition (each squares the defect: 1e-2 goes to 1e-16)."""
    R = T[:, :3, :3]
    defect = float(np.abs(np.swapaxes(R, 1, 2) @ R - _I3).max())
    if defect > ROTATION_TOL or float(np.linalg.det(R).min()) <= 0.0:
        raise ValueError(
            f"target rotations must be rotation matrices (orthonormal, det +1); R^T R is off by {defect:.3g}"
        )
    if defect < 1e-9:  # a rotation to rounding (nearly every target): as it is
        return T
    for _ in range(3):
        R = R @ (1.5 * _I3 - 0.5 * np.swapaxes(R, 1, 2) @ R)
    out = T.copy()
    out[:, :3, :3] = R
    return out


class SE3Filter:
    """Exponential smoothing on SE(3): each update moves ``alpha`` of the way (Pinocchio's
    SE(3) interpolation) from the filtered pose toward the new sample."""

    def __init__(self, alpha: float) -> None:
        self.alpha = alpha
        self._state: pin.SE3 | None = None

    def reset(self, T: np.ndarray | None = None) -> None:
        self._state = None if T is None else pin.SE3(np.asarray(T, dtype=float))

    def __call__(self, T: np.ndarray) -> np.ndarray:
        target = pin.SE3(np.asarray(T, dtype=float))
        self._state = target if self._state is None else pin.SE3.Interpolate(self._state, target, self.alpha)
        return self._state.homogeneous


class BimanualIK:
    """Closed-loop IK for both arms of a robot.

    Args:
        spec: the robot.
        config: solver settings.
    """

    def __init__(self, spec: RobotSpec, config: IKConfig | None = None) -> None:
        self.spec = spec
        self.config = config or IKConfig()
        joints = [j for a in spec.arms for j in a.joints]
        self.model = reduced_model(spec, joints)
        self.data = self.model.createData()
        n = len(spec.arms[0].joints)
        self._qi = np.stack([joint_q_indices(self.model, a.joints) for a in spec.arms])  # (2, n)
        self._fids = [frame_id(self.model, a.ee_site) for a in spec.arms]
        idx = np.concatenate([spec.indices(f"{s}_arm") for s in SIDES])
        self.lower = spec.lower[idx].reshape(2, n)
        self.upper = spec.upper[idx].reshape(2, n)
        self.rest = spec.home[idx].reshape(2, n)
        self._mid = 0.5 * (self.lower + self.upper)
        self._q = self.rest.copy()
        self._W = np.diag([1.0, 1.0, 1.0] + [self.config.rotation_weight] * 3)
        self.filters = [SE3Filter(self.config.filter_alpha) for _ in SIDES]
        self._stuck = np.zeros(2, dtype=int)
        self.restarts = 0

    @property
    def q(self) -> np.ndarray:
        """Current solution, both arms (2 * n,), left then right."""
        return self._q.reshape(-1).copy()

    def reset(self, q: np.ndarray | None = None) -> None:
        self._q = (self.rest if q is None else np.asarray(q, dtype=float).reshape(self.rest.shape)).copy()
        for f in self.filters:
            f.reset()

    def _q_full(self, q: np.ndarray) -> np.ndarray:
        qf = np.zeros(self.model.nq)
        qf[self._qi] = q
        return qf

    def forward(self, q: np.ndarray | None = None) -> np.ndarray:
        """End-effector poses ``(2, 4, 4)`` (left, right) in the world for arm joints ``q``."""
        qq = self._q if q is None else np.asarray(q, dtype=float).reshape(self.rest.shape)
        pin.framesForwardKinematics(self.model, self.data, self._q_full(qq))
        return np.stack([self.data.oMf[f].homogeneous for f in self._fids])

    def _errors(self, targets: list[pin.SE3]) -> tuple[np.ndarray, np.ndarray]:
        """Local-frame errors (2, 6) and their Jacobians (2, 6, n) at the current q."""
        m, d = self.model, self.data
        pin.computeJointJacobians(m, d, self._q_full(self._q))
        pin.updateFramePlacements(m, d)
        err = np.empty((2, 6))
        J = np.empty((2, 6, self._qi.shape[1]))
        for k, (fid, T_t) in enumerate(zip(self._fids, targets, strict=True)):
            iMd = d.oMf[fid].actInv(T_t)
            err[k] = pin.log6(iMd).vector
            Jf = pin.getFrameJacobian(m, d, fid, pin.LOCAL)[:, self._qi[k]]
            J[k] = pin.Jlog6(iMd) @ Jf
        return err, J

    def step(self, targets: list[pin.SE3]) -> tuple[np.ndarray, np.ndarray]:
        """One damped-least-squares iteration toward ``targets``; returns the errors before it."""
        cfg = self.config
        err, J = self._errors(targets)
        W = self._W
        Jw = W @ J
        ew = err @ W  # W is diagonal
        n = J.shape[2]
        free = np.ones((2, n), dtype=bool)
        eye6 = np.eye(6)
        dq = np.zeros((2, n))
        for _ in range(2):  # second pass re-solves with the joints that hit a limit frozen
            Jm = Jw * free[:, None, :]
            A = Jm @ np.swapaxes(Jm, 1, 2) + cfg.damping * eye6
            # pinv via the damped normal equations: J^+ = J^T (J J^T + lambda I)^-1
            Jpinv = np.swapaxes(np.linalg.solve(A, Jm), 1, 2)  # (2, n, 6)
            dq = (Jpinv @ ew[..., None])[..., 0]
            w = np.sqrt(np.maximum(np.linalg.det(Jm @ np.swapaxes(Jm, 1, 2)), 0.0))
            gain = cfg.posture_gain + cfg.singular_gain * np.clip(
                1.0 - w / cfg.manipulability_threshold, 0, 1
            )
            # The projector uses the exact pseudo-inverse: a damped one leaks the posture pull
            # into the task space and stalls convergence.
            N = np.eye(n) - np.linalg.pinv(Jm, rcond=1e-6) @ Jm
            dq += (N @ (gain[:, None] * (self.rest - self._q) * free)[..., None])[..., 0]
            dq *= free
            s = np.max(np.abs(dq), axis=1, keepdims=True) / cfg.max_step
            dq /= np.maximum(s, 1.0)
            q_new = self._q + dq
            hit = ((q_new < self.lower) | (q_new > self.upper)) & free
            if not hit.any():
                break
            free &= ~hit
        self._q = np.clip(self._q + dq, self.lower, self.upper)
        self._w = w
        return err, J

    def _restart(self, k: int, targets: list[pin.SE3], pe: float, re: float) -> tuple[float, float]:
        """Solve arm ``k`` again from the rest posture; keep it if it gets closer. The joint
        command may then move far in one tick: the safety filter limits how fast it is followed."""
        keep = self._q.copy()
        self._q[k] = self.rest[k]
        for _ in range(self.config.restart_iterations):
            err, _ = self.step(targets)
        err, _ = self._errors(targets)
        pe2, re2 = float(np.linalg.norm(err[k, :3])), float(np.linalg.norm(err[k, 3:]))
        if pe2 < pe:
            self.restarts += 1
            other = 1 - k
            self._q[other] = keep[other]  # the other arm is as it was
            return pe2, re2
        self._q = keep
        return pe, re

    def solve(
        self,
        T_world_targets: np.ndarray,
        iterations: int | None = None,
        *,
        filtered: bool = False,
        tol: tuple[float, float] = (1e-3, 1e-2),
    ) -> IKResult:
        """Move toward the targets ``(2, 4, 4)`` (left, right; world, metres).

        Runs ``iterations`` DLS steps (the config's per-tick count by default), stopping early when
        both arms are within ``tol`` (metres, radians). With ``filtered`` the targets first pass
        through the per-arm SE(3) filters (use it once per control tick).
        """
        T = np.asarray(T_world_targets, dtype=float)
        if T.shape != (2, 4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f"targets must be finite with shape (2, 4, 4), got {T.shape}")
        T = _nearest_rotations(T)
        if filtered:
            T = np.stack([f(t) for f, t in zip(self.filters, T, strict=True)])
        targets = [pin.SE3(t) for t in T]
        iters = self.config.iterations if iterations is None else iterations
        done = 0
        for _ in range(iters):
            done += 1
            err, _ = self.step(targets)
            if np.all(np.linalg.norm(err[:, :3], axis=1) < tol[0] * 0.5) and np.all(
                np.linalg.norm(err[:, 3:], axis=1) < tol[1] * 0.5
            ):
                break
        err, J = self._errors(targets)
        pe, re = np.linalg.norm(err[:, :3], axis=1), np.linalg.norm(err[:, 3:], axis=1)
        self._stuck = np.where(pe > self.config.restart_error, self._stuck + 1, 0)
        for k in np.flatnonzero(self._stuck >= self.config.restart_after):
            pe[k], re[k] = self._restart(int(k), targets, float(pe[k]), float(re[k]))
            self._stuck[k] = 0
        err, J = self._errors(targets)
        w = np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, 1, 2)), 0.0))
        return IKResult(self.q, pe, re, w, done, bool(np.all(pe < tol[0]) and np.all(re < tol[1])))
