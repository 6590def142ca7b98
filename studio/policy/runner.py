"""A trained policy driving the robot: observations in, aggregated joint targets out.

Each policy step takes the robot's joint positions and the newest stereo pair (any size: it is
resized the way training resized the recorded video), predicts a chunk of absolute joint
positions, and returns the temporally aggregated action for this step. Steps are counted in the
dataset's frames (``fps``); the control loop runs faster and holds each action between steps.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import torch

from studio.policy.aggregate import TemporalAggregator
from studio.policy.checkpoint import load_policy
from studio.policy.config import PolicyError
from studio.policy.data import resize_images, to_tensor
from studio.robot import RobotSpec


class PolicyRunner:
    """Loads a checkpoint and runs it step by step.

    Args:
        checkpoint: a checkpoint file (or a training folder holding ``last.pt``).
        device: where the network runs. m: temporal aggregation's decay (the checkpoint's
            setting, 0.01 by default, when None).
    """

    def __init__(self, checkpoint: str | Path, device: str = "cpu", m: float | None = None) -> None:
        self.model, self.payload = load_policy(checkpoint, device)
        self.device = torch.device(device)
        self.config = self.model.config
        meta = self.payload["meta"]
        self.action_names: list[str] = list(meta.get("action_names") or [])
        self.fps = float(meta.get("fps") or 30)  # the policy's step rate
        self.recorded_hw = tuple(int(v) for v in meta.get("recorded_hw") or self.config.image_hw)
        self.robot: str | None = meta.get("robot")
        self.aggregator = TemporalAggregator(self.config.chunk, self.config.temporal_m if m is None else m)
        self.t = 0
        self.last_ms = 0.0

    def check_robot(self, spec: RobotSpec) -> None:
        """Refuse a robot whose action layout is not the one the policy was trained on."""
        if self.action_names and list(spec.action_names) != self.action_names:
            raise PolicyError(
                f"policy {self.payload['path']} was trained on {self.robot or 'another robot'} "
                f"({len(self.action_names)} actions); this robot is {spec.name} ({len(spec.action_names)})"
            )

    def reset(self) -> None:
        self.aggregator.reset()
        self.t = 0

    def chunk(self, q: np.ndarray, images: np.ndarray) -> np.ndarray:
        """The raw chunk (k, n) for joint positions q (n,) and images (2, H, W, 3) uint8."""
        q = np.asarray(q, dtype=np.float32)
        if q.shape != (self.model.n,) or not np.isfinite(q).all():
            raise PolicyError(f"state must be {self.model.n} finite joint positions, not {q.shape}")
        ims = resize_images(np.asarray(images)[: self.config.n_cameras], self.config.image_hw)
        s = torch.from_numpy(q)[None].to(self.device)
        x = to_tensor(ims)[None].to(self.device)
        return self.model.predict(s, x)[0].cpu().numpy().astype(float)

    def step(self, q: np.ndarray, images: np.ndarray) -> np.ndarray:
        """One policy step: predict, aggregate, and return this step's action (n,)."""
        t0 = time.perf_counter()
        self.aggregator.add(self.t, self.chunk(q, images))
        action = self.aggregator(self.t)
        self.t += 1
        self.last_ms = (time.perf_counter() - t0) * 1e3
        return action
