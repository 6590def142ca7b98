"""Recording demonstrations: frames in while the operator works, durable episodes out.

Each recorded frame is one control tick's :class:`~studio.teleop.TickSample`: the robot state,
the action sent from it, the operator's raw input and the full simulator state, taken every
``frame_every`` ticks on the loop's own thread, so none is ever missed and frames are exactly
evenly spaced in simulated time. In simulation the stereo pair of each frame is rendered from
that frame's state when the episode is saved: the same pixels the head camera shows for that
state, with no alignment to do and no render competing with the live feed while recording.
Images that come from elsewhere (a real camera) are taken with their state instead
(``on_frame``). Every frame goes to disk as it comes (its columns as a row of a spool file, its
images, if any, to another), so a take of any length holds no more memory than a short one; a
studio killed mid-episode loses that episode and nothing else (the next start removes its spool),
and episodes that were finished but still queued for saving when it died are saved at the next
start (each finished episode's spool has a manifest beside it).

When an episode ends, a separate process (low priority, off the control loop's core, out of
its interpreter) renders if needed, encodes the videos and writes the episode into a LeRobot
v3.0 dataset (:mod:`studio.dataset`).

States: ``idle`` -> ``recording`` -> (stop) saving in the background -> ``idle``. ``discard``
drops the current episode. A dataset that cannot take an episode (a file where a folder should
be, no permission, a full disk) is refused when recording starts; an error later (the disk
filling up) stops the recording and is reported in ``status``; neither touches an episode saved
before.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import logging
import multiprocessing
import os
import queue
import shutil
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from studio.dataset import DatasetError, EpisodeData, FeatureSpec, LeRobotDataset, write_json_atomic
from studio.gestures import EndingGesture
from studio.operator import OperatorInput
from studio.sim import qpos_of_state
from studio.teleop import TickSample

log = logging.getLogger(__name__)

SPOOL_DIR = ".spool"
#: Free space a dataset's disk must have for a recording to start (an episode's videos and
#: parquet files are written when it is saved).
MIN_FREE_BYTES = 64 * 2**20
_SPOOL_BUFFER = 256 * 1024  # bytes buffered before a spool write reaches the file


def sample_columns(sample: TickSample) -> dict[str, np.ndarray]:
    """The non-video columns of one frame (see :func:`studio.dataset.studio_features`)."""
    inp: OperatorInput | None = sample.input
    head = np.zeros(16)
    hands = [np.zeros(400), np.zeros(400)]
    tracked = np.zeros(2)
    if inp is not None:
        head = np.asarray(inp.head, dtype=float).reshape(16)
        for k, h in enumerate(inp.hands):
            if h is not None and np.shape(h.joints) == (25, 4, 4) and h.tracked:
                hands[k] = np.asarray(h.joints, dtype=float).reshape(400)
                tracked[k] = 1.0
    cols = {
        "observation.state": sample.q,
        "observation.velocity": sample.qd,
        "action": sample.action,
        "operator.head": head,
        "operator.left_hand": hands[0],
        "operator.right_hand": hands[1],
        "operator.tracked": tracked,
    }
    if sample.sim_state is not None:
        cols["sim.state"] = sample.sim_state
        cols["sim.time"] = np.array([sample.time])
    return cols


@dataclass(frozen=True)
class SpooledEpisode:
    """An episode on disk, ready to be saved: ``n`` rows of float32 columns in ``columns`` laid
    out as ``layout`` ((key, shape) in order), and the stereo pairs in ``images`` (None: rendered
    from the states when saved)."""

    columns: str
    layout: tuple[tuple[str, tuple[int, ...]], ...]
    images: str | None
    n: int
    manifest: str | None = None  # this description on disk (see write_manifest)

    def write_manifest(self, path: Path, task: str, meta: dict[str, Any] | None) -> SpooledEpisode:
        """Write this description, the task and the metadata beside the spool (flushed to disk)
        so that an episode whose save never finished (the studio killed with saves queued) is
        saved at the next start instead of lost; returns the episode with its manifest."""
        out = replace(self, manifest=str(path))
        body = {
            "columns": out.columns,
            "layout": [[k, list(shape)] for k, shape in out.layout],
            "images": out.images,
            "n": out.n,
            "task": task,
            "meta": meta,
        }
        write_json_atomic(path, body)
        return out

    @classmethod
    def read_manifest(cls, path: Path) -> tuple[SpooledEpisode, str, dict[str, Any] | None]:
        """An episode a stopped studio had not saved yet, its task and its metadata (ValueError,
        OSError or KeyError when the manifest or the files it names are not whole)."""
        body = json.loads(path.read_text())
        ep = cls(
            str(body["columns"]),
            tuple((str(k), tuple(int(x) for x in shape)) for k, shape in body["layout"]),
            None if body["images"] is None else str(body["images"]),
            int(body["n"]),
            str(path),
        )
        for f in (ep.columns, ep.images):
            if f is not None and not Path(f).is_file():
                raise FileNotFoundError(f)
        return ep, str(body["task"]), body.get("meta")

    def read_columns(self) -> dict[str, np.ndarray]:
        width = sum(int(np.prod(shape)) for _, shape in self.layout)
        rows = np.memmap(self.columns, dtype=np.float32, mode="r", shape=(self.n, width))
        out, at = {}, 0
        for key, shape in self.layout:
            size = int(np.prod(shape))
            out[key] = np.array(rows[:, at : at + size]).reshape(self.n, *shape)
            at += size
        del rows
        return out

    def remove(self) -> None:
        for p in (self.columns, self.images, self.manifest):
            if p is not None:
                with contextlib.suppress(OSError):
                    os.unlink(p)


class EpisodeBuffer:
    """One episode being recorded, written to disk as it comes: each frame's columns appended as
    one float32 row to ``<spool>.cols``, its images (if any) to ``<spool>.raw``. Memory does not
    grow with the take: a frame count and the first frame's layout are all that is kept."""

    def __init__(self, spool: Path, hw: tuple[int, int]) -> None:
        spool.parent.mkdir(parents=True, exist_ok=True)
        self.path = spool
        self.columns_path = spool.with_suffix(".cols")
        self.hw = hw
        self._file: Any = None
        # opened now: a spool that cannot be written fails the start, not the first frame
        self._columns: Any = open(self.columns_path, "wb", buffering=_SPOOL_BUFFER)  # noqa: SIM115
        self.layout: tuple[tuple[str, tuple[int, ...]], ...] | None = None
        self._n = 0

    def __len__(self) -> int:
        return self._n

    def add(self, sample: TickSample, images: np.ndarray | None) -> None:
        cols = sample_columns(sample)
        layout = tuple((k, np.shape(v)) for k, v in cols.items())
        if self.layout is None:
            self.layout = layout
        elif layout != self.layout:
            raise DatasetError(f"a frame's columns {layout} differ from the episode's {self.layout}")
        if images is not None:
            if images.shape != (2, *self.hw, 3):
                raise DatasetError(f"stereo images {images.shape}; this recording takes (2, {self.hw}, 3)")
            if self._file is None:
                self._file = open(self.path, "wb")  # noqa: SIM115 - closed in finish()/discard()
            self._file.write(np.ascontiguousarray(images, dtype=np.uint8).tobytes())
        self._columns.write(np.concatenate([np.asarray(v, dtype=np.float32).ravel() for v in cols.values()]))
        self._n += 1

    def finish(self, keep: int | None = None) -> SpooledEpisode:
        """Close the spool files (flushed, on disk); the first ``keep`` frames (all by default)
        make the episode."""
        images = None
        for f in (self._file, self._columns):
            if f is not None:
                f.flush()
                os.fsync(f.fileno())
                f.close()
        if self._file is not None:
            images = str(self.path)
        n = len(self) if keep is None else max(0, min(keep, len(self)))
        return SpooledEpisode(str(self.columns_path), self.layout or (), images, n)

    def discard(self) -> None:
        for f in (self._file, self._columns):
            if f is not None:
                with contextlib.suppress(OSError):
                    f.close()
        for p in (self.path, self.columns_path):
            with contextlib.suppress(OSError):
                p.unlink()


def probe_writable(root: Path) -> None:
    """Raise OSError unless an episode could be written into dataset ``root`` now: every folder
    the dataset has (and the spool's) takes a file, none of its folders is a file, and the disk
    has :data:`MIN_FREE_BYTES` free."""
    root.mkdir(parents=True, exist_ok=True)
    (root / SPOOL_DIR).mkdir(exist_ok=True)
    for name in ("meta", "data", "videos"):
        if (root / name).exists() and not (root / name).is_dir():
            raise NotADirectoryError(
                errno.ENOTDIR, "a file where the dataset's folder should be", str(root / name)
            )
    folders = [root, *(p for p in root.rglob("*") if p.is_dir())]
    for d in folders:
        probe = d / f".probe-{uuid.uuid4().hex[:8]}"
        try:
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            try:
                if os.write(fd, bytes(4096)) < 4096:  # a disk (or a quota) that took only part
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(d))
            finally:
                os.close(fd)
        finally:
            with contextlib.suppress(OSError):
                probe.unlink()
    free = shutil.disk_usage(root).free
    if free < MIN_FREE_BYTES:
        raise OSError(
            errno.ENOSPC, f"{free // 2**20} MiB free, a recording needs {MIN_FREE_BYTES // 2**20}", str(root)
        )


def _worker_init(idle: bool = True) -> None:
    """The save process: SCHED_IDLE (nice 19 where that is not there) on any core, with one
    encoder and one GL worker thread, ended with the studio however the studio ends. Not idle
    (``idle`` False, a batch collection that waits on its saves): the normal priority, since an
    idle-class process on a machine kept busy by anything else never runs.

    It runs on the time the control loop, the web threads and the feed's renderer leave. At
    nice 19 it still took its share beside them: a web thread it preempted while that thread
    held the interpreter lock kept the control loop waiting on the lock 20-40 ms (the soak in
    RESULTS); a hundred encoder and GL threads at nice 19 together outweighed the renderer."""
    from studio.camera import die_with_parent
    from studio.dataset import VideoWriter

    die_with_parent()
    if idle:
        try:
            os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))  # threads started later inherit it
        except (AttributeError, OSError):
            with contextlib.suppress(OSError):
                os.nice(19)
    VideoWriter.threads = 1
    VideoWriter.start_unprivileged = True
    os.environ.setdefault("LP_NUM_THREADS", "1")  # Mesa's llvmpipe, read when the renderer starts


def save_episode(
    root: str,
    features: list[FeatureSpec],
    fps: int,
    robot_type: str | None,
    extra_info: dict[str, Any],
    spooled: SpooledEpisode,
    hw: tuple[int, int],
    task: str,
    model_file: str | None = None,
    meta: dict[str, Any] | None = None,
    camera_prefix: str = "",
) -> tuple[int, float]:
    """Encode and write one episode (runs in the save process); returns its index and the
    seconds it took. Images come from the spool, or are rendered from each frame's simulator
    state with the model in ``model_file`` (MuJoCo's binary format), through the eyes of the robot
    whose names begin with ``camera_prefix`` (a scene of several robots). ``meta``: the episode's metadata (:class:`EpisodeData`). The spool is
    removed once the episode is committed."""
    t0 = time.perf_counter()
    ds = LeRobotDataset(root, features, fps, robot_type, extra_info)
    columns = spooled.read_columns()
    if spooled.images is not None:
        images = np.memmap(spooled.images, dtype=np.uint8, mode="r", shape=(spooled.n, 2, *hw, 3))
        index = ds.append(EpisodeData(columns, images, task, meta=meta))
        del images
    else:
        if model_file is None or "sim.state" not in columns:
            raise DatasetError("an episode without images needs the simulator states and model")
        model = mujoco.MjModel.from_binary_path(model_file)
        from studio.camera import StereoRenderer

        renderer = StereoRenderer(model, hw[1], hw[0], prefix=camera_prefix)
        states = columns["sim.state"]
        try:
            index = ds.append(
                EpisodeData(
                    columns,
                    None,
                    task,
                    render=lambda i: renderer.render(qpos_of_state(model, states[i])),
                    size=hw,
                    meta=meta,
                )
            )
        finally:
            renderer.close()
    spooled.remove()
    return index, time.perf_counter() - t0


@dataclass
class RecorderStatus:
    """What the record panel and the headset overlay show."""

    state: str = "idle"  # idle | recording
    task: str = ""
    dataset: str = ""
    episodes: int = 0  # complete episodes on disk
    frames: int = 0  # frames in the episode being recorded
    saving: int = 0  # episodes being encoded and written
    dropped: int = 0  # frames the camera missed in this episode
    error: str | None = None
    last_saved: int | None = None
    last_save_s: float | None = None
    gesture: float = 0.0  # 0..1 of the ending gesture's hold
    messages: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        d.pop("messages")
        return d


class Recorder:
    """Records episodes from camera frames tagged with tick samples into a dataset.

    Args:
        root: dataset directory (created on the first save; appended to if it exists).
        features: per-frame features; fps: frames per second of the recording.
        hw: image size (height, width) per eye. frame_every: control ticks between frames (a
            gap larger than that counts as a dropped frame).
        robot_type, extra_info: stored in info.json.
        task: the task string of new episodes.
        end_gesture: end and save an episode when the operator holds the ending gesture.
        model: the simulator model: frames given as samples only (``on_sample``) get their
            images rendered from their states when saved, by the eye cameras of the robot whose
            names begin with ``camera_prefix`` (:func:`studio.sim.robot_prefix`; a scene of
            several robots composes them into one model).
        save_idle: the save process takes only the CPU time nothing else wants (the live
            studio, whose control loop and feed come first); False for a batch collection,
            which waits on its saves and would stall behind any other work on the machine.
    """

    def __init__(
        self,
        root: str | Path,
        features: list[FeatureSpec],
        fps: int,
        hw: tuple[int, int],
        *,
        frame_every: int = 1,
        robot_type: str | None = None,
        extra_info: dict[str, Any] | None = None,
        task: str = "teleoperation",
        end_gesture: bool = True,
        model: mujoco.MjModel | None = None,
        camera_prefix: str = "",
        save_idle: bool = True,
    ) -> None:
        self.features, self.fps, self.hw = features, fps, hw
        self.save_idle = save_idle
        self.model, self.camera_prefix = model, camera_prefix
        self.frame_every = frame_every
        self.robot_type, self.extra_info = robot_type, dict(extra_info or {})
        self.gesture = EndingGesture() if end_gesture else None
        self.status = RecorderStatus(task=task)
        self._lock = threading.RLock()
        self._queue: queue.Queue[tuple[TickSample, np.ndarray | None, float] | None] = queue.Queue()
        self._buffer: EpisodeBuffer | None = None
        self._last_tick = -1
        self._gesture_frame: int | None = None
        self._end_at: int | None = None
        self._meta: dict[str, Any] = {}
        self._draining = False
        self._pool: ProcessPoolExecutor | None = None
        self._futures: list[Future[tuple[int, float]]] = []
        self._saving: set[str] = set()  # spools of episodes being saved (never cleaned up)
        self._model_at: Path | None = None  # where this recorder wrote its model (_model_file)
        self.set_dataset(root)
        self._thread = threading.Thread(target=self._run, name="recorder", daemon=True)
        self._thread.start()

    # -- control (any thread) --
    def set_dataset(self, root: str | Path) -> None:
        """Point at another dataset directory (not while recording); it is checked at once."""
        with self._lock:
            if self.status.state == "recording":
                raise DatasetError("stop recording before changing the dataset")
            root = Path(root).expanduser()
            episodes = 0
            try:
                if (root / "meta" / "info.json").exists():
                    # never append to another robot's or layout's dataset; say whose it is
                    actions = next((f.names for f in self.features if f.key == "action"), None) or ()
                    LeRobotDataset(root).check_layout(self.robot_type, actions)
                    ds = LeRobotDataset(root, self.features, self.fps)
                    ds.repair()
                    episodes = ds.num_episodes
                recovered = self._unsaved(root)
            except OSError as e:
                raise DatasetError(f"cannot use {root} as a dataset: {_why(e)}") from e
            # only now, all checked: the status says what the recorder records into
            self.root = root
            self.status.dataset, self.status.episodes = str(root), episodes
            for spooled, task, meta in recovered:
                self._submit(spooled, task, meta)
            if recovered:
                self._say(f"saving {len(recovered)} episode(s) a stopped studio had not saved")

    def _unsaved(self, root: Path) -> list[tuple[SpooledEpisode, str, dict[str, Any] | None]]:
        """The spool of a recorder that stopped (killed, or closed with saves queued): episodes
        that were finished (a whole manifest) are returned to be saved; the rest (an episode
        being recorded when it died, a torn manifest) is removed."""
        out, keep = [], set(self._saving)
        for m in sorted((root / SPOOL_DIR).glob("episode-*.json")):
            stem = str(m.with_suffix(""))
            if stem in keep:
                continue
            try:
                out.append(SpooledEpisode.read_manifest(m))
                keep.add(stem)
            except (OSError, ValueError, KeyError, TypeError):
                log.warning("an unsaved episode's spool %s is not whole: removed", m)
        for p in (root / SPOOL_DIR).glob("episode-*"):
            if str(p.with_suffix("")) not in keep:
                with contextlib.suppress(OSError):
                    p.unlink()
        return out

    def set_task(self, task: str) -> None:
        task = task.strip()
        if not task:
            raise DatasetError("the task needs a name")
        with self._lock:
            self.status.task = task

    def start(self, meta: dict[str, Any] | None = None) -> None:
        """Begin an episode. ``meta``: values stored with it (see :meth:`annotate`). Raises
        DatasetError (and sets ``status.error``) if the dataset directory cannot be written."""
        with self._lock:
            if self.status.state == "recording":
                return
            try:
                probe_writable(self.root)
                spool = self.root / SPOOL_DIR / f"episode-{uuid.uuid4().hex[:12]}.raw"
                self._buffer = EpisodeBuffer(spool, self.hw)
                self._model_file()
            except OSError as e:
                self._fail(f"cannot record into {self.root}: {_why(e)}")
                raise DatasetError(self.status.error or "") from e
            self.status.state, self.status.frames, self.status.dropped = "recording", 0, 0
            self.status.error = None
            self._last_tick = -1
            self._gesture_frame = None
            self._end_at = None
            self._meta = dict(meta or {})
            if self.gesture is not None:
                self.gesture.reset()

    def _model_file(self) -> str | None:
        """The model as a file in the spool (written once per dataset; MuJoCo lets other threads
        run meanwhile), for the save process to render from. Sending the model itself pickled it
        at every save: 70 ms with the interpreter lock held, a gap in the control loop's ticks."""
        if self.model is None:
            return None
        path = self.root / SPOOL_DIR / "model.mjb"
        if self._model_at != path or not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            part = path.with_name(f"model-{uuid.uuid4().hex[:8]}.part")
            mujoco.mj_saveModel(self.model, str(part), None)
            os.replace(part, path)
            self._model_at = path
        return str(path)

    def annotate(self, **meta: Any) -> None:
        """Add values to the episode being recorded, stored in its row of meta/episodes as
        ``studio/<key>`` columns (int, float, bool or str)."""
        with self._lock:
            self._meta.update(meta)

    def stop(self, keep: int | None = None) -> Future[tuple[int, float]] | None:
        """End the episode and save it in the background; returns the save's future (None if
        nothing was recorded). ``keep``: save only the first frames (the ending gesture trims)."""
        with self._lock:
            if self._buffer is None or self.status.state != "recording":
                return None
            self._drain_into(self._buffer)  # frames still queued belong to this episode
            buf, self._buffer = self._buffer, None
            self.status.state = "idle"
            if keep is None:
                keep = self._end_at
            spooled = buf.finish(keep)
            n = self.status.frames = spooled.n
            if n == 0:
                buf.discard()
                self._say("nothing recorded: episode dropped")
                return None
            meta = dict(self._meta) or None
            spooled = spooled.write_manifest(buf.path.with_suffix(".json"), self.status.task, meta)
            return self._submit(spooled, self.status.task, meta)

    def _submit(
        self, spooled: SpooledEpisode, task: str, meta: dict[str, Any] | None
    ) -> Future[tuple[int, float]]:
        """Queue one spooled episode for the save process (with the lock held)."""
        if self._pool is None:
            # a fresh save process for every episode: one that saved eleven in a row had grown
            # from 514 to 726 MB (the soak in RESULTS); starting one costs a second or two
            self._pool = ProcessPoolExecutor(
                1,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_worker_init,
                initargs=(self.save_idle,),
                max_tasks_per_child=1,
            )
        fut = self._pool.submit(
            save_episode,
            str(self.root),
            self.features,
            self.fps,
            self.robot_type,
            self.extra_info,
            spooled,
            self.hw,
            task,
            self._model_file() if spooled.images is None else None,
            meta,
            self.camera_prefix,
        )
        self.status.saving += 1
        self._futures.append(fut)
        stem = str(Path(spooled.columns).with_suffix(""))
        self._saving.add(stem)
        fut.add_done_callback(functools.partial(self._saved, stem))
        return fut

    def discard(self) -> None:
        """Drop the episode being recorded."""
        with self._lock:
            buf, self._buffer = self._buffer, None
            self.status.state, self.status.frames = "idle", 0
            if buf is not None:
                self._drain_into(None)
                buf.discard()
                self._say("episode discarded")

    def wait_saved(self, timeout: float = 120.0) -> None:
        """Block until every save has finished (raises the first save error)."""
        for f in list(self._futures):
            f.result(timeout=timeout)

    def close(self) -> None:
        """Save nothing more: discard a running episode, finish pending saves, stop."""
        self.discard()
        self._queue.put(None)
        self._thread.join(timeout=5)
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def take_messages(self) -> list[str]:
        with self._lock:
            out, self.status.messages = self.status.messages, []
            return out

    # -- frames in (loop or camera thread: cheap) --
    def on_sample(self, sample: TickSample) -> None:
        """A loop listener: every ``frame_every``-th tick becomes a frame (images rendered from
        its state when saved)."""
        if self.status.state == "recording" and sample.tick % self.frame_every == 0:
            self._queue.put((sample, None, time.perf_counter()))

    def on_frame(self, sample: TickSample, images: np.ndarray, stamp: float) -> None:
        """A frame with its images (a real camera's)."""
        if self.status.state == "recording":
            self._queue.put((sample, images, stamp))

    # -- internals --
    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            with self._lock:
                if self._buffer is not None:
                    self._add(self._buffer, *item)

    def _drain_into(self, buf: EpisodeBuffer | None) -> None:
        self._draining = True
        try:
            while True:
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    return
                if item is None:
                    self._queue.put(None)
                    return
                if buf is not None:
                    self._add(buf, *item)
        finally:
            self._draining = False

    def _add(self, buf: EpisodeBuffer, sample: TickSample, images: np.ndarray | None, stamp: float) -> None:
        if self._end_at is not None:
            return  # ended by the gesture; the save is under way
        if self._last_tick >= 0 and sample.tick - self._last_tick > self.frame_every:
            self.status.dropped += (sample.tick - self._last_tick) // self.frame_every - 1
        if sample.tick <= self._last_tick:
            return  # the same tick twice (a paused loop): one frame
        self._last_tick = sample.tick
        try:
            buf.add(sample, images)
        except (OSError, DatasetError) as e:
            self._buffer = None
            buf.discard()
            self.status.state = "idle"
            self._fail(f"recording stopped, could not write to {self.root}: {_why(e)}")
            return
        self.status.frames = len(buf)
        if self.gesture is not None:
            was = self.gesture.since
            fired = self.gesture.update(sample.input)
            if was is None and self.gesture.since is not None:
                self._gesture_frame = len(buf) - 1
            if self.gesture.since is None:
                self._gesture_frame = None
            self.status.gesture = self.gesture.fraction(sample.input.stamp) if sample.input else 0.0
            if fired:
                # the episode ends where the hold began: what follows is the operator turning
                # their hands, not the task
                self._end_at = self._gesture_frame
                self._say("ending gesture: episode saved")
                if not self._draining:
                    self.stop()

    def _saved(self, stem: str, fut: Future[tuple[int, float]]) -> None:
        with self._lock:
            self.status.saving -= 1
            self._saving.discard(stem)
            try:
                index, seconds = fut.result()
            except Exception as e:  # a save that failed: say why, keep going
                msg = str(e) if isinstance(e, DatasetError) else f"{type(e).__name__}: {e}"
                self._fail(f"episode not saved: {msg}")
                return
            self.status.episodes = index + 1
            self.status.last_saved, self.status.last_save_s = index, seconds
            self._say(f"episode {index} saved ({seconds:.1f} s)")

    def _fail(self, msg: str) -> None:
        self.status.error = msg
        self._say(msg)

    def _say(self, msg: str) -> None:
        self.status.messages.append(msg)
        del self.status.messages[:-20]


def _why(e: Exception) -> str:
    """An OSError's reason and the file it names; another error's message."""
    if isinstance(e, OSError) and e.strerror:
        return f"{e.strerror} ({e.filename})" if e.filename else e.strerror
    return str(e)


def record_scene(
    loops: Sequence[Any],
    operators: Sequence[Callable[[float], Any]],
    recorders: Sequence[Recorder | None],
    seconds: float,
    after_tick: Callable[[float], None] | None = None,
    meta: dict[str, Any] | None = None,
    renderer: Any = None,
) -> tuple[float, bool]:
    """Record one episode of a scene's robots without threads (tests, scripted collection):
    at each simulated instant every robot's loop is ticked in turn with its operator's input
    at that time, the path the live studio takes, and its sample goes to its recorder (None:
    that robot is not recorded this time). Frames are samples (the recorder renders them when
    saving) or, with ``renderer`` (a StereoRenderer, for a one-robot scene), rendered here and
    given with their images as a camera would. ``after_tick(t)`` runs after each instant (a
    task judging the scene); ``meta`` goes with each episode. The episode ends after
    ``seconds`` or once every recorder's ending gesture has closed it. Returns the last
    instant's simulated time and whether every ending gesture closed its episode (False: the
    time ran out first)."""
    takes = [r for r in recorders if r is not None]
    if not takes:
        raise ValueError("record_scene: no recorder to record with")
    for r in takes:
        r.start(meta)
    t, closed = 0.0, False
    for i in range(round(seconds * loops[0].config.rate)):
        t = i * loops[0].dt
        for loop, operator, rec in zip(loops, operators, recorders, strict=True):
            inp = operator(t)
            loop.inputs.put(inp)
            loop.tick(now=inp.stamp)
            s = loop.samples.get()
            assert s is not None  # a tick always publishes its sample
            if rec is None:
                continue
            if renderer is None:
                rec.on_sample(s)
            elif s.tick % rec.frame_every == 0:
                rec.on_frame(s, renderer.render(loop.backend.qpos_of(s.sim_state)), time.perf_counter())
        if after_tick is not None:
            after_tick(t)
        if all(r.status.state != "recording" for r in takes):
            closed = True  # every ending gesture closed its episode
            break
    for r in takes:
        r.stop()
    return t, closed


def record_headless(
    loop: Any,
    operator: Any,
    recorder: Recorder,
    seconds: float,
    renderer: Any = None,
    after_tick: Callable[[float], None] | None = None,
    meta: dict[str, Any] | None = None,
) -> int:
    """:func:`record_scene` for one robot. Returns the episode's frames."""
    record_scene([loop], [operator], [recorder], seconds, after_tick, meta, renderer)
    return recorder.status.frames
