"""Recording demonstrations: frames in while the operator works, durable episodes out.

Each recorded frame is one control tick's :class:`~studio.teleop.TickSample`: the robot state,
the action sent from it, the operator's raw input and the full simulator state, taken every
``frame_every`` ticks on the loop's own thread, so none is ever missed and frames are exactly
evenly spaced in simulated time. In simulation the stereo pair of each frame is rendered from
that frame's state when the episode is saved: the same pixels the head camera shows for that
state, with no alignment to do and no render competing with the live feed while recording.
Images that come from elsewhere (a real camera) are taken with their state instead
(``on_frame``) and spooled raw to disk as they come.

When an episode ends, a separate process (low priority, off the control loop's core, out of
its interpreter) renders if needed, encodes the videos and writes the episode into a LeRobot
v3.0 dataset (:mod:`studio.dataset`).

States: ``idle`` -> ``recording`` -> (stop) saving in the background -> ``idle``. ``discard``
drops the current episode; an error (unwritable path, full disk) is reported in ``status`` and
never touches an episode saved before.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from studio.dataset import DatasetError, EpisodeData, FeatureSpec, LeRobotDataset
from studio.gestures import EndingGesture
from studio.operator import OperatorInput
from studio.sim import qpos_of_state
from studio.teleop import TickSample

SPOOL_DIR = ".spool"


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


class EpisodeBuffer:
    """One episode being recorded: columns in memory, images (if any) appended to a raw spool."""

    def __init__(self, spool: Path, hw: tuple[int, int]) -> None:
        spool.parent.mkdir(parents=True, exist_ok=True)
        self.path = spool
        self.hw = hw
        self._file: Any = None
        self.columns: dict[str, list[np.ndarray]] = {}
        self.ticks: list[int] = []

    def __len__(self) -> int:
        return len(self.ticks)

    def add(self, sample: TickSample, images: np.ndarray | None) -> None:
        if images is not None:
            if images.shape != (2, *self.hw, 3):
                raise DatasetError(f"stereo images {images.shape}; this recording takes (2, {self.hw}, 3)")
            if self._file is None:
                self._file = open(self.path, "wb")  # noqa: SIM115 - closed in finish()/discard()
            self._file.write(np.ascontiguousarray(images, dtype=np.uint8).tobytes())
        for k, v in sample_columns(sample).items():
            self.columns.setdefault(k, []).append(np.asarray(v, dtype=np.float32))
        self.ticks.append(sample.tick)

    def finish(self, keep: int | None = None) -> tuple[dict[str, np.ndarray], Path | None, int]:
        """Close the spool; the first ``keep`` frames (all by default) make the episode.
        Returns the columns, the spool (None: images to be rendered) and the frame count."""
        spool = None
        if self._file is not None:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
            spool = self.path
        n = len(self) if keep is None else max(0, min(keep, len(self)))
        cols = {k: np.stack(v[:n]) for k, v in self.columns.items()} if n else {}
        return cols, spool, n

    def discard(self) -> None:
        if self._file is not None:
            with contextlib.suppress(OSError):
                self._file.close()
        with contextlib.suppress(OSError):
            self.path.unlink()


def _worker_init() -> None:
    """The save process: nice 19 on any core (it runs mostly on time the control loop and the
    feed's renderer leave, and a waking loop preempts it; unlike SCHED_IDLE it still gets a
    share when the machine is never idle, so an episode is saved in the end), ended with the
    studio however the studio ends."""
    from studio.camera import die_with_parent

    die_with_parent()
    with contextlib.suppress(OSError):
        os.nice(19)


def save_episode(
    root: str,
    features: list[FeatureSpec],
    fps: int,
    robot_type: str | None,
    extra_info: dict[str, Any],
    columns: dict[str, np.ndarray],
    spool: str | None,
    n: int,
    hw: tuple[int, int],
    task: str,
    model: mujoco.MjModel | None = None,
    meta: dict[str, Any] | None = None,
) -> tuple[int, float]:
    """Encode and write one episode (runs in the save process); returns its index and the
    seconds it took. Images come from the spool, or are rendered from each frame's simulator
    state with ``model``. ``meta``: the episode's metadata (:class:`EpisodeData`). The spool is
    removed once the episode is committed."""
    t0 = time.perf_counter()
    ds = LeRobotDataset(root, features, fps, robot_type, extra_info)
    if spool is not None:
        images = np.memmap(spool, dtype=np.uint8, mode="r", shape=(n, 2, *hw, 3))
        index = ds.append(EpisodeData(columns, images, task, meta=meta))
        del images
        with contextlib.suppress(OSError):
            os.unlink(spool)
    else:
        if model is None or "sim.state" not in columns:
            raise DatasetError("an episode without images needs the simulator states and model")
        from studio.camera import StereoRenderer

        renderer = StereoRenderer(model, hw[1], hw[0])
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
            images rendered from their states when saved.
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
    ) -> None:
        self.features, self.fps, self.hw = features, fps, hw
        self.model = model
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
            self.status.dataset = str(root)
            self.status.episodes = 0
            if (root / "meta" / "info.json").exists():
                # never append to another robot's or layout's dataset; say whose it is
                actions = next((f.names for f in self.features if f.key == "action"), None) or ()
                LeRobotDataset(root).check_layout(self.robot_type, actions)
                ds = LeRobotDataset(root, self.features, self.fps)
                ds.repair()
                self.status.episodes = ds.num_episodes
            # spools of a recorder that was killed: their episodes were never saved
            for p in (root / SPOOL_DIR).glob("*.raw"):
                with contextlib.suppress(OSError):
                    p.unlink()
            self.root = root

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
                self.root.mkdir(parents=True, exist_ok=True)
                spool = self.root / SPOOL_DIR / f"episode-{uuid.uuid4().hex[:12]}.raw"
                self._buffer = EpisodeBuffer(spool, self.hw)
            except OSError as e:
                self._fail(f"cannot record into {self.root}: {e.strerror or e}")
                raise DatasetError(self.status.error or "") from e
            self.status.state, self.status.frames, self.status.dropped = "recording", 0, 0
            self.status.error = None
            self._last_tick = -1
            self._gesture_frame = None
            self._end_at = None
            self._meta = dict(meta or {})
            if self.gesture is not None:
                self.gesture.reset()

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
            cols, spool, n = buf.finish(keep)
            self.status.frames = n
            if n == 0:
                buf.discard()
                self._say("nothing recorded: episode dropped")
                return None
            if self._pool is None:
                self._pool = ProcessPoolExecutor(
                    1, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init
                )
            fut = self._pool.submit(
                save_episode,
                str(self.root),
                self.features,
                self.fps,
                self.robot_type,
                self.extra_info,
                cols,
                None if spool is None else str(spool),
                n,
                self.hw,
                self.status.task,
                self.model if spool is None else None,
                dict(self._meta) or None,
            )
            self.status.saving += 1
            self._futures.append(fut)
            fut.add_done_callback(self._saved)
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
        except OSError as e:
            self._buffer = None
            buf.discard()
            self.status.state = "idle"
            self._fail(f"recording stopped, could not write to {self.root}: {e.strerror or e}")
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

    def _saved(self, fut: Future[tuple[int, float]]) -> None:
        with self._lock:
            self.status.saving -= 1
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


def record_headless(
    loop: Any,
    operator: Any,
    recorder: Recorder,
    seconds: float,
    renderer: Any = None,
    after_tick: Callable[[float], None] | None = None,
    meta: dict[str, Any] | None = None,
) -> int:
    """Record one episode without threads: tick ``loop`` with ``operator(t)`` (sim time), the
    same path the live studio takes, step by step (tests, scripted collection). Frames are
    samples (the recorder renders them when saving) or, with ``renderer`` (a StereoRenderer),
    rendered here and given with their images as a camera would. ``after_tick(t)`` runs after
    each tick (a task judging the scene); ``meta`` goes with the episode. Returns the episode's
    frames."""
    recorder.start(meta)
    backend = loop.backend
    n = round(seconds * loop.config.rate)
    for i in range(n):
        loop.inputs.put(operator(i * loop.dt))
        loop.tick(now=loop.inputs.get().stamp)
        s = loop.samples.get()
        if renderer is None:
            recorder.on_sample(s)
        elif s.tick % recorder.frame_every == 0:
            recorder.on_frame(s, renderer.render(backend.qpos_of(s.sim_state)), time.perf_counter())
        if after_tick is not None:
            after_tick(i * loop.dt)
        if recorder.status.state != "recording":
            break  # the ending gesture closed it
    recorder.stop()
    return recorder.status.frames
