"""Two operators, two robots: the handover scene holds the H1 and the GR-1 across a table; each
headset drives only the robot it chose and reads that robot's eyes; the browser shows both."""

from __future__ import annotations

import asyncio
import os
import time
from collections.abc import Iterator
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
from tests.browser.conftest import Server, open_page, run_async, start_server, stop_server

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


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    s = start_server("--scene", "handover", "--data-root", str(tmp_path_factory.mktemp("data")))
    try:
        s.wait(lambda: s.get("api/health")["ok"], timeout=120, what="health")
        yield s
    finally:
        stop_server(s)


def test_two_headsets_each_drive_their_own_robot_and_the_browser_shows_both(server, browser):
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


def _neck(server, robot: int) -> dict[str, float]:
    return server.get(f"api/state?robot={robot}")["neck"]


def test_a_browser_chooses_the_robot_it_drives_and_sees_through(server, browser):
    """The panel's Drive dropdown: the page's feed comes from that robot's eyes, Take control
    takes that robot, and the look pad turns that robot's neck, not the other's. Then a take of
    that robot, recorded from the panel into its own dataset, replays the scene: its neck back
    where the take began and turning as it did."""
    ctx, page = open_page(browser, server.url + "?transport=ws")
    try:
        page.wait_for_function("document.getElementById('studio-client') !== null", timeout=60000)
        me = page.evaluate("Number(document.getElementById('studio-client').dataset.client)")

        def my_feed() -> dict | None:
            mine = [c for c in server.get("api/stats")["clients"] if c["viser_client"] == me]
            return mine[0] if mine else None

        server.wait(lambda: (f := my_feed()) is not None and f["robot"] == 0 and f["acked"] > 0, what="feed")
        # clicks dispatched in the page: a real mouse click waits on the renderer, and software
        # WebGL drawing two robots on a busy machine may not draw a frame in 30 s
        page.get_by_label("Drive").dispatch_event("click")
        page.get_by_role("option", name="2: gr1_gripper").dispatch_event("click")
        server.wait(lambda: page.evaluate("document.getElementById('studio-client').dataset.robot") == "1")
        server.wait(lambda: (f := my_feed()) is not None and f["robot"] == 1, what="robot 2's feed")
        drawn = page.evaluate("window.studioFeed.drawn")
        server.wait(
            lambda: page.evaluate("window.studioFeed.drawn") > drawn + 3,
            timeout=90,
            what="robot 2's frames drawn",
        )

        button = page.get_by_role("button", name="Take control")
        mine = page.get_by_text("You control robot 2 (gr1_gripper)")
        t_end = time.time() + 45
        while not (mine.count() and mine.first.is_visible()) and time.time() < t_end:
            if button.is_enabled():
                button.dispatch_event("click", timeout=5000)
            page.wait_for_timeout(1000)
        assert server.get("api/state?robot=1")["control"]["key"] == f"ui:{me}"

        before = [_neck(server, k) for k in range(2)]
        box = page.locator("#sf-canvas").bounding_box()
        x0, y0 = box["x"] + box["width"] * 0.6, box["y"] + box["height"] * 0.5

        page.mouse.move(x0, y0)
        page.mouse.down()
        for i in range(1, 13):
            page.mouse.move(x0 - box["width"] * 0.4 * i / 12, y0)
            time.sleep(0.02)
        page.mouse.up()
        server.wait(
            lambda: _neck(server, 1)["head_yaw_joint"] > before[1]["head_yaw_joint"] + 0.05,
            what="robot 2 looks left",
        )
        assert _neck(server, 0) == pytest.approx(before[0], abs=0.01)  # the H1 did not turn
        SHOTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(SHOTS / "two_robots_drive_2.png"))

        # a take of robot 2 from the Record panel, its neck turning back to straight ahead meanwhile
        def yaw() -> float:
            return _neck(server, 1)["head_yaw_joint"]

        page.get_by_role("button", name="Start", exact=True).dispatch_event("click")
        server.wait(lambda: server.get("api/record?robot=1")["state"] == "recording", what="robot 2 records")
        time.sleep(0.5)
        began = yaw()
        page.get_by_role("button", name="Look straight ahead").dispatch_event("click")
        server.wait(lambda: yaw() < began - 0.05, what="robot 2 looks back")
        time.sleep(0.5)
        page.get_by_role("button", name="Stop", exact=True).dispatch_event("click")
        rec: dict = {}

        def saved() -> bool:
            rec.update(server.get("api/record?robot=1"))
            return rec["episodes"] == 1

        try:
            server.wait(saved, timeout=90, what="the take saved")
        except AssertionError as e:
            raise AssertionError(f"{e}: {rec}") from None
        ended = yaw()
        # a replay would move robot 1 too: refused while someone else drives it
        page.get_by_text("Replay", exact=True).first.dispatch_event("click")  # open the folder
        other = server.post("api/control", {"cmd": "take", "robot": 0})["credential"]
        page.get_by_role("button", name="Load", exact=True).dispatch_event("click")
        page.get_by_text("a replay of this scene would move it").first.wait_for(timeout=30000)
        server.post("api/control", {"cmd": "release", "robot": 0}, credential=other)
        # replayed: the scene as recorded, robot 2's neck at the take's start, then turning back
        page.get_by_role("button", name="Load", exact=True).dispatch_event("click")
        page.get_by_text("frame 1 /").first.wait_for(timeout=60000)
        assert yaw() == pytest.approx(began, abs=0.03)
        page.get_by_role("button", name="Play", exact=True).dispatch_event("click")
        server.wait(lambda: yaw() < began - 0.05, timeout=30, what="the replayed neck turning back")
        server.wait(lambda: abs(yaw() - ended) < 0.03, timeout=30, what="the replay's end")
        page.screenshot(path=str(SHOTS / "two_robots_replay.png"))
        page.get_by_role("button", name="Close", exact=True).dispatch_event("click")
        page.get_by_text("Replay closed").first.wait_for(timeout=30000)
    finally:
        ctx.close()


def test_the_headset_page_offers_the_scenes_robots(server, browser):
    """Before entering VR the headset page lists the robots; choosing one reloads it driving
    that robot (its connection names it)."""
    ctx = browser.new_context(viewport={"width": 1000, "height": 700})
    try:
        page = ctx.new_page()
        page.goto(server.url + "xr/")
        pick = page.locator("#robot")
        page.wait_for_function("!document.getElementById('robot-pick').hidden", timeout=60000)
        assert pick.locator("option").all_inner_texts() == ["1: h1_inspire", "2: gr1_gripper"]
        pick.select_option("1")
        page.wait_for_url("**/xr/?robot=1", timeout=30000)
        server.wait(
            lambda: [x for x in server.get("api/stats")["xr"].values() if x["robot"] == 1],
            timeout=60,
            what="a headset driving robot 2",
        )
        assert page.locator("#robot").input_value() == "1"
        # and it shows that robot's feed outside VR (not black)
        page.wait_for_function("window.studioXR && window.studioXR.previewed > 3", timeout=60000)
        SHOTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(SHOTS / "headset_two_robots.png"))
    finally:
        ctx.close()
