"""The robot's stereo head camera: render both eyes, encode once, hand out the newest frame.

Rendering runs in its own process at its own rate from a snapshot of the simulator state, so it
never slows the control loop. The render process owns its GL context (EGL offscreen by default).
Each frame is encoded once (left and right side by side, one JPEG) and stored in a latest-only
slot: a slow consumer skips frames instead of queueing them.
"""

from __future__ import annotations

import contextlib
import copy
import math
import multiprocessing
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing import shared_memory
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess

import cv2
import mujoco
import numpy as np

from studio import timing
from studio.cpus import background_cpus
from studio.sim import EYES, eye_camera_name


@dataclass(frozen=True)
class StereoFrame:
    """One stereo pair. images: (2, H, W, 3) uint8 RGB (left, right). jpeg: both side by side.
    sim_time: simulator time of the state rendered (s). seq: frame counter. stamp: perf_counter
    time when the state was captured (s). marker: applied pose sequence number, if any."""

    images: np.ndarray
    jpeg: bytes | None
    sim_time: float
    seq: int
    stamp: float
    render_ms: float
    encode_ms: float
    marker: int = -1


class StereoRenderer:
    """Renders the two eye cameras of a compiled model. Create and use it on one thread.

    Geoms wholly outside both eyes' view (their bounding spheres outside the frustum) are left
    out before drawing: on a CPU renderer the cost is the triangles, and a head camera looking
    at the table sees well under half of a real robot's meshes (its legs, shoulders and back lie
    outside). The images are the same as drawing everything. The renderer keeps its own copy of
    the model, whose geom groups it changes for that.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        width: int,
        height: int,
        *,
        shadows: bool = False,
        reflections: bool = False,
        prefix: str = "",
    ) -> None:
        self.model = model = copy.copy(model)  # its geom groups change with what the eyes see
        self.data = mujoco.MjData(model)
        self.width, self.height = width, height
        self._renderer = mujoco.Renderer(model, height=height, width=width)
        self._cams = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, eye_camera_name(e, prefix)) for e in EYES
        ]
        if min(self._cams) < 0:
            raise ValueError(
                f"model has no {prefix}left_eye/{prefix}right_eye cameras; compose it with studio.sim.build_spec"
            )
        self._groups = model.geom_group.copy()
        # a bounded geom may be culled; planes (rbound 0) and geoms already hidden stay as they are
        self._cullable = (model.geom_rbound > 0) & (self._groups < 3)
        self._tan = np.array([_half_fov_tan(model, c, width, height) for c in self._cams])
        self._flags = {
            mujoco.mjtRndFlag.mjRND_SHADOW: shadows,
            mujoco.mjtRndFlag.mjRND_REFLECTION: reflections,
        }
        self._out = np.zeros((2, height, width, 3), dtype=np.uint8)
        # what a real camera sees: geoms only, no site markers, frames or labels
        self._option = mujoco.MjvOption()
        self._option.sitegroup[:] = 0

    def render(self, qpos: np.ndarray) -> np.ndarray:
        """Both eyes ``(2, H, W, 3)`` uint8 for a simulator configuration ``qpos``."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        if self.model.nflex:
            mujoco.mj_flex(self.model, self.data)  # a cloth's vertices (else drawn nowhere)
        mujoco.mj_camlight(self.model, self.data)
        self._cull()
        for k, cam in enumerate(self._cams):
            self._renderer.update_scene(self.data, camera=cam, scene_option=self._option)
            for flag, on in self._flags.items():
                self._renderer.scene.flags[flag] = on
            self._renderer.render(out=self._out[k])
        return self._out.copy()

    def _cull(self) -> None:
        """Hide (group 3, not drawn) every geom outside both eyes' frusta, show the rest."""
        m, d = self.model, self.data
        r = m.geom_rbound
        seen = np.zeros(m.ngeom, dtype=bool)
        for cam, (tx, ty) in zip(self._cams, self._tan, strict=True):
            rel = (d.geom_xpos - d.cam_xpos[cam]) @ d.cam_xmat[cam].reshape(3, 3)  # x right, y up, -z ahead
            z = -rel[:, 2]
            seen |= (
                (z + r > 0)
                & (np.abs(rel[:, 0]) - r * math.hypot(1.0, tx) < z * tx)
                & (np.abs(rel[:, 1]) - r * math.hypot(1.0, ty) < z * ty)
            )
        m.geom_group[:] = np.where(self._cullable & ~seen, 3, self._groups)

    def close(self) -> None:
        self._renderer.close()


def _half_fov_tan(model: mujoco.MjModel, cam: int, width: int, height: int) -> tuple[float, float]:
    """tan of a camera's half field of view (horizontal, vertical) as MuJoCo draws it at this
    image size: from its sensor and focal length where it has them, else from fovy and the
    image's aspect."""
    sensor, intr = model.cam_sensorsize[cam], model.cam_intrinsic[cam]
    if sensor[0] > 0 and sensor[1] > 0 and intr[0] > 0 and intr[1] > 0:
        return float(sensor[0] / 2 / intr[0]), float(sensor[1] / 2 / intr[1])
    ty = math.tan(math.radians(float(model.cam_fovy[cam])) / 2)
    return ty * width / height, ty


#: Test marker colours (RGB): a square in the top-left corner of each eye's image.
EYE_MARKERS = ((255, 0, 0), (0, 0, 255))


def mark_eyes(images: np.ndarray) -> None:
    """Paint a red square into the left image and a blue one into the right (tests only), so a
    display can be checked to show each eye its own image."""
    h, w = images.shape[1:3]
    s = max(4, min(h, w) // 5)
    for k, rgb in enumerate(EYE_MARKERS):
        images[k, :s, :s] = rgb


def encode_jpeg(images: np.ndarray, quality: int = 75) -> bytes:
    """Left and right images side by side as one JPEG (RGB in)."""
    sbs = np.concatenate([images[0], images[1]], axis=1)
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(sbs, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return buf.tobytes()


def die_with_parent() -> None:
    """End this process (a multiprocessing child) when its parent process dies, however the
    parent dies: a SIGKILL leaves it no chance to stop the renderer or a save politely.

    A daemon thread waits on the parent's sentinel (a pipe the kernel closes when the parent
    exits) and exits the process. Not PR_SET_PDEATHSIG: the kernel sends that when the *thread*
    that started the child ends, so a save started from the recorder's thread was killed half
    way when the recorder closed, with the studio alive (and could leave the pool's result
    queue locked for the next save process, which then hung the close).

    A parent that died before this ran: the child exits at once. (A save process the studio
    started just before it was killed went on, took the episode queued for it and saved it
    beside the next studio's save of the same episode: one's clean-up deleted the other's
    video, and the episode was counted without it.)"""
    from multiprocessing.connection import wait

    parent = multiprocessing.parent_process()
    if parent is None or parent.pid is None:
        return
    sentinel = parent.sentinel
    if os.getppid() != parent.pid or wait([sentinel], timeout=0):
        os._exit(0)  # orphaned already

    def watch() -> None:
        wait([sentinel])
        os._exit(0)

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def _render_worker(
    model: mujoco.MjModel,
    width: int,
    height: int,
    jpeg_quality: int | None,
    shm_name: str,
    conn: Connection,
    nice: int,
    cpus: set[int] | None,
    eye_markers: bool = False,
    prefix: str = "",
) -> None:
    """Child process: render on request into shared memory, send back the JPEG and timings."""
    import os as _os

    die_with_parent()
    if nice:
        _os.nice(nice)  # the control loop on the other side wins any contention for the CPU
    if cpus:
        # Keep the GL driver's worker threads (they inherit this) off the control loop's core.
        with contextlib.suppress(AttributeError, OSError):
            _os.sched_setaffinity(0, cpus)
    shm = shared_memory.SharedMemory(name=shm_name)
    nq = model.nq
    qpos = np.ndarray((nq,), dtype=np.float64, buffer=shm.buf)
    images = np.ndarray((2, height, width, 3), dtype=np.uint8, buffer=shm.buf, offset=nq * 8)
    try:
        renderer = StereoRenderer(model, width, height, prefix=prefix)
    except Exception as e:  # no GL: say so, the parent raises it
        conn.send(("error", f"{type(e).__name__}: {e}"))
        return
    conn.send(("ready", None))
    try:
        while True:
            msg = conn.recv()
            if msg is None:
                break
            t0 = time.perf_counter()
            images[:] = renderer.render(qpos)
            if eye_markers:
                mark_eyes(images)
            t1 = time.perf_counter()
            jpeg = encode_jpeg(images, jpeg_quality) if jpeg_quality else None
            t2 = time.perf_counter()
            conn.send(("frame", (jpeg, (t1 - t0) * 1e3, (t2 - t1) * 1e3)))
    except (EOFError, KeyboardInterrupt, BrokenPipeError):
        pass
    finally:
        renderer.close()
        del qpos, images
        shm.close()


class CameraStream:
    """Stereo frames at ``rate`` Hz from ``snapshot()`` -> (qpos, sim_time, marker).

    Rendering and encoding run in a child process (its own interpreter, so neither the GIL nor
    the GL driver's threads stall the control loop); a thread here hands it the newest
    simulator state through shared memory and publishes what comes back. ``latest()`` returns the
    newest frame; ``wait(after_seq)`` blocks until a newer one exists.

    ``paced``: the snapshot itself blocks until the next state is due (the studio paces frames by
    control ticks) and returns None when none came; the camera then keeps no clock of its own.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        snapshot: Callable[[], tuple[np.ndarray, float, int] | None],
        *,
        width: int,
        height: int,
        rate: float = 30.0,
        jpeg_quality: int | None = 75,
        nice: int = 2,
        eye_markers: bool = False,
        on_demand: bool = False,
        paced: bool = False,
        prefix: str = "",
    ) -> None:
        if not (0.1 <= rate <= 240.0):
            raise ValueError(f"render rate {rate} Hz must be within 0.1..240")
        self.model, self.snapshot = model, snapshot
        self.width, self.height, self.rate = width, height, rate
        self.jpeg_quality = jpeg_quality
        self.nice = nice
        self.eye_markers = eye_markers
        self.prefix = prefix  # whose eyes: the robot's names in the model (sim.robot_prefix)
        # on demand: render only while someone asked for frames in the last second (an idle
        # studio then draws nothing); the first frame is always drawn
        self.on_demand = on_demand
        self.paced = paced
        self._demand = time.perf_counter()
        self._cond = threading.Condition()
        self._frame: StereoFrame | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._proc: BaseProcess | None = None
        self.error: str | None = None
        self.frames = 0
        self._times: deque[float] = deque(maxlen=60)
        self._make_ms: deque[float] = deque(maxlen=60)  # render + encoding of the recent frames

    def demand(self) -> None:
        """A consumer wants frames (call at least once a second while it does)."""
        self._demand = time.perf_counter()

    def rate_estimate(self) -> float:
        """Frames per second over the recent frames."""
        return timing.rate(self._times)

    def typical_make_ms(self) -> float:
        """The median time to render and encode a frame, over the recent frames (ms; 0 before
        the first): what the next frame will likely take, where one frame's own time may be an
        outlier."""
        return float(np.median(self._make_ms)) if self._make_ms else 0.0

    def start(self) -> CameraStream:
        nq = self.model.nq
        size = nq * 8 + 2 * self.height * self.width * 3
        self._shm = shared_memory.SharedMemory(create=True, size=size)
        self._qpos = np.ndarray((nq,), dtype=np.float64, buffer=self._shm.buf)
        self._images = np.ndarray(
            (2, self.height, self.width, 3), dtype=np.uint8, buffer=self._shm.buf, offset=nq * 8
        )
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_render_worker,
            name="stereo-render",
            daemon=True,
            args=(
                self.model,
                self.width,
                self.height,
                self.jpeg_quality,
                self._shm.name,
                child,
                self.nice,
                background_cpus(),
                self.eye_markers,
                self.prefix,
            ),
        )
        self._proc.start()
        child.close()
        self._thread = threading.Thread(target=self._run, name="stereo-camera", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self._proc is not None:
            with contextlib.suppress(OSError, BrokenPipeError):
                self._conn.send(None)
            self._proc.join(timeout=5)
            if self._proc.is_alive():
                self._proc.kill()
            self._proc = None
            del self._qpos, self._images
            self._shm.close()
            self._shm.unlink()

    def __enter__(self) -> CameraStream:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def latest(self) -> StereoFrame | None:
        with self._cond:
            return self._frame

    def wait(self, after_seq: int = -1, timeout: float = 5.0) -> StereoFrame | None:
        """The first frame with ``seq > after_seq``, or None on timeout or error."""
        with self._cond:
            self._cond.wait_for(
                lambda: self.error is not None or (self._frame is not None and self._frame.seq > after_seq),
                timeout,
            )
            f = self._frame
            return f if f is not None and f.seq > after_seq else None

    def _run(self) -> None:
        try:
            kind, payload = self._conn.recv()
            if kind == "error":
                raise RuntimeError(f"stereo renderer failed to start: {payload}")
            period = 1.0 / self.rate
            next_t = time.perf_counter()
            seq = 0
            while not self._stop.is_set():
                if self.on_demand and seq > 0 and time.perf_counter() - self._demand > 1.0:
                    self._stop.wait(0.1)  # nobody watches
                    next_t = time.perf_counter()
                    continue
                snap = self.snapshot()
                if snap is None:
                    continue
                qpos, sim_time, marker = snap
                stamp = time.perf_counter()
                self._qpos[:] = qpos
                self._conn.send(1)
                if not self._conn.poll(10.0):
                    raise RuntimeError("stereo renderer stopped answering")
                kind, payload = self._conn.recv()
                jpeg, render_ms, encode_ms = payload
                frame = StereoFrame(
                    self._images.copy(), jpeg, sim_time, seq, stamp, render_ms, encode_ms, marker
                )
                with self._cond:
                    self._frame = frame
                    self._cond.notify_all()
                seq += 1
                self.frames = seq
                self._times.append(stamp)
                self._make_ms.append(render_ms + encode_ms)
                if self.paced:
                    continue
                next_t += period
                delay = next_t - time.perf_counter()
                if delay > 0:
                    self._stop.wait(delay)
                else:
                    next_t = time.perf_counter()  # running late: do not try to catch up
        except (EOFError, OSError, RuntimeError) as e:
            with self._cond:
                self.error = str(e) or type(e).__name__
                self._cond.notify_all()
