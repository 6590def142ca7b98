"""One error hierarchy for the studio: every error names what is valid."""

from __future__ import annotations


class StudioError(Exception):
    """Base class of every error the studio raises on purpose."""


class RobotSpecError(StudioError):
    """A robot's ``robot.xml`` / ``robot.toml`` pair is inconsistent or incomplete."""


class SceneError(StudioError):
    """A scene cannot be found or composed with a robot."""


class InputError(StudioError):
    """An operator input sample is malformed (shape, non-finite values, bad rotations)."""


def unknown(kind: str, name: str, valid: list[str] | tuple[str, ...]) -> str:
    """Message for an unknown name that lists the valid ones."""
    shown = ", ".join(sorted(valid)) if valid else "(none)"
    return f"unknown {kind} {name!r}; {kind}s: {shown}"


def spans(numbers: list[int] | tuple[int, ...]) -> str:
    """Numbers in messages, runs shortened: [0, 1, 2, 5, 7, 8] -> "0-2, 5, 7-8"."""
    out: list[str] = []
    for i in numbers:
        if out and i == int(out[-1].rpartition("-")[2]) + 1:
            out[-1] = f"{out[-1].partition('-')[0]}-{i}"
        else:
            out.append(str(i))
    return ", ".join(out)
