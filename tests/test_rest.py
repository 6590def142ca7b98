"""The loop rests only when nobody needs it, and never before a tick has seen the input go."""

from __future__ import annotations

import time

from studio.operator import ScriptedOperator
from studio.robot import load_robot
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop
from tests.conftest import wait_until


def test_the_loop_rests_when_idle_and_holds_before_it_rests():
    spec = load_robot("h1_standin")
    loop = TeleopLoop(spec, MujocoBackend(spec))
    op = ScriptedOperator.for_loop(loop)
    idle = {"v": False}
    loop.may_rest = lambda: idle["v"]
    loop.start()
    try:
        loop.inputs.put(op(0.0))
        assert wait_until(lambda: loop.ticks > 200)  # settled on a still input
        assert not loop.resting  # an operator drives it
        idle["v"] = True
        loop.inputs.clear()  # the operator leaves
        assert wait_until(lambda: loop.resting, timeout=15)
        assert "no_input" in loop.last_held  # it held before it rested
        ticks = loop.ticks
        time.sleep(0.5)
        assert loop.ticks == ticks  # resting: no ticks, no physics
        loop.inputs.put(op(0.0))  # someone is back, and streams
        assert wait_until(lambda: loop.inputs.put(op(0.0)) or loop.ticks > ticks + 30)
        assert not loop.resting
        assert loop.rate() > 45  # the rate of ticking since it woke, not diluted by the rest
    finally:
        loop.stop()
