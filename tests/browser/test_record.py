"""Recording and replay from the browser UI: keyboard shortcuts, the record panel, the replay panel."""

from __future__ import annotations

import json
import time
import urllib.error
from collections.abc import Iterator

import pytest

from studio.dataset import LeRobotDataset
from tests.browser.conftest import ARTIFACTS, Server, open_page, start_server, stop_server
from tests.browser.test_ui import take_control

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def rec_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    root = tmp_path_factory.mktemp("rec") / "ds"
    s = start_server("--dataset", str(root), "--task", "sort the cans")
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    s.root = root  # type: ignore[attr-defined]
    yield s
    stop_server(s)


def record_status(server: Server) -> dict:
    return server.get("api/record")


def test_keyboard_records_and_saves_an_episode(rec_server, browser):
    ctx, page = open_page(browser, rec_server.url)
    try:
        take_control(page)
        page.mouse.click(300, 400)  # focus the page (the 3-D view), not a text field
        page.keyboard.press("r")
        rec_server.wait(lambda: record_status(rec_server)["state"] == "recording", what="recording")
        time.sleep(2.0)
        page.keyboard.press("r")
        st = rec_server.wait(
            lambda: (s := record_status(rec_server))["episodes"] == 1 and s["saving"] == 0 and s,
            timeout=60,
            what="the episode to be saved",
        )
        assert st["error"] is None and st["frames"] >= 20  # about 2 s at 15 frames/s
        ds = LeRobotDataset(rec_server.root)
        assert ds.num_episodes == 1 and ds.tasks() == ["sort the cans"]
        assert ds.video(0, "observation.images.left").shape[0] == ds.num_frames
        # discard with X: nothing more is saved
        page.keyboard.press("r")
        rec_server.wait(lambda: record_status(rec_server)["state"] == "recording", what="recording")
        page.keyboard.press("x")
        rec_server.wait(lambda: record_status(rec_server)["state"] == "idle", what="discarded")
        time.sleep(1.0)
        assert record_status(rec_server)["episodes"] == 1
        page.get_by_text("episodes saved").first.wait_for(timeout=10000)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "record_panel.png"))
    finally:
        ctx.close()


def test_record_panel_buttons_and_replay(rec_server, browser):
    ctx, page = open_page(browser, rec_server.url)
    try:
        take_control(page)
        n0 = record_status(rec_server)["episodes"]
        page.get_by_role("button", name="Start", exact=True).click()
        rec_server.wait(lambda: record_status(rec_server)["state"] == "recording", what="recording")
        time.sleep(1.5)
        page.get_by_role("button", name="Stop", exact=True).click()
        rec_server.wait(
            lambda: record_status(rec_server)["episodes"] == n0 + 1, timeout=60, what="the episode saved"
        )
        # replay it: load, play, and the recorded feed shows beside the live one
        page.get_by_text("Replay", exact=True).first.click()  # open the folder
        page.get_by_role("button", name="Load", exact=True).click()
        page.get_by_text("frame 1 /").first.wait_for(timeout=30000)
        page.get_by_role("button", name="Play", exact=True).click()
        rec_server.wait(
            lambda: page.evaluate(
                """() => [...document.querySelectorAll('img')].some(
                    (i) => i.naturalWidth >= 320 && i.complete)"""
            ),
            timeout=30,
            what="the recorded feed image",
        )
        time.sleep(1.0)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "replay_panel.png"))
        page.get_by_role("button", name="Close", exact=True).click()
        rec_server.wait(
            lambda: rec_server.get("api/stats")["loop_hz"] > 30, timeout=20, what="teleop resumed"
        )
        # the same through the API: a watcher is refused, the holder loads, seeks, plays, closes,
        # and the page's panel follows a replay it did not start
        assert rec_server.get("api/replay") == {"open": False}
        with pytest.raises(urllib.error.HTTPError) as e:
            rec_server.post("api/replay", {"cmd": "load", "episode": n0})
        assert e.value.code == 403
        cred = rec_server.take_control()
        for bad, why in (({"cmd": "load"}, "type"), ({"cmd": "load", "episode": 999}, "refused")):
            with pytest.raises(urllib.error.HTTPError) as e:
                rec_server.post("api/replay", bad, cred)
            assert e.value.code == 400 and json.loads(e.value.read())["reason"] == why
        st = rec_server.post("api/replay", {"cmd": "load", "episode": n0}, cred)
        assert st["open"] and st["episode"] == n0 and st["frame"] == 0 and st["frames"] > 10
        page.get_by_text(f"frame 1 / {st['frames']}").first.wait_for(timeout=30000)
        assert rec_server.post("api/replay", {"cmd": "seek", "frame": 5}, cred)["frame"] == 5
        assert rec_server.post("api/replay", {"cmd": "play"}, cred)["playing"]
        rec_server.wait(lambda: rec_server.get("api/replay")["frame"] > 5, what="the replay to play")
        assert rec_server.post("api/replay", {"cmd": "close"}, cred) == {"open": False}
        page.get_by_text("Replay closed").first.wait_for(timeout=30000)
        rec_server.wait(
            lambda: rec_server.get("api/stats")["loop_hz"] > 30, timeout=20, what="teleop resumed again"
        )
    finally:
        ctx.close()
