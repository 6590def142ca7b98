"""Two operators, two robots: the handover scene holds the H1 and the GR-1 across a table; each
headset drives only the robot it chose and reads that robot's eyes; the browser shows both."""

from __future__ import annotations

import asyncio
import os
import time
from pathlib import Path

import aiohttp
import numpy as np
import pytest

from studio.operator import ScriptedOperator
from studio.robot import load_robot
from studio.server import wire
from studio.server.xr import pose_message
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop
from tests.browser.conftest import open_page, run_async, start_server, stop_server

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("STUDIO_SHOTS", "/tmp/studio-shots"))


def _operator(robot: str, radius: float) -> ScriptedOperator:
    spec = load_robot(robot)
    return ScriptedOperator.for_loop(TeleopLoop(spec, MujocoBackend(spec)), radius=radius, look=0.0)


async def _headset(url: str, robot: int, op: ScriptedOperator, moving: bool, seconds: float) -> dict:
    """A headset on ``/xr/ws?robot=K`` for ``seconds``: 30 poses a second (still at home, or
    tracing the operator's circles), every frame acknowledged; returns its last status and the
    frames it read."""
    frames, status = 0, {}
    async with (
        aiohttp.ClientSession() as http,
        http.ws_connect(url.replace("http", "ws", 1) + f"xr/ws?robot={robot}") as ws,
    ):

        async def reader() -> None:
            nonlocal frames, status
            async for msg in ws:
                if msg.type == aiohttp.WSMsgType.BINARY:
                    seq = wire.FEED_HEADER.unpack_from(msg.data)[1]
                    frames += 1
                    await ws.send_json({"v": wire.POSE_SCHEMA, "type": "ack", "seq": seq, "proc_ms": 0.0})
                elif msg.type == aiohttp.WSMsgType.TEXT:
                    status = msg.json()

        task = asyncio.create_task(reader())
        t0 = time.perf_counter()
        while (t := time.perf_counter() - t0) < seconds:
            await ws.send_json(pose_message(op(t if moving else 0.0), t * 1e3))
            await asyncio.sleep(1 / 30)
        await asyncio.sleep(0.3)
        task.cancel()
    return {"frames": frames, "status": status}


def _ee(server, robot: int) -> np.ndarray:
    st = server.get(f"api/state?robot={robot}")
    return np.array([st["end_effectors"][s]["position"] for s in ("left", "right")])


def test_two_headsets_each_drive_their_own_robot_and_the_browser_shows_both(browser):
    server = start_server("--scene", "handover")
    try:
        server.wait(lambda: server.get("api/health")["ok"], timeout=120, what="health")
        robots = server.get("api/state")["robots"]
        assert robots == ["h1_inspire", "gr1_gripper"]
        home = [_ee(server, k) for k in range(2)]

        async def both() -> list[dict]:
            still = _operator("h1_inspire", 0.0)
            moving = _operator("gr1_gripper", 0.08)
            return await asyncio.gather(
                _headset(server.url, 0, still, False, 6.0), _headset(server.url, 1, moving, True, 6.0)
            )

        out = run_async(both())
        # each headset held control of its own robot and read its robot's eyes
        for k, o in enumerate(out):
            assert o["status"]["robot_index"] == k and o["status"]["robot"] == robots[k]
            assert o["status"]["controls"] is True
            assert o["frames"] > 5, o
        moved = [float(np.linalg.norm(_ee(server, k) - home[k], axis=1).max()) for k in range(2)]
        assert moved[1] > 0.03, moved  # the GR-1 followed its operator's circles
        assert moved[0] < 0.01, moved  # the H1's operator stood still: it did not move
        # one world, one clock: both robots' time is the same
        t = [server.get(f"api/state?robot={k}")["time"] for k in range(2)]
        assert abs(t[0] - t[1]) < 0.1

        # a robot the scene does not hold is refused, and counted
        with pytest.raises(Exception, match="400"):
            server.get("api/state?robot=2")

        # the browser's 3-D view draws the whole scene: both robots
        ctx, page = open_page(browser, server.url)
        try:
            page.wait_for_timeout(4000)
            SHOTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(SHOTS / "two_robots.png"))
        finally:
            ctx.close()
        meshes = server.get("api/meshes")["bodies"]
        names = " ".join(str(b["body"]) for b in meshes)
        assert "r1/" in names  # the GR-1's bodies are drawn beside the H1's
    finally:
        stop_server(server)
