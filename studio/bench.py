"""``studio bench``: the speed figures of the robot core, printed (and optionally as JSON).

Every figure is measured here, on this machine, from the same code paths the studio runs.
"""

from __future__ import annotations

import importlib.util
import json
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from studio.camera import CameraStream, StereoRenderer, encode_jpeg
from studio.frames import wrist_target, xr_to_robot
from studio.geometry import body_meshes, mesh_payload
from studio.hands import keypoints_in_wrist
from studio.operator import ScriptedOperator
from studio.retarget import HandRetargeter
from studio.robot import SIDES, drawn_mesh_faces, list_robots, load_robot
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop

BENCH_DIR = Path(__file__).resolve().parent.parent / "benchmarks"


def _dist(samples_s: list[float]) -> dict[str, float]:
    a = np.asarray(samples_s) * 1e3
    return {"p50": round(float(np.median(a)), 4), "p99": round(float(np.percentile(a, 99)), 4)}


def _timed(fn: Callable[[], Any], n: int) -> list[float]:
    out = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def _loop_and_operator(name: str, scene: str | None) -> tuple[TeleopLoop, ScriptedOperator]:
    spec = load_robot(name)
    loop = TeleopLoop(spec, MujocoBackend(spec, scene))
    return loop, ScriptedOperator.for_loop(loop)


def bench_robot(name: str, frames: int = 600, scene: str | None = "can_sorting") -> dict[str, Any]:
    """Solver, tick and physics figures for one robot on a scripted 60 Hz stream."""
    loop, op = _loop_and_operator(name, scene)
    inputs = [op(i / 60) for i in range(frames)]
    out: dict[str, Any] = {}
    # retarget per hand, on the keypoints the loop would see
    for k, side in enumerate(SIDES):
        r = HandRetargeter(loop.spec, side)
        kps = []
        for inp in inputs:
            h = inp.hands[k]
            assert h is not None
            Tj = xr_to_robot(h.joints)
            kps.append(keypoints_in_wrist(Tj[:, :3, 3], Tj[0]))
        it = iter(kps)
        out[f"retarget_ms_{side}"] = _dist(_timed(lambda: r(next(it)), frames))  # noqa: B023
    # bimanual IK on the targets of the stream
    ik = loop.ik
    targets = []
    anchor = loop.anchor
    for inp in inputs:
        head = xr_to_robot(inp.head)
        wrists = [h.wrist for h in inp.hands if h is not None]
        targets.append(
            np.stack(
                [
                    wrist_target(head, xr_to_robot(w), anchor[k], arm.offset)
                    for k, (w, arm) in enumerate(zip(wrists, loop.spec.arms, strict=True))
                ]
            )
        )
    ik.reset()
    it2 = iter(targets)
    out["ik_ms"] = _dist(_timed(lambda: ik.solve(next(it2), filtered=True), frames))
    # the whole control tick, without physics or rendering
    loop.reset()
    loop.step_backend = False
    ticks = [loop.tick(inp, now=inp.stamp).compute_ms / 1e3 for inp in inputs]
    out["tick_ms"] = _dist(ticks)
    # physics per 60 Hz frame
    backend = loop.backend
    assert isinstance(backend, MujocoBackend)
    backend.reset()
    out["physics_ms_per_frame"] = _dist(_timed(lambda: backend.advance(1 / 60), frames // 2))
    # what /api/meshes sends for the robot alone (an empty scene), as JSON
    bare = MujocoBackend(loop.spec, None)
    mujoco.mj_kinematics(bare.model, bare.data)
    meshes = body_meshes(bare.model)
    ids = [m.body_id for m in meshes]
    payload = mesh_payload(meshes, bare.data.xpos[ids], bare.data.xquat[ids])
    out["api_meshes_mb"] = round(len(json.dumps({"robot": name, "bodies": payload})) / 1e6, 3)
    out["mesh_faces_drawn"] = drawn_mesh_faces(bare.model)
    return out


def bench_render(
    name: str, sizes: tuple[tuple[int, int], ...] = ((240, 320), (480, 640)), n: int = 30
) -> dict[str, Any]:
    """Stereo render cost per pair at each (height, width), and JPEG encoding of the pair."""
    spec = load_robot(name)
    backend = MujocoBackend(spec)
    out: dict[str, Any] = {}
    for h, w in sizes:
        r = StereoRenderer(backend.model, w, h)
        qpos = backend.qpos()
        images = r.render(qpos)
        out[f"render_ms_{h}x{w}"] = _dist(_timed(lambda: r.render(qpos), n))  # noqa: B023
        out[f"jpeg_ms_{h}x{w}"] = _dist(_timed(lambda: encode_jpeg(images, 75), n))  # noqa: B023
        r.close()
    return out


def bench_loop_with_rendering(
    name: str, seconds: float = 5.0, height: int = 480, width: int = 640, render_rate: float = 30.0
) -> dict[str, Any]:
    """The threaded loop at 60 Hz driven by the scripted operator while the camera renders."""
    loop, op = _loop_and_operator(name, "can_sorting")
    backend = loop.backend
    assert isinstance(backend, MujocoBackend)
    cam = CameraStream(
        backend.model,
        lambda: (backend.qpos(), float(backend.data.time), loop.applied_seq),
        width=width,
        height=height,
        rate=render_rate,
    ).start()
    if cam.wait(-1, timeout=30) is None:
        raise RuntimeError(f"camera produced no frame: {cam.error}")
    loop.start()
    t0 = time.perf_counter()
    i = 0
    frames0 = cam.frames
    while time.perf_counter() - t0 < seconds:
        loop.inputs.put(op(i / 60))
        i += 1
        time.sleep(1 / 60)
    rate = loop.rate()
    render_hz = (cam.frames - frames0) / (time.perf_counter() - t0)
    loop.stop()
    cam.stop()
    periods = np.diff(np.asarray(loop.tick_times))
    return {
        "loop_hz_with_render": round(rate, 2),
        "loop_period_ms": _dist(list(periods)),
        "tick_ms_with_render": _dist([t / 1e3 for t in loop.tick_ms]),
        "render_hz": round(render_hz, 2),
        "render_size": f"{height}x{width}",
    }


def bench_dex(name: str = "h1_inspire") -> dict[str, Any]:
    """Our retargeter against dex-retargeting on the same hand and inputs (needs the bench extra)."""
    path = BENCH_DIR / "dex_compare.py"
    spec_ = importlib.util.spec_from_file_location("dex_compare", path)
    if spec_ is None or spec_.loader is None or not path.exists():
        return {"skipped": f"{path} not found"}
    mod = importlib.util.module_from_spec(spec_)
    spec_.loader.exec_module(mod)
    try:
        return {side: mod.compare(name, side) for side in SIDES}
    except ImportError as e:
        return {"skipped": str(e)}


def machine() -> dict[str, Any]:
    return {
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "mujoco_gl": os.environ.get("MUJOCO_GL", ""),
    }


def run(robots: list[str] | None = None, *, quick: bool = False, dex: bool = True) -> dict[str, Any]:
    """All figures, per robot. ``quick`` uses fewer frames (for tests)."""
    robots = robots or list_robots()
    frames = 60 if quick else 600
    result: dict[str, Any] = {"machine": machine(), "robots": {}}
    for name in robots:
        r = bench_robot(name, frames)
        r.update(bench_render(name, n=5 if quick else 30))
        r.update(bench_loop_with_rendering(name, seconds=1.0 if quick else 5.0))
        result["robots"][name] = r
    if dex and not quick:
        result["dex_retargeting"] = bench_dex()
    return result


def format_report(result: dict[str, Any]) -> str:
    lines = [
        f"machine: {result['machine']['processor']}, {result['machine']['cpus']} cpus, "
        f"python {result['machine']['python']}"
    ]
    for name, r in result["robots"].items():
        lines.append(f"\n{name}")
        for key, val in r.items():
            if isinstance(val, dict):
                lines.append(f"  {key:28s} p50 {val['p50']:8.3f} ms   p99 {val['p99']:8.3f} ms")
            else:
                lines.append(f"  {key:28s} {val}")
    if "dex_retargeting" in result:
        lines.append("\ndex-retargeting comparison")
        lines.append(json.dumps(result["dex_retargeting"], indent=2))
    return "\n".join(lines)
