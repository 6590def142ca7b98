"""A running studio: one robot in one scene with its control loop and stereo camera.

``studio serve`` holds one session at a time; switching robot or scene stops it and starts a new
one. Everything the server and UI show is read from here.
"""

from __future__ import annotations

import sys
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from studio.camera import CameraStream, encode_jpeg
from studio.config import SessionConfig
from studio.dataset import IMAGE_KEYS, DatasetError, robot_dataset, studio_features
from studio.errors import StudioError
from studio.frames import quat_wxyz_from_matrix
from studio.geometry import BodyMesh, FlexMesh, body_meshes, flex_meshes
from studio.recorder import Recorder
from studio.replay import Replayer
from studio.robot import SIDES, RobotSpec, load_robot
from studio.sim import MujocoBackend, World, scene_robots
from studio.teleop import LoopConfig, TeleopLoop, TickSample


def _pose(T: np.ndarray) -> dict[str, list[float]]:
    return {
        "position": [float(x) for x in T[:3, 3]],
        "wxyz": [float(x) for x in quat_wxyz_from_matrix(T[:3, :3])],
    }


class Session:
    """Robot, backend, loop and camera, started and stopped together.

    ``world``, ``index``: the session of one robot of a scene that holds several (see
    :func:`open_sessions`); its backend is that robot's in the shared world, and ``meshes`` and
    ``cloths`` (the whole scene's) come from ``shared``, the first robot's session.
    """

    def __init__(
        self,
        config: SessionConfig,
        *,
        world: World | None = None,
        index: int = 0,
        shared: Session | None = None,
    ) -> None:
        self.config = config
        self.index = index
        if world is None:
            self.spec: RobotSpec = load_robot(config.robot)
            self.backend = MujocoBackend(self.spec, config.scene)
        else:
            self.spec = world.robots[index]
            self.backend = world.backend(index)
        self.world = self.backend.world
        self.loop = TeleopLoop(
            self.spec, self.backend, LoopConfig(rate=config.rate, realtime=config.realtime)
        )
        self.camera = CameraStream(
            self.backend.model,
            self._snapshot,
            width=config.width,
            height=config.height,
            rate=config.render_rate,
            jpeg_quality=config.jpeg_quality,
            eye_markers=config.eye_markers,
            on_demand=True,
            paced=True,
            prefix=self.backend.prefix,
        )
        # A frame every `frame_every` control ticks, rendered from that tick's exact state.
        self.frame_every = max(1, round(config.rate / config.render_rate))
        self._frame_tick = -1
        self.meshes: list[BodyMesh] = body_meshes(self.backend.model) if shared is None else shared.meshes
        self.cloths: list[FlexMesh] = flex_meshes(self.backend.model) if shared is None else shared.cloths
        self.started_at = time.time()
        self.record_fps = config.rate / self.frame_every
        if abs(self.record_fps - round(self.record_fps)) > 1e-9:
            raise StudioError(
                f"control rate {config.rate} Hz / {self.frame_every} ticks per frame is not a whole "
                "number of frames per second; choose rates that divide"
            )
        hw = (config.height, config.width)
        self.data_root = config.dataset_root()
        self.recorder = Recorder(
            config.dataset_path(),
            studio_features(self.spec.action_names, hw, self.backend.state_size),
            round(self.record_fps),
            hw,
            frame_every=self.frame_every,
            robot_type=self.spec.name,
            extra_info={
                "studio": {
                    "robot": self.spec.name,
                    "index": self.backend.index,  # its place among the scene's robots
                    "scene": config.scene_name,
                    "control_rate": config.rate,
                    "camera": {"fovx_deg": self.spec.camera.fovx_deg, "fovy_deg": self.spec.camera.fovy_deg},
                }
            },
            task=config.task or config.scene_name.replace("_", " "),
            model=self.backend.model,
            camera_prefix=self.backend.prefix,  # its own eyes, in a scene of several robots
        )
        self.loop.listeners.append(self.recorder.on_sample)
        #: the sessions of every robot in this one's world, itself included (:func:`open_sessions`)
        self.world_sessions: list[Session] = [self]
        self.replayer: Replayer | None = None
        self.replay_feed: list[bytes] = []
        self._replay_stop = threading.Event()
        self._replay_thread: threading.Thread | None = None
        self._replay_tick = 0

    def _snapshot(self) -> tuple[np.ndarray, float, int] | None:
        """The next tick due for a frame (the camera thread waits here), or None if none came."""
        last, every = self._frame_tick, self.frame_every
        # the newest tick at least a frame after the last one drawn (a slow render draws fewer
        # frames, never older ones)
        s = self.loop.samples.wait(lambda s: s.tick - last >= every or s.tick < last, timeout=0.2)
        if s is None:
            if self.loop.resting or self._frame_tick < 0:
                s = self._hold_sample()  # nothing ticks: show the state as it stands
            else:
                return None
        self._frame_tick = s.tick
        assert s.sim_state is not None
        return self.backend.qpos_of(s.sim_state), s.time, self.loop.applied_seq

    def _hold_sample(self) -> TickSample:
        js = self.backend.read()
        return TickSample(-2, js.time, js.q, js.qd, self.loop.safety.last, self.backend.sim_state(), None)

    def start(self, timeout: float = 60.0) -> Session:
        # Threads that want the GIL get it within 0.5 ms (Python's default is 5 ms): the loop
        # thread then never waits a whole interval behind the camera, recorder or web threads.
        sys.setswitchinterval(0.0005)
        self.camera.start()
        if self.camera.wait(-1, timeout=timeout) is None:
            self.camera.stop()
            raise StudioError(f"the stereo camera did not start: {self.camera.error or 'timed out'}")
        self.loop.start()
        return self

    def stop(self) -> None:
        self.replay_close(restart=False)
        self.recorder.stop()  # an episode in progress is saved, not lost
        self.recorder.close()
        self.loop.stop()
        self.camera.stop()

    # -- recording --------------------------------------------------------------------------
    def record_start(self) -> None:
        if any(w.replayer is not None for w in self.world_sessions):
            raise StudioError("close the replay before recording")
        self.recorder.start()

    @property
    def busy(self) -> bool:
        """Recording, saving or replaying: the loop must keep running unwatched."""
        st = self.recorder.status
        return st.state == "recording" or st.saving > 0 or self.replaying is not None

    # -- replay -----------------------------------------------------------------------------
    def replay_open(self, episode: int, dataset: str | Path | None = None) -> Replayer:
        """Stop teleoperation and put an episode on the robot (at its first frame, paused).

        In a scene of several robots the replay is the whole scene's: every robot's loop stops
        (a replay sets the shared world's state and clock), the episode is played by its
        recorded states (:class:`~studio.replay.Replayer` ``follow_states``: this robot's
        dataset holds the scene's state but only its own actions), and every robot's camera
        shows it. It is refused while any robot of the scene records; a replay another robot's
        session has open is closed first."""
        for w in self.world_sessions:
            if w.recorder.status.state == "recording":
                who = "" if w is self else f" ({w.spec.name}, robot {w.index + 1} of this scene)"
                raise StudioError(f"stop recording{who} before replaying")
        root = Path(dataset) if dataset is not None else self.recorder.root
        try:
            rep = Replayer(
                root, episode, self.backend, self.config.rate, follow_states=len(self.world_sessions) > 1
            )
            left, right = (rep.dataset.video(episode, k) for k in IMAGE_KEYS)
        except (DatasetError, OSError) as e:
            raise StudioError(f"cannot replay: {e}") from e
        for w in self.world_sessions:
            w.replay_close(restart=False)
        # the recorded feed, kept compressed: one side-by-side JPEG per frame
        self.replay_feed = [encode_jpeg(np.stack([a, b]), 80) for a, b in zip(left, right, strict=False)]
        for w in self.world_sessions:
            w.loop.stop()
        self.replayer = rep
        rep.seek(0)
        self._publish()
        return rep

    def replay_seek(self, index: int) -> None:
        if self.replayer is None:
            raise StudioError("no replay open")
        self.replay_pause()
        self.replayer.seek(index)
        self._publish()

    def replay_play(self) -> None:
        rep = self.replayer
        if rep is None:
            raise StudioError("no replay open")
        if self._replay_thread is not None and self._replay_thread.is_alive():
            return
        if rep.index >= len(rep) - 1:
            rep.seek(0)
        self._replay_stop.clear()
        self._replay_thread = threading.Thread(
            target=rep.play, args=(self._replay_stop, lambda _: self._publish()), daemon=True, name="replay"
        )
        self._replay_thread.start()

    def replay_pause(self) -> None:
        self._replay_stop.set()
        if self._replay_thread is not None:
            self._replay_thread.join(timeout=2)
            self._replay_thread = None

    def replay_close(self, restart: bool = True) -> None:
        """End the replay; teleoperation resumes from where the robots are (no jump): every
        robot's of the scene, each loop anchored afresh."""
        if self.replayer is None:
            return
        self.replay_pause()
        self.replayer = None
        self.replay_feed = []
        for w in self.world_sessions:
            w.loop.reset()
            if restart:
                w.loop.start()

    @property
    def replaying(self) -> Session | None:
        """The session of this scene whose replay is open (this one or another robot's), or None."""
        return next((w for w in self.world_sessions if w.replayer is not None), None)

    def _publish(self) -> None:
        """Hand the replayed state to the cameras (as the loops do with their ticks): this
        robot's, and in a scene of several every robot's."""
        for w in self.world_sessions:
            js = w.backend.read()
            w._replay_tick += w.frame_every
            w.loop.samples.put(
                TickSample(w._replay_tick, js.time, js.q, js.qd, js.q, w.backend.sim_state(), None)
            )

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions (n, 3) and wxyz (n, 4) of the bodies in ``meshes``."""
        ids = [m.body_id for m in self.meshes]
        with self.backend.lock:
            return self.backend.data.xpos[ids].copy(), self.backend.data.xquat[ids].copy()

    def cloth_vertices(self) -> list[np.ndarray]:
        """World positions (n, 3) of each cloth's vertices (``cloths``)."""
        if not self.cloths:  # most scenes: no lock taken on the UI's update
            return []
        with self.backend.lock:
            xs = self.backend.data.flexvert_xpos
            return [xs[c.vert_adr : c.vert_adr + c.n_vertices].copy() for c in self.cloths]

    def site_pose(self, name: str) -> np.ndarray:
        """World pose (4, 4) of this robot's site ``name`` (its own name, without the prefix a
        scene of several robots gives it)."""
        with self.backend.lock:
            s = self.backend.data.site(self.backend.prefix + name)
            T = np.eye(4)
            T[:3, :3] = s.xmat.reshape(3, 3)
            T[:3, 3] = s.xpos
        return T

    def state(self) -> dict[str, Any]:
        """Joint positions by name, wrist targets and end-effectors, neck, tracking state."""
        js = self.backend.read()
        loop = self.loop
        targets = loop.targets
        neck_idx = self.spec.indices("neck")
        return {
            "robot": self.spec.name,
            "scene": str(self.config.scene),
            "time": js.time,
            "joints": {n: float(v) for n, v in zip(self.spec.action_names, js.q, strict=True)},
            "command": {n: float(v) for n, v in zip(self.spec.action_names, loop.safety.last, strict=True)},
            "targets": {s: _pose(targets[k]) for k, s in enumerate(SIDES)},
            "end_effectors": {
                s: _pose(self.site_pose(a.ee_site)) for s, a in zip(SIDES, self.spec.arms, strict=True)
            },
            "neck": {n: float(js.q[i]) for n, i in zip(self.spec.neck.joints, neck_idx, strict=True)},
            "grip": {s: loop.grip(s) for s in SIDES},
            "tracking": {
                "held": list(loop.last_held),
                "applied_seq": loop.applied_seq,
                "tracking_error_m": [float(x) for x in loop.tracking_error],
            },
        }

    def stats(self) -> dict[str, Any]:
        loop, cam = self.loop, self.camera
        ticks = np.asarray(loop.tick_ms) if loop.tick_ms else np.zeros(1)
        latest = cam.latest()
        return {
            "loop_hz": round(loop.rate(), 2),
            "resting": loop.resting,  # nobody watches, nothing moves: the loop does not tick
            "tick_ms_p50": round(float(np.median(ticks)), 3),
            "tick_ms_p99": round(float(np.percentile(ticks, 99)), 3),
            "tick_ms_max": round(float(ticks.max()), 3),  # over the last 600 ticks
            "period_ms_max": round(float(np.diff(np.asarray(loop.tick_times)).max(initial=0.0)) * 1e3, 3),
            "ticks": loop.ticks,
            "loop_scheduling": loop.scheduling,
            "long_gaps": [  # the last gaps over two periods between ticks, and where they went
                {
                    "at": round(at, 3),
                    "ms": round(ms, 2),
                    "woke_late_ms": round(late, 2),  # the sleep before the tick overran
                    "lock_ms": round(lock, 2),  # taking the loop's lock from another thread
                    "tick_ms": round(tick, 2),
                    "physics_ms": round(phys, 2),  # the physics step after the tick
                }
                for at, ms, late, lock, tick, phys in loop.long_gaps
            ],
            "slow_ticks": [  # the last ticks over the period: when, how long, of it CPU, of it waiting
                {  # for a CPU (the rest: waiting on the interpreter lock)
                    "at": round(at, 3),
                    "ms": round(ms, 2),
                    "cpu_ms": round(cpu, 2),
                    "cpu_wait_ms": None if np.isnan(wait) else round(wait, 2),
                }
                for at, ms, cpu, wait in loop.slow_ticks
            ],
            "render_hz": round(cam.rate_estimate(), 2),
            "render_ms": round(latest.render_ms, 2) if latest else None,
            "encode_ms": round(latest.encode_ms, 2) if latest else None,
            "frames_rendered": cam.frames,
            "camera_error": cam.error,
            "rejected_inputs": dict(loop.rejected),
            "safety": loop.safety.counters.as_dict(),
        }


def open_sessions(config: SessionConfig) -> list[Session]:
    """The sessions ``config`` asks for: one, or one per robot if its scene holds several
    (``robots.toml``, :func:`studio.sim.scene_robots`; ``config.robot`` is then not used). The
    robots share one world; each records into a dataset of its own, ``<dataset>-<k>-<robot>``
    (default ``<data root>/<scene>-<k>-<robot>``), on the same simulated clock."""
    placed = scene_robots(config.scene)
    if placed is None:
        return [Session(config)]
    world = World([(load_robot(name), place) for name, place in placed], config.scene)
    root = config.dataset_root().root
    base = Path(config.dataset).expanduser() if config.dataset else root / config.scene_name
    out: list[Session] = []
    for k, (name, _) in enumerate(placed):
        cfg = replace(
            config,
            robot=name,
            dataset=str(robot_dataset(base, k, name)),
            data_root=str(root),
        )
        out.append(Session(cfg, world=world, index=k, shared=out[0] if out else None))
    for s in out:
        s.world_sessions = out
    return out
