"""Training data for ACT from the studio's LeRobot v3 datasets.

Every episode's joint positions, actions and camera images are loaded once (images resized to
the policy's size, kept as uint8), and batches are drawn at random frames: the state and images
at frame t and the action chunk t, t+s, .. t+(k-1)s, padded with the episode's last action (and
marked as padding) past its end. The stride s (1 by default) trains a policy that steps at a
fraction of the recorded rate (``fps`` / s): a chunk then spans s times as much motion, and
each action differs more from the state it is sent from.

With the configuration's ``state_lag``, a training batch's state comes from a random earlier
frame (see :class:`~studio.policy.config.PolicyConfig`); the stages it keys on are the episode's
start and the times in its ``advanced_at`` metadata (written by ``studio collect``).
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import torch

from studio.dataset import IMAGE_KEYS, DatasetError, LeRobotDataset
from studio.policy.config import PolicyConfig, PolicyError


def resize_images(images: np.ndarray, hw: tuple[int, int]) -> np.ndarray:
    """(..., H, W, 3) uint8 -> (..., h, w, 3) uint8, area-averaged (the same path for training
    and for rollouts)."""
    h, w = hw
    if images.shape[-3:-1] == (h, w):
        return np.ascontiguousarray(images)
    flat = images.reshape(-1, *images.shape[-3:])
    out = np.stack([cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA) for im in flat])
    return out.reshape(*images.shape[:-3], h, w, 3)


def to_tensor(images: np.ndarray) -> torch.Tensor:
    """(..., K, H, W, 3) uint8 -> (..., K, 3, H, W) float in [0, 1]."""
    t = torch.from_numpy(np.ascontiguousarray(images)).float().div_(255.0)
    return t.movedim(-1, -3)


@dataclass
class Episode:
    state: np.ndarray  # (n, J)
    action: np.ndarray  # (n, J)
    images: np.ndarray  # (n, K, h, w, 3) uint8
    stages: np.ndarray  # (m,) frames at which a stage of the task began, the first 0


class ChunkDataset:
    """The episodes of one or more datasets, ready to sample training batches from.

    Args:
        roots: a dataset's directory, or several (recorded for the same robot, action layout
            and frame rate: collections run side by side, say). config: the policy (image size,
            cameras, chunk). episodes: which episodes (all by default), numbered over the
            datasets in the order given. stride: recorded frames between the policy's steps
            (its rate is the datasets' fps / stride).
    """

    def __init__(
        self,
        roots: str | Path | Sequence[str | Path],
        config: PolicyConfig,
        episodes: Sequence[int] | None = None,
        stride: int = 1,
    ) -> None:
        if stride < 1:
            raise PolicyError(f"stride {stride}: give 1 (every recorded frame) or more")
        paths = [Path(roots)] if isinstance(roots, str | Path) else [Path(r) for r in roots]
        if not paths:
            raise PolicyError("no dataset to train on")
        self.datasets: list[LeRobotDataset] = []
        for root in paths:
            try:
                self.datasets.append(LeRobotDataset(root))
            except DatasetError as e:
                raise PolicyError(f"cannot train on {root}: {e}") from e
        keys = IMAGE_KEYS[: config.n_cameras]
        for root, ds in zip(paths, self.datasets, strict=True):
            if ds.num_episodes == 0:
                raise PolicyError(f"dataset {root} has no episodes")
            for key in ("observation.state", "action"):
                if key not in ds.features:
                    raise PolicyError(f"dataset {root} has no {key!r} feature")
            for key in keys:
                if key not in ds.video_keys:
                    raise PolicyError(
                        f"dataset {root} has no {key!r} video; videos: {', '.join(ds.video_keys)}"
                    )
        self.dataset = first = self.datasets[0]
        self.action_names = list(first.features["action"].get("names") or [])
        self.image_hw = tuple(int(v) for v in first.features[keys[0]]["shape"][:2])
        for root, ds in zip(paths[1:], self.datasets[1:], strict=True):
            ds.check_layout(first.recorded_robot, self.action_names)
            if ds.fps != first.fps:
                raise PolicyError(
                    f"{root} is recorded at {ds.fps} fps, {paths[0]} at {first.fps}: train on one rate"
                )
        self.config = config
        self.stride = stride
        self.fps = first.fps / stride  # the policy's step rate
        index = [(ds, i) for ds in self.datasets for i in range(ds.num_episodes)]
        ids = list(range(len(index))) if episodes is None else list(episodes)
        bad = [i for i in ids if not 0 <= i < len(index)]
        if bad:
            raise PolicyError(
                f"episode {bad[0]} asked for; the datasets hold {len(index)} (0 to {len(index) - 1})"
            )
        twice = sorted(i for i, n in Counter(ids).items() if n > 1)
        if twice:
            raise PolicyError(f"episode {twice[0]} asked for more than once")
        self.ids = ids
        self.episodes: list[Episode] = []
        for i in ids:
            ds, j = index[i]
            fr = ds.frames(j)
            cams = []
            for key in keys:
                video = ds.video(j, key)
                if len(video) != len(fr["action"]):
                    raise PolicyError(
                        f"{ds.root} episode {j}: {len(video)} frames of {key} but {len(fr['action'])} actions"
                    )
                cams.append(resize_images(video, config.image_hw))
            self.episodes.append(
                Episode(
                    fr["observation.state"].astype(np.float32),
                    fr["action"].astype(np.float32),
                    np.stack(cams, axis=1),
                    _stage_frames(ds, j, len(fr["action"])),
                )
            )
        self.n_joints = self.episodes[0].action.shape[1]
        self._lengths = np.array([len(e.action) for e in self.episodes])
        self._starts = np.concatenate([[0], np.cumsum(self._lengths)])

    def __len__(self) -> int:
        return int(self._starts[-1])

    def stats(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Mean and std of the state and of the action over every frame."""
        s = np.concatenate([e.state for e in self.episodes])
        a = np.concatenate([e.action for e in self.episodes])
        return s.mean(0), s.std(0), a.mean(0), a.std(0)

    def state_frame(self, ep: Episode, t: int, rng: np.random.Generator | None) -> int:
        """The frame whose state goes with frame ``t``'s images and actions: ``t`` itself, or,
        with a ``state_lag`` and an ``rng`` (training), a random earlier one."""
        lag = round(self.config.state_lag * self.dataset.fps)
        if rng is None or lag == 0:
            return t
        if self.config.state_lag_on == "all":
            return int(rng.integers(max(0, t - lag), t + 1)) if rng.random() < 0.5 else t
        begun = int(ep.stages[np.searchsorted(ep.stages, t, side="right") - 1])
        return int(rng.integers(begun, t + 1)) if t - begun < lag else t

    def item(
        self, index: int, rng: np.random.Generator | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Frame ``index`` over all episodes: state, images, action chunk, padding mask. ``rng``:
        draw the state's lag (training)."""
        e = int(np.searchsorted(self._starts, index, side="right") - 1)
        t = index - int(self._starts[e])
        ep = self.episodes[e]
        k = self.config.chunk
        chunk = ep.action[t : t + k * self.stride : self.stride]
        pad = np.zeros(k, dtype=bool)
        if len(chunk) < k:
            pad[len(chunk) :] = True
            chunk = np.concatenate([chunk, np.repeat(ep.action[-1:], k - len(chunk), axis=0)])
        return ep.state[self.state_frame(ep, t, rng)], ep.images[t], chunk, pad

    def batch(self, indices: np.ndarray, rng: np.random.Generator | None = None) -> dict[str, torch.Tensor]:
        """The frames ``indices`` as tensors; ``rng``: a training batch (the state's lag drawn)."""
        items = [self.item(int(i), rng) for i in indices]
        return {
            "state": torch.from_numpy(np.stack([it[0] for it in items])),
            "images": to_tensor(np.stack([it[1] for it in items])),
            "actions": torch.from_numpy(np.stack([it[2] for it in items])),
            "is_pad": torch.from_numpy(np.stack([it[3] for it in items])),
        }


def _stage_frames(ds: LeRobotDataset, episode: int, n: int) -> np.ndarray:
    """Frame 0 and the frames at which the episode's task advanced (its ``advanced_at`` times)."""
    raw = ds.episode_meta(episode).get("advanced_at") or "[]"
    try:
        times = [float(t) for t in json.loads(raw)]
    except (TypeError, ValueError) as e:
        raise PolicyError(f"{ds.root} episode {episode}: unreadable advanced_at {raw!r}") from e
    frames = {0, *(min(n - 1, max(0, round(t * ds.fps))) for t in times)}
    return np.array(sorted(frames), dtype=np.int64)
