"""The headset socket ``/xr/ws``: operator poses in, stereo frames out.

Message schema, version 1 (JSON text frames from the page, decoded by :mod:`studio.server.wire`;
every field checked, anything else rejected and counted by reason per message, never raised into
the session)::

    {"v": 1, "type": "pose", "seq": int, "t": float,         # t: page clock, ms
     "engaged": bool,
     "head": [16 numbers],                                    # viewer pose, column-major, local-floor
     "hands": {"left" | "right": null | {
         "tracked": bool,
         "joints": [25 * 16 numbers or null],                  # WebXR joint order, column-major
         "radii": [25 numbers or null] | null,
         "pinch": number | null}}}                             # a controller's trigger, 0..1
    {"v": 1, "type": "ack", "seq": int, "proc_ms": float}    # a frame was drawn
    {"v": 1, "type": "control"}                               # take control of the robot
    {"v": 1, "type": "ping"}                                  # still here: once a second

The page sends its poses in a binary form instead (:func:`parse_pose_binary`,
:data:`studio.server.wire.POSE_HEADER`): the compact one (``SP02``, about 1 kB, one packet: the
head and wrists as float32s, the other joints as float16 offsets and quaternions), or the same
fields as float32s (``SP01``, 3.5 kB); every form is taken, and takes the same path from there.

A pose is applied whole or not at all: its seq must advance past the connection's last applied
one, and a head or a tracked hand out of range, not a rotation, or not shaped like a hand rejects
it (:func:`check_sample`). A hand the device lost (untracked, or joints null this frame) is no
reason: the loop holds that hand.

From the server: binary frames (the feed's header, :data:`studio.server.wire.FEED_HEADER`, as the
browser feed's, then one JPEG of left | right) and ``{"type": "status", ...}`` JSON once a second.
"""

from __future__ import annotations

import math
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from studio.errors import InputError
from studio.frames import matrix_from_column_major, matrix_from_quat_wxyz, quat_wxyz_from_matrix
from studio.hands import NUM_JOINTS
from studio.operator import HandInput, OperatorInput, check_hand, check_pose
from studio.robot import SIDES
from studio.server import wire

SCHEMA_VERSION = wire.POSE_SCHEMA
MAX_MESSAGE_BYTES = 64 * 1024


def _numbers(value: Any, n: int, what: str, allow_null: bool = False) -> np.ndarray:
    if not isinstance(value, list) or len(value) != n:
        raise InputError(f"shape: {what} must be a list of {n} numbers")
    out = np.empty(n)
    for i, x in enumerate(value):
        if x is None and allow_null:
            out[i] = np.nan  # a joint the device lost this frame
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            out[i] = float(x)
        else:
            raise InputError(f"type: {what}[{i}] is {type(x).__name__}, not a number")
    return out


def parse_pose(msg: dict[str, Any], stamp: float, source: str = "xr") -> OperatorInput:
    """A validated ``pose`` message (from :func:`wire.decode`: numbers finite) to an
    :class:`OperatorInput` (WebXR conventions, metres).

    Raises:
        InputError: the first problem, prefixed by a reason code ("shape:", "type:", ...).
    """
    if msg.get("v") != SCHEMA_VERSION:
        raise InputError(f"version: schema version {msg.get('v')!r}; this server speaks {SCHEMA_VERSION}")
    seq = wire.integer(msg, "seq", minimum=0)
    head = matrix_from_column_major(_numbers(msg.get("head"), 16, "head"))
    if not np.all(np.isfinite(head)):
        raise InputError("non_finite: head pose")
    hands_msg = msg.get("hands")
    if not isinstance(hands_msg, dict) or set(hands_msg) - set(SIDES):
        raise InputError("shape: hands must be an object with 'left' and/or 'right'")
    hands: list[HandInput | None] = []
    for side in SIDES:
        h = hands_msg.get(side)
        if h is None:
            hands.append(None)
            continue
        if not isinstance(h, dict):
            raise InputError(f"shape: hands.{side} must be an object or null")
        tracked = h.get("tracked")
        if not isinstance(tracked, bool):
            raise InputError(f"type: hands.{side}.tracked must be true or false")
        joints = matrix_from_column_major(
            _numbers(h.get("joints"), NUM_JOINTS * 16, f"hands.{side}.joints", allow_null=True).reshape(
                NUM_JOINTS, 16
            )
        )
        radii = (
            None if h.get("radii") is None else _numbers(h["radii"], NUM_JOINTS, f"hands.{side}.radii", True)
        )
        pinch = h.get("pinch")
        if pinch is not None and (
            not isinstance(pinch, (int, float)) or isinstance(pinch, bool) or not math.isfinite(pinch)
        ):
            raise InputError(f"type: hands.{side}.pinch must be a number or null")
        hands.append(HandInput(joints, radii, tracked, None if pinch is None else float(pinch)))
    engaged = wire.flag(msg, "engaged", False)
    return OperatorInput(head, (hands[0], hands[1]), stamp, seq, source, engaged)


def parse_pose_binary(data: bytes, stamp: float, source: str = "xr") -> OperatorInput:
    """A binary pose (:data:`studio.server.wire.POSE_HEADER`, then float32s) to an
    :class:`OperatorInput`: what :func:`parse_pose` gives for the same pose as JSON.

    Raises:
        InputError: ``binary`` (not a pose: too short, or another magic), ``shape`` (flags
        and length that do not agree), ``non_finite`` (an infinity anywhere, NaN in the head
        or a pinch; NaN in joints and radii is a joint lost, as JSON's null).
    """
    hdr = wire.POSE_HEADER
    if len(data) < hdr.size or data[:4] not in (wire.POSE_MAGIC, wire.POSE_COMPACT_MAGIC):
        raise InputError(
            f"binary: a binary message is a pose ({wire.POSE_MAGIC.decode()} or "
            f"{wire.POSE_COMPACT_MAGIC.decode()}, {hdr.size}+ bytes)"
        )
    if data[:4] == wire.POSE_COMPACT_MAGIC:
        return _parse_pose_compact(data, stamp, source)
    seq, flags, bits = _pose_flags(data)
    sizes = [
        0
        if not flags & b["present"]
        else NUM_JOINTS * 16 + NUM_JOINTS * bool(flags & b["radii"]) + bool(flags & b["pinch"])
        for b in bits
    ]
    n = 16 + sum(sizes)
    if len(data) != hdr.size + 4 * n:
        raise InputError(f"shape: these flags take {hdr.size + 4 * n} bytes, not {len(data)}")
    x = np.frombuffer(data, "<f4", count=n, offset=hdr.size).astype(float)
    if np.isinf(x).any():
        raise InputError("non_finite: an infinity")
    head = matrix_from_column_major(x[:16])
    if not np.all(np.isfinite(head)):
        raise InputError("non_finite: head pose")
    hands: list[HandInput | None] = []
    at = 16
    for b, size in zip(bits, sizes, strict=True):
        if not size:
            hands.append(None)
            continue
        joints = matrix_from_column_major(x[at : at + NUM_JOINTS * 16].reshape(NUM_JOINTS, 16))
        at += NUM_JOINTS * 16
        radii = None
        if flags & b["radii"]:
            radii, at = x[at : at + NUM_JOINTS], at + NUM_JOINTS
        pinch = None
        if flags & b["pinch"]:
            pinch, at = float(x[at]), at + 1
            if not math.isfinite(pinch):
                raise InputError("non_finite: pinch")
        hands.append(HandInput(joints, radii, bool(flags & b["tracked"]), pinch))
    return OperatorInput(head, (hands[0], hands[1]), stamp, seq, source, bool(flags & wire.POSE_ENGAGED))


def _pose_flags(data: bytes) -> tuple[int, int, list[dict[str, int]]]:
    """A binary pose's seq and flags, checked, and each hand's flag bits."""
    _magic, seq, _t, flags = wire.POSE_HEADER.unpack_from(data)
    bits = [wire.pose_bits(k) for k in range(2)]
    if flags & ~(wire.POSE_ENGAGED | sum(sum(b.values()) for b in bits)):
        raise InputError(f"shape: unknown flag bits {flags:#x}")
    for b in bits:
        if not flags & b["present"] and flags & (b["tracked"] | b["radii"] | b["pinch"]):
            raise InputError("shape: flags of a hand that is not there")
    return seq, flags, bits


#: The compact pose's joints after the wrist, and how far a decoded rotation may be from unit
#: length (float16 rounding is below 1e-3; anything further is not a rotation).
_COMPACT_JOINTS = NUM_JOINTS - 1
_UNIT_TOLERANCE = 0.05


def _parse_pose_compact(data: bytes, stamp: float, source: str) -> OperatorInput:
    """:data:`studio.server.wire.POSE_COMPACT_MAGIC`'s form; raises as :func:`parse_pose_binary`."""
    seq, flags, bits = _pose_flags(data)
    layout: list[tuple[bool, bool] | None] = []  # per hand: None, or (has radii, has a pinch)
    size = wire.POSE_HEADER.size + 64
    for b in bits:
        if not flags & b["present"]:
            layout.append(None)
            continue
        has_radii, has_pinch = bool(flags & b["radii"]), bool(flags & b["pinch"])
        layout.append((has_radii, has_pinch))
        size += 64 + 2 * 7 * _COMPACT_JOINTS + 2 * NUM_JOINTS * has_radii + 4 * has_pinch
    if len(data) != size:
        raise InputError(f"shape: these flags take {size} bytes, not {len(data)}")
    at = wire.POSE_HEADER.size

    def take(dtype: str, n: int) -> np.ndarray:
        nonlocal at
        x = np.frombuffer(data, dtype, count=n, offset=at).astype(float)
        at += n * np.dtype(dtype).itemsize
        if np.isinf(x).any():
            raise InputError("non_finite: an infinity")
        return x

    head = matrix_from_column_major(take("<f4", 16))
    if not np.all(np.isfinite(head)):
        raise InputError("non_finite: head pose")
    hands: list[HandInput | None] = []
    for b, lay in zip(bits, layout, strict=True):
        if lay is None:
            hands.append(None)
            continue
        joints = np.empty((NUM_JOINTS, 4, 4))
        joints[0] = matrix_from_column_major(take("<f4", 16))
        rest = take("<f2", 7 * _COMPACT_JOINTS).reshape(_COMPACT_JOINTS, 7)
        lost = np.isnan(rest).any(axis=1)
        norm = np.linalg.norm(rest[:, 3:], axis=1)
        if (np.abs(norm[~lost] - 1.0) > _UNIT_TOLERANCE).any():
            raise InputError("shape: a joint's rotation is not a unit quaternion")
        origin = joints[0, :3, 3] if np.all(np.isfinite(joints[0, :3, 3])) else head[:3, 3]
        rest[lost] = [0, 0, 0, 1, 0, 0, 0]
        joints[1:] = np.eye(4)
        joints[1:, :3, :3] = matrix_from_quat_wxyz(rest[:, 3:])
        joints[1:, :3, 3] = origin + rest[:, :3]
        joints[1:][lost] = np.nan
        radii = take("<f2", NUM_JOINTS) if lay[0] else None
        pinch = None
        if lay[1]:
            pinch = float(take("<f4", 1)[0])
            if not math.isfinite(pinch):
                raise InputError("non_finite: pinch")
        hands.append(HandInput(joints, radii, bool(flags & b["tracked"]), pinch))
    return OperatorInput(head, (hands[0], hands[1]), stamp, seq, source, bool(flags & wire.POSE_ENGAGED))


def _cols(T: np.ndarray) -> np.ndarray:
    """4x4 matrices, column-major and flat, as WebXR's are."""
    return np.swapaxes(np.asarray(T, float), -1, -2).reshape(-1)


def pose_compact(inp: OperatorInput, t_ms: float = 0.0) -> bytes:
    """The compact binary pose the page sends for ``inp`` (:data:`studio.server.wire.POSE_COMPACT_MAGIC`;
    :func:`parse_pose_binary` reads it back to float16's precision)."""

    flags = wire.POSE_ENGAGED if inp.engaged else 0
    out = [b"", _cols(inp.head).astype("<f4").tobytes()]  # the header once the flags are known
    for k, h in enumerate(inp.hands):
        if h is None:
            continue
        b = wire.pose_bits(k)
        flags |= b["present"] | (b["tracked"] if h.tracked else 0)
        J = np.asarray(h.joints, float)
        out.append(_cols(J[0]).astype("<f4").tobytes())
        origin = J[0, :3, 3] if np.all(np.isfinite(J[0, :3, 3])) else np.asarray(inp.head)[:3, 3]
        rest = np.full((_COMPACT_JOINTS, 7), np.nan)
        for j in range(1, NUM_JOINTS):
            if np.all(np.isfinite(J[j])):
                rest[j - 1] = [*(J[j, :3, 3] - origin), *quat_wxyz_from_matrix(J[j, :3, :3])]
        out.append(rest.astype("<f2").tobytes())
        if h.radii is not None:
            flags |= b["radii"]
            out.append(np.asarray(h.radii, float).astype("<f2").tobytes())
        if h.pinch is not None:
            flags |= b["pinch"]
            out.append(np.array([h.pinch]).astype("<f4").tobytes())
    out[0] = wire.POSE_HEADER.pack(wire.POSE_COMPACT_MAGIC, inp.seq & 0xFFFFFFFF, t_ms, flags)
    return b"".join(out)


def pose_binary(inp: OperatorInput, t_ms: float = 0.0) -> bytes:
    """The binary pose a page sends for ``inp`` (the inverse of :func:`parse_pose_binary`)."""
    flags = wire.POSE_ENGAGED if inp.engaged else 0
    parts = [_cols(inp.head)]
    for k, h in enumerate(inp.hands):
        if h is None:
            continue
        b = wire.pose_bits(k)
        flags |= b["present"] | (b["tracked"] if h.tracked else 0)
        parts.append(_cols(h.joints))
        if h.radii is not None:
            flags |= b["radii"]
            parts.append(np.asarray(h.radii, float))
        if h.pinch is not None:
            flags |= b["pinch"]
            parts.append(np.array([h.pinch], float))
    body = np.concatenate(parts).astype("<f4").tobytes()
    return wire.POSE_HEADER.pack(wire.POSE_MAGIC, inp.seq & 0xFFFFFFFF, t_ms, flags) + body


def pose_message(inp: OperatorInput, t_ms: float = 0.0) -> dict[str, Any]:
    """The ``pose`` message a page sends for ``inp`` (the inverse of :func:`parse_pose`): what a
    headset emulated from Python (benchmarks, tests) puts on the wire."""

    hands: dict[str, Any] = {}
    for side, h in zip(SIDES, inp.hands, strict=True):
        hands[side] = (
            None
            if h is None
            else {
                "tracked": h.tracked,
                "joints": _cols(h.joints).tolist(),
                "radii": None if h.radii is None else np.asarray(h.radii).tolist(),
                "pinch": h.pinch,
            }
        )
    return {
        "v": SCHEMA_VERSION,
        "type": "pose",
        "seq": inp.seq,
        "t": t_ms,
        "engaged": inp.engaged,
        "head": _cols(inp.head).tolist(),
        "hands": hands,
    }


def check_sample(inp: OperatorInput) -> str | None:
    """Why a parsed pose can drive nothing (``head_range``, ``right_rotation``, ...), or None."""
    bad = check_pose(inp.head, "head")
    if bad is not None:
        return f"head_{bad}"
    for side, h in zip(SIDES, inp.hands, strict=True):
        why = None if h is None or not h.tracked else check_hand(h)
        if why is not None and why != "non_finite":  # non_finite: joints lost this frame (null)
            return f"{side}_{why}"
    return None


@dataclass
class XRClientStats:
    """Counters of one headset connection."""

    transport: str = "websocket"  # or "webrtc"
    robot: int = 0  # which robot of the scene it drives
    connected_at: float = field(default_factory=time.time)
    poses: int = 0
    frames: int = 0  # frames the page drew (its acknowledgements)
    rejected: Counter[str] = field(default_factory=Counter)
    hands_tracked: Counter[str] = field(default_factory=Counter)
    pose_times: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    last_seq: int = -1

    def on_pose(self, inp: OperatorInput) -> None:
        self.poses += 1
        self.last_seq = inp.seq
        self.pose_times.append(time.perf_counter())
        for side, h in zip(SIDES, inp.hands, strict=True):
            if h is not None and h.tracked:
                self.hands_tracked[side] += 1

    def pose_rate(self) -> float:
        t = list(self.pose_times)
        return (len(t) - 1) / (t[-1] - t[0]) if len(t) >= 2 and t[-1] > t[0] else 0.0

    def as_dict(self) -> dict[str, Any]:
        return {
            "transport": self.transport,
            "robot": self.robot,
            "frames": self.frames,
            "poses": self.poses,
            "pose_hz": round(self.pose_rate(), 2),
            "rejected": dict(self.rejected),
            "hands_tracked": dict(self.hands_tracked),
            "last_seq": self.last_seq,
        }
