"""A trained policy driving the live studio's robot, with operator takeover.

One click starts it: at each new camera frame, no faster than the rate it was trained at (its
dataset's fps, or a fraction of it), the policy steps on the robot's joint positions and that
stereo pair, and the loop holds the temporally aggregated action (through the safety filter)
until the next. The policy moves the neck too, so the head turns as the policy says.

Takeover (beyond the paper, which names relabelling as missing): the moment an operator's live
input drives the robot (a headset engages), the policy lets go and the operator's segment is
recorded as an episode marked ``correction``; when the operator disengages, the policy takes
over again from the state the operator left, with a fresh aggregation (its old chunks describe
a robot that is no longer there). ``reset`` puts the scene back as it was when the rollout
started.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from pathlib import Path
from typing import TYPE_CHECKING, Any

from studio import timing
from studio.errors import StudioError

if TYPE_CHECKING:
    from studio.session import Session

#: hold reasons of a tick (TeleopLoop.last_held) that mean no operator drives the robot
_NOT_LIVE = ("no_input", "disengaged", "stale", "head")


class Rollout:
    """Runs a :class:`studio.policy.runner.PolicyRunner` against a running session.

    Args:
        session: the studio session. checkpoint: the policy. device: where it runs.
        m: temporal aggregation's decay (the checkpoint's, 0.01 by default). record_corrections:
        record takeover segments as correction episodes.
    """

    def __init__(
        self,
        session: Session,
        checkpoint: str | Path,
        device: str = "cpu",
        m: float | None = None,
        record_corrections: bool = True,
    ) -> None:
        import torch

        from studio.policy.runner import PolicyRunner

        # one intra-op thread: torch's pool would otherwise spin on the loop's core too
        torch.set_num_threads(1)
        self.runner = PolicyRunner(checkpoint, device, m)
        self.runner.check_robot(session.spec)
        self.session = session
        self.checkpoint = str(checkpoint)
        self.record_corrections = record_corrections
        self.state = "stopped"  # stopped | running | takeover
        self.steps = 0
        self.corrections = 0
        self.error: str | None = None
        self._step_times: deque[float] = deque(maxlen=60)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._initial = session.backend.sim_state()
        self._correcting = False

    # -- control ------------------------------------------------------------------------------
    def start(self) -> Rollout:
        if self._thread is not None and self._thread.is_alive():
            return self
        if self.session.replaying is not None:
            raise StudioError("close the replay before starting a policy")
        self.runner.reset()
        self._stop.clear()
        self.state = "running"
        self.error = None
        self._thread = threading.Thread(target=self._run, name="policy-rollout", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the policy; the robot holds where it is."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None
        self._end_correction()
        self.session.loop.set_action(None)
        with self.session.loop.lock:
            self.session.loop.reset()  # hold here: IK targets from the measured state
        self.state = "stopped"

    def reset(self) -> None:
        """Stop and put the scene and robot back as they were when the rollout was created (in a
        scene of several robots the others stay where they are: ``set_scene_state``)."""
        self.stop()
        s = self.session
        with s.loop.lock, s.backend.lock:
            s.backend.set_scene_state(self._initial)
            s.loop.reset()
        self.runner.reset()
        self.steps = 0

    def status(self) -> dict[str, Any]:
        hz = timing.rate(self._step_times)
        return {
            "state": self.state,
            "checkpoint": self.checkpoint,
            "steps": self.steps,
            "policy_hz": round(hz, 2),
            "inference_ms": round(self.runner.last_ms, 2),
            "dataset_fps": self.runner.fps,
            "temporal_m": self.runner.aggregator.m,
            "corrections": self.corrections,
            "error": self.error,
        }

    # -- the thread ---------------------------------------------------------------------------
    def _run(self) -> None:
        s = self.session
        loop, cam = s.loop, s.camera
        seq = -1
        last_step = -1e9
        period = 0.95 / self.runner.fps  # a frame a little early still counts
        try:
            while not self._stop.is_set():
                cam.demand()  # the policy needs frames whether or not anyone watches
                frame = cam.wait(seq, timeout=0.5)
                if frame is None:
                    continue
                seq = frame.seq
                held = loop.last_held
                live = (
                    self.state != "stopped"
                    and not loop.action_driven
                    and not any(h in held for h in _NOT_LIVE)
                )
                if live and self.steps > 0:
                    if self.state != "takeover":
                        loop.set_action(None)  # a stale action must not wait for the hand-back
                        # recording first: whoever sees "takeover" sees its correction recording
                        self._begin_correction()
                        self.state = "takeover"
                    continue
                if self.state == "takeover":  # handed back
                    self._end_correction()
                    self.runner.reset()
                    self.state = "running"
                if time.perf_counter() - last_step < period:
                    continue  # a chunk's actions are one trained step apart, not one frame
                sample = loop.samples.get()
                if sample is None:
                    continue
                last_step = time.perf_counter()
                action = self.runner.step(sample.q, frame.images)
                loop.set_action(action)
                self.steps += 1
                self._step_times.append(time.perf_counter())
        except Exception as e:  # the policy failed: hold still, say why
            self.error = f"{type(e).__name__}: {e}"
            loop.set_action(None)
            self.state = "stopped"

    def _begin_correction(self) -> None:
        rec = self.session.recorder
        if not self.record_corrections or rec.status.state == "recording":
            return
        try:
            rec.start(meta={"correction": True, "policy": Path(self.checkpoint).name})
            self._correcting = True
        except StudioError as e:
            self.error = f"correction not recorded: {e}"

    def _end_correction(self) -> None:
        if self._correcting:
            self._correcting = False
            self.session.recorder.stop()
            self.corrections += 1
