"""The studio's actions: everything a client can ask of the running studio, in one place.

:class:`Studio` holds the session (robot, scene, loop, camera, recorder) and what goes with it:
switching robot or scene, recording, policies and training, control and its handovers, and the
look pad. Each action names who asks (an :class:`~studio.server.control.Actor`, or None for a
client that proved nothing) and passes :class:`~studio.server.control.Control`'s gate before it
changes anything; names a client gives (a robot, a scene, a dataset, a checkpoint) are checked
against their lists first, a refusal counted under ``names``. The API, the sockets and the UI
panels all call these methods, and nothing else of each other: this is the narrow interface
between the web side and the rest.
"""

from __future__ import annotations

import concurrent.futures
import threading
import time
from collections.abc import Callable, Sized
from dataclasses import replace
from typing import TYPE_CHECKING, Any, TypeVar

from studio import gcpauses
from studio.config import ServeConfig, SessionConfig
from studio.errors import InputError, StudioError
from studio.paths import choose
from studio.robot import list_robots
from studio.server import wire
from studio.server.commands import ControlCommand, PolicyCommand, RecordCommand, ReplayCommand
from studio.server.control import Action, Actor, Control
from studio.session import Session, open_sessions
from studio.sim import list_scenes

if TYPE_CHECKING:
    from studio.server.feed import FeedClient
    from studio.server.pairing import Pairing
    from studio.server.ui import StudioUI

T = TypeVar("T")


class Studio:
    """The running studio: its session and every action on it (see the module's docstring)."""

    def __init__(self, session_config: SessionConfig, serve: ServeConfig) -> None:
        self.serve_config = serve
        self.session_config = session_config
        self.control = Control()
        #: one session per robot of the scene (most scenes: one); ``session`` is the first's
        self.sessions: list[Session] = open_sessions(session_config)
        self.session: Session = self.sessions[0]
        # what a client may switch to: a listed robot or scene by name, or the one the operator
        # started with (its name -> the folder or path it came from)
        self.robots = {n: n for n in list_robots()}
        for s in self.sessions:
            self.robots.setdefault(s.spec.name, str(s.spec.root))
        self.scenes = {n: n for n in list_scenes()}
        self.scenes.setdefault(str(session_config.scene), str(session_config.scene))
        self._session_lock = threading.RLock()
        #: Every page or headset reading the feed, by client id (the feed's registry).
        self.feeds: dict[int, FeedClient] = {}
        #: The pages and headsets on WebRTC now, headsets and watchers (the front server's
        #: ``rtc.Peers``; none without one): they read the camera as the feed's clients do.
        self.rtc_peers: Sized = ()
        #: Every message a socket or endpoint rejected, by channel ("xr", "ui", "api/record", ...).
        self.rejected = wire.Rejections()
        self.looks: dict[int, list[float]] = {}  # yaw, pitch from drag-to-look (rad), by robot
        #: the robot each browser drives and sees through (its panel's choice), by actor key
        self.driving: dict[str, int] = {}
        self.rollouts: dict[int, Any] = {}  # robot -> studio.rollout.Rollout, while a policy is loaded
        self.training: Any = None  # studio.policy.train.TrainingJob started from the panel
        self.ui: StudioUI | None = None
        # how devices reach the studio (set by the front server): its address, LAN mode's codes
        self.url = ""
        self.pairing: Pairing | None = None
        self._next_client = 0
        self.gc = gcpauses.Pauses()  # the collector's pauses in this process, for /api/stats

    def new_client_id(self) -> int:
        """A number for a new page or headset, unique in this run."""
        n = self._next_client
        self._next_client += 1
        return n

    # -- lifecycle ------------------------------------------------------------------------
    def start(self) -> None:
        """Start the session. Sessions (their loop and camera threads) start from one worker,
        created here before the caller lowers its priority, so every loop keeps the normal one."""
        self._starter = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="session")
        self._starter.submit(lambda: None).result()
        for s in self.sessions:
            self._starter.submit(s.start).result()
            self._attach(s)

    def switch(self, actor: Actor | None, robot: str | None = None, scene: str | None = None) -> None:
        """Stop the current session and start one with another robot and/or scene, each named
        from ``robots`` / ``scenes`` (InputError ``robot_unknown`` / ``scene_unknown`` otherwise)."""
        self.control.allow(actor, Action.SWITCH)
        with self._session_lock:
            cfg = replace(
                self.session_config,
                robot=self._named("robot", robot, self.robots) or self.session_config.robot,
                scene=self._named("scene", scene, self.scenes) or self.session_config.scene,
            )
            new = open_sessions(cfg)  # raises before anything stops if the robot or scene is bad
            self._drop_rollout()
            for s in self.sessions:
                s.stop()
            for s in new:
                self._starter.submit(s.start).result()
                self._attach(s)
            self.sessions, self.session = new, new[0]
            self.session_config = cfg
            self.looks, self.driving = {}, {}
            for c in self.feeds.values():  # a browser's feed follows its panel (the first robot
                if c.actor is not None and c.actor.kind == "ui":  # again); a headset keeps its own
                    c.robot = 0
            if self.ui is not None:
                self.ui.build_scene(self.sessions)
            gcpauses.settle()  # the new session's long-lived objects out of the collector's way

    def stop(self) -> None:
        self.gc.close()
        self._drop_rollout()
        if self.training is not None:
            self.training.stop()
        for s in self.sessions:
            s.stop()

    def robot(self, robot: int) -> Session:
        """The session of the scene's ``robot``-th robot (InputError ``robot_index`` if none)."""
        if not 0 <= robot < len(self.sessions):
            self.rejected.add("names", "robot_index")
            raise InputError(
                f"robot_index: robot {robot} is not in this scene (it holds {len(self.sessions)})"
            )
        return self.sessions[robot]

    def robot_index(self, given: Any) -> int:
        """The robot a client names (a query value or a body field: an int or its digits; None:
        the first), checked against the scene's (InputError ``robot_index`` otherwise)."""
        if given is None:
            return 0
        try:
            k = -1 if isinstance(given, bool) else int(given)
        except (TypeError, ValueError):
            k = -1
        return self.robot(k).index

    def drive(self, actor: Actor, robot: int) -> None:
        """``actor`` (a browser) now drives and sees through ``robot``: its panel, its feed
        socket and its look pad act on that robot (choosing is not acting: no control needed)."""
        self.robot(robot)
        self.driving[actor.key] = robot
        for c in list(self.feeds.values()):
            if c.actor is not None and c.actor.key == actor.key:
                c.robot = robot
                c.event.set()

    def driven_by(self, actor: Actor | None) -> int:
        """The robot ``actor`` drives (the first unless it chose another, or the scene changed)."""
        k = 0 if actor is None else self.driving.get(actor.key, 0)
        return k if k < len(self.sessions) else 0

    def leave(self, actor: Actor) -> None:
        """A browser or headset is gone: it lets go of control and of its choice of robot."""
        self.driving.pop(actor.key, None)
        self.control.forget(actor)

    def _attach(self, session: Session) -> None:
        """Let the session's loop rest while nobody looks (no feed client, no WebRTC peer: the
        camera draws a frame every few ticks, so a resting loop would slow the feed of a page
        that only watches) and nothing records or replays. With
        several robots no loop rests: the world's time moves only as far as every robot's clock."""
        if len(self.sessions) > 1:
            session.loop.may_rest = None
            return
        session.loop.may_rest = lambda: (
            not self.feeds
            and not len(self.rtc_peers)
            and not (self.ui is not None and self.ui.panels)
            and not session.busy
            and not (self.rollouts.get(0) is not None and self.rollouts[0].state != "stopped")
        )

    def _named(self, kind: str, name: str | None, choices: dict[str, str]) -> str | None:
        """``choose`` a name a client gave (None: none given); a refusal is counted under
        ``names`` by its reason, whichever socket, endpoint or panel it came from."""
        return None if name is None else self._checked(lambda: choose(kind, name, choices))

    def _checked(self, check: Callable[[], T]) -> T:
        """``check()``; an InputError it raises (a name refused) is counted under ``names``."""
        try:
            return check()
        except InputError as e:
            self.rejected.add("names", wire.reason(e))
            raise

    # -- control --------------------------------------------------------------------------
    def control_command(
        self, actor: Actor | None, cmd: ControlCommand, to: str | None, robot: int = 0
    ) -> dict[str, Any]:
        """Take, release or hand over control of ``robot``; a take without a credential is a new
        API client (the answer holds its ``credential``)."""
        self.robot(robot)
        out: dict[str, Any] = {}
        if cmd is ControlCommand.TAKE:
            if actor is None:
                actor = self.control.issue("api", "API client {n}")
            self.control.take(actor, robot)
            out = {"key": actor.key, "credential": actor.credential}
        elif cmd is ControlCommand.RELEASE:
            self.control.allow(actor, Action.RELEASE, robot)
            assert actor is not None
            self.control.release(actor, robot)
        else:
            assert to is not None
            self.control.hand_over(actor, to, robot)
        return {**out, "control": self.holder(robot)}

    def allow_scene_replay(self, actor: Actor | None, robot: int = 0) -> None:
        """``actor`` may replay ``robot``'s take (control of it), and, a replay of a scene of
        several robots moving them all, no other browser or headset drives another of them."""
        self.control.allow(actor, Action.REPLAY, robot)
        for j, session in enumerate(self.sessions):
            h = self.control.holder_of(j)
            if j != robot and h is not None and (actor is None or h.key != actor.key):
                raise StudioError(
                    f"{h.label} drives robot {j + 1} ({session.spec.name}): a replay of "
                    "this scene would move it; replay when nobody else drives"
                )

    def holder(self, robot: int = 0) -> dict[str, str] | None:
        """Who controls ``robot`` (key and label), or None."""
        h = self.control.holder_of(robot)
        return None if h is None else {"key": h.key, "label": h.label}

    # -- recording ------------------------------------------------------------------------
    def record(
        self,
        actor: Actor | None,
        cmd: RecordCommand,
        task: str | None = None,
        dataset: str | None = None,
        robot: int = 0,
    ) -> dict[str, Any]:
        """Record panel, keyboard and API: status (anyone), start | stop | discard | rerecord |
        toggle, a task or a dataset (control of ``robot``); returns the status."""
        s = self.robot(robot)
        if cmd is not RecordCommand.STATUS or task is not None:
            self.control.allow(actor, Action.RECORD, robot)
        if dataset is not None:
            self.control.allow(actor, Action.DATASET, robot)
        rec = s.recorder
        # the name checked before anything changes: a refusal leaves the status as it was
        path = None if dataset is None else self._checked(lambda: s.data_root.dataset(dataset))
        if task is not None:
            rec.set_task(str(task)[:200])
        if path is not None and path != rec.root.resolve():
            rec.set_dataset(path)
        if cmd is RecordCommand.START:
            s.record_start()
        elif cmd is RecordCommand.STOP:
            rec.stop()
        elif cmd is RecordCommand.DISCARD:
            rec.discard()
        elif cmd is RecordCommand.RERECORD:
            rec.discard()
            s.record_start()
        elif cmd is RecordCommand.TOGGLE:
            if rec.status.state == "recording":
                rec.stop()
            else:
                s.record_start()
        return rec.status.as_dict()

    # -- replay ---------------------------------------------------------------------------
    def replay(
        self,
        actor: Actor | None,
        cmd: ReplayCommand,
        episode: int | None = None,
        frame: int | None = None,
        robot: int = 0,
    ) -> dict[str, Any]:
        """Replay panel and API: status (anyone); load an episode of ``robot``'s dataset, play,
        pause, seek to a frame, close (control of ``robot``; a load or play in a scene of several
        robots moves them all: :meth:`allow_scene_replay`). Every command but load acts on the
        scene's open replay, whichever robot's dataset it came from. Returns the status."""
        s = self.robot(robot)
        if cmd is not ReplayCommand.STATUS:
            if cmd in (ReplayCommand.LOAD, ReplayCommand.PLAY):
                self.allow_scene_replay(actor, robot)
            else:
                self.control.allow(actor, Action.REPLAY, robot)
        r = s.replaying
        if cmd is ReplayCommand.LOAD:
            if episode is None:
                raise InputError("type: episode (the number of the episode to load) is required")
            s.replay_open(episode)
        elif cmd is ReplayCommand.CLOSE:
            if r is not None:  # closing what is not open: nothing to do
                r.replay_close()
        elif cmd is not ReplayCommand.STATUS:
            if r is None or r.replayer is None:
                raise StudioError("no replay open: load an episode first")
            if cmd is ReplayCommand.PLAY:
                r.replay_play()
            elif cmd is ReplayCommand.PAUSE:
                r.replay_pause()
            else:
                if frame is None:
                    raise InputError("type: frame (the frame to go to) is required")
                r.replay_seek(min(frame, len(r.replayer) - 1))
        return self.replay_status(robot)

    def replay_status(self, robot: int = 0) -> dict[str, Any]:
        """The scene's open replay, if any: whose dataset, which episode, where, playing or not."""
        r = self.robot(robot).replaying
        rep = None if r is None else r.replayer
        if r is None or rep is None:
            return {"open": False}
        return {
            "open": True,
            "robot": r.index,  # whose dataset the episode came from
            "dataset": str(rep.dataset.root),
            "episode": rep.episode,
            "frame": rep.index,
            "frames": len(rep),
            "playing": rep.playing,
        }

    # -- policies -------------------------------------------------------------------------
    def _drop_rollout(self, robot: int | None = None) -> None:
        """Stop and forget ``robot``'s rollout (None: every robot's)."""
        for k in list(self.rollouts) if robot is None else [robot]:
            r = self.rollouts.pop(k, None)
            if r is not None:
                r.stop()

    def checkpoints(self, robot: int = 0) -> list[str]:
        """What ``robot`` can run: the policy its robot ships for this scene's task first
        (``robots/NAME/policies/TASK.pt``), then the checkpoints under the policies folder."""
        from studio.policy.files import list_checkpoints, shipped_policies

        session = self.robot(robot)
        shipped = shipped_policies(session.spec.root).get(session.config.scene_name)
        return [str(p) for p in ([shipped] if shipped else []) + list_checkpoints(self.serve_config.policies)]

    def policy(
        self,
        actor: Actor | None,
        cmd: PolicyCommand,
        checkpoint: str | None = None,
        m: float | None = None,
        steps: int | None = None,
        robot: int = 0,
    ) -> dict[str, Any]:
        """Policy panel and API: status (anyone), start | stop | reset | train | train_stop
        (control of ``robot``). Each robot runs a policy of its own (made for it: another robot's
        is refused); training, one at a time, learns from ``robot``'s dataset."""
        session = self.robot(robot)
        if cmd is not PolicyCommand.STATUS:
            training = cmd in (PolicyCommand.TRAIN, PolicyCommand.TRAIN_STOP)
            self.control.allow(actor, Action.TRAIN if training else Action.POLICY, robot)
        rollout = self.rollouts.get(robot)
        if cmd in (PolicyCommand.START, PolicyCommand.TRAIN):
            from studio.policy.files import require_torch

            require_torch()
        if cmd is PolicyCommand.START:
            if checkpoint is None and rollout is None:
                raise StudioError("choose a checkpoint to start")
            if checkpoint is not None:
                checkpoint = self._named("checkpoint", checkpoint, {c: c for c in self.checkpoints(robot)})
            if checkpoint is not None and (
                rollout is None
                or rollout.checkpoint != checkpoint
                or (m is not None and m != rollout.runner.aggregator.m)
            ):
                from studio.rollout import Rollout

                self._drop_rollout(robot)
                rollout = self.rollouts[robot] = Rollout(session, checkpoint, m=m)
            assert rollout is not None
            rollout.start()
        elif cmd is PolicyCommand.STOP:
            if rollout is not None:
                rollout.stop()
        elif cmd is PolicyCommand.RESET:
            if rollout is not None:
                rollout.reset()
        elif cmd is PolicyCommand.TRAIN:
            from studio.policy.train import TrainingJob

            if self.training is not None and self.training.running:
                raise StudioError(f"already training into {self.training.out}")
            dataset = session.recorder.root
            out = self.serve_config.policies / f"{dataset.name}-{time.strftime('%Y%m%d-%H%M%S')}"
            self.training = TrainingJob(dataset, out, int(steps or 2000))
        elif cmd is PolicyCommand.TRAIN_STOP and self.training is not None:
            self.training.stop()
        return self.policy_status(robot)

    def policy_status(self, robot: int = 0) -> dict[str, Any]:
        """The checkpoints, ``robot``'s rollout and the training."""
        rollout = self.rollouts.get(self.robot_index(robot))
        return {
            "checkpoints": self.checkpoints(robot),
            "rollout": rollout.status() if rollout is not None else None,
            "training": self.training.status() if self.training is not None else None,
        }

    # -- the look pad ---------------------------------------------------------------------
    def current_look(self, robot: int = 0) -> tuple[float, float]:
        """Where ``robot``'s neck points now (yaw, pitch), so the first drag starts from there."""
        loop = self.robot(robot).loop
        yaw, pitch, _ = loop.neck.look(loop.neck_angles())
        return yaw, pitch

    def set_look(self, actor: Actor | None, yaw: float, pitch: float, robot: int = 0) -> None:
        """Drag-to-look: head yaw (left positive) and pitch (down positive), rad, within the neck's reach."""
        loop = self.robot(robot).loop
        self.control.allow(actor, Action.LOOK, robot)
        # keep the accumulated angles inside what the neck can do, so dragging back responds at once
        yaw, pitch, _ = loop.neck.look(loop.set_look(yaw, pitch))
        self.looks[robot] = [yaw, pitch]

    def drag_look(self, actor: Actor | None, dx: float, dy: float, robot: int = 0) -> None:
        """A drag on the feed of (dx, dy) pixels turns the neck by ``look_gain`` rad a pixel."""
        g = self.serve_config.look_gain
        look = self.looks.get(robot)
        yaw, pitch = look if look is not None else self.current_look(robot)
        self.set_look(actor, yaw - g * dx, pitch + g * dy, robot)
