"""Replaying a recorded episode on the simulated robot.

The replay starts from the episode's recorded simulator state and sends the recorded actions,
one frame at a time, each held for the frame's share of control ticks; ``seek`` jumps to any
frame by restoring that frame's recorded state exactly. Recorded at the control rate, a replay
reproduces the recorded joint trajectory to numerical precision; recorded at a lower rate it
differs by what the unrecorded in-between commands did (see ``tests/test_recording.py``).

In a scene of several robots one robot's dataset holds its own actions but the whole scene's
state: such a replay (``follow_states``) plays by restoring each frame's recorded state, every
robot and object as it was, rather than simulating one robot's actions beside robots that would
stand still.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from studio.dataset import DatasetError, LeRobotDataset
from studio.sim import MujocoBackend


@dataclass(frozen=True)
class ReplayResult:
    """q_replayed, q_recorded: (n, nu) joint positions at each frame. error: max abs difference
    per frame (rad or m)."""

    q_replayed: np.ndarray
    q_recorded: np.ndarray

    @property
    def error(self) -> np.ndarray:
        return np.abs(self.q_replayed - self.q_recorded).max(axis=1)


class Replayer:
    """Plays one episode of a dataset on a backend.

    Args:
        dataset: the dataset (or its directory). episode: which episode.
        backend: the simulated robot (same robot and scene as recorded).
        control_rate: the rate the actions were sent at while recording (Hz).
        follow_states: play by restoring each frame's recorded state (a scene of several
            robots) instead of simulating the recorded actions.
    """

    def __init__(
        self,
        dataset: LeRobotDataset | str | Path,
        episode: int,
        backend: MujocoBackend,
        control_rate: float = 60.0,
        follow_states: bool = False,
    ) -> None:
        self.dataset = dataset if isinstance(dataset, LeRobotDataset) else LeRobotDataset(dataset)
        self.episode = episode
        self.dataset.check_layout(backend.spec.name, backend.spec.action_names)
        frames = self.dataset.frames(episode)
        if "sim.state" not in frames:
            raise DatasetError(f"episode {episode} has no simulator state (recorded on hardware?)")
        self.actions = frames["action"].astype(float)
        self.q = frames["observation.state"].astype(float)
        self.states = frames["sim.state"].astype(float)
        if self.states.shape[1] != backend.state_size:
            raise DatasetError(
                f"episode {episode} was recorded with another robot or scene (state size "
                f"{self.states.shape[1]}, this one {backend.state_size})"
            )
        self.backend = backend
        self.fps = self.dataset.fps
        self.ticks_per_frame = max(1, round(control_rate / self.fps))
        self.dt = 1.0 / (self.fps * self.ticks_per_frame)
        self.follow_states = follow_states
        self.index = 0
        self.playing = False
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self.actions)

    def seek(self, index: int) -> None:
        """Restore frame ``index``'s recorded state exactly (scrubbing)."""
        if not 0 <= index < len(self):
            raise DatasetError(f"frame {index} outside 0..{len(self) - 1}")
        with self._lock:
            self.backend.set_sim_state(self.states[index])
            self.index = index

    def step(self) -> bool:
        """Apply the current frame's action for one frame's time (or, following states, restore
        the next frame's); False at the episode's end."""
        with self._lock:
            if self.index >= len(self):
                return False
            if self.follow_states:
                if self.index + 1 < len(self):
                    self.backend.set_sim_state(self.states[self.index + 1])
            else:
                self.backend.command(self.actions[self.index])
                for _ in range(self.ticks_per_frame):
                    self.backend.advance(self.dt)
            self.index += 1
            return self.index < len(self)

    def run(self) -> ReplayResult:
        """Replay the whole episode from its first frame, as fast as possible."""
        self.seek(0)
        out = np.empty_like(self.q)
        for i in range(len(self)):
            out[i] = self.backend.read().q
            self.step()
        return ReplayResult(out, self.q)

    def play(self, stop: threading.Event, on_frame: Callable[[int], None] | None = None) -> None:
        """Play in real time until the end or ``stop`` is set (call on a thread of its own)."""
        period = 1.0 / self.fps
        next_t = time.perf_counter()
        self.playing = True
        try:
            while not stop.is_set() and self.playing:
                if not self.step():
                    break
                if on_frame is not None:
                    on_frame(self.index)
                next_t += period
                stop.wait(max(0.0, next_t - time.perf_counter()))
        finally:
            self.playing = False
