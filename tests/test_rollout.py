"""A policy rollout in a running studio session: the policy drives (neck included), an operator
takes over and is recorded as a correction episode, handing back resumes the policy, and reset
puts the scene back."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from studio.dataset import LeRobotDataset  # noqa: E402
from studio.operator import ScriptedOperator  # noqa: E402
from studio.policy.act import ACT  # noqa: E402
from studio.policy.checkpoint import save_checkpoint  # noqa: E402
from studio.policy.config import PolicyConfig  # noqa: E402
from studio.robot import load_robot  # noqa: E402
from studio.rollout import Rollout  # noqa: E402
from studio.session import Session, SessionConfig  # noqa: E402
from tests.conftest import wait_until  # noqa: E402


def test_rollout_takeover_and_reset(tmp_path: Path) -> None:
    spec = load_robot("h1_standin")
    torch.manual_seed(0)
    model = ACT(PolicyConfig.tiny(chunk=8), spec.nu)
    home = np.asarray(spec.home, dtype=float)
    # a policy whose actions sit at home with the neck turned left: its output is its bias
    target = home.copy()
    target[spec.indices("neck")[0]] += 0.3
    with torch.no_grad():
        model.action_head.weight.zero_()
        model.action_head.bias.zero_()
    model.set_stats(home, np.ones(spec.nu), target, np.ones(spec.nu))
    ckpt = save_checkpoint(
        tmp_path / "p.pt", model, {"action_names": list(spec.action_names), "fps": 30, "robot": spec.name}
    )
    s = Session(SessionConfig(robot="h1_standin", width=80, height=64, dataset=str(tmp_path / "ds"))).start()
    r = Rollout(s, ckpt)
    try:
        start_q = s.backend.read().q.copy()
        r.start()
        neck = spec.indices("neck")[0]
        assert wait_until(lambda: r.steps >= 10 and s.loop.action_driven, 30.0)
        assert wait_until(lambda: s.backend.read().q[neck] > start_q[neck] + 0.2, 30.0)  # the head turns
        # an operator engages: the policy lets go and the segment is recorded as a correction
        op = ScriptedOperator.for_loop(s.loop)
        stop = threading.Event()

        def feed() -> None:
            t0 = time.perf_counter()
            while not stop.is_set():
                s.loop.inputs.put(op(time.perf_counter() - t0))
                time.sleep(1 / 60)

        feeder = threading.Thread(target=feed, daemon=True)
        feeder.start()
        assert wait_until(lambda: r.state == "takeover", 30.0)
        assert s.recorder.status.state == "recording"
        assert not s.loop.action_driven
        time.sleep(1.0)
        stop.set()
        feeder.join()
        # the input goes stale: the policy drives again, the correction is saved
        assert wait_until(lambda: r.state == "running" and s.loop.action_driven, 30.0)
        s.recorder.wait_saved()
        ds = LeRobotDataset(tmp_path / "ds")
        assert ds.num_episodes == 1 and r.corrections == 1
        meta = ds.episode_meta(0)
        assert meta["correction"] is True and meta["policy"] == "p.pt"
        r.reset()
        assert r.state == "stopped" and not s.loop.action_driven
        assert np.abs(s.backend.read().q - start_q).max() < 1e-9
    finally:
        r.stop()
        s.stop()
