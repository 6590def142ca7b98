"""Policy cost: ACT's step latency at batch 1 and its training step at batch 45, per
configuration, on this machine's CPU (and its GPU where there is one); and whether the live
control loop holds its rate while a policy drives the robot.

    python benchmarks/policy.py [--configs tiny paper resnet18] [--device cpu|cuda] [--train-batch 45]
                                [--rollout-seconds 20] [--json out.json]

Configurations: ``tiny`` (3-layer CNN, 64x80 stereo, hidden 64), ``paper`` (DINOv2 ViT-S/14 on
two 224x308 images, 4 + 7 layers, hidden 512, chunk 60), ``paper-frozen`` (the same with the
backbone frozen), ``resnet18`` (the paper's configuration with ACT's ResNet18 backbone),
``left`` (the paper's configuration, left image only). Weights are random (the cost does not
depend on them).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
import warnings

import numpy as np
import torch

os.environ.setdefault("MUJOCO_GL", "egl")

from studio.policy.act import ACT
from studio.policy.config import PolicyConfig

CONFIGS = {
    "tiny": PolicyConfig.tiny(),
    "paper": PolicyConfig.paper(),
    "paper-frozen": PolicyConfig.paper(freeze_backbone=True),
    "resnet18": PolicyConfig.paper(backbone="resnet18"),
    "left": PolicyConfig.paper(cameras="left"),
}
N_JOINTS = 28  # H1 with Inspire hands


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize()


def step_latency(config: PolicyConfig, device: torch.device, n: int) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = ACT(config, N_JOINTS).to(device).eval()
    s = torch.randn(1, N_JOINTS, device=device)
    x = torch.rand(1, config.n_cameras, 3, *config.image_hw, device=device)
    for _ in range(3):
        model.predict(s, x)
    _sync(device)
    ms = []
    for _ in range(n):
        t0 = time.perf_counter()
        model.predict(s, x)
        _sync(device)
        ms.append((time.perf_counter() - t0) * 1e3)
    return {
        "params_M": round(sum(p.numel() for p in model.parameters()) / 1e6, 2),
        "step_ms_p50": round(float(np.median(ms)), 2),
        "step_ms_p95": round(float(np.percentile(ms, 95)), 2),
        "hz": round(1e3 / float(np.median(ms)), 1),
    }


def train_step(config: PolicyConfig, device: torch.device, batch: int, n: int) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = ACT(config, N_JOINTS).to(device).train()
    opt = torch.optim.AdamW(model.param_groups(), lr=config.lr, weight_decay=config.weight_decay)
    s = torch.randn(batch, N_JOINTS, device=device)
    x = torch.rand(batch, config.n_cameras, 3, *config.image_hw, device=device)
    a = torch.randn(batch, config.chunk, N_JOINTS, device=device)
    pad = torch.zeros(batch, config.chunk, dtype=torch.bool, device=device)
    times = []
    for i in range(n + 1):
        t0 = time.perf_counter()
        loss, _ = model.loss(s, x, a, pad)
        opt.zero_grad()
        loss.backward()
        opt.step()
        _sync(device)
        if i:  # the first step warms up
            times.append(time.perf_counter() - t0)
    return {"batch": batch, "train_step_s": round(float(np.median(times)), 3)}


def rollout_rate(seconds: float) -> dict:
    """The live loop's rate and tick with no policy, then with the tiny policy driving."""
    from studio.policy.checkpoint import save_checkpoint
    from studio.rollout import Rollout
    from studio.session import Session, SessionConfig

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        s = Session(SessionConfig(width=320, height=240, dataset=f"{tmp}/ds")).start()
        try:
            model = ACT(PolicyConfig.tiny(), s.spec.nu)
            home = np.asarray(s.spec.home, float)
            model.set_stats(home, np.ones(s.spec.nu), home, np.full(s.spec.nu, 0.05))
            ckpt = save_checkpoint(
                f"{tmp}/p.pt", model, {"action_names": list(s.spec.action_names), "fps": 30}
            )
            for phase in ("no policy", "tiny policy"):
                r = Rollout(s, ckpt) if phase != "no policy" else None
                if r is not None:
                    r.start()
                s.loop.tick_ms.clear()
                s.loop.tick_times.clear()
                t_end = time.perf_counter() + seconds
                while time.perf_counter() < t_end:
                    s.camera.demand()
                    time.sleep(0.05)
                st = s.stats()
                out[phase] = {
                    "loop_hz": st["loop_hz"],
                    "tick_ms_p50": st["tick_ms_p50"],
                    "tick_ms_p99": st["tick_ms_p99"],
                }
                if r is not None:
                    out[phase] |= {k: r.status()[k] for k in ("steps", "policy_hz", "inference_ms")}
                    r.stop()
        finally:
            s.stop()
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--configs", nargs="+", default=["tiny", "paper", "resnet18", "left"])
    ap.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    ap.add_argument("--steps", type=int, default=10, help="timed policy steps per configuration")
    ap.add_argument("--train-batch", type=int, default=45)
    ap.add_argument("--train-steps", type=int, default=2)
    ap.add_argument("--train-configs", nargs="*", default=["tiny", "paper-frozen", "paper"])
    ap.add_argument("--rollout-seconds", type=float, default=20.0)
    ap.add_argument("--json")
    args = ap.parse_args()
    device = torch.device(args.device)
    name = (
        torch.cuda.get_device_name(0) if device.type == "cuda" else f"CPU, {torch.get_num_threads()} threads"
    )
    result: dict = {"device": name, "step": {}, "train": {}}
    for c in args.configs:
        result["step"][c] = step_latency(CONFIGS[c], device, args.steps)
        print(f"step  {c:13s} {result['step'][c]}", flush=True)
    for c in args.train_configs:
        result["train"][c] = train_step(CONFIGS[c], device, args.train_batch, args.train_steps)
        print(f"train {c:13s} {result['train'][c]}", flush=True)
    if args.rollout_seconds > 0 and device.type == "cpu":
        result["rollout"] = rollout_rate(args.rollout_seconds)
        print(f"rollout {result['rollout']}", flush=True)
    print(json.dumps(result, indent=2))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
