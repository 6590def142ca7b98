"""Re-rendering a simulated dataset: the same episodes with their images drawn again.

Every frame of a dataset recorded in simulation keeps the full simulator state, so its stereo
pair can be rendered again exactly as the scene stood at that instant: at another resolution,
with another camera setting, or after a change to the scene's look. States, actions and the
operator's input are copied unchanged.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from studio.camera import StereoRenderer
from studio.dataset import DatasetError, EpisodeData, LeRobotDataset, studio_features
from studio.robot import load_robot
from studio.sim import backend_in_scene


def rerender(source: str | Path, out: str | Path, width: int, height: int, progress: bool = False) -> int:
    """Write every episode of ``source`` into a new dataset ``out`` with images of
    ``width`` x ``height`` per eye rendered from the recorded states; returns the episode count."""
    src = LeRobotDataset(source)
    meta = src.info.get("studio")
    if not isinstance(meta, dict) or "sim.state" not in src.features:
        raise DatasetError(f"{source}: not recorded in the studio's simulation (no simulator state)")
    if Path(out).exists():
        raise DatasetError(f"{out} exists; choose a new directory")
    spec = load_robot(str(meta["robot"]))
    src.check_layout(spec.name, spec.action_names)  # its robot.toml may have changed since
    # in a scene of several robots, this robot's place in the world they were recorded in
    index = meta.get("index")
    backend = backend_in_scene(spec, str(meta["scene"]), index if isinstance(index, int) else None)
    if src.features["sim.state"]["shape"] != [backend.state_size]:
        raise DatasetError(f"{source}: its simulator state does not fit {spec.name} in {meta['scene']}")
    hw = (height, width)
    features = studio_features(spec.action_names, hw, backend.state_size)
    dst = LeRobotDataset(out, features, src.fps, src.info.get("robot_type"), {"studio": meta})
    renderer = StereoRenderer(backend.model, width, height, prefix=backend.prefix)  # its own eyes
    tasks = src.tasks()
    try:
        for e in range(src.num_episodes):
            fr = src.frames(e)
            n = len(fr["index"])
            images = np.empty((n, 2, height, width, 3), np.uint8)
            for i, state in enumerate(fr["sim.state"]):
                images[i] = renderer.render(backend.qpos_of(state.astype(float)))
            cols = {f.key: fr[f.key] for f in features if not f.video}
            task = tasks[int(fr["task_index"][0])] if tasks else "task"
            dst.append(EpisodeData(cols, images, task))
            if progress:
                print(f"\repisode {e + 1}/{src.num_episodes} ({n} frames)", end="", file=sys.stderr)
    finally:
        renderer.close()
    if progress:
        print(file=sys.stderr)
    return src.num_episodes
