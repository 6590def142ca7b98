"""Hostile messages at every socket and POST endpoint of a real server: each one rejected and
counted by its reason, no connection lost for it (the valid messages among them still apply),
never a 500, and the robot stays still."""

from __future__ import annotations

import asyncio
import json
import math
from collections import Counter
from collections.abc import Callable, Iterator

import aiohttp
import numpy as np
import pytest

from studio.operator import hand_input
from studio.server import wire
from studio.server.xr import parse_pose, pose_binary, pose_compact
from tests.browser.conftest import Server, run_async, start_server, stop_server

N_XR = 6000
N_UI = 2000
N_HTTP = 500  # per endpoint
VALID_EVERY = 20  # every 20th message is a valid one, which must still be applied or answered
Gen = np.random.Generator


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    s = start_server("--render-rate", "5")
    s.wait(lambda: s.get("api/health")["ok"], what="health")
    yield s
    stop_server(s)


def _port(s: Server) -> int:
    return int(s.url.rstrip("/").rsplit(":", 1)[1])


def _rejected(s: Server, channel: str) -> Counter[str]:
    return Counter(s.get("api/stats")["rejected"].get(channel, {}))


def _no_tracebacks(s: Server) -> None:
    out = "".join(s.output)
    assert "Traceback" not in out and "Error handling request" not in out, out[-4000:]


# -- hostile JSON, the same for every channel -----------------------------------------------
def _nested(rng: Gen) -> str:
    d = int(rng.integers(17, 20_000))  # 20,000 deep is 40 KB, under every size limit
    return "[" * d + "]" * d


_BAD_VALUES: dict[str, Callable[[Gen], str]] = {
    "depth": _nested,
    "overflow": lambda rng: str(
        rng.choice(["1e999", "-1e400", "123456789012345678901234567890", "9" * 5000])
    ),
    "non_finite": lambda rng: str(rng.choice(["NaN", "Infinity", "-Infinity"])),
    "utf8": lambda rng: str(rng.choice(['"\\ud800"', '"x\\udfff"', '"\\udc00\\ud800"'])),
}


def _with(base: dict, key: str, value_json: str) -> str:
    """``base`` as JSON text with ``key``'s value replaced by raw JSON text."""
    return json.dumps({**base, key: "__HOLE__"}).replace('"__HOLE__"', value_json)


def _bad_json(rng: Gen, base: dict) -> tuple[str, str]:
    """Text that no channel may parse, and its reason: broken, not an object, or a bad value
    (too deep, overflowing, NaN, a lone surrogate) at any field of an otherwise valid message."""
    k = int(rng.integers(0, 7))
    if k == 0:
        text = json.dumps(base)
        return text[: int(rng.integers(0, len(text) - 1))], "json"
    if k == 1:
        return str(rng.choice(["[1, 2]", '"pose"', "5", "null", "true", "[]"])), "shape"
    if k == 2:
        return _nested(rng), "depth"
    why = str(rng.choice(sorted(_BAD_VALUES)))
    key = str(rng.choice([*base, "extra"]))
    return _with(base, key, _BAD_VALUES[why](rng)), why


# -- the headset socket -----------------------------------------------------------------------
def _pose(seq: int, hands: bool = True) -> dict:
    head = np.eye(4)
    head[1, 3] = 1.6
    right = hand_input("right", np.eye(4), curl=0.3)
    return {
        "v": 1,
        "type": "pose",
        "seq": seq,
        "t": 0.0,
        "engaged": False,  # applied, and the robot holds still
        "head": head.T.reshape(-1).tolist(),
        "hands": {
            "left": None,
            "right": (
                {
                    "tracked": True,
                    "joints": np.swapaxes(right.joints, 1, 2).reshape(-1).tolist(),
                    "radii": None,
                }
                if hands
                else None
            ),
        },
    }


def _xr_hostile(rng: Gen, seq: int, last_applied: int) -> tuple[str | bytes, str]:
    kind = int(rng.integers(0, 10))
    m = _pose(seq, hands=bool(rng.integers(0, 2)))
    if kind <= 2:
        base = m if kind == 0 else {"v": 1, "type": "ack", "seq": 3, "proc_ms": 1.0}
        return _bad_json(rng, base)
    if kind == 3:  # bytes: random, or a binary pose cut short
        if rng.integers(0, 2):
            return bytes(rng.integers(0, 256, int(rng.integers(1, 64)), dtype=np.uint8)), "binary"
        raw = (pose_compact if rng.integers(0, 2) else pose_binary)(parse_pose(m, 0.0))
        return raw[: int(rng.integers(wire.POSE_HEADER.size, len(raw)))], "shape"
    if kind == 4:  # wrong types
        bad = [
            ("seq", "seven"),
            ("seq", 1.5),
            ("seq", -3),
            ("engaged", 1),
            ("head", ["x"] * 16),
            ("hands", {"right": {"tracked": "yes", "joints": [0.0] * 400}}),
            ("hands", {"right": {"tracked": True, "joints": ["a"] * 400}}),
            ("type", str(rng.choice(["hello", "drop_tables", ""]))),
            ("type", 5),
        ][int(rng.integers(0, 9))]
        return json.dumps({**m, bad[0]: bad[1]}), "type"
    if kind == 5:
        ack = {"v": 1, "type": "ack", "seq": str(rng.choice(["x", "1"])), "proc_ms": 1}
        return json.dumps(ack if rng.integers(0, 2) else {**ack, "seq": 2, "proc_ms": "slow"}), "type"
    if kind == 6:
        m["v"] = int(rng.integers(2, 100))
        return json.dumps(m), "version"
    if kind == 7:
        bad = [("head", m["head"][: int(rng.integers(0, 15))]), ("hands", {"middle": None})]
        k = int(rng.integers(0, 3))
        if k == 2:
            m["hands"] = {"left": {"tracked": True, "joints": [0.0] * int(rng.integers(0, 399))}}
        else:
            m[bad[k][0]] = bad[k][1]
        return json.dumps(m), "shape"
    if kind == 8:  # a seq that does not advance: a replay, or a reordered message
        m["seq"] = int(rng.integers(0, last_applied + 1))
        return json.dumps(m), "seq"
    # a pose that parses but could only throw the arms: out of range, not a rotation, no hand
    part = int(rng.integers(0, 4))
    if part <= 1:
        head = np.eye(4)
        head[:3, 3] = (0.0, 1.6, float(rng.uniform(11, 1e6)))
        if part == 1:
            head[:3, :3] *= float(rng.uniform(1.1, 5))
            head[:3, 3] = (0, 1.6, 0)
        m["head"] = head.T.reshape(-1).tolist()
        return json.dumps(m), ("head_range", "head_rotation")[part]
    m = _pose(seq)
    joints = m["hands"]["right"]["joints"]
    if part == 2:
        joints[12:15] = [0.0, float(rng.uniform(11, 1e3)), 0.0]  # the wrist, far away
        return json.dumps(m), "right_range"
    joints[16 * 24 + 13] += float(rng.uniform(0.5, 3))  # the pinky tip, off the hand
    return json.dumps(m), "right_hand_geometry"


async def _close_code(ws: aiohttp.ClientWebSocketResponse) -> int | None:
    """Read until the server ends the socket (frames and status may come first); its close code."""
    ends = (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.ERROR)
    for _ in range(1000):
        if (await ws.receive(timeout=10)).type in ends:
            break
    return ws.close_code


def test_the_headset_socket_survives_hostile_input_and_counts_it(server):
    s = server
    rng = np.random.default_rng(7)
    port = _port(s)
    before_joints = s.get("api/state")["joints"]
    before = _rejected(s, "xr")
    expected: Counter[str] = Counter()
    valid: list[int] = []

    async def go() -> tuple[dict, list[int | None]]:
        closed = []
        async with aiohttp.ClientSession() as sess:
            ws = await sess.ws_connect(f"http://127.0.0.1:{port}/xr/ws", max_msg_size=0)
            for i in range(1, N_XR + 1):
                if i % VALID_EVERY == 1:  # the first one too: a seq to go back from
                    await ws.send_str(json.dumps(_pose(i)))
                    valid.append(i)
                    continue
                msg, why = _xr_hostile(rng, i, valid[-1])
                expected[why] += 1
                await (ws.send_bytes(msg) if isinstance(msg, bytes) else ws.send_str(msg))
                if i % 200 == 0:
                    await asyncio.sleep(0)  # a flood, with the odd breath
            # every valid pose among them was applied: the socket lived through the flood
            for _ in range(600):
                mine = (await (await sess.get(f"http://127.0.0.1:{port}/api/stats")).json())["xr"]
                if mine and next(iter(mine.values()))["poses"] >= len(valid):
                    break
                await asyncio.sleep(0.1)
            assert not ws.closed
            applied = next(iter(mine.values()))
            # two messages end a socket, as RFC 6455 says they must: one over the size limit,
            # and a text frame that is not UTF-8. Each on its own socket; both counted.
            await ws.send_str(json.dumps({"v": 1, "type": "pose", "head": [0.0] * 20_000}))
            closed.append(await _close_code(ws))
            ws2 = await sess.ws_connect(f"http://127.0.0.1:{port}/xr/ws")
            await ws2.send_frame(b'{"type": "\xff"}', aiohttp.WSMsgType.TEXT)
            closed.append(await _close_code(ws2))
            # and a new headset connects and is applied as ever
            ws3 = await sess.ws_connect(f"http://127.0.0.1:{port}/xr/ws")
            await ws3.send_str(json.dumps(_pose(1)))
            for _ in range(100):
                xr = (await (await sess.get(f"http://127.0.0.1:{port}/api/stats")).json())["xr"]
                if any(v["poses"] == 1 for v in xr.values()):
                    break
                await asyncio.sleep(0.1)
            else:
                raise AssertionError(f"a new headset's pose was not applied: {xr}")
            await ws3.close()
        return applied, closed

    applied, closed = run_async(go())
    assert applied["poses"] == len(valid) and applied["last_seq"] == valid[-1], (applied, len(valid))
    assert applied["rejected"] == dict(expected), (applied["rejected"], dict(expected))
    # 1009 and 1007 from the server, or 1006 where a loaded server gave up waiting for our reply
    assert len(closed) == 2 and closed[0] in (1009, 1006) and closed[1] in (1007, 1006), closed
    expected["too_large"] += 1
    expected["utf8"] += 1
    s.wait(lambda: _rejected(s, "xr") - before == expected, what="every rejection counted")
    st = s.get("api/stats")
    assert Counter(st["xr_rejected"]) - before == expected
    after = s.get("api/state")["joints"]
    assert max(abs(after[k] - before_joints[k]) for k in before_joints) < 1e-3  # the robot never moved
    assert all(math.isfinite(v) for v in after.values())
    _no_tracebacks(s)
    print(f"/xr/ws: {N_XR} messages, {len(valid)} valid; rejected: {dict(sorted(expected.items()))}")


# -- the browser's feed socket ---------------------------------------------------------------
def _ui_hostile(rng: Gen) -> tuple[str | bytes, str]:
    kind = int(rng.integers(0, 6))
    bases = [
        {"type": "ack", "seq": 1, "proc_ms": 2.0},
        {"type": "hello", "tab": "t", "credential": None},
        {"type": "look", "dx": 1.0, "dy": -1.0},
    ]
    if kind <= 2:
        return _bad_json(rng, bases[int(rng.integers(0, 3))])
    if kind == 3:
        return bytes(rng.integers(0, 256, int(rng.integers(1, 64)), dtype=np.uint8)), "not_text"
    if kind == 4:
        bad = [
            {"type": "ack", "seq": 1.5},
            {"type": "ack", "seq": "1"},
            {"type": "ack"},
            {"type": "ack", "seq": 1, "proc_ms": "2"},
            {"type": "hello", "credential": 5},
            {"type": "hello", "tab": 5},
            {"type": "look", "dx": "left", "dy": 0},
            {"type": "look", "dx": 1},
            {"type": "record", "cmd": 5},
            {"type": "drop_tables"},
            {"type": 5},
            {"type": ["ack"]},
            {},
        ]
        return json.dumps(bad[int(rng.integers(0, len(bad)))]), "type"
    return json.dumps({"type": "record", "cmd": "toggle"}), "not_in_control"  # a watcher


def test_the_feed_socket_survives_hostile_input_answers_and_counts_it(server):
    s = server
    rng = np.random.default_rng(11)
    port = _port(s)
    before = _rejected(s, "ui")
    expected: Counter[str] = Counter()
    answered: Counter[str] = Counter()

    async def go() -> None:
        async with aiohttp.ClientSession() as sess:
            ws = await sess.ws_connect(f"http://127.0.0.1:{port}/ui/ws", max_msg_size=0)
            for i in range(1, N_UI + 1):
                if i % VALID_EVERY == 0:  # valid: no answer, but applied (the tab shows in the stats)
                    await ws.send_str(json.dumps({"type": "hello", "tab": f"fuzz-{i}", "credential": None}))
                    continue
                msg, why = _ui_hostile(rng)
                expected[why] += 1
                await (ws.send_bytes(msg) if isinstance(msg, bytes) else ws.send_str(msg))
                while True:  # every rejected message is answered with its reason
                    reply = await ws.receive(timeout=10)
                    assert reply.type in (aiohttp.WSMsgType.TEXT, aiohttp.WSMsgType.BINARY), reply
                    if reply.type == aiohttp.WSMsgType.TEXT:  # binary: feed frames
                        break
                r = json.loads(reply.data)
                assert r["type"] == "error" and r["reason"] == why and r["error"], (r, why, msg[:200])
                answered[r["reason"]] += 1
            tabs = [
                c["tab"]
                for c in (await (await sess.get(f"http://127.0.0.1:{port}/api/stats")).json())["clients"]
            ]
            assert f"fuzz-{N_UI}" in tabs, tabs
            await ws.close()

    run_async(go())
    assert answered == expected
    s.wait(lambda: _rejected(s, "ui") - before == expected, what="every rejection counted")
    _no_tracebacks(s)
    print(f"/ui/ws: {N_UI} messages, {N_UI // VALID_EVERY} valid; rejected: {dict(sorted(expected.items()))}")


# -- the POST endpoints ----------------------------------------------------------------------
_TYPE_ERRORS = {
    "api/record": [{"cmd": 5}, {"cmd": ["start"]}, {"task": []}, {"task": {"a": 1}}, {"dataset": 7}],
    "api/replay": [{"cmd": 5}, {"episode": "one"}, {"episode": -1}, {"frame": 2.5}, {"robot": []}],
    "api/policy": [
        {"cmd": 5},
        {"checkpoint": 5},
        {"m": "0.01"},
        {"m": True},
        {"steps": 1.5},
        {"steps": 0},
        {"steps": "many"},
    ],
}


def _http_hostile(rng: Gen, path: str) -> tuple[bytes, str]:
    kind = int(rng.integers(0, 6))
    base = {"cmd": "status"}
    if kind <= 2:
        text, why = _bad_json(rng, base)
        return text.encode(), why
    if kind == 3:  # bytes that are not UTF-8, inside a string or anywhere
        raw = bytearray(json.dumps({"cmd": "status", "task": "abc"}).encode())
        raw.insert(int(rng.integers(0, len(raw) + 1)), int(rng.choice([0x80, 0xC3, 0xFF, 0xFE])))
        return bytes(raw), "utf8"
    if kind == 4:
        bad = _TYPE_ERRORS[path]
        return json.dumps({**base, **bad[int(rng.integers(0, len(bad)))]}).encode(), "type"
    return json.dumps({"cmd": str(rng.choice(["drop_tables", "", "START"]))}).encode(), "command"


@pytest.mark.parametrize("path", ["api/record", "api/replay", "api/policy"])
def test_post_endpoints_answer_hostile_bodies_400_with_the_reason_and_count_it(server, path):
    s = server
    rng = np.random.default_rng(13)
    url = s.url + path
    before = _rejected(s, path)
    expected: Counter[str] = Counter()

    answers: list[tuple[int, dict | str, str | None, bytes]] = []

    async def go() -> None:
        async with aiohttp.ClientSession() as sess:
            for i in range(1, N_HTTP + 1):
                if i % VALID_EVERY == 0:
                    body, why = json.dumps({"cmd": "status"}).encode(), None
                else:
                    body, why = _http_hostile(rng, path)
                    expected[why] += 1
                async with sess.post(url, data=body, headers={"Content-Type": "application/json"}) as r:
                    reply = await r.json() if r.content_type == "application/json" else await r.text()
                    answers.append((r.status, reply, why, body))
            # a body over the size limit (4 MiB): 413, and counted the same way
            async with sess.post(url, data=b" " * (5 << 20)) as r:
                reply = await r.json() if r.content_type == "application/json" else await r.text()
                answers.append((r.status, reply, "too_large", b""))
            expected["too_large"] += 1

    run_async(go())
    statuses = Counter(a[0] for a in answers)
    assert set(statuses) <= {200, 400, 413}, (statuses, [a[1:] for a in answers if a[0] >= 500][:3])
    for status, reply, why, body in answers:
        assert isinstance(reply, dict), (status, reply)
        if why is None:
            assert status == 200 and reply.get("error") is None, reply
        else:
            assert status == (413 if why == "too_large" else 400), (status, reply)
            assert reply["reason"] == why and reply["error"], (reply, why, body[:200])
    assert _rejected(s, path) - before == expected
    _no_tracebacks(s)
    print(
        f"POST /{path}: {N_HTTP + 1} bodies, {N_HTTP // VALID_EVERY} valid; rejected: {dict(sorted(expected.items()))}"
    )
