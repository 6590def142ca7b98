"""The one decoder every socket and endpoint uses: hostile text is an InputError with a reason."""

import json

import numpy as np
import pytest

from studio.errors import InputError
from studio.server import wire
from studio.server.xr import check_sample, parse_pose
from tests.test_xr_schema import _message

NESTED = "[" * 20_000 + "]" * 20_000  # 40 KB: Python's decoder recursed out of its stack on it


@pytest.mark.parametrize(
    ("raw", "reason"),
    [
        (NESTED, "depth"),
        ('{"type": "pose", "head": ' + NESTED + "}", "depth"),
        ('{"a": ' + "[" * 17 + "]" * 17 + "}", "depth"),
        ('{"type": "ack", "seq": 1e999}', "overflow"),
        ('{"seq": -1e400}', "overflow"),
        ('{"seq": 123456789012345678901234567890}', "overflow"),
        ('{"seq": ' + "9" * 5000 + "}", "overflow"),  # int() refuses beyond 4300 digits
        ('{"dx": NaN}', "non_finite"),
        ('{"dx": -Infinity}', "non_finite"),
        ('{"tab": "\\ud800"}', "utf8"),
        ('{"\\udfff": 1}', "utf8"),
        (b'{"tab": "\xff"}', "utf8"),
        (b"\xc3\x28", "utf8"),
        ('{"type": "pose"', "json"),
        ("", "json"),
        ("[1, 2]", "shape"),
        ("null", "shape"),
        ('"pose"', "shape"),
        ("7", "shape"),
    ],
)
def test_hostile_text_is_rejected_with_its_reason(raw, reason):
    with pytest.raises(InputError, match=f"^{reason}:") as e:
        wire.decode(raw)
    assert wire.reason(e.value) == reason


def test_valid_messages_decode_as_before():
    assert wire.decode('{"a": [1, 2.5, {"b": null}], "c": "\\ud83d\\ude00 é"}') == {
        "a": [1, 2.5, {"b": None}],
        "c": "\U0001f600 é",
    }
    assert wire.decode(b'{"a": "[[[[[[[[[[[[[[[[[[[[[[[["}') == {"a": "[" * 24}  # brackets in text
    assert wire.decode('{"a": ' + "[" * 15 + "]" * 15 + "}")["a"] is not None  # 16 deep: fine
    assert wire.decode('{"seq": 9007199254740992, "x": 1e308}')["seq"] == 2**53


@pytest.mark.parametrize(
    ("read", "value", "reason"),
    [
        (wire.text, 5, "type"),
        (wire.text, ["a"], "type"),
        (wire.text, "x" * 2000, "type"),
        (wire.number, "1.5", "type"),
        (wire.number, True, "type"),
        (wire.number, [1.0], "type"),
        (wire.integer, 1.5, "type"),
        (wire.integer, "3", "type"),
        (wire.integer, False, "type"),
        (wire.flag, 1, "type"),
    ],
)
def test_field_readers_reject_wrong_types(read, value, reason):
    with pytest.raises(InputError, match=f"^{reason}:"):
        read({"k": value}, "k")


def test_field_readers_take_defaults_and_right_types():
    m = {"s": "x", "n": 2, "i": 3, "b": True, "null": None}
    assert wire.text(m, "s") == "x" and wire.text(m, "null", "d") == "d" and wire.text(m, "no", None) is None
    assert wire.number(m, "n") == 2.0 and isinstance(wire.number(m, "n"), float)
    assert wire.integer(m, "i", minimum=3) == 3
    assert wire.flag(m, "b") is True and wire.flag(m, "no", False) is False
    with pytest.raises(InputError, match=r"^type: i must be at least 4"):
        wire.integer(m, "i", minimum=4)
    with pytest.raises(InputError, match=r"^type: no is required"):
        wire.number(m, "no")


def test_rejections_count_by_channel_and_reason():
    r = wire.Rejections()
    r.add("xr", "depth")
    r.add("xr", "depth")
    r.add("api/record", "json")
    assert r.as_dict() == {"xr": {"depth": 2}, "api/record": {"json": 1}}
    assert r.of("ui") == {}
    assert r.total() == 3


def _pose(**over):
    return parse_pose(wire.decode(json.dumps(_message(**over))), stamp=0.0)


def test_a_pose_out_of_range_is_rejected_per_message_with_the_part_that_is():
    assert check_sample(_pose()) is None
    far = np.eye(4)
    far[:3, 3] = (0, 1.6, 30.0)  # 30 m from the origin
    assert check_sample(_pose(head=far.T.reshape(-1).tolist())) == "head_range"
    skew = np.eye(4) * 2.0
    skew[3, 3] = 1.0
    assert check_sample(_pose(head=skew.T.reshape(-1).tolist())) == "head_rotation"
    msg = _message()
    msg["hands"]["right"]["joints"][12:15] = [0.0, 50.0, 0.0]  # the wrist, 50 m up
    assert check_sample(parse_pose(msg, 0.0)) == "right_range"
    msg = _message()
    msg["hands"]["right"]["joints"][16 * 24 + 12] += 1.0  # the pinky tip, 1 m off the hand
    assert check_sample(parse_pose(msg, 0.0)) == "right_hand_geometry"


def test_a_hand_the_device_lost_is_no_reason_to_reject_the_pose():
    msg = _message()
    msg["hands"]["right"]["joints"][160:] = [None] * 240  # joints lost this frame
    assert check_sample(parse_pose(msg, 0.0)) is None
    msg = _message()
    msg["hands"]["right"]["tracked"] = False
    msg["hands"]["right"]["joints"][12:15] = [0.0, 50.0, 0.0]  # untracked: whatever it says
    assert check_sample(parse_pose(msg, 0.0)) is None


def test_the_pages_read_the_wire_formats_from_the_server_and_hard_code_none():
    """The feed header and pose schema are defined once (studio/server/wire.py); the pages get
    them from /wire.js. A header packed by the server reads back at the offsets the pages use."""
    import json
    import re
    import struct
    from pathlib import Path

    from studio.hands import JOINT_NAMES

    js = wire.js_constants()
    w = json.loads(re.search(r"window\.STUDIO_WIRE = (\{.*\});", js).group(1))
    assert w["schema"] == wire.POSE_SCHEMA and w["joints"] == list(JOINT_NAMES)
    assert w["feed"]["size"] == wire.FEED_HEADER.size
    header = wire.FEED_HEADER.pack(wire.FEED_MAGIC, 7, 640, 480, 12.5, -1)
    fmt = dict(wire.FEED_FIELDS)
    got = {k: struct.unpack_from("<" + fmt[k], header, w["feed"][k])[0] for k in fmt}
    assert got == {
        "magic": wire.FEED_MAGIC,
        "seq": 7,
        "width": 640,
        "height": 480,
        "capture": 12.5,
        "pose_seq": -1,
    }
    # the binary pose's header, read at the offsets the headset page writes it at
    pose = wire.POSE_HEADER.pack(wire.POSE_MAGIC, 9, 33.5, wire.POSE_ENGAGED | wire.pose_bits(1)["present"])
    fmt = dict(wire.POSE_FIELDS)
    at = w["pose"]["at"]
    assert at["size"] == wire.POSE_HEADER.size and at["size"] % 4 == 0  # float32s follow, aligned
    got = {k: struct.unpack_from("<" + fmt[k], pose, at[k])[0] for k in fmt}
    assert got == {"magic": wire.POSE_MAGIC, "seq": 9, "t": 33.5, "flags": 1 | 32}
    assert w["pose"]["hands"] == [wire.pose_bits(0), wire.pose_bits(1)] and w["pose"]["engaged"] == 1
    web = Path(__file__).resolve().parent.parent / "web"
    for page in (web / "xr" / "xr.js", web / "ui" / "overlay.js"):
        src = page.read_text()
        assert "STUDIO_WIRE" in src, page
        # no byte offsets, header sizes, schema versions or fields of view written into a page
        assert not re.search(r"get(Uint|Int|Float)\d+\(\d", src), page
        assert not re.search(r"HEADER = \d|SCHEMA = \d|FOV_[XY] =", src), page
    assert '<script src="/wire.js">' in (web / "xr" / "index.html").read_text()


def test_a_failing_ui_update_is_logged_and_counted_not_swallowed(caplog):
    import logging

    from studio.server.ui import _Errors

    errors = _Errors(every=60.0)
    with caplog.at_level(logging.WARNING, logger="studio.server.ui"):
        for _ in range(3):
            with errors("update_scene"):
                raise RuntimeError("a panel went away")
    assert errors.counts["update_scene"] == 3
    logged = [r for r in caplog.records if "update_scene" in r.getMessage()]
    assert len(logged) == 1 and logged[0].exc_info is not None  # once, with its traceback
