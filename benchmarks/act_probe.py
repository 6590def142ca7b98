"""Does an ACT policy find the can in the image? An open-loop probe on recorded episodes.

At the moment a can has just come on (``--after`` seconds after it appeared, the arms still at
rest in the scripted demonstrations), only the image says where the can stands. The probe feeds
the recorded state and images of that frame to the policy, takes the chunk's action
``--horizon`` steps ahead, and puts both arms' end effectors where those joint positions put
them (Pinocchio forward kinematics of the robot's model). It compares that with where the
recorded actions put them at the same step, and with a policy that ignores the image: the mean
of the recorded end-effector positions over the probed cans.

    python benchmarks/act_probe.py --dataset DS [DS ...] --episodes 44 45 \\
        --checkpoint runA/last.pt runC/last.pt [--after 0.25] [--state-after 0] [--horizon 29]

It prints, per checkpoint, the moving hand's median and mean error (cm) against the recorded
target, and the same for the mean-position baseline: an error near the baseline's says the
policy goes where a can usually stands, wherever it is. ``--state-after 0`` gives it the arms
at rest with the image of a moment later: a policy that reads the can's place from the first
millimetres of the recorded motion (not from the image) then misses by the baseline's error or
more, and so it does in closed loop, where nothing has moved yet. ``--rendered`` feeds images
rendered from the recorded simulator state (as a rollout sees them) instead of the decoded video.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import torch

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from studio.camera import StereoRenderer  # noqa: E402
from studio.kinematics import configuration, frame_id, full_model  # noqa: E402
from studio.policy.checkpoint import load_policy  # noqa: E402
from studio.policy.data import ChunkDataset, resize_images, to_tensor  # noqa: E402
from studio.robot import load_robot  # noqa: E402
from studio.sim import backend_in_scene  # noqa: E402


def spawn_frames(ds: ChunkDataset, after: float) -> list[tuple[int, int]]:
    """(index into ``ds.episodes``, frame) a little after each can of each episode came on
    (the stages the dataset read from the episodes' ``advanced_at``)."""
    lag = round(after * ds.dataset.fps)
    return [
        (k, f) for k, ep in enumerate(ds.episodes) for s in ep.stages if (f := int(s) + lag) < len(ep.action)
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", type=Path, nargs="+", required=True)
    ap.add_argument("--episodes", type=int, nargs="+", required=True, help="numbered over the datasets")
    ap.add_argument("--checkpoint", type=Path, nargs="+", required=True)
    ap.add_argument("--after", type=float, default=0.25, help="seconds after the can appeared")
    ap.add_argument("--horizon", type=int, default=29, help="the chunk's step compared (0-based)")
    ap.add_argument(
        "--state-after",
        type=float,
        default=None,
        help="take the state from this many seconds after the can came on (the image still from "
        "--after): at 0 the arms are at rest, so only the image can say where the can is",
    )
    ap.add_argument(
        "--rendered",
        action="store_true",
        help="images rendered from the recorded simulator state, as a rollout sees them, instead "
        "of the recorded (video-coded) ones the policy trained on",
    )
    args = ap.parse_args()
    torch.set_num_threads(1)
    for ckpt in args.checkpoint:
        print(probe(ckpt, args), flush=True)


def probe(ckpt: Path, args: argparse.Namespace) -> str:
    """One checkpoint's line."""
    model, _ = load_policy(ckpt)
    model.eval()
    ds = ChunkDataset(args.dataset, model.config, episodes=args.episodes)
    spec = load_robot(ds.dataset.recorded_robot)
    pm = full_model(spec)
    pdata = pm.createData()
    sites = [frame_id(pm, a.ee_site) for a in spec.arms]
    names = ds.action_names

    def ee(action: np.ndarray) -> np.ndarray:
        q = configuration(pm, dict(zip(names, map(float, action), strict=True)))
        pin.framesForwardKinematics(pm, pdata, q)
        return np.stack([pdata.oMf[s].translation.copy() for s in sites])  # (2, 3)

    frames = spawn_frames(ds, args.after)
    render = None
    if args.rendered:
        studio = ds.dataset.info["studio"]
        backend = backend_in_scene(spec, str(studio["scene"]), None)
        h, w = ds.image_hw
        renderer = StereoRenderer(backend.model, w, h)
        index = [(d, i) for d in ds.datasets for i in range(d.num_episodes)]
        states = [index[e][0].frames(index[e][1])["sim.state"] for e in args.episodes]

        def render(k: int, f: int) -> np.ndarray:
            im = renderer.render(backend.qpos_of(states[k][f].astype(float)))
            return resize_images(im, model.config.image_hw)[: model.config.n_cameras]

    got, want, rest = [], [], []
    for k, f in frames:
        ep = ds.episodes[k]
        fs = f if args.state_after is None else f + round((args.state_after - args.after) * ds.fps)
        state = torch.from_numpy(ep.state[fs][None])
        images = to_tensor((ep.images[f] if render is None else render(k, f))[None])
        pred = model.predict(state, images)[0, args.horizon].numpy()
        target = ep.action[min(f + args.horizon * ds.stride, len(ep.action) - 1)]
        got.append(ee(pred))
        want.append(ee(target))
        rest.append(ee(ep.action[fs]))
    g, w, r = np.array(got), np.array(want), np.array(rest)
    moving = np.linalg.norm(w - r, axis=-1).argmax(axis=1)  # the hand that goes for the can
    pick = np.arange(len(frames))
    gm, wm = g[pick, moving], w[pick, moving]
    base = np.stack([wm[moving == s].mean(0) for s in range(2)])[moving]
    err, err0 = np.linalg.norm(gm - wm, axis=1), np.linalg.norm(base - wm, axis=1)
    return (
        f"{ckpt}{' (rendered)' if args.rendered else ''}: {len(frames)} cans, image {args.after:.2f} s "
        f"and state {args.after if args.state_after is None else args.state_after:.2f} s after each came "
        f"on, {args.horizon} steps ahead | "
        f"policy error median {100 * np.median(err):.1f} cm, mean {100 * err.mean():.1f} | "
        f"image-blind mean position {100 * np.median(err0):.1f} / {100 * err0.mean():.1f} cm | "
        f"moving hand {int((moving == 0).sum())} left, {int((moving == 1).sum())} right"
    )


if __name__ == "__main__":
    main()
