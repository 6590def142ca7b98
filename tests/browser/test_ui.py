"""The studio's browser UI in real headless Chromium against a real `studio serve`."""

from __future__ import annotations

import contextlib
import time

import numpy as np
import pytest

from tests.browser.conftest import ARTIFACTS, feed_brightness, open_page

pytestmark = pytest.mark.browser


def neck(server) -> dict[str, float]:
    return server.get("api/state")["neck"]


def controller(server):
    c = server.get("api/state")["control"]
    return None if c is None else c["key"]


def take_control(page, timeout: float = 45.0) -> None:
    """Click "Take control" until this page says it controls the robot. The button may turn
    disabled between a check and a click (control granted meanwhile), so no single click is
    waited on for long. The click is dispatched in the page, not moved there with the mouse:
    Playwright's wait for a "stable" element takes two animation frames and its mouse input waits
    on the renderer, and a busy machine's software WebGL draws under one frame a second, so a
    2 s click never landed (a disabled button ignores the event, so the race stays harmless)."""
    button = page.get_by_role("button", name="Take control")
    button.wait_for(timeout=30000)
    mine = page.get_by_text("You control the robot")
    t_end = time.time() + timeout
    while time.time() < t_end:
        if mine.count() and mine.first.is_visible():
            return
        if button.is_enabled():
            with contextlib.suppress(Exception):
                button.dispatch_event("click", timeout=5000)
        with contextlib.suppress(Exception):
            mine.first.wait_for(timeout=2000)
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "take_control_failed.png"))
    raise AssertionError("this page never got control of the robot")


def wait_watching(page, timeout: float = 60.0) -> None:
    """Wait until this page's Control panel says it watches. Read from the page's text, not a
    visible element: a busy machine's second page in software WebGL lays out late, and a 30 s wait
    for visibility timed out once in CI. On failure the message holds what the panel said."""
    try:
        page.wait_for_function(
            "document.body.innerText.includes('Watching')", timeout=timeout * 1000, polling=500
        )
    except Exception as e:
        ARTIFACTS.mkdir(exist_ok=True)
        with contextlib.suppress(Exception):
            page.screenshot(path=str(ARTIFACTS / "watching_failed.png"))
        said = page.evaluate(
            "[...document.querySelectorAll('strong')].map(e => e.parentElement.innerText).join(' | ')"
        )
        raise AssertionError(f"this page never said it watches; its panel says: {said[:500]}") from e


def drag(page, x0: float, y0: float, dx: float, dy: float, steps: int = 12) -> None:
    page.mouse.move(x0, y0)
    page.mouse.down()
    for i in range(1, steps + 1):
        page.mouse.move(x0 + dx * i / steps, y0 + dy * i / steps)
        time.sleep(0.02)
    page.mouse.up()


def feed_box(page):
    page.wait_for_function("document.getElementById('sf-canvas') !== null", polling=250)
    return page.locator("#sf-canvas").bounding_box()


def test_page_shows_the_robot_and_a_live_feed(server, browser):
    ctx, page = open_page(browser, server.url)
    try:
        server.wait(lambda: feed_brightness(page) > 30, timeout=60, what="a non-black feed")
        ARTIFACTS.mkdir(exist_ok=True)
        path = ARTIFACTS / "ui.png"
        import cv2

        def robot_view() -> tuple[np.ndarray, float]:
            """The 3-D view (centre of the page, right of the feed, left of the panel) of a fresh
            screenshot, and its share of dark robot pixels."""
            page.screenshot(path=str(path))
            img = cv2.imread(str(path))
            h, w = img.shape[:2]
            view = img[int(h * 0.2) : int(h * 0.65), int(w * 0.3) : int(w * 0.7)]
            return view, float(np.mean(view.max(axis=2) < 110))

        # the robot's meshes arrive after the page (software WebGL on a busy machine: seconds)
        t_end = time.time() + 45.0
        view, dark = robot_view()
        while dark <= 0.01 and time.time() < t_end:
            time.sleep(1.0)
            view, dark = robot_view()
        # it draws the robot: dark robot colours and the table's wood, not a flat background
        assert dark > 0.01, f"no robot-dark pixels in the 3-D view ({dark:.4f})"
        assert view.std() > 20
        # the feed: both halves bright and different (two eyes)
        left, right = feed_brightness(page, "left"), feed_brightness(page, "right")
        assert left > 30 and right > 30
        # and its frame-rate line under it, which says what the page draws: over 4 s, the line's
        # readings against the frames the page counted (software WebGL on a loaded machine can
        # hold the page below a few frames a second, so the check is of agreement, not speed)
        page.wait_for_function(
            "/^[0-9]+[.][0-9] fps$/.test(document.getElementById('sf-stats').textContent)", timeout=30000
        )
        readings, n0, t0 = [], page.evaluate("window.studioFeed.drawn"), time.time()
        for _ in range(8):
            time.sleep(0.5)
            readings.append(float(page.locator("#sf-stats").text_content().split()[0]))
        rate = (page.evaluate("window.studioFeed.drawn") - n0) / (time.time() - t0)
        line = float(np.median(readings))
        assert 0 <= line < 100, readings
        assert abs(line - rate) <= max(1.0, 0.5 * rate), (readings, rate)
    finally:
        ctx.close()


def test_mouse_drag_on_the_feed_turns_the_neck(server, browser):
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        server.wait(lambda: controller(server) is not None, what="control")
        box = feed_box(page)
        before = neck(server)
        # drag right and down: look right (yaw falls) and down (pitch grows)
        drag(
            page,
            box["x"] + box["width"] * 0.3,
            box["y"] + box["height"] * 0.3,
            box["width"] * 0.25,
            box["height"] * 0.25,
        )
        after = server.wait(
            lambda: (n := neck(server))["neck_yaw_joint"] < before["neck_yaw_joint"] - 0.05 and n,
            what="neck yaw to turn right",
        )
        assert after["neck_pitch_joint"] > before["neck_pitch_joint"] - 1e-3
        # and back left: yaw grows again
        drag(page, box["x"] + box["width"] * 0.6, box["y"] + box["height"] * 0.5, -box["width"] * 0.4, 0)
        server.wait(lambda: neck(server)["neck_yaw_joint"] > after["neck_yaw_joint"] + 0.05, what="yaw left")
    finally:
        ctx.close()


def test_touch_drag_turns_the_neck_on_a_phone(server, browser):
    ctx, page = open_page(
        browser,
        server.url,
        viewport={"width": 390, "height": 844},
        is_mobile=True,
        has_touch=True,
        device_scale_factor=2,
    )
    try:
        take_control(page)
        box = feed_box(page)
        assert box["width"] <= 390
        before = neck(server)
        cdp = ctx.new_cdp_session(page)
        x0, y0 = box["x"] + box["width"] * 0.6, box["y"] + box["height"] * 0.3
        cdp.send("Input.dispatchTouchEvent", {"type": "touchStart", "touchPoints": [{"x": x0, "y": y0}]})
        for i in range(1, 13):
            cdp.send(
                "Input.dispatchTouchEvent",
                {
                    "type": "touchMove",
                    "touchPoints": [
                        {"x": x0 - box["width"] * 0.4 * i / 12, "y": y0 + box["height"] * 0.4 * i / 12}
                    ],
                },
            )
            time.sleep(0.02)
        cdp.send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})
        # dragged left and down: look left (yaw grows) and down (pitch grows)
        server.wait(lambda: neck(server)["neck_yaw_joint"] > before["neck_yaw_joint"] + 0.05, what="yaw left")
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "phone.png"))
    finally:
        ctx.close()


def test_grip_control_closes_the_hand(server, browser):
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        # the real H1's right Inspire hand (its URDF's joint names)
        fingers = [f"R_{f}_proximal_joint" for f in ("index", "middle", "ring", "pinky")]
        before = server.get("api/state")["joints"]
        box = page.get_by_text("Grip right").bounding_box()
        # the slider's number field sits on the same row as its label
        field = page.locator("input[type='text'], input:not([type])").filter().all()
        target = min(field, key=lambda el: abs((el.bounding_box() or {"y": 1e9})["y"] - box["y"]))
        target.fill("1")
        target.press("Enter")
        server.wait(
            lambda: all(server.get("api/state")["joints"][f] > before[f] + 0.8 for f in fingers),
            timeout=20,
            what="the right hand to close",
        )
    finally:
        ctx.close()


def test_second_client_watches_until_it_takes_control(server, browser):
    # two pages of software WebGL share two cores: at 1280x800 each drew under two frames a
    # second (one alone draws 12-25) and every input event waits for a frame; at 800x500 they
    # drew 22 and 31
    small = {"viewport": {"width": 800, "height": 500}}
    ctx1, p1 = open_page(browser, server.url, **small)
    ctx2, p2 = open_page(browser, server.url, **small)
    try:
        take_control(p1)
        clients = server.wait(lambda: server.get("api/clients"), what="clients")
        server.wait(lambda: server.get("api/clients")["control"] is not None, what="control")
        me1 = p1.evaluate("Number(document.getElementById('studio-client').dataset.client)")
        assert server.get("api/clients")["control"]["key"] == f"ui:{me1}"
        assert len(clients["clients"]) >= 2
        wait_watching(p2)
        box = feed_box(p2)
        # left to right across the feed's middle (3 steps: each input event waits on a frame)
        sweep = (box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.5, box["width"] * 0.4, 0)
        before = neck(server)
        drag(p2, *sweep, steps=3)
        time.sleep(1.0)
        assert abs(neck(server)["neck_yaw_joint"] - before["neck_yaw_joint"]) < 0.02, (
            "a watcher moved the neck"
        )
        take_control(p2)
        me2 = p2.evaluate("Number(document.getElementById('studio-client').dataset.client)")
        server.wait(
            lambda: server.get("api/clients")["control"]["key"] == f"ui:{me2}", what="control to move"
        )
        wait_watching(p1)
        drag(p2, *sweep, steps=3)
        server.wait(
            lambda: neck(server)["neck_yaw_joint"] < before["neck_yaw_joint"] - 0.05, what="yaw right"
        )
    finally:
        ctx1.close()
        ctx2.close()


def _project(cam: dict, p: np.ndarray) -> tuple[float, float]:
    """World point -> page pixels for a viser view camera (OpenCV convention: +z forward, +y down)."""
    from studio.frames import matrix_from_quat_wxyz

    R = matrix_from_quat_wxyz(np.asarray(cam["wxyz"]))
    x, y, z = R.T @ (p - np.asarray(cam["position"]))
    h, w = cam["image_height"], cam["image_width"]
    f = (h / 2) / np.tan(cam["fov"] / 2)
    return w / 2 + f * x / z, h / 2 + f * y / z


def test_dragging_a_wrist_gizmo_moves_that_arm(server, browser):
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        me = page.evaluate("Number(document.getElementById('studio-client').dataset.client)")
        cams = server.wait(
            lambda: [
                c
                for c in server.get("api/clients")["clients"]
                if c["client"] == me and c["camera"]["image_width"] > 0
            ],
            what="the view camera",
        )
        cam = cams[0]["camera"]
        st = server.get("api/state")
        side = "left"
        T = st["targets"][side]
        from studio.frames import matrix_from_quat_wxyz

        R = matrix_from_quat_wxyz(np.asarray(T["wxyz"]))
        p0 = np.asarray(T["position"])
        ee0 = np.asarray(st["end_effectors"][side]["position"])
        # grab one of the gizmo's arrows and drag along it, the longest on screen first: where an
        # arrow's grab point falls on a rotation ring (which turns the target, not moves it), try
        # the next, from where the target then is
        moved = None
        for attempt in range(3):
            T = server.get("api/state")["targets"][side]
            R, p0 = matrix_from_quat_wxyz(np.asarray(T["wxyz"])), np.asarray(T["position"])
            arrows = []
            for k in range(3):
                a = _project(cam, p0 + R[:, k] * 0.16 * 0.9)  # near the tip, clear of the rings
                b = _project(cam, p0 + R[:, k] * 0.16 * 1.0)
                arrows.append((float(np.linalg.norm(np.subtract(b, a))), k, a, np.subtract(b, a)))
            _, axis, start, d = sorted(arrows, reverse=True)[attempt]
            direction = d / np.linalg.norm(d)
            drag(page, start[0], start[1], direction[0] * 60, direction[1] * 60, steps=20)
            # the target moved along that axis, and the arm's end-effector followed it
            with contextlib.suppress(AssertionError):
                moved = server.wait(
                    lambda p0=p0: (
                        np.linalg.norm(np.asarray(server.get("api/state")["targets"][side]["position"]) - p0)
                        > 0.02
                        and server.get("api/state")
                    ),
                    timeout=8,
                    what="the gizmo to move the target",
                )
            if moved:
                break
        assert moved, "no arrow of the gizmo moved the target"
        p1 = np.asarray(moved["targets"][side]["position"])
        assert (p1 - p0) @ R[:, axis] > 0.02
        server.wait(
            lambda: (
                np.linalg.norm(np.asarray(server.get("api/state")["end_effectors"][side]["position"]) - p1)
                < np.linalg.norm(ee0 - p1) - 0.015
            ),
            what="the end-effector to follow",
        )
        other = np.asarray(server.get("api/state")["targets"]["right"]["position"])
        assert np.linalg.norm(other - np.asarray(st["targets"]["right"]["position"])) < 1e-3
    finally:
        ctx.close()


def test_switching_the_robot_reloads_cleanly(server, browser):
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        robot_select = page.get_by_label("Robot")
        robot_select.click()
        page.get_by_role("option", name="gr1_gripper").click()
        server.wait(lambda: server.get("api/health")["robot"] == "gr1_gripper", timeout=90, what="the switch")
        st = server.get("api/state")
        # the real GR-1's 3-DoF head is its neck (its URDF's joint names)
        assert len(st["joints"]) == 19 and set(st["neck"]) == {
            "head_yaw_joint",
            "head_roll_joint",
            "head_pitch_joint",
        }
        # the loop and the feed run again
        t0 = server.get("api/stats")["ticks"]
        server.wait(lambda: server.get("api/stats")["ticks"] > t0 + 30, what="ticks")
        server.wait(lambda: feed_brightness(page) > 30, timeout=60, what="the feed")
        # and back, so other tests see the default robot
        robot_select.click()
        page.get_by_role("option", name="h1_inspire").click()
        server.wait(lambda: server.get("api/health")["robot"] == "h1_inspire", timeout=90, what="switch back")
    finally:
        ctx.close()
