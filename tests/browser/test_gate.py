"""Who may act, and from where, against a real `studio serve` on localhost: a page on another site,
a rebinding name, a socket that claims someone else's identity, a watcher, viser's own port."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import aiohttp
import pytest

from tests.browser.conftest import Server, free_port, open_page, run_async, start_server, stop_server
from tests.browser.test_ui import take_control

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    s = start_server("--dataset", str(tmp_path_factory.mktemp("gate") / "ds"))
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    yield s
    stop_server(s)


def _port(s: Server) -> int:
    return int(s.url.rstrip("/").rsplit(":", 1)[1])


def _raw(s: Server, path: str, body: bytes | None = None, headers: dict[str, str] | None = None):
    """(status, JSON answer) of a request with the headers given (a browser's, an attacker's)."""
    req = urllib.request.Request(s.url + path, body, headers or {}, method="POST" if body else "GET")
    try:
        with urllib.request.urlopen(req, timeout=20) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def _rejected(s: Server, channel: str) -> dict[str, int]:
    return s.get("api/stats")["rejected"].get(channel, {})


def test_a_page_on_another_site_cannot_act(server):
    """A form or fetch from any site (text/plain needs no preflight) carries its Origin: refused."""
    port = _port(server)
    evil = {"Origin": "http://evil.example", "Content-Type": "text/plain"}
    attacks = [
        ("api/record", {"cmd": "start"}),
        ("api/record", {"cmd": "status", "dataset": "/tmp/elsewhere"}),
        ("api/policy", {"cmd": "train", "steps": 10}),
        ("api/replay", {"cmd": "load", "episode": 0}),
        ("api/control", {"cmd": "take"}),
    ]
    before = server.get("api/record")
    for path, body in attacks:
        status, answer = _raw(server, path, json.dumps(body).encode(), evil)
        assert status == 403 and answer["reason"] == "origin", (path, status, answer)
    # a page of another local service (another port) is another site too
    status, _ = _raw(server, "api/control", b'{"cmd": "take"}', {"Origin": "http://localhost:1"})
    assert status == 403
    assert server.get("api/record") == before and server.get("api/policy")["training"] is None
    assert server.get("api/control")["control"] is None

    async def ws(path: str) -> int:
        async with aiohttp.ClientSession() as sess:
            try:
                async with sess.ws_connect(f"http://127.0.0.1:{port}{path}", origin="http://evil.example"):
                    return 101
            except aiohttp.WSServerHandshakeError as e:
                return e.status

    assert [run_async(ws(p)) for p in ("/ui/ws", "/xr/ws", "/")] == [403, 403, 403]
    assert _rejected(server, "guard")["origin"] >= len(attacks) + 4


def test_a_rebinding_name_gets_nothing(server):
    """evil.example resolving to 127.0.0.1 makes the browser send Host: evil.example: refused,
    reads included, and no websocket of its gets a feed or control."""
    port = _port(server)
    for path in ("api/state", "", "xr/", "ui/overlay.js"):
        status, answer = _raw(server, path, headers={"Host": f"evil.example:{port}"})
        assert status == 403 and answer["reason"] == "host", (path, status)
    status, _ = _raw(server, "api/record", b'{"cmd": "start"}', {"Host": f"evil.example:{port}"})
    assert status == 403

    async def ws(path: str) -> int:
        async with aiohttp.ClientSession() as sess:
            try:
                async with sess.ws_connect(
                    f"http://127.0.0.1:{port}{path}",
                    headers={"Host": f"evil.example:{port}"},
                    origin=f"http://evil.example:{port}",  # same-origin, for the browser
                ):
                    return 101
            except aiohttp.WSServerHandshakeError as e:
                return e.status

    assert [run_async(ws(p)) for p in ("/ui/ws", "/xr/ws", "/")] == [403, 403, 403]
    assert server.get("api/stats")["xr"] == {}  # no headset socket was let in


def test_a_feed_socket_that_claims_a_browsers_id_cannot_act_for_it(server, browser):
    """The id /api/state shows is not a credential: a socket that names it (the old hello), or
    guesses a credential, stays a watcher, while the page with the credential its panel shows
    acts."""
    ctx, page = open_page(browser, server.url)
    try:
        take_control(page)
        me = page.evaluate("Number(document.getElementById('studio-client').dataset.client)")
        assert server.get("api/state")["control"]["key"] == f"ui:{me}"
        neck0 = server.get("api/state")["neck"]["neck_yaw_joint"]
        port = _port(server)

        async def intruder() -> list[str]:
            reasons = []
            async with aiohttp.ClientSession() as sess:
                ws = await sess.ws_connect(f"http://127.0.0.1:{port}/ui/ws")
                await ws.send_json({"type": "hello", "tab": "x", "client": me})
                await ws.send_json({"type": "hello", "tab": "x", "credential": f"ui:{me}", "client": me})
                for m in ({"type": "look", "dx": -300.0, "dy": 0.0}, {"type": "record", "cmd": "start"}):
                    await ws.send_json(m)
                    while (r := await ws.receive(timeout=10)).type != aiohttp.WSMsgType.TEXT:
                        pass  # feed frames
                    reasons.append(json.loads(r.data)["reason"])
                await ws.close()
            return reasons

        assert run_async(intruder()) == ["not_in_control", "not_in_control"]
        time.sleep(0.5)
        assert abs(server.get("api/state")["neck"]["neck_yaw_joint"] - neck0) < 0.02
        assert server.get("api/record")["state"] == "idle"
        assert server.get("api/stats")["refused"]["look"]["not_in_control"] >= 1
    finally:
        ctx.close()


def test_a_watcher_cannot_discard_the_operators_episode(server):
    operator = server.take_control()
    try:
        server.post("api/record", {"cmd": "start"}, operator)
        server.wait(lambda: server.get("api/record")["frames"] > 3, what="frames recorded")
        for who in ({}, {"X-Studio-Credential": "made-up"}, {"X-Studio-Credential": "é"}):
            for cmd in ("discard", "stop", "rerecord"):
                status, answer = _raw(
                    server,
                    "api/record",
                    json.dumps({"cmd": cmd}).encode(),
                    {"Content-Type": "application/json", **who},
                )
                assert status == 403 and answer["reason"] == "not_in_control", (who, cmd, answer)
        assert "API client" in answer["error"]  # says who controls
        assert server.get("api/record")["state"] == "recording"
        status, _ = _raw(server, "api/control", b'{"cmd": "release"}', {})
        assert status == 403 and server.get("api/control")["control"] is not None
        n = server.get("api/record")["episodes"]
        server.post("api/record", {"cmd": "stop"}, operator)
        server.wait(lambda: server.get("api/record")["episodes"] == n + 1, timeout=60, what="saved")
        assert _rejected(server, "api/record")["not_in_control"] >= 9
    finally:
        server.post("api/control", {"cmd": "release"}, operator)
    assert server.get("api/control")["control"] is None


def _listening_ports(pid: int) -> set[int]:
    """The TCP ports process ``pid`` listens on (Linux /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with_inode = re.fullmatch(r"socket:\[(\d+)\]", os.readlink(fd)) if fd.is_symlink() else None
        if with_inode:
            inodes.add(with_inode.group(1))
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="finds viser's port in /proc")
def test_visers_internal_port_takes_no_websocket_but_the_proxys(server):
    (internal,) = _listening_ports(server.proc.pid) - {_port(server)}
    clients = server.get("api/stats")["viser_clients"]

    async def go() -> tuple[aiohttp.WSMsgType, int | None]:
        url = f"http://127.0.0.1:{internal}/"
        async with aiohttp.ClientSession() as sess, sess.ws_connect(url, protocols=["viser-v1.1.1"]) as ws:
            msg = await ws.receive(timeout=10)
            return msg.type, ws.close_code

    kind, code = run_async(go())
    assert kind in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED) and code == 1008
    assert _rejected(server, "viser_port") == {"not_the_proxy": 1}
    assert server.get("api/stats")["viser_clients"] == clients
    assert "Traceback" not in "".join(server.output)


def test_the_proxy_takes_viser_sized_messages_from_a_browser_only(server):
    """A browser's message to viser over 1 MiB ends that socket (1009, or 1006 when the close
    overtakes the rest of the upload), counted under ``viser``; the next socket works."""
    before = _rejected(server, "viser").get("too_large", 0)

    async def go() -> tuple[int | None, aiohttp.WSMsgType]:
        url = f"http://127.0.0.1:{_port(server)}/"
        async with aiohttp.ClientSession() as sess:
            async with sess.ws_connect(url, protocols=["viser-v1.1.1"], max_msg_size=0) as ws:
                await ws.send_bytes(b"\0" * (2 << 20))
                for _ in range(1000):  # viser's own messages may come first
                    if (await ws.receive(timeout=10)).type in (
                        aiohttp.WSMsgType.CLOSE,
                        aiohttp.WSMsgType.CLOSED,
                    ):
                        break
                code = ws.close_code
            async with sess.ws_connect(url, protocols=["viser-v1.1.1"], max_msg_size=0) as ws2:
                return code, (await ws2.receive(timeout=10)).type

    code, next_kind = run_async(go())
    assert code in (1009, 1006)
    assert next_kind == aiohttp.WSMsgType.BINARY  # viser's first messages to a new client
    assert _rejected(server, "viser").get("too_large", 0) == before + 1
    assert "Traceback" not in "".join(server.output)


def test_serving_beyond_loopback_without_lan_is_refused():
    exe = [sys.executable, "-m", "studio.cli"]
    for host in ("0.0.0.0", "::"):
        r = subprocess.run(
            [*exe, "serve", "--host", host, "--port", str(free_port())],
            capture_output=True,
            text=True,
            timeout=60,
            env={**os.environ, "MUJOCO_GL": "egl"},
        )
        assert r.returncode != 0 and "--lan" in r.stderr and "token" in r.stderr, (r.returncode, r.stderr)


def test_a_dataset_a_client_names_stays_under_the_data_root(server, tmp_path: Path):
    """`../..`, "", an absolute path elsewhere, 300 characters, odd characters: each a 400 with its
    reason, counted, and the recorder's status just as it was (nothing created anywhere)."""
    from tests.test_paths import BAD_DATASETS

    operator = server.take_control()
    keys = ("state", "dataset", "task", "episodes", "error")
    try:
        before = {k: server.get("api/record")[k] for k in keys}
        counted = Counter(_rejected(server, "names"))
        for name, reason in [*BAD_DATASETS, (str(tmp_path / "elsewhere"), "dataset_outside")]:
            body = json.dumps({"cmd": "start", "task": "other", "dataset": name}).encode()
            headers = {"Content-Type": "application/json", "X-Studio-Credential": operator}
            status, answer = _raw(server, "api/record", body, headers)
            assert status == 400 and answer["reason"] == reason, (name, status, answer)
            assert {k: server.get("api/record")[k] for k in keys} == before, name
        assert not (tmp_path / "elsewhere").exists()
        assert Counter(_rejected(server, "names")) - counted == Counter(r for _, r in BAD_DATASETS) + Counter(
            ["dataset_outside"]
        )
        st = server.post("api/record", {"dataset": "team/take 2"}, operator)
        assert st["dataset"] == str(Path(before["dataset"]).parent / "team" / "take 2")
        server.post("api/record", {"dataset": Path(before["dataset"]).name}, operator)
    finally:
        server.post("api/control", {"cmd": "release"}, operator)
