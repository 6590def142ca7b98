"""Datasets in LeRobot's v3.0 layout, written one durable episode at a time, and read back.

Layout (the same as LeRobot's own, see ``tests/fixtures/lerobot_v3_sample``)::

    meta/info.json                                  features, fps, counts, path templates
    meta/stats.json                                 per-feature min/max/mean/std/count/quantiles
    meta/tasks.parquet                              task strings (the index) -> task_index
    meta/episodes/chunk-000/file-NNN.parquet        one row per episode: length, files, stats
    data/chunk-000/file-NNN.parquet                 frames: features + timestamp, indices
    videos/<image key>/chunk-000/file-NNN.mp4       one AV1 stream per camera

LeRobot itself appends every episode of a session to shared files that it closes at the end, so
a crash loses the whole session. The v3.0 metadata lets each episode live in its own files (file
index = episode index), which is what this writer does: an episode's files are written under
temporary names, flushed, renamed, and only then does ``meta/info.json`` (replaced atomically)
count it. ``info.json`` is the commit point: on opening, files of episodes it does not count are
leftovers of an interrupted save and are removed, so a killed process loses at most the episode
being saved, and recording appends after the last complete one.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import av
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from studio.cpus import LOOP_RT_PRIORITY
from studio.errors import StudioError

CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
IMAGE_KEYS = ("observation.images.left", "observation.images.right")
INDEX_FEATURES = ("timestamp", "frame_index", "episode_index", "index", "task_index")
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
#: What LeRobot writes by default (frequent keyframes so that training can seek anywhere fast).
VIDEO_OPTIONS = {"g": "2", "crf": "30", "preset": "12"}
_PARTIAL = ".partial"
META_PREFIX = "studio/"  # per-episode metadata columns in meta/episodes


class DatasetError(StudioError):
    """A dataset that cannot be opened, written or read, with the reason."""


@dataclass(frozen=True)
class FeatureSpec:
    """One per-frame column: float32 vectors of ``shape`` (names optional) or a camera stream."""

    key: str
    shape: tuple[int, ...]
    names: tuple[str, ...] | None = None
    video: bool = False

    def info(self, fps: int) -> dict[str, Any]:
        if self.video:
            h, w, c = self.shape
            return {
                "dtype": "video",
                "shape": [h, w, c],
                "names": ["height", "width", "channels"],
                "info": {
                    "video.height": h,
                    "video.width": w,
                    "video.codec": "av1",
                    "video.pix_fmt": "yuv420p",
                    "video.is_depth_map": False,
                    "video.fps": fps,
                    "video.channels": c,
                    "has_audio": False,
                },
            }
        return {
            "dtype": "float32",
            "shape": list(self.shape),
            "names": list(self.names) if self.names else None,
        }


def studio_features(
    action_names: Sequence[str], image_hw: tuple[int, int], sim_state_size: int | None
) -> list[FeatureSpec]:
    """The features the studio records: robot state and action in the action layout, both
    stereo images, the operator's raw input (so an episode can be retargeted to another robot),
    and in simulation the full simulator state (so it can be restored and re-rendered)."""
    n = len(action_names)
    names = tuple(action_names)
    h, w = image_hw
    out = [
        FeatureSpec("observation.state", (n,), names),
        FeatureSpec("observation.velocity", (n,), names),
        FeatureSpec("action", (n,), names),
        *(FeatureSpec(k, (h, w, 3), video=True) for k in IMAGE_KEYS),
        # WebXR poses, row-major 4x4, metres: the viewer, then each hand's 25 joints
        FeatureSpec("operator.head", (16,)),
        FeatureSpec("operator.left_hand", (25 * 16,)),
        FeatureSpec("operator.right_hand", (25 * 16,)),
        FeatureSpec("operator.tracked", (2,), ("left", "right")),
    ]
    if sim_state_size is not None:
        out += [FeatureSpec("sim.state", (sim_state_size,)), FeatureSpec("sim.time", (1,))]
    return out


def robot_dataset(base: str | Path, index: int, robot: str) -> Path:
    """Where robot ``index`` (named ``robot``) of a scene of several records, beside the others:
    ``<base>-<index>-<robot>`` (one dataset per robot, each its own action layout)."""
    base = Path(base)
    return base.parent / f"{base.name}-{index}-{Path(robot).name}"


@dataclass(frozen=True)
class EpisodeData:
    """One finished episode, ready to write. columns: key -> (n, *shape) float arrays for every
    non-video feature. images: (n, 2, H, W, 3) uint8 (left, right), an array or a memmap of a
    spool file; or None with ``render`` set: a function giving frame i's pair (2, H, W, 3), so
    that an episode recorded as simulator states is rendered while it is encoded."""

    columns: dict[str, np.ndarray]
    images: np.ndarray | None
    task: str
    render: Callable[[int], np.ndarray] | None = None
    size: tuple[int, int] | None = None  # (H, W) when rendered
    # per-episode values stored in the episode's row of meta/episodes as ``studio/<key>``
    # columns (int, float, bool or str; LeRobot readers carry extra columns along)
    meta: dict[str, Any] | None = None

    @property
    def length(self) -> int:
        if self.images is not None:
            return int(self.images.shape[0])
        return len(next(iter(self.columns.values()))) if self.columns else 0

    @property
    def hw(self) -> tuple[int, int]:
        if self.images is not None:
            return int(self.images.shape[2]), int(self.images.shape[3])
        if self.size is None:
            raise DatasetError("a rendered episode needs its image size")
        return self.size

    def frame(self, i: int) -> np.ndarray:
        if self.images is not None:
            return np.asarray(self.images[i])
        if self.render is None:
            raise DatasetError("an episode needs images or a renderer")
        return self.render(i)


# -- small file helpers ------------------------------------------------------------------------


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _commit(tmp: Path, final: Path) -> None:
    """Make a fully written temporary file visible under its final name, durably."""
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    _fsync_dir(final.parent)


def write_json_atomic(path: Path, obj: Any) -> None:
    """Write ``obj`` as JSON to ``path``: whole or not at all, and on disk when this returns."""
    tmp = path.with_name(path.name + _PARTIAL)
    tmp.write_text(json.dumps(obj, indent=4))
    _commit(tmp, path)


def _partial(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path.with_name(path.name + _PARTIAL)


def _file_number(path: Path) -> int:
    """chunk-C/file-F.ext -> C * CHUNKS_SIZE + F (-1 if the name is not of that form)."""
    try:
        chunk = int(path.parent.name.split("-")[1])
        return chunk * CHUNKS_SIZE + int(path.name.split(".")[0].split("-")[1])
    except (IndexError, ValueError):
        return -1


# -- statistics --------------------------------------------------------------------------------


def _stats(x: np.ndarray) -> dict[str, np.ndarray]:
    """LeRobot's per-feature statistics over axis 0 (images: per channel, over frames and
    pixels, with shape (3, 1, 1), values in 0..1)."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 4:  # (n, h, w, 3) images: channels first, keep dims
        flat = x.transpose(3, 0, 1, 2).reshape(3, -1).T
        s = _stats(flat)
        return {k: (v.reshape(3, 1, 1) if k != "count" else v) for k, v in s.items()}
    out = {
        "min": x.min(axis=0),
        "max": x.max(axis=0),
        "mean": x.mean(axis=0),
        "std": x.std(axis=0),
        "count": np.array([x.shape[0]]),
    }
    for q, v in zip(QUANTILES, np.quantile(x, QUANTILES, axis=0), strict=True):
        out[f"q{round(q * 100):02d}"] = v
    return out


def _image_stats(sampled: np.ndarray, count: int) -> dict[str, np.ndarray]:
    """Statistics of one camera from a subsample of its frames (uint8, any size), pixels scaled
    to 0..1 as LeRobot does; ``count`` is the camera's frame count."""
    s = _stats(np.asarray(sampled, dtype=np.float32) / 255.0)
    s["count"] = np.array([count])
    return s


def aggregate_stats(per_episode: list[dict[str, dict[str, np.ndarray]]]) -> dict[str, dict[str, Any]]:
    """Dataset statistics from per-episode ones: exact min, max, mean, std and count; quantiles
    as the count-weighted mean of the episodes' (LeRobot aggregates them the same way)."""
    out: dict[str, dict[str, Any]] = {}
    for key in per_episode[0]:
        eps = [e[key] for e in per_episode]
        n = np.array([float(e["count"][0]) for e in eps])
        w = (n / n.sum()).reshape(-1, *([1] * np.ndim(eps[0]["mean"])))
        means = np.stack([e["mean"] for e in eps])
        mean = (w * means).sum(0)
        var = (w * (np.stack([e["std"] for e in eps]) ** 2 + (means - mean) ** 2)).sum(0)
        agg = {
            "min": np.min(np.stack([e["min"] for e in eps]), 0),
            "max": np.max(np.stack([e["max"] for e in eps]), 0),
            "mean": mean,
            "std": np.sqrt(var),
            "count": np.array([int(n.sum())]),
        }
        for q in QUANTILES:
            name = f"q{round(q * 100):02d}"
            agg[name] = (w * np.stack([e[name] for e in eps])).sum(0)
        out[key] = {k: v.tolist() for k, v in agg.items()}
    return out


# -- video -------------------------------------------------------------------------------------


def _realtime_threads() -> list[int]:
    """Ids of this process's threads that run real-time above the control loop's priority (a
    loop thread in this process keeps its own; Linux, else none)."""
    out = []
    with contextlib.suppress(OSError):
        for tid in os.listdir("/proc/self/task"):
            with contextlib.suppress(OSError):
                t = int(tid)
                if (
                    os.sched_getscheduler(t) in (os.SCHED_FIFO, os.SCHED_RR)
                    and os.sched_getparam(t).sched_priority > LOOP_RT_PRIORITY
                ):
                    out.append(t)
    return out


def _leave_realtime(policy: int) -> None:
    """Put every thread of this process real-time above the loop back under ``policy`` (a thread
    keeps its nice value). SVT-AV1, when it may (run as root, or with CAP_SYS_NICE), makes its worker threads and
    the thread that first encodes SCHED_FIFO at priority 99: above the control loop, which then
    waits on a video encode. Lowering a policy needs no privilege."""
    for tid in _realtime_threads():
        with contextlib.suppress(OSError):
            os.sched_setscheduler(tid, policy, os.sched_param(0))


#: The user id the save process borrows while the encoder starts its threads (Linux's nobody).
NOBODY_UID = 65534


@contextlib.contextmanager
def _not_root(enabled: bool) -> Iterator[None]:
    """Run the block with the effective user id of nobody, where this process runs as root and
    ``enabled``: SVT-AV1 asks for SCHED_FIFO 99 for the threads it starts only when run as root
    (geteuid), and a thread started that way preempts the control loop until it is put back
    (:func:`_leave_realtime`). Files already open stay writable. The change is the whole
    process's: only for a process with no other work running (the recorder's save process)."""
    if not enabled or not hasattr(os, "seteuid") or os.geteuid() != 0:
        yield
        return
    os.seteuid(NOBODY_UID)
    try:
        yield
    finally:
        os.seteuid(0)


class VideoWriter:
    """One AV1 mp4 stream (libsvtav1, yuv420p, LeRobot's settings), written frame by frame, at
    the priority of the thread that opened it (the encoder's own bid for real-time priority is
    undone).

    ``threads``: the encoder's worker threads (None: as many as it likes, about 25 a stream
    here). The recorder's save process sets 1: it works beside a live studio on one core, where
    fifty threads at nice 19 together outweigh the camera's renderer. ``start_unprivileged``: the
    save process also sets it, so that the encoder never starts a real-time thread at all (as
    root it starts them at SCHED_FIFO 99, and until they are put back, during the first frame's
    encoding, they held the control loop off its CPU for up to 14 ms in the soak)."""

    threads: int | None = None
    start_unprivileged: bool = False

    def __init__(self, path: Path, fps: int, hw: tuple[int, int]) -> None:
        os.environ.setdefault("SVT_LOG", "1")  # the encoder's banner and warnings: errors only
        self._policy = os.sched_getscheduler(0) if hasattr(os, "sched_getscheduler") else None
        options = dict(VIDEO_OPTIONS)
        if self.threads is not None:
            options["svtav1-params"] = f"lp={self.threads}"
        self._c = av.open(str(path), mode="w", format="mp4")
        self._s = self._c.add_stream("libsvtav1", rate=Fraction(fps), options=options)
        self._s.height, self._s.width = hw
        self._s.pix_fmt = "yuv420p"
        self.frames = 0

    def write(self, rgb: np.ndarray) -> None:
        vf = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb), format="rgb24")
        vf.pts = self.frames  # time base 1/fps: frame i at i/fps exactly, as LeRobot seeks
        with _not_root(self.start_unprivileged and self.frames == 0):  # the encoder starts its threads
            packets = self._s.encode(vf)
        self._c.mux(packets)
        if self.frames == 0 and self._policy is not None:  # the encoder starts its threads here
            _leave_realtime(self._policy)
        self.frames += 1

    def close(self) -> None:
        self._c.mux(self._s.encode(None))
        self._c.close()


def decode_video(path: Path, start: float = 0.0, end: float | None = None) -> np.ndarray:
    """RGB frames (n, H, W, 3) uint8 with start <= time < end (seconds), decoded with PyAV."""
    out = []
    with av.open(str(path)) as c:
        s = c.streams.video[0]
        for f in c.decode(s):
            t = float(f.time) if f.time is not None else 0.0
            if t < start - 1e-6:
                continue
            if end is not None and t >= end - 1e-6:
                break
            out.append(f.to_ndarray(format="rgb24"))
    if not out:
        raise DatasetError(f"{path}: no frames between {start:.3f} s and {end} s")
    return np.stack(out)


# -- tables ------------------------------------------------------------------------------------


def _vector_column(x: np.ndarray) -> pa.Array:
    x = np.ascontiguousarray(x, dtype=np.float32).reshape(len(x), -1)
    return pa.FixedSizeListArray.from_arrays(pa.array(x.ravel()), x.shape[1])


def _hf_features(features: list[FeatureSpec]) -> dict[str, Any]:
    """The Hugging Face `datasets` schema LeRobot stores in each data file's metadata."""
    out: dict[str, Any] = {}
    for f in features:
        if f.video:
            continue
        n = int(np.prod(f.shape))
        if f.shape == (1,):
            out[f.key] = {"dtype": "float32", "_type": "Value"}
        else:
            out[f.key] = {"feature": {"dtype": "float32", "_type": "Value"}, "length": n, "_type": "List"}
    out["timestamp"] = {"dtype": "float32", "_type": "Value"}
    for k in INDEX_FEATURES[1:]:
        out[k] = {"dtype": "int64", "_type": "Value"}
    return out


def _tasks_table(tasks: list[str]) -> pa.Table:
    """meta/tasks.parquet as pandas writes it (LeRobot reads it with pandas, the task string as
    the index): a task_index column and the index column with pandas' schema metadata."""
    t = pa.table(
        {
            "task_index": pa.array(range(len(tasks)), pa.int64()),
            "__index_level_0__": pa.array(tasks, pa.large_string()),
        }
    )
    meta = {
        "index_columns": ["__index_level_0__"],
        "column_indexes": [
            {
                "name": None,
                "field_name": None,
                "pandas_type": "unicode",
                "numpy_type": "str",
                "metadata": {"encoding": "UTF-8"},
            }
        ],
        "columns": [
            {
                "name": "task_index",
                "field_name": "task_index",
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {
                "name": None,
                "field_name": "__index_level_0__",
                "pandas_type": "object",
                "numpy_type": "str",
                "metadata": None,
            },
        ],
        "attributes": {},
        "creator": {"library": "pyarrow", "version": pa.__version__},
    }
    return t.replace_schema_metadata({b"pandas": json.dumps(meta).encode()})


def _stats_columns(stats: dict[str, dict[str, np.ndarray]]) -> dict[str, pa.Array]:
    cols: dict[str, pa.Array] = {}
    for key, s in stats.items():
        for name, v in s.items():
            if name == "count":
                cols[f"stats/{key}/{name}"] = pa.array([[int(c) for c in v]], pa.list_(pa.int64()))
            else:
                cols[f"stats/{key}/{name}"] = pa.array([np.asarray(v, dtype=np.float64).tolist()])
    return cols


# -- the dataset -------------------------------------------------------------------------------


class LeRobotDataset:
    """A dataset directory in LeRobot's v3.0 layout: create, append episodes, read.

    Args:
        root: the dataset directory.
        features: what each frame holds (required to create a dataset; checked when appending to
            an existing one).
        fps: frames per second (required to create).
        robot_type: stored in info.json.
        extra_info: more keys for info.json (the studio stores robot, scene and camera there).
    """

    def __init__(
        self,
        root: str | Path,
        features: list[FeatureSpec] | None = None,
        fps: int | None = None,
        robot_type: str | None = None,
        extra_info: dict[str, Any] | None = None,
    ) -> None:
        self.root = Path(root)
        info_path = self.root / "meta" / "info.json"
        if info_path.exists():
            try:
                self.info = json.loads(info_path.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise DatasetError(f"{info_path}: unreadable ({e})") from e
            if self.info.get("codebase_version") != CODEBASE_VERSION:
                raise DatasetError(
                    f"{self.root}: codebase_version {self.info.get('codebase_version')!r}; "
                    f"supported: {CODEBASE_VERSION}"
                )
            if features is not None:
                want = {f.key: f.info(self.fps) for f in features}
                have = {k: v for k, v in self.info["features"].items() if k not in INDEX_FEATURES}
                if want != have:
                    diff = sorted(set(want) ^ set(have)) or sorted(k for k in want if want[k] != have.get(k))
                    raise DatasetError(
                        f"{self.root} holds other features than this recording (differing: "
                        f"{', '.join(diff)}); record into a new dataset"
                    )
        else:
            if features is None or fps is None:
                raise DatasetError(f"{self.root}: not a dataset (no meta/info.json)")
            self.info = self._new_info(features, fps, robot_type, extra_info or {})

    # -- metadata --
    @property
    def recorded_robot(self) -> str | None:
        """The robot the dataset was recorded for (the studio's record of it, else
        ``robot_type``), or None where it does not say."""
        studio = self.info.get("studio")
        name = studio.get("robot") if isinstance(studio, dict) else None
        name = name or self.info.get("robot_type")
        return None if name is None else str(name)

    @property
    def action_names(self) -> tuple[str, ...] | None:
        """The action layout (``features["action"]["names"]``), or None where it has none."""
        names = self.info["features"].get("action", {}).get("names")
        return tuple(str(n) for n in names) if names else None

    def check_layout(self, robot: str | None, action_names: Sequence[str]) -> None:
        """Refuse to use the dataset for a robot or action layout other than its own.

        Args:
            robot: the robot's name (None: compare the layouts only).
            action_names: the robot's action layout.

        Raises:
            DatasetError: naming both robots and layouts, and the first action that differs.
        """
        have, want = self.action_names, tuple(action_names)
        other_robot = robot is not None and self.recorded_robot not in (None, robot)
        if not other_robot and (have is None or have == want):
            return
        there = f"robot {self.recorded_robot or '(not stored)'!r}"
        if have is not None:
            there += f" ({len(have)} actions)"
        here = f"{robot or 'this robot'!r} ({len(want)} actions)"
        why = ""
        if have is not None and have != want:
            k = next(
                (i for i, (a, b) in enumerate(zip(have, want, strict=False)) if a != b),
                min(len(have), len(want)),
            )
            a = have[k] if k < len(have) else "(none)"
            b = want[k] if k < len(want) else "(none)"
            why = f"; action {k} is {a!r} there, {b!r} here"
        raise DatasetError(
            f"{self.root} was recorded with another robot or action layout: {there}, not {here}{why}"
        )

    @staticmethod
    def _new_info(
        features: list[FeatureSpec], fps: int, robot_type: str | None, extra: dict[str, Any]
    ) -> dict[str, Any]:
        feats = {f.key: f.info(fps) for f in features}
        feats["timestamp"] = {"dtype": "float32", "shape": [1], "names": None}
        for k in INDEX_FEATURES[1:]:
            feats[k] = {"dtype": "int64", "shape": [1], "names": None}
        return {
            "codebase_version": CODEBASE_VERSION,
            "robot_type": robot_type,
            "total_episodes": 0,
            "total_frames": 0,
            "total_tasks": 0,
            "chunks_size": CHUNKS_SIZE,
            "data_files_size_in_mb": 100,
            "video_files_size_in_mb": 200,
            "fps": fps,
            "splits": {},
            "data_path": DATA_PATH,
            "video_path": VIDEO_PATH,
            "features": feats,
            **extra,
        }

    @property
    def fps(self) -> int:
        return int(self.info["fps"])

    @property
    def num_episodes(self) -> int:
        return int(self.info["total_episodes"])

    @property
    def num_frames(self) -> int:
        return int(self.info["total_frames"])

    @property
    def features(self) -> dict[str, Any]:
        return dict(self.info["features"])

    @property
    def video_keys(self) -> list[str]:
        return [k for k, v in self.info["features"].items() if v["dtype"] == "video"]

    def tasks(self) -> list[str]:
        p = self.root / "meta" / "tasks.parquet"
        if not p.exists():
            return []
        t = pq.read_table(p)
        col = "__index_level_0__" if "__index_level_0__" in t.column_names else "task"
        pairs = sorted(zip(t.column("task_index").to_pylist(), t.column(col).to_pylist(), strict=True))
        return [task for _, task in pairs]

    def episodes(self) -> list[dict[str, Any]]:
        """Rows of meta/episodes (every committed episode), in episode order."""
        rows: dict[int, dict[str, Any]] = {}
        for p in sorted((self.root / "meta" / "episodes").glob("chunk-*/file-*.parquet")):
            if _file_number(p) >= self.num_episodes:
                continue  # never more files than episodes: a leftover of an interrupted save
            for r in pq.read_table(p).to_pylist():
                if r["episode_index"] < self.num_episodes:
                    rows.setdefault(r["episode_index"], r)
        return [rows[k] for k in sorted(rows)]

    def episode(self, index: int) -> dict[str, Any]:
        for r in self.episodes():
            if r["episode_index"] == index:
                return r
        raise DatasetError(f"{self.root}: no episode {index}; episodes: 0..{self.num_episodes - 1}")

    def episode_meta(self, index: int) -> dict[str, Any]:
        """The studio's per-episode metadata (see :class:`EpisodeData`), empty if none."""
        return _studio_meta(self.episode(index))

    def episode_metas(self) -> list[dict[str, Any]]:
        """:meth:`episode_meta` of every episode, in episode order, read once."""
        return [_studio_meta(row) for row in self.episodes()]

    def stats(self) -> dict[str, Any]:
        p = self.root / "meta" / "stats.json"
        return json.loads(p.read_text()) if p.exists() else {}

    # -- reading --
    def frames(self, index: int) -> dict[str, np.ndarray]:
        """Every non-video column of one episode: key -> (n, *shape) arrays, (n,) for scalars."""
        ep = self.episode(index)
        path = self.root / DATA_PATH.format(
            chunk_index=ep["data/chunk_index"], file_index=ep["data/file_index"]
        )
        t = pq.read_table(path)
        out: dict[str, np.ndarray] = {}
        lo, hi = ep["dataset_from_index"], ep["dataset_to_index"]
        idx = np.asarray(t.column("index").to_numpy())
        sel = np.nonzero((idx >= lo) & (idx < hi))[0]
        t = t.take(pa.array(sel))
        for name in t.column_names:
            col = t.column(name).combine_chunks()
            if pa.types.is_fixed_size_list(col.type):
                width = col.type.list_size
                arr = np.asarray(col.flatten().to_numpy(zero_copy_only=False)).reshape(-1, width)
                shape = self.info["features"].get(name, {}).get("shape", [width])
                out[name] = arr.reshape(-1, *shape)
            else:
                out[name] = np.asarray(col.to_numpy(zero_copy_only=False))
        return out

    def video(self, index: int, key: str) -> np.ndarray:
        """One camera of one episode as RGB frames (n, H, W, 3) uint8."""
        if key not in self.video_keys:
            raise DatasetError(f"unknown video {key!r}; videos: {', '.join(self.video_keys)}")
        ep = self.episode(index)
        path = self.root / VIDEO_PATH.format(
            video_key=key,
            chunk_index=ep[f"videos/{key}/chunk_index"],
            file_index=ep[f"videos/{key}/file_index"],
        )
        return decode_video(path, ep[f"videos/{key}/from_timestamp"], ep[f"videos/{key}/to_timestamp"])

    # -- writing --
    def repair(self) -> list[Path]:
        """Remove what an interrupted save left behind (partial files, files of uncounted
        episodes); returns what was removed. Every counted episode stays as it is."""
        removed: list[Path] = []
        n = self.num_episodes
        if not self.root.exists():
            return removed
        for p in self.root.rglob("*"):
            if not p.is_file():
                continue
            rel = p.relative_to(self.root).as_posix()
            stray = p.name.endswith(_PARTIAL)
            if p.name.startswith("file-") and (rel.startswith(("data/", "videos/", "meta/episodes/"))):
                stray = stray or _file_number(p) >= n
            if stray:
                p.unlink()
                removed.append(p)
        return removed

    def append(self, episode: EpisodeData) -> int:
        """Write one episode durably and count it; returns its index. On any error nothing
        counted before is touched and the episode's partial files are removed."""
        n = episode.length
        if n == 0:
            raise DatasetError("an episode needs at least one frame")
        for k, v in episode.columns.items():
            if len(v) != n:
                raise DatasetError(f"column {k!r} has {len(v)} rows; the episode has {n} frames")
        want = [
            k for k, f in self.info["features"].items() if k not in INDEX_FEATURES and f["dtype"] != "video"
        ]
        missing = sorted(set(want) - set(episode.columns))
        if missing:
            raise DatasetError(f"episode lacks columns: {', '.join(missing)}")
        self.repair()
        ep = self.num_episodes
        chunk, file = divmod(ep, CHUNKS_SIZE)
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            return self._append(episode, ep, chunk, file)
        except OSError as e:
            self.repair()
            raise DatasetError(f"could not save episode {ep} in {self.root}: {e.strerror or e}") from e

    def _append(self, episode: EpisodeData, ep: int, chunk: int, file: int) -> int:
        n, fps = episode.length, self.fps
        tasks = self.tasks()
        if episode.task not in tasks:
            tasks.append(episode.task)
        task_index = tasks.index(episode.task)
        start = self.num_frames
        timestamps = np.arange(n, dtype=np.float64) / fps
        # 1. videos: one pass over the frames feeds both streams (a frame may be rendered on
        # demand, see EpisodeData)
        stats: dict[str, dict[str, np.ndarray]] = {}
        video_cols: dict[str, Any] = {}
        h, w = episode.hw
        keys = [k for k in IMAGE_KEYS if k in self.info["features"]]
        paths = [self.root / VIDEO_PATH.format(video_key=k, chunk_index=chunk, file_index=file) for k in keys]
        writers = [VideoWriter(_partial(p), fps, (h, w)) for p in paths]
        picks = set(np.linspace(0, n - 1, min(n, 100)).round().astype(int).tolist())
        sampled: list[list[np.ndarray]] = [[] for _ in keys]
        try:
            for i in range(n):
                pair = episode.frame(i)
                for cam, wr in enumerate(writers):
                    wr.write(pair[cam])
                    if i in picks:
                        sampled[cam].append(pair[cam][::4, ::4].copy())
        finally:
            for wr in writers:
                wr.close()
        for cam, (key, path, wr) in enumerate(zip(keys, paths, writers, strict=True)):
            if wr.frames != n:
                raise DatasetError(f"{key}: encoded {wr.frames} frames of {n}")
            _commit(_partial(path), path)
            stats[key] = _image_stats(np.stack(sampled[cam]), n)
            video_cols |= {
                f"videos/{key}/chunk_index": chunk,
                f"videos/{key}/file_index": file,
                f"videos/{key}/from_timestamp": 0.0,
                f"videos/{key}/to_timestamp": n / fps,
            }
        # 2. frames
        cols: dict[str, pa.Array] = {}
        for key, f in self.info["features"].items():
            if key in INDEX_FEATURES or f["dtype"] == "video":
                continue
            x = np.asarray(episode.columns[key], dtype=np.float32).reshape(n, -1)
            # shape (1,) is a plain float column in LeRobot's schema, anything else a fixed list
            cols[key] = pa.array(x[:, 0]) if list(f["shape"]) == [1] else _vector_column(x)
            stats[key] = _stats(x)
        index_cols: dict[str, np.ndarray] = {
            "timestamp": timestamps.astype(np.float32),
            "frame_index": np.arange(n, dtype=np.int64),
            "episode_index": np.full(n, ep, dtype=np.int64),
            "index": np.arange(start, start + n, dtype=np.int64),
            "task_index": np.full(n, task_index, dtype=np.int64),
        }
        for key, v in index_cols.items():
            cols[key] = pa.array(v)
            stats[key] = _stats(v.reshape(n, 1).astype(np.float64))
        table = pa.table(cols).replace_schema_metadata(
            {b"huggingface": json.dumps({"info": {"features": _hf_features(self._feature_specs())}}).encode()}
        )
        final = self.root / DATA_PATH.format(chunk_index=chunk, file_index=file)
        tmp = _partial(final)
        pq.write_table(table, tmp)
        _commit(tmp, final)
        # 3. the episode's row
        row: dict[str, Any] = {
            "episode_index": pa.array([ep], pa.int64()),
            "tasks": pa.array([[episode.task]], pa.list_(pa.string())),
            "length": pa.array([n], pa.int64()),
            "data/chunk_index": pa.array([chunk], pa.int64()),
            "data/file_index": pa.array([file], pa.int64()),
            "dataset_from_index": pa.array([start], pa.int64()),
            "dataset_to_index": pa.array([start + n], pa.int64()),
        }
        row |= {k: pa.array([v]) for k, v in video_cols.items()}
        row |= _stats_columns(stats)
        for k, v in (episode.meta or {}).items():
            if not isinstance(v, (bool, int, float, str)):
                raise DatasetError(f"episode metadata {k!r} is a {type(v).__name__}; int, float, bool or str")
            row[f"{META_PREFIX}{k}"] = pa.array([v])
        row |= {"meta/episodes/chunk_index": pa.array([chunk]), "meta/episodes/file_index": pa.array([file])}
        final = self.root / EPISODES_PATH.format(chunk_index=chunk, file_index=file)
        tmp = _partial(final)
        pq.write_table(pa.table(row), tmp)
        _commit(tmp, final)
        # 4. tasks, stats, and last info.json: the commit point
        if len(tasks) != len(self.tasks()):
            final = self.root / "meta" / "tasks.parquet"
            tmp = _partial(final)
            pq.write_table(_tasks_table(tasks), tmp)
            _commit(tmp, final)
        all_stats = [self._episode_stats(r) for r in self.episodes()] + [stats]
        write_json_atomic(self.root / "meta" / "stats.json", aggregate_stats(all_stats))
        info = dict(self.info)
        info |= {
            "total_episodes": ep + 1,
            "total_frames": start + n,
            "total_tasks": len(tasks),
            "splits": {"train": f"0:{ep + 1}"},
        }
        write_json_atomic(self.root / "meta" / "info.json", info)
        self.info = info
        return ep

    def _feature_specs(self) -> list[FeatureSpec]:
        return [
            FeatureSpec(k, tuple(v["shape"]), video=v["dtype"] == "video")
            for k, v in self.info["features"].items()
            if k not in INDEX_FEATURES
        ]

    @staticmethod
    def _episode_stats(row: dict[str, Any]) -> dict[str, dict[str, np.ndarray]]:
        out: dict[str, dict[str, np.ndarray]] = {}
        for k, v in row.items():
            if k.startswith("stats/"):
                key, name = k[len("stats/") :].rsplit("/", 1)
                out.setdefault(key, {})[name] = np.asarray(v, dtype=np.float64)
        return out


def _studio_meta(row: dict[str, Any]) -> dict[str, Any]:
    """The studio's metadata columns of a meta/episodes row, without their prefix."""
    return {k[len(META_PREFIX) :]: v for k, v in row.items() if k.startswith(META_PREFIX)}
