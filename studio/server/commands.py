"""The commands the record, replay, policy and control endpoints (and the panels and keys) take, as typed
values: a string from a client becomes one of these at the edge, or the message is refused."""

from __future__ import annotations

from enum import StrEnum
from typing import TypeVar

from studio.errors import InputError


class RecordCommand(StrEnum):
    STATUS = "status"
    START = "start"
    STOP = "stop"
    DISCARD = "discard"
    RERECORD = "rerecord"  # discard, and record again
    TOGGLE = "toggle"  # start, or stop and save


class PolicyCommand(StrEnum):
    STATUS = "status"
    START = "start"
    STOP = "stop"
    RESET = "reset"
    TRAIN = "train"
    TRAIN_STOP = "train_stop"


class ReplayCommand(StrEnum):
    STATUS = "status"
    LOAD = "load"  # an episode of the dataset of the robot asked for
    PLAY = "play"
    PAUSE = "pause"
    SEEK = "seek"  # to a frame
    CLOSE = "close"  # teleoperation resumes


class ControlCommand(StrEnum):
    TAKE = "take"
    RELEASE = "release"
    HAND_OVER = "hand_over"


C = TypeVar("C", bound=StrEnum)


def parse(kind: type[C], text: str) -> C:
    """``text`` as a member of ``kind``.

    Raises:
        InputError: ``command:`` an unknown command (the message lists the known ones).
    """
    try:
        return kind(text)
    except ValueError:
        what = kind.__name__.removesuffix("Command").lower()
        known = ", ".join(c.value for c in kind)
        raise InputError(f"command: unknown {what} command {text[:64]!r}; commands: {known}") from None
