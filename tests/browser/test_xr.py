"""The headset page in headless Chromium with an emulated Quest (iwer), against a real server."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from tests.browser.conftest import ARTIFACTS, start_server, stop_server

pytestmark = pytest.mark.browser
IWER = Path(__file__).resolve().parent / "node_modules" / "iwer" / "build" / "iwer.min.js"
SETUP = """
const device = new IWER.XRDevice(IWER.metaQuest3);
device.primaryInputMode = 'hand';
device.stereoEnabled = true;
device.installRuntime({ forceInstall: true });  // Chromium already has a navigator.xr
window.__xr = device;
"""


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory):
    # test-only eye markers: a red square in the left image, a blue one in the right
    s = start_server("--eye-markers", "--dataset", str(tmp_path_factory.mktemp("xr") / "ds"))
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    yield s
    stop_server(s)


def _enter(browser, url):
    ctx = browser.new_context(viewport={"width": 1000, "height": 700})
    ctx.add_init_script(IWER.read_text() + "\n" + SETUP)
    page = ctx.new_page()
    # the websocket path: WebRTC, the page's default, has its own tests (test_rtc.py)
    page.goto(url + "xr/?transport=ws")
    page.locator("#enter").wait_for()
    page.wait_for_function("!document.getElementById('enter').disabled", timeout=30000)
    page.click("#enter")
    page.wait_for_function("document.body.dataset.xr === 'running'", timeout=30000)
    engage(page)
    return ctx, page


def engage(page, on: bool = True) -> None:
    """The engage gesture: both hands pinched for more than half a second, then released."""
    if page.evaluate("window.studioXR.engaged") == on:
        return
    page.evaluate("window.__xr.hands.left.updatePinchValue(1); window.__xr.hands.right.updatePinchValue(1)")
    page.wait_for_function(f"window.studioXR.engaged === {'true' if on else 'false'}", timeout=15000)
    page.evaluate("window.__xr.hands.left.updatePinchValue(0); window.__xr.hands.right.updatePinchValue(0)")
    page.wait_for_timeout(500)


@pytest.fixture
def headset(server, browser):
    if not IWER.exists():
        pytest.skip("iwer is not installed (bash .ci/run installs it: npm ci --prefix tests/browser)")
    ctx, page = _enter(browser, server.url)
    yield page
    ctx.close()


def _xr(server):
    xr = server.get("api/stats")["xr"]
    return next(iter(xr.values())) if xr else None


def test_session_starts_and_both_hands_stream_valid_poses(server, headset):
    s = server.wait(
        lambda: (
            (x := _xr(server))
            and x["poses"] > 60
            and x["hands_tracked"].get("left", 0) > 30
            and x["hands_tracked"].get("right", 0) > 30
            and x
        ),
        timeout=60,
        what="poses from both hands",
    )
    assert s["rejected"] == {}, s["rejected"]
    st = server.get("api/state")
    assert st["control"]["key"].startswith("xr:")
    assert "no_input" not in st["tracking"]["held"]


def test_moving_the_emulated_hands_moves_the_end_effectors(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")

    def target(side):
        return np.asarray(server.get("api/state")["targets"][side]["position"])

    for side in ("left", "right"):
        # operator's right (+x in WebXR) is the robot's right (-y); up is up; forward (-z) is forward
        for axis, delta, robot_axis, sign in (("x", 0.12, 1, -1), ("y", 0.12, 2, 1), ("z", -0.12, 0, 1)):
            p0 = target(side)
            for _ in range(4):  # as a hand moves: 3 cm at a time (a 12 cm teleport is a jump, held)
                headset.evaluate(f"window.__xr.hands.{side}.position.{axis} += {delta / 4}")
                time.sleep(0.1)
            moved = server.wait(
                lambda side=side, p0=p0, ra=robot_axis, sg=sign: sg * (target(side)[ra] - p0[ra]) > 0.08,
                timeout=20,
                what=f"{side} hand along {axis}",
            )
            assert moved
    ARTIFACTS.mkdir(exist_ok=True)
    headset.screenshot(path=str(ARTIFACTS / "xr.png"))


def test_turning_the_head_turns_the_neck(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")
    q = np.array([0.0, np.sin(0.2), 0.0, np.cos(0.2)])  # 0.4 rad about +y: look left (x, y, z, w)
    headset.evaluate(f"window.__xr.quaternion.set({q[0]}, {q[1]}, {q[2]}, {q[3]})")
    server.wait(
        lambda: server.get("api/state")["neck"]["neck_yaw_joint"] > 0.3, timeout=20, what="neck yaw left"
    )


def test_a_pinch_closes_the_hand_and_opening_reopens_it(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")
    index = "R_index_proximal_joint"  # the real H1's right Inspire hand
    fingers = [index, "R_thumb_proximal_yaw_joint"]

    def joints():
        return server.get("api/state")["joints"]

    headset.evaluate("window.__xr.hands.right.updatePinchValue(0)")
    open_q = server.wait(lambda: (j := joints()) and j, what="state")
    headset.evaluate("window.__xr.hands.right.updatePinchValue(1)")  # iwer blends to its pinch pose
    closed = server.wait(
        lambda: (j := joints())[index] > open_q[index] + 0.2 and j,
        timeout=20,
        what="the index finger to close",
    )
    assert any(closed[f] != open_q[f] for f in fingers)
    headset.evaluate("window.__xr.hands.right.updatePinchValue(0)")
    server.wait(
        lambda: joints()[index] < closed[index] - 0.15,
        timeout=20,
        what="the hand to reopen",
    )


def _each_eye_its_own_image(page, name: str) -> None:
    """The page's canvas shows the left image (its red marker) on the left and the right image
    (its blue marker) on the right, and is not black."""
    import cv2

    ARTIFACTS.mkdir(exist_ok=True)
    path = ARTIFACTS / name
    page.locator("#gl").screenshot(path=str(path))
    img = cv2.imread(str(path))[:, :, ::-1].astype(int)  # RGB
    w = img.shape[1]
    red = (img[..., 0] > 170) & (img[..., 1] < 80) & (img[..., 2] < 80)
    blue = (img[..., 2] > 170) & (img[..., 0] < 80) & (img[..., 1] < 80)
    left, right = slice(0, w // 2), slice(w // 2, w)
    assert red[:, left].sum() > 50 and blue[:, right].sum() > 50, (red[:, left].sum(), blue[:, right].sum())
    assert red[:, right].sum() < 10 and blue[:, left].sum() < 10
    assert img.mean() > 20  # not a black page


def test_each_eye_shows_its_own_image(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")
    headset.wait_for_function("window.studioXR.frames > 0 || document.body.dataset.xr === 'running'")
    import time

    time.sleep(3.0)  # a few frames drawn
    _each_eye_its_own_image(headset, "xr_eyes.png")


def test_outside_vr_the_page_shows_the_live_feed(server, browser):
    """Before entering VR (or where WebXR is missing) the page's canvas is the feed, not black."""
    ctx = browser.new_context(viewport={"width": 1000, "height": 700})
    try:
        page = ctx.new_page()
        page.goto(server.url + "xr/")
        page.wait_for_function("window.studioXR && window.studioXR.previewed > 3", timeout=30000)
        assert page.evaluate("document.body.dataset.xr") != "running"
        _each_eye_its_own_image(page, "xr_preview.png")
    finally:
        ctx.close()


def test_the_status_strip_shows_connection_rates_and_recording(server, headset):
    import time

    import cv2

    headset.wait_for_function("window.studioXR.hudText.includes('ENGAGED')", timeout=20000)
    # recording from a script: it takes control (a watcher may not record), and hands it back after
    operator = server.get("api/state")["control"]["key"]
    me = server.take_control()
    server.post("api/record", {"cmd": "start"}, me)
    try:
        headset.wait_for_function("window.studioXR.hudText.includes('REC')", timeout=20000)
        text = headset.evaluate("window.studioXR.hudText")
        assert "connected" in text and "poses" in text and "frames" in text and "latency" in text
        time.sleep(1.0)
        ARTIFACTS.mkdir(exist_ok=True)
        path = ARTIFACTS / "xr_status.png"
        headset.locator("#gl").screenshot(path=str(path))
        img = cv2.imread(str(path))[:, :, ::-1].astype(int)
        h = img.shape[0]
        # the strip sits under the feed: red "REC" text there, in both eyes
        red = (img[..., 0] > 200) & (img[..., 1] < 140) & (img[..., 2] < 140)
        w = img.shape[1]
        lower = slice(h // 2, h)
        assert red[lower, : w // 2].sum() > 20 and red[lower, w // 2 :].sum() > 20
    finally:
        server.post("api/record", {"cmd": "stop"}, me)
        server.post("api/control", {"cmd": "hand_over", "to": operator}, me)
    headset.wait_for_function("window.studioXR.hudText.includes('1 episodes saved')", timeout=60000)


def test_a_dropped_socket_holds_the_robot_and_the_page_resumes_without_a_jump(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")
    before = server.get("api/state")
    headset.evaluate("window.studioXR.ws.close()")
    server.wait(lambda: "no_input" in server.get("api/state")["tracking"]["held"], timeout=10, what="hold")
    # the page reconnects by itself and streams again
    server.wait(
        lambda: (
            (x := _xr(server))
            and x["poses"] > 10
            and "no_input" not in server.get("api/state")["tracking"]["held"]
        ),
        timeout=30,
        what="resume",
    )
    after = server.get("api/state")
    for side in ("left", "right"):
        # the arms stayed, and the target was taken up from where the arm is (the safety model)
        ee = np.subtract(after["end_effectors"][side]["position"], before["end_effectors"][side]["position"])
        anchor = np.subtract(after["targets"][side]["position"], before["end_effectors"][side]["position"])
        assert np.linalg.norm(ee) < 0.01 and np.linalg.norm(anchor) < 0.01, (side, ee, anchor)


def test_a_pinch_closes_the_gr1_gripper(browser):
    s = start_server("--robot", "gr1_gripper")
    try:
        s.wait(lambda: s.get("api/health")["ok"], what="health")
        ctx, page = _enter(browser, s.url)
        try:
            s.wait(lambda: (x := _xr(s)) and x["poses"] > 30, timeout=60, what="poses")
            page.evaluate("window.__xr.hands.left.updatePinchValue(0)")
            open_q = s.wait(
                lambda: (q := s.get("api/state")["joints"]["left_gripper_joint"]) > 0.02 and q,
                timeout=20,
                what="an open gripper",
            )
            page.evaluate("window.__xr.hands.left.updatePinchValue(1)")
            s.wait(
                lambda: s.get("api/state")["joints"]["left_gripper_joint"] < open_q - 0.015,
                timeout=20,
                what="the gripper to close",
            )
            page.evaluate("window.__xr.hands.left.updatePinchValue(0)")
            s.wait(
                lambda: s.get("api/state")["joints"]["left_gripper_joint"] > open_q - 0.005,
                timeout=20,
                what="the gripper to reopen",
            )
        finally:
            ctx.close()
    finally:
        stop_server(s)


def test_the_robot_follows_only_while_engaged(server, headset):
    server.wait(lambda: (x := _xr(server)) and x["poses"] > 30, timeout=60, what="poses")

    def target():
        return np.asarray(server.get("api/state")["targets"]["right"]["position"])

    engage(headset, False)
    server.wait(lambda: "disengaged" in server.get("api/state")["tracking"]["held"], what="hold")
    p0 = target()
    headset.evaluate("window.__xr.hands.right.position.x += 0.15")
    headset.wait_for_timeout(1500)
    assert np.linalg.norm(target() - p0) < 0.005, "moved while disengaged"
    engage(headset, True)  # re-anchored: no jump on engaging, then it follows again
    server.wait(lambda: "disengaged" not in server.get("api/state")["tracking"]["held"], what="engaged")
    p1 = target()
    # the hand moved 0.15 m while disengaged; without re-anchoring the target would jump by that.
    # What remains is the wrist's own motion as the engage pinch is released (iwer's pinch pose).
    assert np.linalg.norm(p1 - p0) < 0.05, "jumped on engaging"
    headset.evaluate("window.__xr.hands.right.position.x += 0.12")
    server.wait(lambda: p1[1] - target()[1] > 0.08, timeout=20, what="following again")
