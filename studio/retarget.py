"""Hand retargeting: the paper's vector optimiser, on Pinocchio kinematics with NLopt SLSQP.

Solves, per hand and per frame::

    min_q  sum_i || alpha * v_i - f_i(q) ||^2 + beta * || q - q_prev ||^2,   lower <= q <= upper

with ``v_i`` human keypoint vectors in the wrist frame and ``f_i`` the robot's vectors between
sites in the hand-base frame. ``q`` are the actuated hand joints; coupled joints follow linearly,
so the full hand configuration is ``M q + b``. A vector term in "length" mode matches only the
length (a gripper's jaw opening from the thumb-index distance).
"""

from __future__ import annotations

from dataclasses import dataclass

import nlopt
import numpy as np
import pinocchio as pin

from studio.kinematics import frame_id, joint_q_indices, reduced_model
from studio.robot import RobotSpec, Side


@dataclass(frozen=True)
class RetargetResult:
    """q: actuated hand joints (n,), rad or m. error: per-vector residual norms (m) before
    filtering. converged: SLSQP met its tolerance (False when it stopped on the evaluation cap)."""

    q: np.ndarray
    error: np.ndarray
    evaluations: int
    converged: bool


class HandRetargeter:
    """Vector retargeting for one hand, chosen by ``side``; both hands share this code path."""

    def __init__(
        self,
        spec: RobotSpec,
        side: Side,
        *,
        max_evals: int = 60,
        tol: float = 1e-7,
        lowpass: float | None = None,
    ) -> None:
        self.spec = spec
        self.hand = hand = spec.hand(side)
        passive = [c.joint for c in hand.coupling]
        self.model = reduced_model(spec, list(hand.joints) + passive)
        self.data = self.model.createData()
        nq, na = self.model.nq, len(hand.joints)
        # q_full = M q_act + b
        self._M = np.zeros((nq, na))
        self._b = np.zeros(nq)
        self._M[joint_q_indices(self.model, hand.joints), np.arange(na)] = 1.0
        for c in hand.coupling:
            i = joint_q_indices(self.model, [c.joint])[0]
            self._M[i, hand.joints.index(c.source)] = c.ratio
            self._b[i] = c.offset
        act = spec.indices(f"{side}_hand")
        self.lower, self.upper = spec.lower[act].copy(), spec.upper[act].copy()
        # Re-root the reduced model at the hand base: the locked arm only places the hand, so
        # moving every universe-attached placement by the base's inverse makes the world frame
        # the hand-base frame, and vectors and Jacobians need no rotation per evaluation.
        pin.framesForwardKinematics(self.model, self.data, self._M @ self.lower + self._b)
        base_inv = self.data.oMf[frame_id(self.model, hand.base_site)].inverse()
        for j in range(1, self.model.njoints):
            if self.model.parents[j] == 0:
                self.model.jointPlacements[j] = base_inv * self.model.jointPlacements[j]
        for fr in self.model.frames:
            if fr.parentJoint == 0:
                fr.placement = base_inv * fr.placement
        self.data = self.model.createData()
        sites = sorted({s for v in hand.vectors for s in (v.origin, v.task)})
        self._sites = sites
        self._fids = [frame_id(self.model, s) for s in sites]
        # f = S p: each vector is task site minus origin site
        self._S = np.zeros((len(hand.vectors), len(sites)))
        for i, v in enumerate(hand.vectors):
            self._S[i, sites.index(v.task)] += 1.0
            self._S[i, sites.index(v.origin)] -= 1.0
        self._length = np.array([v.mode == "length" for v in hand.vectors])
        self._any_length = bool(self._length.any())
        self._human = np.array([v.human for v in hand.vectors])
        # Sites upstream of every hand joint (the hand base) never move: read them once.
        pin.framesForwardKinematics(self.model, self.data, self._M @ self.lower + self._b)
        self._p = np.array([self.data.oMf[f].translation for f in self._fids])
        self._J = np.zeros((len(sites), 3, nq))
        pin.computeJointJacobians(self.model, self.data, self._M @ self.upper + self._b)
        self._moving = [
            (i, f)
            for i, f in enumerate(self._fids)
            if np.any(pin.getFrameJacobian(self.model, self.data, f, pin.LOCAL_WORLD_ALIGNED) != 0)
        ]
        self.alpha, self.beta = hand.alpha, hand.beta
        self.lowpass = hand.lowpass if lowpass is None else lowpass
        if not (0.0 < self.lowpass <= 1.0):
            raise ValueError(f"lowpass {self.lowpass} must be in (0, 1] (1 = no filter)")
        self._opt = nlopt.opt(nlopt.LD_SLSQP, na)
        self._opt.set_lower_bounds(self.lower)
        self._opt.set_upper_bounds(self.upper)
        self._opt.set_ftol_abs(tol)
        self._opt.set_xtol_abs(1e-4)  # rad: far below what a hand resolves
        self._opt.set_maxeval(max_evals)
        self._target = np.zeros((len(hand.vectors), 3))
        self._q_prev = np.clip(spec.home[act], self.lower, self.upper)
        self._q_out = self._q_prev.copy()
        self._evals = 0
        self._opt.set_min_objective(self._objective)

    @property
    def q(self) -> np.ndarray:
        """The last output (after the low-pass filter)."""
        return self._q_out.copy()

    def reset(self, q: np.ndarray | None = None) -> None:
        """Forget the warm start and filter state (start again from ``q``, default home)."""
        act = self.spec.indices(f"{self.hand.side}_hand")
        q0 = self.spec.home[act] if q is None else np.asarray(q, dtype=float)
        self._q_prev = np.clip(q0, self.lower, self.upper)
        self._q_out = self._q_prev.copy()

    def human_vectors(self, keypoints: np.ndarray) -> np.ndarray:
        """Human vectors ``(n_vec, 3)`` from wrist-frame keypoints ``(25, 3)``, metres."""
        return keypoints[self._human[:, 1]] - keypoints[self._human[:, 0]]

    def robot_vectors(self, q: np.ndarray) -> np.ndarray:
        """Robot vectors ``(n_vec, 3)`` in the hand-base frame for actuated joints ``q``."""
        return self._residual(np.asarray(q, dtype=float), False)[0]

    def _residual(self, q: np.ndarray, jac: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """Robot vectors f(q) (n_vec, 3) and, if asked, df/dq (n_vec, 3, na)."""
        qf = self._M @ q + self._b
        m, d = self.model, self.data
        if jac:
            pin.computeJointJacobians(m, d, qf)  # also places the joints
        else:
            pin.forwardKinematics(m, d, qf)
        p = self._p
        # only the frames the vectors use: a real robot's model holds a frame for every link and
        # site of the whole body, and placing them all cost a third of a gripper's solve
        for i, f in self._moving:
            p[i] = pin.updateFramePlacement(m, d, f).translation
        f = self._S @ p
        if not jac:
            return f, None
        Js, lwa = self._J, pin.LOCAL_WORLD_ALIGNED
        for i, fid in self._moving:
            Js[i] = pin.getFrameJacobian(m, d, fid, lwa)[:3]
        J = (self._S @ Js.reshape(len(Js), -1)).reshape(len(f), 3, -1) @ self._M
        return f, J

    def _objective(self, q: np.ndarray, grad: np.ndarray) -> float:
        self._evals += 1
        f, J = self._residual(q, grad.size > 0)
        dq = q - self._q_prev
        if self._any_length:
            r, dr = self._length_terms(f, J)
        else:
            r, dr = self._target - f, J
        r = r.reshape(-1)
        if grad.size > 0:
            assert dr is not None
            grad[:] = -2.0 * (r @ dr.reshape(len(r), -1)) + 2.0 * self.beta * dq
        return float(r @ r + self.beta * (dq @ dq))

    def _length_terms(self, f: np.ndarray, J: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
        """Residual rows (n_vec, 3) and their Jacobians; a length term keeps only column 0."""
        L = self._length
        r = self._target - f
        n = np.linalg.norm(f[L], axis=1, keepdims=True)
        r[L] = 0.0
        r[L, 0] = np.linalg.norm(self._target[L], axis=1) - n[:, 0]
        dr = None
        if J is not None:
            u = f[L] / np.maximum(n, 1e-9)
            dr = J.copy()
            dr[L] = 0.0
            dr[L, 0] = np.einsum("ij,ijk->ik", u, J[L])
        return r, dr

    def solve(self, human_vectors: np.ndarray) -> RetargetResult:
        """Retarget one frame of human vectors ``(n_vec, 3)`` (metres, wrist frame).

        Warm-starts from and regularises toward the previous solution; applies the low-pass
        filter ``q_out = a q + (1 - a) q_out_prev`` with ``a = lowpass`` (robot.toml's by default).
        """
        v = np.asarray(human_vectors, dtype=float)
        if v.shape != self._target.shape or not np.all(np.isfinite(v)):
            raise ValueError(f"human vectors must be finite with shape {self._target.shape}, got {v.shape}")
        self._target = self.alpha * v
        self._evals = 0
        x0 = np.clip(self._q_prev, self.lower, self.upper)
        try:
            q = self._opt.optimize(x0)
            converged = self._opt.last_optimize_result() in (
                nlopt.FTOL_REACHED,
                nlopt.XTOL_REACHED,
                nlopt.SUCCESS,
                nlopt.STOPVAL_REACHED,
            )
        except nlopt.RoundoffLimited:
            q, converged = x0, False
        q = np.clip(q, self.lower, self.upper)
        f, _ = self._residual(q, False)
        r = self._length_terms(f, None)[0] if self._any_length else self._target - f
        self._q_prev = q
        a = self.lowpass
        self._q_out = a * q + (1.0 - a) * self._q_out
        return RetargetResult(self._q_out.copy(), np.linalg.norm(r, axis=1), self._evals, bool(converged))

    def __call__(self, keypoints: np.ndarray) -> RetargetResult:
        """Retarget from wrist-frame keypoints ``(25, 3)``."""
        return self.solve(self.human_vectors(keypoints))
