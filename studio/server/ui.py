"""The viser UI: the robot and scene drawn live, wrist gizmos, grip and control panels, status.

The 3-D scene is shared by every browser; the panels are per client (each sees whether it
controls or watches). Each viser client gets an identity from the gate (:mod:`studio.server.
control`), and everything it does passes the gate: a client that does not control cannot move
anything, its gizmo drags are undone and its buttons are refused with a notification.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections import Counter, deque
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np
import viser

from studio.errors import StudioError
from studio.frames import matrix_from_quat_wxyz, quat_wxyz_from_matrix
from studio.robot import SIDES
from studio.server import onboarding
from studio.server.commands import PolicyCommand, RecordCommand, ReplayCommand, parse
from studio.server.control import Action, Actor, Holder, Refused
from studio.session import Session
from studio.sim import robot_prefix

if TYPE_CHECKING:
    from studio.server.actions import Studio

log = logging.getLogger(__name__)
UPDATE_HZ = 30.0
STATUS_HZ = 2.0
HISTORY = 120


class _Errors:
    """The UI's updates go on when one fails (a browser that left mid-update, a panel gone), but
    no error passes silently: each kind is logged with its traceback the first time, then once
    every ``every`` seconds with how many there were; counts are kept per place."""

    def __init__(self, every: float = 30.0) -> None:
        self.every = every
        self.counts: Counter[str] = Counter()
        self._logged: dict[tuple[str, str], float] = {}

    @contextlib.contextmanager
    def __call__(self, where: str) -> Iterator[None]:
        try:
            yield
        except Exception as e:
            self.counts[where] += 1
            key, now = (where, type(e).__name__), time.monotonic()
            last = self._logged.get(key)
            if last is None or now - last > self.every:
                self._logged[key] = now
                log.warning(
                    "UI update %r failed (%d so far)", where, self.counts[where], exc_info=last is None
                )


class _ClientPanel:
    """One browser's panels."""

    def __init__(self, ui: StudioUI, client: viser.ClientHandle, actor: Actor) -> None:
        self.ui, self.client, self.actor = ui, client, actor
        gui = client.gui
        # A marker the injected overlay script reads to tie its feed socket to this viser client:
        # the credential proves it (only this client is shown it), the number is for people; the
        # robot is the one whose feed it shows.
        self.marker = gui.add_html(self._marker())
        with gui.add_folder("Control"):
            # a scene of several robots: which one this browser drives and sees through
            self.drive = gui.add_dropdown("Drive", ["1"], initial_value="1")
            self._show_robots()
            self.who = gui.add_markdown("")
            self.take = gui.add_button("Take control", icon=viser.Icon.HAND_STOP)
            self.grips: dict[str, Any] = {s: gui.add_slider(f"Grip {s}", 0.0, 1.0, 0.05, 0.0) for s in SIDES}
            self.reset_look = gui.add_button("Look straight ahead")
        with gui.add_folder("Robot and scene"):
            # by name, from the server's lists (STUDIO_ROBOTS_PATH's and the built-in robots, the
            # scenes, and the ones the studio started with): it takes nothing else
            s = ui.studio.session
            self.robot = gui.add_dropdown("Robot", list(ui.studio.robots), initial_value=s.spec.name)
            self.scene = gui.add_dropdown("Scene", list(ui.studio.scenes), initial_value=str(s.config.scene))
        with gui.add_folder("Record"):
            rec = ui.studio.session.recorder.status
            self.rec_status = gui.add_markdown("")
            self.rec_task = gui.add_text("Task", rec.task)
            self.rec_dataset = gui.add_text("Dataset", rec.dataset)
            self.rec_buttons = gui.add_button_group("Episode", ["Start", "Stop", "Discard", "Re-record"])
            gui.add_markdown(
                "Keys: **R** start / stop and save, **X** discard, **N** discard and record again. "
                "On a headset: hold both palms up, hands open, for a second to end and save."
            )
        replaying = ui.studio.session.replaying  # the scene's open replay, whichever robot's dataset
        with gui.add_folder("Replay", expand_by_default=replaying is not None):
            self.rep_episode = gui.add_number("Episode", 0, min=0, step=1)
            self.rep_buttons = gui.add_button_group("Replay", ["Load", "Play", "Pause", "Close"])
            self.rep_frame = gui.add_slider("Frame", 0, 1, 1, 0)
            self.rep_info = gui.add_markdown("Load an episode of the dataset to replay it.")
            self.rep_image = gui.add_image(
                np.zeros((24, 64, 3), np.uint8), label="Recorded feed", format="jpeg"
            )
            self.rep_shown = -1
            if replaying is not None and replaying.replayer is not None:
                self.rep_frame.max = max(1, len(replaying.replayer) - 1)
        with gui.add_folder("Policy", expand_by_default=False):
            ckpts = ui.studio.checkpoints(self.k)
            self.pol_ckpt = gui.add_dropdown(
                "Checkpoint", ckpts or ["(none)"], initial_value=(ckpts or ["(none)"])[0]
            )
            self.pol_m = gui.add_number("Aggregation m", 0.01, min=-1.0, max=1.0, step=0.005)
            self.pol_buttons = gui.add_button_group("Rollout", ["Start policy", "Stop policy", "Reset scene"])
            self.pol_refresh = gui.add_button("Refresh checkpoints")
            self.pol_status = gui.add_markdown(
                "No policy running. Train one below, or put checkpoints under `policies/`."
            )
            self.pol_steps = gui.add_number("Training steps", 2000, min=10, step=100)
            self.pol_train = gui.add_button_group("Train on the dataset", ["Train", "Stop training"])
            self.pol_plot = gui.add_uplot(
                data=(np.zeros(1), np.zeros(1)),
                series=({"label": "step"}, {"label": "loss", "stroke": "#1c7ed6", "width": 2}),
                title="Training loss",
                scales={"x": {"time": False}, "y": {"distr": 3}},
                aspect=2.0,
            )
            self.pol_shown = (-1, -1)
        with gui.add_folder("Status"):
            self.status = gui.add_markdown("")
            self.plot = gui.add_uplot(
                data=(np.zeros(1), np.zeros(1), np.zeros(1)),
                series=(
                    {"label": "s"},
                    {"label": "loop Hz", "stroke": "#2b8a3e", "width": 2},
                    {"label": "feed latency ms", "stroke": "#c92a2a", "width": 2, "scale": "ms"},
                ),
                title="Loop rate and feed latency",
                scales={"x": {"time": False}, "ms": {"auto": True}},
                axes=(
                    {},
                    {"label": "Hz"},
                    {"scale": "ms", "side": 1, "label": "ms", "grid": {"show": False}},
                ),
                aspect=2.0,
            )
        self.pair: tuple[Any, Any] | None = None
        if ui.studio.pairing is not None:
            with gui.add_folder("Headset (LAN)", expand_by_default=False):
                url = ui.pairing_url()
                self.pair = (
                    gui.add_markdown(_pair_text(url)),
                    gui.add_image(onboarding.qr_image(url), format="png"),
                )

        @self.take.on_click
        def _(_: Any) -> None:
            self._guarded(lambda: ui.studio.control.take(actor, self.k))

        @self.reset_look.on_click
        def _(_: Any) -> None:
            self._guarded(lambda: ui.studio.set_look(actor, 0.0, 0.0, self.k))

        self.drive.on_update(lambda ev: self._drive(ev))

        for side, slider in self.grips.items():
            slider.on_update(lambda ev, side=side: self._grip(side, ev))
        self.rec_buttons.on_click(lambda ev: self._record(ev))
        self.rep_buttons.on_click(lambda ev: self._replay(ev))
        self.rep_frame.on_update(lambda ev: self._scrub(ev))
        self.pol_buttons.on_click(lambda ev: self._policy(ev.target.value))
        self.pol_train.on_click(lambda ev: self._policy(ev.target.value))
        self.pol_refresh.on_click(lambda _: self.show_checkpoints())
        self.robot.on_update(lambda _: self._switch(robot=self.robot.value))
        self.scene.on_update(lambda _: self._switch(scene=self.scene.value))
        self.refresh()

    @property
    def k(self) -> int:
        """The robot of the scene this browser drives."""
        return self.ui.studio.driven_by(self.actor)

    @property
    def session(self) -> Session:
        return self.ui.studio.sessions[self.k]

    def _marker(self) -> str:
        return (
            f'<span id="studio-client" data-client="{self.client.client_id}" '
            f'data-credential="{self.actor.credential}" data-robot="{self.k}"></span>'
        )

    def _show_robots(self) -> None:
        """The Drive dropdown: the scene's robots (shown only when it holds several)."""
        sessions = self.ui.studio.sessions
        options = [f"{i + 1}: {s.spec.name}" for i, s in enumerate(sessions)]
        self.drive.options = options
        self.drive.value = options[self.k]  # type: ignore[misc]
        self.drive.visible = len(sessions) > 1

    def _drive(self, ev: Any) -> None:
        if ev.client is None:  # our own update
            return
        options = list(self.drive.options)
        k = options.index(self.drive.value) if self.drive.value in options else 0
        if k != self.k:
            self._guarded(lambda: self.ui.studio.drive(self.actor, k))
            self.robot_changed()

    def robot_changed(self) -> None:
        """The robot this browser drives changed (its choice, or a new scene): panels follow."""
        self._show_robots()
        self.marker.content = self._marker()
        self.refresh()
        loop = self.session.loop
        for side, slider in self.grips.items():
            g = loop.grip(side)
            slider.value = 0.0 if g is None else g
        self.rec_dataset.value = self.session.recorder.status.dataset  # type: ignore[misc]
        self.show_checkpoints()  # the policies its robot ships for this task

    def show_pairing(self, url: str) -> None:
        if self.pair is not None:
            self.pair[0].content = _pair_text(url)
            self.pair[1].image = onboarding.qr_image(url)

    def _guarded(self, fn: Any, action: Action | None = None) -> bool:
        """Run ``fn`` if the gate lets this client do ``action`` (or what ``fn`` asks the gate)."""
        try:
            if action is not None:
                self.ui.studio.control.allow(self.actor, action, self.k)
            fn()
        except Refused:
            self.client.add_notification(
                "Watching", "Take control first.", auto_close_seconds=3.0, color="yellow"
            )
            return False
        except (StudioError, ValueError) as e:
            self.client.add_notification("Error", str(e), color="red", auto_close_seconds=8.0)
            return False
        return True

    def _grip(self, side: str, ev: Any) -> None:
        if ev.client is None:  # our own programmatic update
            return
        value = float(self.grips[side].value)
        loop = self.session.loop
        if not self._guarded(lambda: loop.set_grip(side, value), Action.GRIP):
            current = loop.grip(side)
            self.grips[side].value = 0.0 if current is None else current

    def _record(self, ev: Any) -> None:
        cmd = {
            "Start": RecordCommand.START,
            "Stop": RecordCommand.STOP,
            "Discard": RecordCommand.DISCARD,
            "Re-record": RecordCommand.RERECORD,
        }[ev.target.value]
        task, dataset, k = self.rec_task.value, self.rec_dataset.value, self.k
        rec = self.ui.studio.sessions[k].recorder.status
        self._guarded(
            lambda: self.ui.studio.record(
                self.actor,
                cmd,
                task=task if task != rec.task else None,
                dataset=dataset if dataset != rec.dataset else None,
                robot=k,
            )
        )
        self.rec_dataset.value = rec.dataset  # type: ignore[misc]  # where it records now

    def _replay(self, ev: Any) -> None:
        # Load: an episode of the dataset of the robot this browser drives; the rest: the
        # scene's open replay (in a scene of several robots it moves them all)
        cmd = parse(ReplayCommand, str(ev.target.value).lower())
        episode = int(self.rep_episode.value) if cmd is ReplayCommand.LOAD else None
        self._guarded(lambda: self.ui.studio.replay(self.actor, cmd, episode=episode, robot=self.k))

    def _policy(self, what: str) -> None:
        studio = self.ui.studio
        ckpt = None if self.pol_ckpt.value == "(none)" else str(self.pol_ckpt.value)
        cmd = {
            "Start policy": PolicyCommand.START,
            "Stop policy": PolicyCommand.STOP,
            "Reset scene": PolicyCommand.RESET,
            "Train": PolicyCommand.TRAIN,
            "Stop training": PolicyCommand.TRAIN_STOP,
        }[what]
        self._guarded(
            lambda: studio.policy(
                self.actor, cmd, ckpt, float(self.pol_m.value), int(self.pol_steps.value), self.k
            )
        )
        self.show_policy(studio.policy_status(self.k))

    def show_checkpoints(self) -> None:
        ckpts = self.ui.studio.checkpoints(self.k) or ["(none)"]
        current = self.pol_ckpt.value
        self.pol_ckpt.options = ckpts
        if current not in ckpts:
            self.pol_ckpt.value = ckpts[0]  # type: ignore[misc]

    def show_policy(self, st: dict[str, Any]) -> None:
        """The rollout's and the training's state, and the loss curve while training."""
        lines = []
        r = st["rollout"]
        if r is not None:
            who = {
                "running": "**policy drives**",
                "takeover": "**operator took over** (recording a correction)",
            }
            lines.append(
                f"{who.get(r['state'], 'stopped')} · `{Path(r['checkpoint']).parent.name}/{Path(r['checkpoint']).name}`"
            )
            lines.append(
                f"steps {r['steps']} · {r['policy_hz']:.1f} Hz · inference {r['inference_ms']:.1f} ms · corrections {r['corrections']}"
            )
            if r["error"]:
                lines.append(f"**Error:** {r['error']}")
        t = st["training"]
        if t is not None:
            state = "training" if t["running"] else ("trained" if t["exit_code"] == 0 else "training failed")
            loss = "" if t["loss"] is None else f" · loss {t['loss']:.4f}"
            lines.append(f"{state}: step {t['step']} / {t['steps']}{loss} · `{t['out']}`")
            if t["error"] and not t["running"] and t["exit_code"]:
                lines.append(f"**Error:** {t['error']}")
            job = self.ui.studio.training
            key = (id(job), t["step"])
            if job is not None and key != self.pol_shown:
                self.pol_shown = key
                h = job.history()
                if h:
                    self.pol_plot.data = (np.array([x["step"] for x in h]), np.array([x["loss"] for x in h]))
            if (
                not t["running"]
                and t["exit_code"] == 0
                and str(Path(t["out"]) / "last.pt") not in self.pol_ckpt.options
            ):
                self.show_checkpoints()
        self.pol_status.content = "  \n".join(lines) if lines else "No policy running."

    def _scrub(self, ev: Any) -> None:
        s = self.session.replaying
        if ev.client is None or s is None or s.replayer is None:
            return
        index = int(self.rep_frame.value)
        if index != s.replayer.index:
            self._guarded(
                lambda: self.ui.studio.replay(self.actor, ReplayCommand.SEEK, frame=index, robot=self.k)
            )

    def show_replay(self) -> None:
        """Follow the replay: frame slider and the recorded image beside the live feed."""
        s = self.session.replaying
        rep = None if s is None else s.replayer
        if s is None or rep is None or rep.index == self.rep_shown or not s.replay_feed:
            return
        i = min(rep.index, len(s.replay_feed) - 1)
        self.rep_shown = rep.index
        img = cv2.imdecode(np.frombuffer(s.replay_feed[i], np.uint8), cv2.IMREAD_COLOR)
        if img is not None:
            self.rep_image.image = img[:, :, ::-1]
        self.rep_frame.value = i  # type: ignore[misc]
        self.rep_info.content = f"Episode **{rep.episode}**: frame {i + 1} / {len(rep)} ({'playing' if rep.playing else 'paused'})"

    def show_recorder(self, st: dict[str, Any], messages: list[str]) -> None:
        state = "**recording**" if st["state"] == "recording" else "idle"
        lines = [
            f"{state} · episodes saved **{st['episodes']}**"
            + (f" · saving {st['saving']}" if st["saving"] else ""),
            f"frames {st['frames']}" + (f" · dropped {st['dropped']}" if st["dropped"] else ""),
            f"`{st['dataset']}`",
        ]
        if st["error"]:
            lines.append(f"**Error:** {st['error']}")
        self.rec_status.content = "  \n".join(lines)
        for m in messages:
            bad = "not saved" in m or "could not" in m or "cannot" in m
            self.client.add_notification(
                "Recording", m, color="red" if bad else "blue", auto_close_seconds=12.0 if bad else 4.0
            )

    def _switch(self, robot: str | None = None, scene: str | None = None) -> None:
        s = self.ui.studio.session
        if (robot is None or robot == s.spec.name) and (scene is None or scene == str(s.config.scene)):
            return
        if not self._guarded(lambda: None, Action.SWITCH):
            self._show(s)
            return
        note = self.client.add_notification(
            "Switching",
            f"Loading {robot or s.spec.name} in {scene or s.config.scene}",
            loading=True,
            with_close_button=False,
        )
        try:
            self.ui.studio.switch(self.actor, robot=robot, scene=scene)
        except StudioError as e:
            self.client.add_notification("Could not switch", str(e), color="red", auto_close_seconds=10.0)
            self._show(s)
        finally:
            note.remove()

    def _show(self, s: Session) -> None:
        """Put the dropdowns back to what runs."""
        self.robot.value = s.spec.name  # type: ignore[misc]
        self.scene.value = str(s.config.scene)  # type: ignore[misc]

    def refresh(self) -> None:
        """Who controls the robot this browser drives."""
        key, k = self.actor.key, self.k
        holder: Holder | None = self.ui.studio.control.holder_of(k)
        robot = (
            "the robot" if len(self.ui.studio.sessions) < 2 else f"robot {k + 1} ({self.session.spec.name})"
        )
        if holder is None:
            self.who.content = f"**Nobody controls {robot}.**"
        elif holder.key == key:
            self.who.content = f"**You control {robot}.**"
        else:
            self.who.content = f"**Watching:** {holder.label} controls {robot}."
        self.take.disabled = holder is not None and holder.key == key
        for slider in self.grips.values():
            slider.disabled = holder is None or holder.key != key


def _pair_text(url: str) -> str:
    return f"Scan with the headset, or open `{url}` (signs in one device, once)"


class StudioUI:
    """Builds the shared scene, the per-client panels, and keeps both live."""

    def __init__(self, server: viser.ViserServer, studio: Studio) -> None:
        self.server, self.studio = server, studio
        self.panels: dict[int, _ClientPanel] = {}
        self.actors: dict[int, Actor] = {}  # viser client id -> the identity the gate issued
        self.errors = _Errors()  # what failed in the updates, logged and counted
        self._pair_code: str | None = None
        if studio.pairing is not None:
            studio.pairing.on_redeem(self._paired)
        self._lock = threading.RLock()
        self._handles: list[Any] = []
        self._gizmo_active: dict[tuple[int, str], float] = {}
        self._history: deque[tuple[float, float, float]] = deque(maxlen=HISTORY)
        self._t0 = time.time()
        self._replay_shown_at = 0.0
        self._replay_seen: Any = None  # the replay the panels were last set up for
        server.scene.set_up_direction("+z")
        server.scene.add_grid("/grid", width=6, height=6, cell_size=0.25, section_size=1.0)
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)
        studio.control.on_change(self._control_changed)
        self._stop = threading.Event()
        threading.Thread(target=self._update_loop, name="viser-update", daemon=True).start()

    # -- clients ---------------------------------------------------------------------------
    def _connect(self, client: viser.ClientHandle) -> None:
        client.camera.position = (1.9, -1.4, 1.9)
        client.camera.look_at = (0.35, 0.0, 1.05)
        actor = self.studio.control.issue("ui", "browser {n}", client.client_id)
        self.studio.control.claim_if_free(actor)
        with self._lock:
            self.actors[client.client_id] = actor
            self.panels[client.client_id] = _ClientPanel(self, client, actor)

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self.panels.pop(client.client_id, None)
            actor = self.actors.pop(client.client_id, None)
        if actor is not None:
            self.studio.leave(actor)

    def pairing_url(self) -> str:
        """The headset page's URL with the pairing code every panel shows (one at a time)."""
        assert self.studio.pairing is not None
        with self._lock:
            if self._pair_code is None:
                self._pair_code = self.studio.pairing.code()
            return f"{self.studio.url}xr/?token={self._pair_code}"

    def _paired(self, code: str) -> None:
        """A code was spent: if it was the panels' one, they show a fresh one."""
        with self._lock:
            if code != self._pair_code:
                return
            self._pair_code = None
        url = self.pairing_url()
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("show_pairing"):
                p.show_pairing(url)

    def _control_changed(self) -> None:
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("refresh"):
                p.refresh()

    # -- scene -----------------------------------------------------------------------------
    def build_scene(self, sessions: list[Session]) -> None:
        """(Re)create the scene: its bodies (every robot's: they share one world) and each robot's
        wrist gizmos and camera frustum."""
        with self._lock:
            for h in self._handles:
                with self.errors("remove"):
                    h.remove()
            self._handles.clear()
            self.sessions = sessions
            self.session = session = sessions[0]
            pos, quat = session.body_poses()
            self._bodies = [
                self.server.scene.add_mesh_trimesh(f"/world/{m.body}", m.mesh, position=p, wxyz=q)
                for m, p, q in zip(session.meshes, pos, quat, strict=True)
            ]
            self._handles += self._bodies
            self._sent_pos, self._sent_quat = pos.copy(), quat.copy()
            self._sent_cloth = session.cloth_vertices()
            self._cloths = [
                self.server.scene.add_mesh_simple(
                    f"/world/cloth/{c.name}",
                    v,
                    c.faces,
                    color=c.rgba[:3],
                    side="double",
                )
                for c, v in zip(session.cloths, self._sent_cloth, strict=True)
            ]
            self._handles += self._cloths
            self._gizmos: dict[tuple[int, str], Any] = {}  # by robot and side
            self._frustums = []
            for r, sr in enumerate(sessions):
                prefix = robot_prefix(r)
                targets = sr.loop.targets
                for k, side in enumerate(SIDES):
                    g = self.server.scene.add_transform_controls(
                        f"/targets/{prefix}{side}",
                        scale=0.16,
                        line_width=3.0,
                        depth_test=False,
                        position=targets[k, :3, 3],
                        wxyz=quat_wxyz_from_matrix(targets[k, :3, :3]),
                    )
                    g.on_update(self._gizmo_callback(r, side))
                    self._gizmos[r, side] = g
                    self._handles.append(g)
                cam = sr.spec.camera
                f = self.server.scene.add_camera_frustum(
                    f"/{prefix}head_camera",
                    fov=np.radians(cam.fovy_deg),
                    aspect=cam.width / cam.height,
                    scale=0.12,
                    color=(30, 110, 220),
                )
                self._frustums.append(f)
                self._handles.append(f)
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("robot_changed"):
                p.robot_changed()

    def _gizmo_callback(self, robot: int, side: str) -> Any:
        def cb(ev: Any) -> None:
            self._gizmo(robot, side, ev)

        return cb

    def _gizmo(self, robot: int, side: str, ev: Any) -> None:
        if ev.client is None:
            return
        loop = self.sessions[robot].loop
        k = SIDES.index(side)
        if not self.studio.control.may(self.actors.get(ev.client.client_id), Action.ARMS, robot):
            if ev.phase == "start":
                ev.client.add_notification(
                    "Watching", "Take control to move the arms.", auto_close_seconds=3.0, color="yellow"
                )
            T = loop.targets[k]  # undo the drag
            ev.target.position, ev.target.wxyz = T[:3, 3], quat_wxyz_from_matrix(T[:3, :3])
            return
        self._gizmo_active[robot, side] = time.perf_counter()
        T = loop.goals  # the other arm keeps going where it was going
        T[k, :3, :3] = matrix_from_quat_wxyz(np.asarray(ev.target.wxyz))
        T[k, :3, 3] = np.asarray(ev.target.position)
        with loop.lock:
            loop.set_targets(T)

    def _update_loop(self) -> None:
        period = 1.0 / UPDATE_HZ
        next_status = 0.0
        while not self._stop.is_set():
            t0 = time.perf_counter()
            if not self.panels:  # nobody looks at the 3-D view
                self._stop.wait(0.2)
                continue
            with self.errors("update_scene"):
                self._update_scene()
            with self.errors("update_replay"):
                self._update_replay()
            if t0 >= next_status:
                next_status = t0 + 1.0 / STATUS_HZ
                with self.errors("update_status"):
                    self._update_status()
            self._stop.wait(max(0.0, period - (time.perf_counter() - t0)))

    def _update_scene(self) -> None:
        with self._lock:
            s = self.session
            pos, quat = s.body_poses()
            eyes = [(sr.site_pose(sr.spec.camera.site), sr.loop.targets) for sr in self.sessions]
            # only bodies that moved: most of the scene is static most of the time
            moved = np.flatnonzero(
                (np.abs(pos - self._sent_pos).max(1) > 1e-4) | (np.abs(quat - self._sent_quat).max(1) > 1e-4)
            )
            self._sent_pos[moved], self._sent_quat[moved] = pos[moved], quat[moved]
            cloths = s.cloth_vertices()
            with self.server.atomic():
                for i in moved:
                    self._bodies[i].position, self._bodies[i].wxyz = pos[i], quat[i]
                for k, v in enumerate(cloths):  # a cloth's vertices move one by one
                    if np.abs(v - self._sent_cloth[k]).max() > 1e-4:
                        self._cloths[k].vertices = v.astype(np.float32)
                        self._sent_cloth[k] = v
                now = time.perf_counter()
                for r, (cam_T, targets) in enumerate(eyes):
                    # viser frustums look along +z with +y down: turn the site frame (x fwd, z up)
                    R = cam_T[:3, :3] @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
                    f = self._frustums[r]
                    f.position, f.wxyz = cam_T[:3, 3], quat_wxyz_from_matrix(R)
                    for k, side in enumerate(SIDES):
                        if now - self._gizmo_active.get((r, side), 0.0) > 0.5:  # follow, unless dragged
                            g = self._gizmos[r, side]
                            g.position, g.wxyz = targets[k, :3, 3], quat_wxyz_from_matrix(targets[k, :3, :3])

    def replay_loaded(self, rep: Any) -> None:
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("replay_loaded"):
                p.rep_shown = -1
                if rep is not None:
                    p.rep_frame.max = max(1, len(rep) - 1)
                    p.rep_frame.value = 0  # type: ignore[misc]
                else:
                    p.rep_info.content = "Replay closed: teleoperation resumed."

    def _update_replay(self) -> None:
        s = self.studio.session.replaying
        rep = None if s is None else s.replayer
        if rep is not self._replay_seen:  # loaded or closed, from a panel or the API
            self._replay_seen = rep
            self.replay_loaded(rep)
        if rep is None:
            return
        now = time.perf_counter()
        if now - self._replay_shown_at < 0.1:  # the recorded image at 10 Hz
            return
        self._replay_shown_at = now
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            p.show_replay()

    def _update_status(self) -> None:
        recs = [(s.recorder.status.as_dict(), s.recorder.take_messages()) for s in self.studio.sessions]
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("show_recorder"):
                p.show_recorder(*recs[min(p.k, len(recs) - 1)])
        if self.studio.rollouts or self.studio.training is not None:
            pst = [self.studio.policy_status(k) for k in range(len(self.studio.sessions))]
            for p in panels:
                with self.errors("show_policy"):
                    p.show_policy(pst[min(p.k, len(pst) - 1)])
        st = self.studio.session.stats()
        lat = [c.stats()["latency_ms_p50"] for c in self.studio.feeds.values()]
        lat_v = (
            float(np.median([x for x in lat if x is not None])) if any(x is not None for x in lat) else 0.0
        )
        self._history.append((time.time() - self._t0, float(st["loop_hz"]), lat_v))
        h = np.array(self._history)
        data = (h[:, 0], h[:, 1], h[:, 2])
        text = (
            f"loop **{st['loop_hz']} Hz**, tick p50 {st['tick_ms_p50']} ms, p99 {st['tick_ms_p99']} ms  \n"
            f"camera {st['render_hz']} Hz; feed clients {len(self.studio.feeds)}, latency p50 {lat_v:.1f} ms  \n"
            f"rejected inputs: {sum(st['rejected_inputs'].values()) if st['rejected_inputs'] else 0}, "
            f"messages: {self.studio.rejected.total()}"
        )
        with self._lock:
            panels = list(self.panels.values())
        for p in panels:
            with self.errors("status"):
                p.status.content = text
                p.plot.data = data

    def stop(self) -> None:
        self._stop.set()
