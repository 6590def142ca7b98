import json

import numpy as np
import pytest

from studio.errors import InputError
from studio.frames import robot_to_xr
from studio.operator import check_hand, hand_input
from studio.server.xr import SCHEMA_VERSION, parse_pose


def _message(**over):
    T = robot_to_xr(np.eye(4))
    T[:3, 3] = (0, 1.6, 0)
    hand = hand_input("right", np.eye(4) @ np.diag([1, 1, 1, 1.0]), curl=0.3)
    msg = {
        "v": SCHEMA_VERSION,
        "type": "pose",
        "seq": 7,
        "t": 12.5,
        "engaged": True,
        "head": T.T.reshape(-1).tolist(),  # column-major, as WebXR sends it
        "hands": {
            "left": None,
            "right": {
                "tracked": True,
                "joints": np.swapaxes(hand.joints, 1, 2).reshape(-1).tolist(),
                "radii": [0.01] * 25,
                "pinch": None,
            },
        },
    }
    msg.update(over)
    return json.loads(json.dumps(msg))


def test_a_valid_message_round_trips():
    inp = parse_pose(_message(), stamp=1.0)
    assert inp.seq == 7 and inp.engaged and inp.hands[0] is None
    right = inp.hands[1]
    assert right is not None and right.joints.shape == (25, 4, 4)
    assert check_hand(right) is None
    np.testing.assert_allclose(inp.head[:3, 3], (0, 1.6, 0))


@pytest.mark.parametrize(
    ("over", "reason"),
    [
        ({"v": 99}, "version"),
        ({"seq": -1}, "type"),
        ({"seq": "7"}, "type"),
        ({"head": [0.0] * 15}, "shape"),
        ({"head": ["x"] * 16}, "type"),
        ({"hands": {"middle": None}}, "shape"),
        ({"hands": {"right": {"tracked": "yes", "joints": [0.0] * 400}}}, "type"),
        ({"hands": {"right": {"tracked": True, "joints": [0.0] * 399}}}, "shape"),
        ({"hands": {"right": {"tracked": True, "joints": [0.0] * 400, "pinch": "full"}}}, "type"),
        ({"engaged": 1}, "type"),
    ],
)
def test_malformed_messages_are_rejected_with_a_reason(over, reason):
    with pytest.raises(InputError, match=f"^{reason}:"):
        parse_pose(_message(**over), stamp=0.0)


def test_lost_joints_arrive_as_nan_and_the_hand_check_rejects_them():
    msg = _message()
    joints = msg["hands"]["right"]["joints"]
    joints[160:] = [None] * (400 - 160)
    inp = parse_pose(msg, stamp=0.0)
    assert np.isnan(inp.hands[1].joints[10:]).all()
    assert check_hand(inp.hands[1]) == "non_finite"


def test_pose_message_is_what_parse_pose_reads():
    from studio.operator import ScriptedOperator
    from studio.robot import load_robot
    from studio.server.xr import pose_message
    from studio.sim import MujocoBackend
    from studio.teleop import TeleopLoop

    spec = load_robot("h1_standin")
    op = ScriptedOperator.for_loop(TeleopLoop(spec, MujocoBackend(spec)))
    inp = op(1.3)
    back = parse_pose(json.loads(json.dumps(pose_message(inp))), stamp=inp.stamp, source=inp.source)
    np.testing.assert_allclose(back.head, inp.head, atol=1e-12)
    for a, b in zip(back.hands, inp.hands, strict=True):
        assert a is not None and b is not None
        np.testing.assert_allclose(a.joints, b.joints, atol=1e-12)
    assert back.seq == inp.seq and back.engaged


def _binary(**over) -> bytes:
    from studio.server.xr import pose_binary

    return pose_binary(parse_pose(_message(**over), stamp=0.0), 12.5)


def test_the_binary_pose_reads_as_the_json_one():
    """The page's binary pose (half the bytes) reads as the same pose as its JSON form, to float32."""
    from studio.server.xr import parse_pose_binary

    msg = _message()
    msg["hands"]["left"] = {**msg["hands"]["right"], "radii": None, "pinch": 0.75, "tracked": False}
    js = parse_pose(msg, stamp=1.0)
    raw = _binary(hands=msg["hands"])
    assert len(raw) == 20 + 4 * (16 + 400 + 25 + 400 + 1) < len(json.dumps(msg)) / 2
    b = parse_pose_binary(raw, stamp=1.0)
    assert (b.seq, b.engaged, b.stamp) == (js.seq, js.engaged, 1.0)
    np.testing.assert_allclose(b.head, js.head, atol=1e-6)
    for x, y in zip(b.hands, js.hands, strict=True):
        assert x is not None and y is not None and x.tracked == y.tracked and x.pinch == y.pinch
        np.testing.assert_allclose(x.joints, y.joints, atol=1e-6)
        assert (x.radii is None) == (y.radii is None)
    assert check_hand(b.hands[1]) is None


def test_a_lost_joint_travels_as_nan_in_the_binary_pose():
    from studio.server.xr import parse_pose_binary

    msg = _message()
    msg["hands"]["right"]["joints"][160:] = [None] * 240
    b = parse_pose_binary(_binary(hands=msg["hands"]), stamp=0.0)
    assert np.isnan(b.hands[1].joints[10:]).all() and check_hand(b.hands[1]) == "non_finite"


def _compact(**over) -> bytes:
    from studio.server.xr import pose_compact

    return pose_compact(parse_pose(_message(**over), stamp=0.0), 12.5)


def test_the_compact_pose_is_one_packet_and_reads_as_the_json_one_to_float16():
    """What the page sends: two tracked hands with their radii in about 1 kB (one packet of a
    data channel), the head and wrists exact to float32, the other joints to a tenth of a
    millimetre and a milliradian; a controller's hand with its pinch, a hand's lost joints."""
    from studio.server.xr import parse_pose_binary

    msg = _message()
    left = hand_input("left", np.eye(4), curl=0.6)
    msg["hands"]["left"] = {
        "tracked": False,
        "joints": np.swapaxes(left.joints, 1, 2).reshape(-1).tolist(),
        "radii": None,
        "pinch": 0.75,
    }
    msg["hands"]["left"]["joints"][16 * 7 : 16 * 9] = [None] * 32  # joints 7 and 8 lost
    js = parse_pose(msg, stamp=1.0)
    raw = _compact(hands=msg["hands"])
    both = _compact(hands={"left": msg["hands"]["right"], "right": msg["hands"]["right"]})
    assert (
        len(both) == 20 + 64 + 2 * (64 + 24 * 14 + 50) <= 1100
        and len(raw) < len(_binary(hands=msg["hands"])) / 3
    )
    b = parse_pose_binary(raw, stamp=1.0)
    assert (b.seq, b.engaged, b.stamp) == (js.seq, js.engaged, 1.0)
    np.testing.assert_allclose(b.head, js.head, atol=1e-6)
    for x, y in zip(b.hands, js.hands, strict=True):
        assert x is not None and y is not None and x.tracked == y.tracked and x.pinch == y.pinch
        lost = np.isnan(y.joints).any(axis=(1, 2))
        np.testing.assert_array_equal(np.isnan(x.joints).any(axis=(1, 2)), lost)
        np.testing.assert_allclose(x.joints[0], y.joints[0], atol=1e-6)  # the wrist: float32
        np.testing.assert_allclose(x.joints[~lost][:, :3, 3], y.joints[~lost][:, :3, 3], atol=1e-4)
        np.testing.assert_allclose(x.joints[~lost][:, :3, :3], y.joints[~lost][:, :3, :3], atol=2e-3)
        assert (x.radii is None) == (y.radii is None)
        if x.radii is not None:
            np.testing.assert_allclose(x.radii, y.radii, atol=1e-5)
    assert check_hand(b.hands[1]) is None and check_hand(b.hands[0]) == check_hand(js.hands[0]) == "lost"


def test_a_compact_pose_whose_wrist_is_lost_places_its_joints_from_the_head():
    from studio.server.xr import parse_pose_binary

    msg = _message()
    msg["hands"]["right"]["joints"][:16] = [None] * 16
    js = parse_pose(msg, stamp=0.0)
    b = parse_pose_binary(_compact(hands=msg["hands"]), stamp=0.0)
    assert np.isnan(b.hands[1].joints[0]).all()
    np.testing.assert_allclose(b.hands[1].joints[1:, :3, 3], js.hands[1].joints[1:, :3, 3], atol=1e-3)


@pytest.mark.parametrize(
    ("mangle", "reason"),
    [
        (lambda raw: raw[:-2], "shape"),  # a float16 short
        (lambda raw: raw + b"\0\0", "shape"),
        (lambda raw: raw[:16] + (1 << 20).to_bytes(4, "little") + raw[20:], "shape"),  # unknown flag
        (lambda raw: raw[: 84 + 64] + np.float16(np.inf).tobytes() + raw[84 + 66 :], "non_finite"),  # a joint
        (lambda raw: raw[:20] + np.float32(np.nan).tobytes() + raw[24:], "non_finite"),  # head
        # a joint's rotation that is not one: (w, x, y, z) = 0
        (lambda raw: raw[: 84 + 64 + 6] + np.zeros(4, "<f2").tobytes() + raw[84 + 64 + 14 :], "shape"),
        (lambda raw: raw[:-2] + np.float16(-np.inf).tobytes(), "non_finite"),  # a radius
    ],
)
def test_a_malformed_compact_pose_is_rejected_with_a_reason(mangle, reason):
    from studio.server.xr import parse_pose_binary

    with pytest.raises(InputError, match=f"^{reason}:"):
        parse_pose_binary(mangle(_compact()), stamp=0.0)


@pytest.mark.parametrize(
    ("mangle", "reason"),
    [
        (lambda raw: raw[:-4], "shape"),  # a float short
        (lambda raw: raw + b"\0\0\0\0", "shape"),
        (lambda raw: b"XX01" + raw[4:], "binary"),
        (lambda raw: raw[:10], "binary"),
        (lambda raw: b"", "binary"),
        (lambda raw: raw[:16] + (1 << 20).to_bytes(4, "little") + raw[20:], "shape"),  # unknown flag
        (lambda raw: raw[:16] + (2 | 4).to_bytes(4, "little") + raw[20:], "shape"),  # flags: another size
        (lambda raw: raw[:20] + np.float32(np.inf).tobytes() + raw[24:], "non_finite"),
        (lambda raw: raw[:20] + np.float32(np.nan).tobytes() + raw[24:], "non_finite"),  # head
        (lambda raw: raw[:-4] + np.float32(-np.inf).tobytes(), "non_finite"),  # a radius
    ],
)
def test_a_malformed_binary_pose_is_rejected_with_a_reason(mangle, reason):
    from studio.server.xr import parse_pose_binary

    with pytest.raises(InputError, match=f"^{reason}:"):
        parse_pose_binary(mangle(_binary()), stamp=0.0)
