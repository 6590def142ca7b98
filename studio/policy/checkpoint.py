"""Policy checkpoints: weights with the configuration and everything needed to run them.

A checkpoint is one ``torch.save`` file read back with ``weights_only=True`` (no code runs on
load): ``format``, the :class:`PolicyConfig` as a dict, ``n_joints``, the model's state dict
(normalisation included), the optimiser's state and step for resuming, and ``meta`` (robot,
action names, the dataset's fps and image size, the loss history). It is written to a temporary
name and renamed, so a crash never leaves a half-written checkpoint under the real name.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import torch

from studio.policy.act import ACT
from studio.policy.config import PolicyConfig, PolicyError

FORMAT = "studio-act-1"


def save_checkpoint(
    path: str | Path,
    model: ACT,
    meta: dict[str, Any],
    optimizer: torch.optim.Optimizer | None = None,
    step: int = 0,
) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "config": model.config.to_dict(),
        "n_joints": model.n,
        "model": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "optimizer": optimizer.state_dict() if optimizer is not None else None,
        "step": int(step),
        "meta": meta,
    }
    tmp = path.with_name(path.name + ".partial")
    with open(tmp, "wb") as f:
        torch.save(payload, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """The checkpoint's contents, checked; a clear :class:`PolicyError` for anything else."""
    p = Path(path).expanduser()
    if p.is_dir():
        p = p / "last.pt"
    if not p.is_file():
        raise PolicyError(f"checkpoint {p} not found")
    try:
        payload = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # a truncated zip, random bytes, a pickle with code in it
        raise PolicyError(f"checkpoint {p} cannot be read (corrupt or not a studio checkpoint): {e}") from e
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise PolicyError(f"{p} is not a studio policy checkpoint (format {FORMAT})")
    missing = [k for k in ("config", "n_joints", "model", "meta") if k not in payload]
    if missing:
        raise PolicyError(f"checkpoint {p} lacks {', '.join(missing)}")
    payload["path"] = str(p)
    return payload


def load_policy(path: str | Path, device: str | torch.device = "cpu") -> tuple[ACT, dict[str, Any]]:
    """The model of a checkpoint, in eval mode on ``device``, and the checkpoint's contents."""
    payload = read_checkpoint(path)
    config = PolicyConfig.from_dict(payload["config"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = ACT(config, int(payload["n_joints"]), load_weights=False)
    try:
        model.load_state_dict(payload["model"], strict=True)
    except RuntimeError as e:
        raise PolicyError(f"checkpoint {payload['path']} does not fit its own configuration: {e}") from e
    return model.to(device).eval(), payload
