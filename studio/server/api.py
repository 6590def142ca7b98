"""The JSON API under ``/api/``: what the studio is doing, and the actions a script may take.

GET routes read (health, state, stats, the connected browsers, the robot's meshes, the recorder,
the replay, policies, who controls); POST routes act (``/api/record``, ``/api/replay``,
``/api/policy``, ``/api/control``):
the body goes through the one decoder into typed arguments (400 with the reason otherwise), then
to :class:`~studio.server.actions.Studio`'s action as the actor whose credential the request
carries (header ``X-Studio-Credential``), off the event loop: 403 when the gate refuses, 400
"refused" when the action or the disk does. In a scene of several robots, ``robot`` (a query
parameter of the GETs, a field of the POSTs; 0 by default) says which one.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from typing import Any

import viser
from aiohttp import web

from studio.errors import InputError, StudioError
from studio.geometry import mesh_payload
from studio.server import wire
from studio.server.actions import Studio
from studio.server.commands import ControlCommand, PolicyCommand, RecordCommand, ReplayCommand, parse
from studio.server.control import Refused
from studio.server.headset import Headsets
from studio.server.replies import CREDENTIAL_HEADER, bad_request, read_body, refused


class Api:
    """The ``/api/`` routes, over the studio's actions and what the front server knows."""

    def __init__(
        self, studio: Studio, headsets: Headsets, viser_server: Callable[[], viser.ViserServer]
    ) -> None:
        self.studio = studio
        self.headsets = headsets
        self._viser = viser_server

    def add_routes(self, router: web.UrlDispatcher) -> None:
        router.add_get("/api/health", self.health)
        router.add_get("/api/state", self.state)
        router.add_get("/api/stats", self.stats)
        router.add_get("/api/meshes", self.meshes)
        router.add_get("/api/clients", self.clients)
        router.add_get("/api/record", self.record)
        router.add_post("/api/record", self.record)
        router.add_get("/api/replay", self.replay)
        router.add_post("/api/replay", self.replay)
        router.add_get("/api/policy", self.policy)
        router.add_post("/api/policy", self.policy)
        router.add_get("/api/control", self.control)
        router.add_post("/api/control", self.control)

    async def health(self, request: web.Request) -> web.Response:
        s = self.studio.session
        return web.json_response(
            {
                "ok": s.camera.error is None,
                "robot": s.spec.name,
                "scene": str(s.config.scene),
                "uptime_s": round(time.time() - s.started_at, 1),
            }
        )

    def _robot(self, request: web.Request) -> int:
        """``?robot=K`` (InputError ``robot_index`` unless the scene holds it)."""
        return self.studio.robot_index(request.query.get("robot"))

    async def state(self, request: web.Request) -> web.Response:
        try:
            k = self._robot(request)
        except InputError as e:
            return bad_request(self.studio.rejected, request, e)
        st = self.studio.sessions[k].state()
        st["control"] = self.studio.holder(k)
        st["robot_index"] = k
        st["robots"] = [s.spec.name for s in self.studio.sessions]
        return web.json_response(st)

    async def stats(self, request: web.Request) -> web.Response:
        studio = self.studio
        try:
            st = studio.sessions[self._robot(request)].stats()
        except InputError as e:
            return bad_request(studio.rejected, request, e)
        st["clients"] = [c.stats() for c in studio.feeds.values()]
        st["xr"] = self.headsets.stats()
        st["rejected"] = studio.rejected.as_dict()
        st["rtc"] = self.headsets.rtc.stats()  # the WebRTC watchers, and every peer's video encoder
        st["xr_rejected"] = studio.rejected.of("xr")  # the headsets', as before
        st["refused"] = studio.control.refused.as_dict()  # actions the gate refused, by action
        st["viser_clients"] = len(self._viser().get_clients())
        st["ui_errors"] = dict(studio.ui.errors.counts) if studio.ui is not None else {}  # logged too
        st.update(studio.gc.stats())
        return web.json_response(st)

    async def clients(self, request: web.Request) -> web.Response:
        """Connected browsers: who controls, and what each one's 3-D view camera sees."""
        out = []
        holder = self.studio.holder()
        for cid, c in self._viser().get_clients().items():
            cam = c.camera
            out.append(
                {
                    "client": cid,
                    "controls": holder is not None and holder["key"] == f"ui:{cid}",
                    "camera": {
                        "position": cam.position.tolist(),
                        "wxyz": cam.wxyz.tolist(),
                        "look_at": cam.look_at.tolist(),
                        "fov": float(cam.fov),
                        "aspect": float(cam.aspect),
                        "image_width": int(cam.image_width),
                        "image_height": int(cam.image_height),
                    },
                }
            )
        return web.json_response({"clients": out, "control": holder})

    async def meshes(self, request: web.Request) -> web.Response:
        """Body meshes (body frame) and current poses, for pages that draw the robot themselves."""
        s = self.studio.session
        pos, quat = s.body_poses()
        bodies = mesh_payload(s.meshes, pos, quat)
        return web.json_response({"robot": s.spec.name, "bodies": bodies})

    async def record(self, request: web.Request) -> web.Response:
        """GET: the recorder's status. POST {"cmd": ..., "task"?: ..., "dataset"?: ...}."""
        if request.method == "GET":
            try:
                k = self._robot(request)
            except InputError as e:
                return bad_request(self.studio.rejected, request, e)
            return web.json_response(self.studio.sessions[k].recorder.status.as_dict())
        return await self._act(
            request,
            lambda body: (
                parse(RecordCommand, wire.text(body, "cmd", "status")),
                wire.text(body, "task", None),
                wire.text(body, "dataset", None),
                wire.integer(body, "robot", 0, minimum=0),
            ),
            self.studio.record,
        )

    async def replay(self, request: web.Request) -> web.Response:
        """GET: the scene's open replay. POST {"cmd": load|play|pause|seek|close, "episode"?: N
        (load: of robot K's dataset), "frame"?: N (seek), "robot"?: K}."""
        if request.method == "GET":
            try:
                k = self._robot(request)
            except InputError as e:
                return bad_request(self.studio.rejected, request, e)
            return web.json_response(self.studio.replay_status(k))
        return await self._act(
            request,
            lambda body: (
                parse(ReplayCommand, wire.text(body, "cmd", "status")),
                wire.integer(body, "episode", None, minimum=0),
                wire.integer(body, "frame", None, minimum=0),
                wire.integer(body, "robot", 0, minimum=0),
            ),
            self.studio.replay,
        )

    async def policy(self, request: web.Request) -> web.Response:
        """GET (``?robot=K``): checkpoints, robot K's rollout and the training's status. POST
        {"cmd": start|stop|reset|train|train_stop, "checkpoint"?: path, "m"?: float, "steps"?:
        int, "robot"?: K}."""
        if request.method == "GET":
            try:
                k = self._robot(request)
            except InputError as e:
                return bad_request(self.studio.rejected, request, e)
            return web.json_response(await asyncio.to_thread(self.studio.policy_status, k))
        return await self._act(
            request,
            lambda body: (
                parse(PolicyCommand, wire.text(body, "cmd", "status")),
                wire.text(body, "checkpoint", None, max_len=4096),
                wire.number(body, "m", None),
                wire.integer(body, "steps", None, minimum=1),
                wire.integer(body, "robot", 0, minimum=0),
            ),
            self.studio.policy,
        )

    async def control(self, request: web.Request) -> web.Response:
        """GET: who controls. POST {"cmd": "take" | "release" | "hand_over", "to"?: key}: take
        (without a credential, as a new API client: the answer holds its ``credential`` for the
        X-Studio-Credential header), give up, or hand control to another client."""
        if request.method == "GET":
            try:
                k = self._robot(request)
            except InputError as e:
                return bad_request(self.studio.rejected, request, e)
            return web.json_response({"control": self.studio.holder(k)})

        def read(body: dict[str, Any]) -> tuple[ControlCommand, str | None, int]:
            cmd = parse(ControlCommand, wire.text(body, "cmd"))
            to = wire.text(body, "to", None, max_len=64)
            if cmd is ControlCommand.HAND_OVER and to is None:
                raise InputError("type: to (the key of the client to hand control to) is required")
            return cmd, to, wire.integer(body, "robot", 0, minimum=0)

        return await self._act(request, read, self.studio.control_command)

    async def _act(
        self,
        request: web.Request,
        read: Callable[[dict[str, Any]], tuple[Any, ...]],
        action: Callable[..., dict[str, Any]],
    ) -> web.Response:
        """A POST that acts: its body through the one decoder, ``read`` into the action's
        arguments (400 on bad input), then ``action(actor, *args)`` off the event loop, the actor
        being whose credential the request carries: 403 when the gate refuses, 400 "refused" when
        the action refuses or the disk does; answered with its status."""
        rejected = self.studio.rejected
        try:
            args = read(await read_body(request))
        except InputError as e:
            return bad_request(rejected, request, e)
        actor = self.studio.control.actor(request.headers.get(CREDENTIAL_HEADER))
        try:
            st = await asyncio.to_thread(action, actor, *args)
        except Refused as e:
            return refused(rejected, request.path.lstrip("/"), e.reason, str(e))
        except InputError as e:  # a name the action checked (a dataset, a checkpoint): its reason
            return bad_request(rejected, request, e)
        except (StudioError, ValueError, OSError) as e:  # the action refused, or the disk did
            return bad_request(rejected, request, e, "refused")
        return web.json_response(st)
