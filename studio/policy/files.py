"""Where policies lie: the ones a robot ships (``robots/NAME/policies/TASK.pt``) and the
checkpoints under a folder. File names only, no torch: a studio installed without the ``learn``
extra still lists them, and says what to install when one is started."""

from __future__ import annotations

from pathlib import Path

from studio.policy.config import PolicyError

#: the folder of a robot's own that holds the policies it ships, one per task
SHIPPED_DIR = "policies"

#: what a policy needs that a plain ``pip install -e .`` leaves out
NEEDS_TORCH = "policies need torch, the studio's learn extra: pip install -e '.[learn]'"


def shipped_policies(robot_root: Path) -> dict[str, Path]:
    """The policies a robot ships, by task (its folder's ``policies/TASK.pt``)."""
    d = Path(robot_root) / SHIPPED_DIR
    return {p.stem: p for p in sorted(d.glob("*.pt"))} if d.is_dir() else {}


def default_policy(robot_root: Path, robot: str, task: str) -> Path:
    """The policy ``robot`` ships for ``task`` (``--operator default``), or a clear error that
    says what it does ship and how to make one."""
    found = shipped_policies(robot_root)
    if task in found:
        return found[task]
    ships = f"it ships policies for {', '.join(found)}" if found else "it ships none"
    raise PolicyError(
        f"robot {robot} ships no policy for task {task} ({ships}, under {Path(robot_root) / SHIPPED_DIR}); "
        "train one (studio collect, then studio train) and pass its checkpoint"
    )


def list_checkpoints(root: Path) -> list[Path]:
    """Checkpoints under ``root``: training folders' ``last.pt`` and loose ``*.pt`` files."""
    if not root.is_dir():
        return []
    found = {p for p in root.glob("*/last.pt")} | {p for p in root.glob("*.pt")}
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def require_torch() -> None:
    """Refuse, with what to install, where torch is missing."""
    try:
        import torch  # noqa: F401
    except ImportError as e:
        raise PolicyError(NEEDS_TORCH) from e
