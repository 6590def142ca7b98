"""Every JSON message the server takes in, from a socket or a POST body, is decoded here.

:func:`decode` turns raw text or bytes into a JSON object and the field readers (:func:`text`,
:func:`number`, :func:`integer`, :func:`flag`) check what a handler takes from it. Anything
unusable raises :class:`~studio.errors.InputError` whose message starts with a reason code, so a
socket or an endpoint rejects the message, counts it by that reason and goes on: no input may
raise anything else into a handler (a RecursionError or an OverflowError used to end the socket).

Reasons: ``utf8`` (bytes that are not UTF-8, or a lone surrogate escape), ``json`` (not JSON),
``depth`` (nested deeper than :data:`MAX_DEPTH`), ``non_finite`` (NaN, Infinity), ``overflow`` (a
number beyond a double, or an integer beyond what JSON carries exactly), ``shape`` (the top
level is not an object), ``type`` (a field of the wrong type).
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter, defaultdict
from typing import Any

from studio.errors import InputError

#: Deepest nesting of arrays and objects a message may have (a pose message has 3).
MAX_DEPTH = 16
#: Largest integer magnitude accepted: what a JavaScript number (a double) holds exactly.
MAX_INT = 2**53
_SURROGATE = re.compile(r"\\u[dD][89a-fA-F]")


def _float(s: str) -> float:
    x = float(s)
    if not math.isfinite(x):
        raise InputError(f"overflow: number {s[:32]} is beyond a double")
    return x


def _int(s: str) -> int:
    # digits first: int() of a very long digit string is slow, and beyond 4300 digits raises
    if len(s.lstrip("-")) > 16 or abs(x := int(s)) > MAX_INT:
        raise InputError(f"overflow: integer {s[:32]} is beyond ±2^53")
    return x


def _constant(s: str) -> float:
    raise InputError(f"non_finite: {s} is not a number JSON carries")


def _check_tree(value: Any) -> None:
    """Depth and strings of a decoded value, iteratively (never recursing on hostile input)."""
    stack = [(value, 1)]
    while stack:
        v, depth = stack.pop()
        if isinstance(v, str):
            _check_str(v)
        elif isinstance(v, (dict, list)):
            if depth > MAX_DEPTH:
                raise InputError(f"depth: nested deeper than {MAX_DEPTH}")
            if isinstance(v, dict):
                for k, x in v.items():
                    _check_str(k)
                    stack.append((x, depth + 1))
            else:
                stack.extend((x, depth + 1) for x in v)


def _check_str(s: str) -> None:
    if not s.isascii():
        try:
            s.encode("utf-8")
        except UnicodeEncodeError:  # "\ud800": valid JSON, but no text (nothing can save it)
            raise InputError("utf8: a string holds a lone surrogate") from None


def decode(raw: str | bytes | bytearray) -> dict[str, Any]:
    """One message as a JSON object, checked all the way down.

    Raises:
        InputError: prefixed by the reason code (see the module docstring).
    """
    if isinstance(raw, (bytes, bytearray)):
        try:
            raw = bytes(raw).decode("utf-8")
        except UnicodeDecodeError as e:
            raise InputError(f"utf8: byte {e.start} is not UTF-8") from None
    try:
        value = json.loads(raw, parse_float=_float, parse_int=_int, parse_constant=_constant)
    except RecursionError:  # the C decoder gives up on deep nesting cleanly
        raise InputError(f"depth: nested deeper than {MAX_DEPTH}") from None
    except ValueError as e:  # JSONDecodeError
        raise InputError(f"json: {e}") from None
    # The walk costs as much as the decoding: skip it when the text shows it cannot fail (too few
    # brackets to nest that deep, no surrogate escape). A pose has 9 brackets.
    if raw.count("[") + raw.count("{") > MAX_DEPTH or _SURROGATE.search(raw):
        _check_tree(value)
    if not isinstance(value, dict):
        raise InputError(f"shape: a message is a JSON object, not {_kind(value)}")
    return value


def _kind(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    return "an array" if isinstance(v, list) else "an object"


_MISSING: Any = object()


def _get(m: dict[str, Any], key: str, default: Any) -> Any:
    if key in m and m[key] is not None:
        return m[key]
    if default is _MISSING:
        raise InputError(f"type: {key} is required")
    return default


def text(m: dict[str, Any], key: str, default: Any = _MISSING, max_len: int = 1024) -> Any:
    """``m[key]`` as a string of at most ``max_len`` characters (``default`` if absent or null)."""
    v = _get(m, key, default)
    if v is default:
        return v
    if not isinstance(v, str):
        raise InputError(f"type: {key} must be a string, not {_kind(v)}")
    if len(v) > max_len:
        raise InputError(f"type: {key} is longer than {max_len} characters")
    return v


def number(m: dict[str, Any], key: str, default: Any = _MISSING) -> Any:
    """``m[key]`` as a float (``default`` if absent or null); the decoder made it finite."""
    v = _get(m, key, default)
    if v is default:
        return v
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        raise InputError(f"type: {key} must be a number, not {_kind(v)}")
    return float(v)


def integer(m: dict[str, Any], key: str, default: Any = _MISSING, minimum: int | None = None) -> Any:
    """``m[key]`` as an int of at least ``minimum`` (``default`` if absent or null)."""
    v = _get(m, key, default)
    if v is default:
        return v
    if not isinstance(v, int) or isinstance(v, bool):
        raise InputError(f"type: {key} must be an integer, not {_kind(v)}")
    if minimum is not None and v < minimum:
        raise InputError(f"type: {key} must be at least {minimum}")
    return v


def flag(m: dict[str, Any], key: str, default: Any = _MISSING) -> Any:
    """``m[key]`` as a bool (``default`` if absent or null)."""
    v = _get(m, key, default)
    if v is not default and not isinstance(v, bool):
        raise InputError(f"type: {key} must be true or false, not {_kind(v)}")
    return v


def reason(e: InputError) -> str:
    """The reason code an :class:`InputError` from this module (or the pose parser) starts with."""
    return str(e).split(":", 1)[0]


class Rejections:
    """Messages rejected, by channel (a socket or an endpoint) and reason, for ``/api/stats``."""

    def __init__(self) -> None:
        self._counts: defaultdict[str, Counter[str]] = defaultdict(Counter)

    def add(self, channel: str, why: str) -> None:
        self._counts[channel][why] += 1

    def of(self, channel: str) -> dict[str, int]:
        return dict(self._counts.get(channel, {}))

    def total(self) -> int:
        return sum(c.total() for c in self._counts.values())

    def as_dict(self) -> dict[str, dict[str, int]]:
        return {k: dict(v) for k, v in self._counts.items()}
