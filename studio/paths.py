"""Names a client gives that name files: datasets under one root, robots and scenes from their lists.

The operator chooses at start where datasets live (``studio serve --data-root DIR``); a dataset a
client names (``POST /api/record {"dataset": ...}``, the Record panel's field) must resolve,
symlinks followed, to a folder below that root. A robot or a scene a client asks for must be one
of the names the server lists. Anything else raises :class:`~studio.errors.InputError` whose
message starts with its reason code (``dataset_empty``, ``dataset_dotdot``, ``dataset_outside``,
``dataset_too_long``, ``dataset_characters``, ``robot_unknown``, ``scene_unknown``), so the
endpoint answers 400 with it and counts it.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

from studio.errors import InputError, unknown

#: Longest folder name in a dataset path (ext4 and APFS allow 255 bytes; a name a person types
#: is far shorter) and the most folders below the root.
MAX_COMPONENT = 100
MAX_DEPTH = 4
# a folder name: letters, digits and _ first, then also space . + - = @ , (no leading dot: no
# hidden folders, no "." or ".."; nothing a shell, a URL or another OS reads differently)
_COMPONENT = re.compile(r"[^\W][\w .+\-=@,]*")


class DataRoot:
    """The folder datasets live under.

    Args:
        root: the operator's choice (``~`` expanded, symlinks resolved once, here).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root).expanduser().resolve()

    def __repr__(self) -> str:
        return f"DataRoot({str(self.root)!r})"

    def dataset(self, name: str) -> Path:
        """The dataset folder a client names: relative to the root, or an absolute path in it.

        Raises:
            InputError: the reason first (see the module docstring), then what is allowed.
        """
        where = f"datasets live under {self.root}"
        if not name.strip():
            raise InputError(f"dataset_empty: name a dataset folder; {where}")
        p = Path(name)
        if p.is_absolute():
            if not p.is_relative_to(self.root):  # lexically: the resolved check follows
                raise InputError(f"dataset_outside: {name[:120]!r} is not under the data root; {where}")
            p = p.relative_to(self.root)
        parts = p.parts
        if any(c == ".." for c in name.replace("\\", "/").split("/")):
            raise InputError(f"dataset_dotdot: {name[:120]!r} climbs out with '..'; {where}")
        if not parts:
            raise InputError(f"dataset_empty: the data root itself is not a dataset; {where}")
        if len(parts) > MAX_DEPTH or any(len(c) > MAX_COMPONENT for c in parts):
            raise InputError(
                f"dataset_too_long: at most {MAX_DEPTH} folders of {MAX_COMPONENT} characters each; {where}"
            )
        bad = next((c for c in parts if not _COMPONENT.fullmatch(c) or c != c.strip()), None)
        if bad is not None:
            raise InputError(
                f"dataset_characters: {bad[:120]!r}: folder names are letters, digits and _ . + - = @ , "
                f"and spaces, not starting with a dot; {where}"
            )
        full = (self.root / p).resolve()  # a symlink inside may point anywhere
        if full == self.root or not full.is_relative_to(self.root):
            raise InputError(
                f"dataset_outside: {name[:120]!r} leads to {full}, not under the data root; {where}"
            )
        return full

    def holds(self, path: str | Path) -> bool:
        """Whether ``path`` (resolved) is below the root."""
        full = Path(path).expanduser().resolve()
        return full != self.root and full.is_relative_to(self.root)


def choose(kind: str, name: str, choices: Mapping[str, str]) -> str:
    """What to load for a ``kind`` ("robot", "scene") a client picked by name from ``choices``
    (its name -> what the loader takes: the name itself, or the folder the operator started it
    from).

    Raises:
        InputError: ``<kind>_unknown``, listing the names there are.
    """
    if name not in choices:
        raise InputError(f"{kind}_unknown: {unknown(kind, name[:120], list(choices))}")
    return choices[name]
