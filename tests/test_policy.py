"""Policies: ACT's pieces (DINOv2 with official names, ResNet18, temporal aggregation), a
training step that lowers the loss, a tiny policy that overfits a recorded episode, checkpoints
that reload exactly or fail clearly, and a policy driving the simulated robot."""

from __future__ import annotations

import json
import math
import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from studio.dataset import studio_features  # noqa: E402
from studio.operator import ScriptedOperator  # noqa: E402
from studio.policy.act import ACT, SpatialSoftmax  # noqa: E402
from studio.policy.aggregate import TemporalAggregator  # noqa: E402
from studio.policy.augment import Augment  # noqa: E402
from studio.policy.backbones import ResNet18  # noqa: E402
from studio.policy.checkpoint import load_policy, save_checkpoint  # noqa: E402
from studio.policy.config import PolicyConfig, PolicyError  # noqa: E402
from studio.policy.data import ChunkDataset  # noqa: E402
from studio.policy.dinov2 import DinoV2, dinov2_vits14  # noqa: E402
from studio.policy.runner import PolicyRunner  # noqa: E402
from studio.policy.train import TrainConfig, arm_mask, train  # noqa: E402
from studio.recorder import Recorder, record_headless  # noqa: E402
from studio.robot import load_robot  # noqa: E402
from studio.sim import MujocoBackend  # noqa: E402
from studio.teleop import TeleopLoop  # noqa: E402

HW = (48, 64)


def _batch(config: PolicyConfig, n: int, B: int = 4, seed: int = 0) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    pad = torch.zeros(B, config.chunk, dtype=torch.bool)
    pad[0, -3:] = True
    return {
        "state": torch.randn(B, n, generator=g),
        "images": torch.rand(B, config.n_cameras, 3, *config.image_hw, generator=g),
        "actions": torch.randn(B, config.chunk, n, generator=g),
        "is_pad": pad,
    }


@pytest.fixture(scope="module")
def episode_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One scripted H1 episode (4 s at 30 fps, 48x64 stereo) recorded through the real stack."""
    root = tmp_path_factory.mktemp("policy") / "ds"
    spec = load_robot("h1_standin")
    backend = MujocoBackend(spec)
    loop = TeleopLoop(spec, backend)
    rec = Recorder(
        root,
        studio_features(spec.action_names, HW, backend.state_size),
        30,
        HW,
        frame_every=2,
        save_idle=False,  # an idle-class save gets no CPU beside other work, and times out
        robot_type=spec.name,
        task="wave",
        model=backend.model,
        extra_info={"studio": {"robot": spec.name, "scene": "can_sorting", "control_rate": 60.0}},
    )
    op = ScriptedOperator.for_loop(loop, period=2.0, grip_period=2.0)
    record_headless(
        loop, op, rec, seconds=4.0, meta={"advanced_at": json.dumps([1.5])}
    )  # a second stage at 1.5 s
    rec.wait_saved()
    rec.close()
    return root


# -- pieces ---------------------------------------------------------------------------------


def test_dinov2_has_the_official_parameter_names_and_loads_strictly(tmp_path: Path) -> None:
    net = DinoV2()
    keys = set(net.state_dict())
    block = {
        f"blocks.{i}.{p}"
        for i in range(12)
        for p in (
            "norm1.weight",
            "norm1.bias",
            "attn.qkv.weight",
            "attn.qkv.bias",
            "attn.proj.weight",
            "attn.proj.bias",
            "ls1.gamma",
            "norm2.weight",
            "norm2.bias",
            "mlp.fc1.weight",
            "mlp.fc1.bias",
            "mlp.fc2.weight",
            "mlp.fc2.bias",
            "ls2.gamma",
        )
    }
    top = {
        "cls_token",
        "pos_embed",
        "mask_token",
        "patch_embed.proj.weight",
        "patch_embed.proj.bias",
        "norm.weight",
        "norm.bias",
    }
    assert keys == block | top
    assert net.pos_embed.shape == (1, 1 + 37 * 37, 384)  # trained at 518 px
    assert sum(p.numel() for p in net.parameters()) == pytest.approx(22.06e6, rel=0.01)  # ViT-S/14
    # a user's file loads strictly; a file with another layout is refused by name
    path = tmp_path / "dinov2_vits14_pretrain.pth"
    torch.save(net.state_dict(), path)
    loaded = dinov2_vits14(path)
    assert torch.equal(loaded.pos_embed, net.pos_embed)
    bad = dict(net.state_dict())
    bad["blocks.0.attn.qkv.weight"] = bad.pop("blocks.0.attn.qkv.weight")[:10]
    torch.save(bad, tmp_path / "bad.pth")
    with pytest.raises(PolicyError, match="do not fit"):
        dinov2_vits14(tmp_path / "bad.pth")
    with pytest.raises(PolicyError, match="not found"):
        dinov2_vits14(tmp_path / "missing.pth")
    with pytest.warns(UserWarning, match="randomly initialised"):
        dinov2_vits14(None)


def test_dinov2_position_grid_interpolates_and_keeps_the_patch_layout() -> None:
    net = DinoV2(depth=0)
    with torch.no_grad():
        m = 37
        rows = torch.linspace(-1, 1, m)[:, None].expand(m, m)
        net.pos_embed[0, 1:, 0] = rows.reshape(-1)  # channel 0: the row; channel 1: a constant
        net.pos_embed[0, 1:, 1] = 0.5
        pos = net.interpolate_pos_encoding(16, 22)
    assert pos.shape == (1, 1 + 16 * 22, 384)
    grid = pos[0, 1:].reshape(16, 22, 384)
    assert torch.allclose(grid[..., 1], torch.full((16, 22), 0.5), atol=1e-5)  # constant stays
    col = grid[:, 5, 0]
    assert bool((col[1:] > col[:-1]).all())  # the row ramp runs down the rows, not the columns
    assert torch.allclose(grid[:, 0, 0], grid[:, 21, 0], atol=1e-5)
    assert torch.equal(net.interpolate_pos_encoding(37, 37), net.pos_embed)
    # a patch that differs shows up at its own (row, col) of the feature map (224x308: 16x22)
    x = torch.zeros(1, 3, 224, 308)
    x[:, :, 3 * 14 : 4 * 14, 17 * 14 : 18 * 14] = 1.0
    with torch.no_grad():
        base = net(torch.zeros(1, 3, 224, 308))
        hit = net(x)
    assert hit.shape == (1, 384, 16, 22)
    change = (hit - base).abs().sum(1)[0]
    assert divmod(int(change.argmax()), 22) == (3, 17)


def test_resnet18_has_torchvision_parameter_names() -> None:
    keys = list(ResNet18().state_dict())
    assert len(keys) == 122  # torchvision's resnet18 state dict
    for k in (
        "conv1.weight",
        "bn1.running_var",
        "layer2.0.downsample.0.weight",
        "layer4.1.bn2.bias",
        "fc.weight",
    ):
        assert k in keys
    assert all(re.match(r"^(conv1|bn1|layer[1-4]\.[01]|fc)\.", k) for k in keys)


def test_temporal_aggregation_matches_a_hand_computed_example() -> None:
    agg = TemporalAggregator(chunk=3, m=0.5)
    agg.add(0, np.array([[0.0], [1.0], [2.0]]))  # predicts steps 0, 1, 2
    assert agg(0) == pytest.approx([0.0])
    agg.add(1, np.array([[10.0], [11.0], [12.0]]))  # steps 1, 2, 3
    w0, w1 = 1.0, np.exp(-0.5)  # the oldest prediction weighs most
    assert agg(1) == pytest.approx([(w0 * 1.0 + w1 * 10.0) / (w0 + w1)])
    agg.add(2, np.array([[20.0], [21.0], [22.0]]))  # steps 2, 3, 4
    w2 = np.exp(-1.0)
    assert agg(2) == pytest.approx([(w0 * 2.0 + w1 * 11.0 + w2 * 20.0) / (w0 + w1 + w2)])
    agg.add(3, np.array([[30.0], [31.0], [32.0]]))  # the chunk from step 0 no longer covers 3
    assert agg(3) == pytest.approx([(w0 * 12.0 + w1 * 21.0 + w2 * 30.0) / (w0 + w1 + w2)])
    assert TemporalAggregator(2, m=0.0).__class__  # m = 0 is an even average
    even = TemporalAggregator(2, m=0.0)
    even.add(0, np.array([[0.0], [4.0]]))
    even.add(1, np.array([[8.0], [9.0]]))
    assert even(1) == pytest.approx([6.0])
    with pytest.raises(ValueError, match="finite"):
        agg.add(4, np.full((3, 1), np.nan))
    newest = TemporalAggregator(2, m=-1.0)  # a negative m weighs the newest prediction more
    newest.add(0, np.array([[0.0], [4.0]]))
    newest.add(1, np.array([[8.0], [9.0]]))
    assert newest(1) == pytest.approx([(4.0 + np.e * 8.0) / (1.0 + np.e)])
    for bad in (1.5, -2.0, float("nan")):
        with pytest.raises(ValueError, match="within -1 and 1"):
            TemporalAggregator(2, m=bad)
        with pytest.raises(PolicyError, match="within -1 and 1"):
            PolicyConfig.tiny(temporal_m=bad)


def test_augmentation_is_the_same_draw_for_both_eyes_and_identity_when_off() -> None:
    x = torch.rand(3, 1, 3, 48, 64).expand(3, 2, 3, 48, 64).contiguous()
    y = Augment()(x, torch.Generator().manual_seed(1))
    assert torch.allclose(y[:, 0], y[:, 1], atol=1e-6)  # one warp and colour for both eyes
    assert float((y - x).abs().mean()) > 0.01 and float(y.min()) >= 0 and float(y.max()) <= 1
    off = Augment(0, 0, 0, 0, 0, 0, 0, (1.0, 1.0), (0.1, 0.1), 0.0)
    assert torch.allclose(off(x), x, atol=1e-4)


def test_config_checks() -> None:
    with pytest.raises(PolicyError, match="multiples of 14"):
        PolicyConfig.paper(image_hw=(224, 300))
    with pytest.raises(PolicyError, match="unknown backbone"):
        PolicyConfig(backbone="vgg")  # type: ignore[arg-type]
    c = PolicyConfig.paper()
    assert (c.enc_layers, c.dec_layers, c.hidden, c.ff, c.chunk, c.kl_weight) == (4, 7, 512, 3200, 60, 10.0)
    assert PolicyConfig.from_dict(c.to_dict()) == c


# -- learning ---------------------------------------------------------------------------------


def test_one_training_step_lowers_the_loss_on_a_fixed_batch() -> None:
    torch.manual_seed(0)
    config = PolicyConfig.tiny()
    model = ACT(config, 28)
    b = _batch(config, 28)
    opt = torch.optim.AdamW(model.param_groups(), lr=config.lr)

    def loss() -> float:
        torch.manual_seed(7)  # the same latent draw each time
        with torch.no_grad():
            return float(model.loss(b["state"], b["images"], b["actions"], b["is_pad"])[0])

    before = loss()
    torch.manual_seed(7)
    total, _ = model.loss(b["state"], b["images"], b["actions"], b["is_pad"])
    opt.zero_grad()
    total.backward()
    opt.step()
    assert loss() < before


def test_every_decoder_layer_reaches_the_loss() -> None:
    config = PolicyConfig.tiny(dec_layers=3)
    model = ACT(config, 28)
    b = _batch(config, 28)
    model.loss(b["state"], b["images"], b["actions"], b["is_pad"])[0].backward()
    for i, layer in enumerate(model.decoder):
        g = layer.ff[0].weight.grad
        assert g is not None and float(g.abs().sum()) > 0, f"decoder layer {i} gets no gradient"


def test_a_tiny_policy_overfits_one_recorded_episode(episode_dataset: Path, tmp_path: Path) -> None:
    """Trained on one scripted episode (250 steps), the policy replayed open-loop on that
    episode's observations (with temporal aggregation) tracks its recorded actions: mean error
    under 0.05 rad over all joints and frames (measured 0.02-0.03 on MuJoCo 4.1; 0.044 on 4.2,
    whose episode differs), a quarter or less of the actions' own spread (0.22; a policy that
    learnt nothing is off by about the spread)."""
    config = PolicyConfig.tiny(augment=False, chunk=10, batch=16, lr=2e-3, lr_backbone=2e-3, kl_weight=1.0)
    out = tmp_path / "run"
    summary = train(
        config,
        TrainConfig(episode_dataset, out, steps=250, save_every=250, seed=0, threads=1),
        on_progress=None,
    )
    assert (out / "last.pt").exists() and (out / "loss.png").exists() and (out / "losses.csv").exists()
    history = load_policy(out)[1]["meta"]["history"]
    assert history[-1]["l1"] < 0.3 * history[0]["l1"]
    data = ChunkDataset(episode_dataset, config)
    ep = data.episodes[0]
    runner = PolicyRunner(out)
    runner.reset()
    pred = np.stack([runner.step(ep.state[t], ep.images[t]) for t in range(len(ep.action))])
    err = np.abs(pred - ep.action)
    spread = np.abs(ep.action - ep.action.mean(0)).mean()
    assert err.mean() < 0.05, f"mean error {err.mean():.3f} rad"
    assert err.mean() < 0.25 * spread, f"error {err.mean():.3f} vs spread {spread:.3f}"
    assert summary["steps"] == 250


def test_a_stride_trains_a_slower_policy_on_every_stride_th_action(
    episode_dataset: Path, tmp_path: Path
) -> None:
    """With stride 3 a chunk holds the actions 3 recorded frames apart (padded past the end), and
    the checkpoint says the policy steps at a third of the dataset's rate (its rollouts and
    evaluations pace by it)."""
    config = PolicyConfig.tiny(chunk=4, batch=4)
    one, three = ChunkDataset(episode_dataset, config), ChunkDataset(episode_dataset, config, stride=3)
    a = one.episodes[0].action
    _, _, chunk, pad = three.item(5)
    assert np.array_equal(chunk, a[[5, 8, 11, 14]]) and not pad.any()
    n = len(a)
    _, _, chunk, pad = three.item(n - 4)  # frames n-4 and n-1, then padding
    assert np.array_equal(chunk[:2], a[[n - 4, n - 1]]) and pad.tolist() == [False, False, True, True]
    assert np.array_equal(chunk[2:], a[[n - 1, n - 1]])
    assert three.fps == one.fps / 3
    with pytest.raises(PolicyError, match="stride"):
        ChunkDataset(episode_dataset, config, stride=0)
    out = tmp_path / "run"
    train(config, TrainConfig(episode_dataset, out, steps=2, save_every=2, stride=3), on_progress=None)
    meta = load_policy(out)[1]["meta"]
    assert meta["stride"] == 3 and meta["fps"] == one.fps / 3
    assert PolicyRunner(out).fps == one.fps / 3


def test_training_on_several_datasets_holds_out_episodes_and_keeps_snapshots(
    episode_dataset: Path, tmp_path: Path
) -> None:
    """Two datasets' episodes are numbered in order; the last ``val_episodes`` are held out and
    their open-loop L1 is written at every checkpoint (and only there); ``keep_every`` keeps a
    copy of the checkpoint."""
    from studio.policy.train import read_history

    config = PolicyConfig.tiny(chunk=4, batch=4)
    both = ChunkDataset([episode_dataset, episode_dataset], config)
    assert len(both.episodes) == 2 and len(both) == 2 * len(ChunkDataset(episode_dataset, config))
    with pytest.raises(PolicyError, match="episode 2 asked for"):
        ChunkDataset([episode_dataset, episode_dataset], config, episodes=[2])
    out = tmp_path / "run"
    cfg = TrainConfig(
        (episode_dataset, episode_dataset), out, steps=6, save_every=3, val_episodes=1, keep_every=3
    )
    train(config, cfg, on_progress=None, log_every=1)
    rows = read_history(out / "losses.csv")
    assert [r["step"] for r in rows] == [1, 2, 3, 4, 5, 6]
    assert [r["step"] for r in rows if "val_l1" in r] == [3, 6]
    assert all(0 < r["val_l1"] < 10 for r in rows if "val_l1" in r)
    assert sorted(p.name for p in out.glob("step_*.pt")) == ["step_000003.pt", "step_000006.pt"]
    meta = load_policy(out)[1]["meta"]
    assert meta["episodes"] == 1 and meta["val_episodes"] == 1 and len(meta["dataset"]) == 2
    with pytest.raises(PolicyError, match="leave none"):
        train(
            config, TrainConfig(episode_dataset, tmp_path / "r2", steps=1, val_episodes=1), on_progress=None
        )
    with pytest.raises(PolicyError, match="episode 1 asked for more than once"):
        ChunkDataset([episode_dataset, episode_dataset], config, episodes=[1, 0, 1])


def test_studio_train_takes_a_subset_of_the_episodes(episode_dataset: Path, tmp_path: Path) -> None:
    """``--episodes`` picks episodes across the datasets (the curve against the number of
    demonstrations); the checkpoint says which it trained on, and a bad number is refused."""
    from studio.cli import main

    out = tmp_path / "sub"
    args = ["train", "--dataset", str(episode_dataset), str(episode_dataset), "--out", str(out)]
    args += ["--steps", "1", "--chunk", "4", "--batch", "2", "--device", "cpu", "--threads", "1"]
    assert main([*args, "--episodes", "1"]) in (0, None)
    meta = load_policy(out)[1]["meta"]
    assert meta["episodes"] == 1 and meta["episode_ids"] == [1]
    assert main([*args, "--out", str(tmp_path / "bad"), "--episodes", "2"]) == 2
    with pytest.raises(PolicyError, match=r"trained on episodes 1, not 0-1: resume with"):
        train(
            PolicyConfig.tiny(chunk=4, batch=2),
            TrainConfig((episode_dataset, episode_dataset), out, steps=2, resume=True),
            on_progress=None,
        )


def test_training_resumes_where_it_stopped_and_refuses_to_overwrite(
    episode_dataset: Path, tmp_path: Path
) -> None:
    config = PolicyConfig.tiny(chunk=5, batch=4)
    out = tmp_path / "run"
    train(config, TrainConfig(episode_dataset, out, steps=4, save_every=2), on_progress=None, log_every=1)
    with pytest.raises(PolicyError, match="--resume"):
        train(config, TrainConfig(episode_dataset, out, steps=8), on_progress=None)
    s = train(config, TrainConfig(episode_dataset, out, steps=8, resume=True), on_progress=None, log_every=1)
    assert s["steps"] == 8
    _, payload = load_policy(out)
    assert [h["step"] for h in payload["meta"]["history"]] == list(range(1, 9))
    assert payload["step"] == 8 and payload["optimizer"] is not None


def test_a_cosine_schedule_lowers_the_learning_rate_to_zero_at_the_last_step(
    episode_dataset: Path, tmp_path: Path
) -> None:
    from studio.policy.train import lr_factor

    assert lr_factor("constant", 7, 10) == 1.0
    assert lr_factor("cosine", 0, 10) == 1.0 and abs(lr_factor("cosine", 5, 10) - 0.5) < 1e-12
    assert lr_factor("cosine", 10, 10) == 0.0
    config = PolicyConfig.tiny(chunk=5, batch=4, lr_schedule="cosine", lr=1e-3, lr_backbone=2e-4)
    out = tmp_path / "run"
    train(config, TrainConfig(episode_dataset, out, steps=2, save_every=2), on_progress=None)
    _, payload = load_policy(out)
    assert payload["config"]["lr_schedule"] == "cosine"
    lrs = [g["lr"] for g in payload["optimizer"]["param_groups"]]
    assert np.allclose(lrs, [0.5e-3, 1e-4])  # the last step (1 of 0..1) ran at half the rate
    train(config, TrainConfig(episode_dataset, out, steps=4, resume=True), on_progress=None)
    _, payload = load_policy(out)
    lrs = [g["lr"] for g in payload["optimizer"]["param_groups"]]
    assert np.allclose(lrs, [lr_factor("cosine", 3, 4) * v for v in (1e-3, 2e-4)])
    with pytest.raises(PolicyError, match="unknown lr_schedule"):
        PolicyConfig.tiny(lr_schedule="step")


def test_checkpoints_reload_to_identical_outputs(tmp_path: Path) -> None:
    config = PolicyConfig.tiny()
    model = ACT(config, 28).eval()
    model.set_stats(np.zeros(28), np.full(28, 0.5), np.ones(28), np.full(28, 2.0))
    path = save_checkpoint(
        tmp_path / "p.pt", model, {"action_names": [f"j{i}" for i in range(28)], "fps": 30}
    )
    again, payload = load_policy(path)
    b = _batch(config, 28, B=2)
    assert torch.equal(model.predict(b["state"], b["images"]), again.predict(b["state"], b["images"]))
    assert payload["meta"]["fps"] == 30


def test_spatial_softmax_keypoints_find_a_spot_with_sub_cell_precision() -> None:
    """A score map peaked on one cell of a 16 x 20 grid: at a high temperature the keypoint
    is the cell's centre in [-1, 1] (x, y); a spot between two cells lands between them."""
    kp = SpatialSoftmax(1, 1)
    with torch.no_grad():
        kp.score.weight.fill_(1.0)
        kp.score.bias.zero_()
        kp.log_temp.fill_(math.log(0.01))
    feats = torch.zeros(2, 1, 16, 20)
    feats[0, 0, 3, 15] = 1.0
    feats[1, 0, 8, 4:6] = 1.0  # two cells lit: halfway
    xy = kp(feats)
    assert xy.shape == (2, 1, 2)
    xs, ys = torch.linspace(-1, 1, 20), torch.linspace(-1, 1, 16)
    assert torch.allclose(xy[0, 0], torch.stack([xs[15], ys[3]]), atol=1e-4)
    assert torch.allclose(xy[1, 0], torch.stack([(xs[4] + xs[5]) / 2, ys[8]]), atol=1e-4)


def test_a_keypoint_policy_with_state_noise_trains_reloads_and_predicts_without_noise(tmp_path: Path) -> None:
    config = PolicyConfig.tiny(keypoints=8, state_noise=0.5)
    assert PolicyConfig.from_dict(config.to_dict()) == config
    torch.manual_seed(0)
    model = ACT(config, 28)
    b = _batch(config, 28)
    total, _ = model.loss(b["state"], b["images"], b["actions"], b["is_pad"])
    total.backward()
    for p in (model.keypoints.score.weight, model.backbone.net.net[0].weight, model.keypoint_embed):
        assert p.grad is not None and float(p.grad.abs().sum()) > 0  # the image path learns
    model.train()
    torch.manual_seed(1)
    noisy = model(b["state"], b["images"])[0]
    torch.manual_seed(2)
    assert not torch.allclose(noisy, model(b["state"], b["images"])[0])  # noise in training
    model.eval()
    path = save_checkpoint(
        tmp_path / "k.pt", model, {"action_names": [f"j{i}" for i in range(28)], "fps": 20}
    )
    again, _ = load_policy(path)
    assert again.config.keypoints == 8
    # at inference the state is used as given: the same input, the same actions
    assert torch.equal(model.predict(b["state"], b["images"]), again.predict(b["state"], b["images"]))
    with pytest.raises(PolicyError, match="keypoints, state_noise and state_lag"):
        PolicyConfig.tiny(keypoints=-1)
    # noise on the arms only: the hands and the neck go in exact
    spec = load_robot("h1_standin")
    mask = arm_mask(spec.name, list(spec.action_names))
    arms = {j for a in spec.arms for j in a.joints}
    assert mask.tolist() == [float(n in arms) for n in spec.action_names] and 0 < mask.sum() < len(mask)
    model.train()
    model.noise_mask.zero_()
    torch.manual_seed(1)
    a = model(b["state"], b["images"])[0]
    torch.manual_seed(2)
    assert torch.equal(a, model(b["state"], b["images"])[0])  # nothing masked in: no noise
    with pytest.raises(PolicyError, match="state_noise_on"):
        PolicyConfig.tiny(state_noise_on="hands")  # type: ignore[arg-type]


def test_a_dropped_neck_is_not_an_input_but_stays_an_action(episode_dataset: Path, tmp_path: Path) -> None:
    """--state-drop neck: the neck's joints are found by the robot's group, kept in the
    checkpoint, and the policy's actions (the neck's included) do not change whatever the
    neck's state says, before and after reloading; the other joints still matter. A name that
    is neither a joint nor a group is refused."""
    config = PolicyConfig.tiny(augment=False, chunk=4, batch=4)
    out = tmp_path / "run"
    cfg = TrainConfig(episode_dataset, out, steps=3, save_every=3, threads=1, state_drop=("neck",))
    train(config, cfg, on_progress=None)
    model, payload = load_policy(out)
    spec = load_robot("h1_standin")
    neck = spec.indices("neck").tolist()
    assert list(model.config.state_drop) == neck
    assert payload["meta"]["state_dropped"] == list(spec.groups["neck"])
    b = _batch(model.config, spec.nu, B=2)
    turned = b["state"].clone()
    turned[:, neck] += 1.0
    a = model.predict(b["state"], b["images"])
    assert torch.equal(a, model.predict(turned, b["images"]))
    moved = b["state"].clone()
    moved[:, 0] += 1.0
    assert not torch.allclose(a, model.predict(moved, b["images"]))
    assert a.shape[-1] == spec.nu  # the neck is still driven
    with pytest.raises(PolicyError, match="neither a joint of the state nor a group"):
        train(config, replace(cfg, out=tmp_path / "bad", state_drop=("nose",)), on_progress=None)
    with pytest.raises(PolicyError, match="out of range"):
        ACT(PolicyConfig.tiny(state_drop=(40,)), spec.nu, load_weights=False)


def test_a_state_lag_takes_the_state_from_earlier_in_the_same_stage(episode_dataset: Path) -> None:
    """--state-lag 0.5 at 30 fps: in the first 15 frames of each stage (the episode's start and
    its advanced_at, 1.5 s: frame 45) a training batch's state comes from a random frame since
    the stage began, never before it; later frames and evaluation batches keep their own state,
    and the images and actions stay the current frame's. ``all``: half of every frame's states
    come from up to 15 frames back."""
    ds = ChunkDataset(episode_dataset, PolicyConfig.tiny(chunk=4, state_lag=0.5))
    ep = ds.episodes[0]
    assert ep.stages.tolist() == [0, 45]
    rng = np.random.default_rng(0)
    drawn = {t: {ds.state_frame(ep, t, rng) for _ in range(300)} for t in (10, 50, 59, 60, 80)}
    assert drawn[10] == set(range(11)) and drawn[50] == set(range(45, 51))
    assert drawn[59] <= set(range(45, 60)) and len(drawn[59]) > 10
    assert drawn[60] == {60} and drawn[80] == {80}
    assert ds.state_frame(ep, 50, None) == 50
    b = ds.batch(np.full(40, 50), rng)
    states = b["state"].numpy()
    assert all(any(np.array_equal(s, ep.state[u]) for u in range(45, 51)) for s in states)
    assert any(not np.array_equal(s, ep.state[50]) for s in states)  # the arm moves: lags show
    assert np.array_equal(b["actions"][0].numpy(), ep.action[50:54])
    assert np.array_equal(ds.batch(np.full(3, 50))["state"].numpy(), np.repeat(ep.state[50:51], 3, 0))
    ds.config = replace(ds.config, state_lag_on="all")
    draws = [ds.state_frame(ep, 100, rng) for _ in range(400)]
    assert set(draws) <= set(range(85, 101)) and 0.35 < draws.count(100) / 400 < 0.7
    with pytest.raises(PolicyError, match="state_lag_on"):
        PolicyConfig.tiny(state_lag_on="never")  # type: ignore[arg-type]
    with pytest.raises(PolicyError, match="state_lag"):
        PolicyConfig.tiny(state_lag=-1.0)


def test_fine_tuning_starts_from_a_checkpoint_of_the_same_architecture(
    episode_dataset: Path, tmp_path: Path
) -> None:
    """--init: the run starts from the checkpoint's weights and normalisation (with a zero
    learning rate it ends where it began) under its own settings, with its own optimiser;
    another architecture or --resume with it is refused clearly."""
    config = PolicyConfig.tiny(chunk=4, batch=4)
    train(config, TrainConfig(episode_dataset, tmp_path / "a", steps=3), on_progress=None)
    base, _ = load_policy(tmp_path / "a")
    still = replace(config, lr=0.0, lr_backbone=0.0, weight_decay=0.0, state_lag=0.5)
    s = train(
        still,
        TrainConfig(episode_dataset, tmp_path / "b", steps=2, init=tmp_path / "a" / "last.pt"),
        on_progress=None,
    )
    assert s["steps"] == 2
    tuned, payload = load_policy(tmp_path / "b")
    assert payload["step"] == 2 and payload["config"]["state_lag"] == 0.5
    b = _batch(base.config, base.n, B=2)
    assert torch.allclose(base.predict(b["state"], b["images"]), tuned.predict(b["state"], b["images"]))
    with pytest.raises(PolicyError, match="another architecture"):
        train(
            replace(config, hidden=32),
            TrainConfig(episode_dataset, tmp_path / "c", steps=1, init=tmp_path / "a" / "last.pt"),
            on_progress=None,
        )
    with pytest.raises(PolicyError, match="not both"):
        TrainConfig(episode_dataset, tmp_path / "a", resume=True, init=tmp_path / "a" / "last.pt")


def test_a_corrupt_checkpoint_gives_a_clear_error(tmp_path: Path) -> None:
    config = PolicyConfig.tiny()
    path = save_checkpoint(tmp_path / "p.pt", ACT(config, 28), {})
    data = path.read_bytes()
    (tmp_path / "truncated.pt").write_bytes(data[: len(data) // 2])
    (tmp_path / "noise.pt").write_bytes(np.random.default_rng(0).bytes(4096))
    torch.save({"weights": 1}, tmp_path / "other.pt")
    for name, match in (
        ("truncated.pt", "corrupt"),
        ("noise.pt", "corrupt"),
        ("other.pt", "not a studio policy checkpoint"),
        ("missing.pt", "not found"),
    ):
        with pytest.raises(PolicyError, match=match):
            load_policy(tmp_path / name)
    payload = torch.load(path, weights_only=True)
    payload["model"]["action_head.weight"] = torch.zeros(3, 3)
    torch.save(payload, tmp_path / "mismatch.pt")
    with pytest.raises(PolicyError, match="does not fit"):
        load_policy(tmp_path / "mismatch.pt")


# -- driving the robot ------------------------------------------------------------------------


def test_a_policy_action_drives_the_robot_and_an_operator_takes_over_without_a_jump() -> None:
    spec = load_robot("h1_standin")
    backend = MujocoBackend(spec)
    loop = TeleopLoop(spec, backend)
    goal = np.array(spec.home, dtype=float)
    arm = spec.indices("left_arm")
    goal[arm[0]] += 0.3
    loop.set_action(goal)
    for _ in range(120):
        info = loop.tick(None, now=0.0)
    assert "policy" in info.held and loop.action_driven
    assert abs(backend.read().q[arm[0]] - goal[arm[0]]) < 0.05
    with pytest.raises(ValueError, match="finite"):
        loop.set_action(np.full(spec.nu, np.nan))
    assert loop.rejected["action"] == 1
    # an operator engages: the arms stay where the policy left them, then follow the operator
    ee = loop.ik.forward()[:, :3, 3].copy()
    op = ScriptedOperator.for_loop(loop)
    info = loop.tick(op(0.0), now=0.0)
    assert not loop.action_driven and "policy" not in info.held
    assert np.abs(loop.ik.forward()[:, :3, 3] - ee).max() < 0.01


def test_studio_eval_runs_a_policy_checkpoint(episode_dataset: Path, tmp_path: Path) -> None:
    from studio.evaluate import evaluate, run_policy_episode

    config = PolicyConfig.tiny(chunk=5, batch=4)
    out = tmp_path / "run"
    train(config, TrainConfig(episode_dataset, out, steps=2, save_every=2), on_progress=None)
    result = evaluate(
        "can_sorting",
        "h1_standin",
        1,
        0,
        tmp_path / "eval",
        operator=str(out / "last.pt"),
        objects=1,
        max_seconds=2.0,
        temporal_m=0.5,
    )
    assert result["operator"].endswith("last.pt") and set(result["rates"]) == {"pick", "place"}
    assert result["temporal_m"] == 0.5
    assert (tmp_path / "eval" / "results.json").exists()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gr1 = load_robot("gr1_gripper")
    with pytest.raises(PolicyError, match="trained on h1_standin"):
        PolicyRunner(out).check_robot(gr1)
    seen: list[float] = []  # watch: called after every control tick with the run and the time
    run_policy_episode(
        "can_sorting",
        "h1_standin",
        0,
        PolicyRunner(out),
        max_seconds=0.25,
        objects=1,
        watch=lambda run, t: seen.append(t) if run.current_object() else None,
    )
    assert 15 <= len(seen) <= 16 and seen[0] == 0.0 and seen[-1] < 0.25 and np.allclose(np.diff(seen), 1 / 60)


def test_training_runs_under_torchrun_with_two_processes(episode_dataset: Path, tmp_path: Path) -> None:
    """PyTorch's own launcher, two CPU processes (gloo): DDP averages the gradients, rank 0 writes."""
    import subprocess
    import sys

    out = tmp_path / "ddp"
    cmd = [
        *(sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2"),
        *("-m", "studio.cli", "train", "--dataset", str(episode_dataset), "--out", str(out)),
        *("--steps", "3", "--batch", "2", "--chunk", "5", "--device", "cpu", "--threads", "1"),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=Path(__file__).parent.parent)
    assert r.returncode == 0, r.stderr[-2000:]
    _, payload = load_policy(out)
    assert payload["step"] == 3


def test_a_robot_ships_a_default_policy_per_task(
    episode_dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``robots/NAME/policies/TASK.pt`` is the policy the robot ships for a task: ``studio eval
    --operator default`` takes it, the server lists it first for a session of that task and
    starts it, and a task the robot ships nothing for is refused with what it does ship."""
    import shutil

    from studio import cli
    from studio.config import ServeConfig, SessionConfig
    from studio.policy.files import default_policy, shipped_policies
    from studio.server.actions import Studio
    from studio.server.commands import PolicyCommand

    robots = tmp_path / "robots"
    shutil.copytree(Path(__file__).parent / "fixtures" / "robots" / "h1_standin", robots / "h1_standin")
    monkeypatch.setenv("STUDIO_ROBOTS_PATH", str(robots))
    spec = load_robot("h1_standin")
    assert spec.root == robots / "h1_standin" and shipped_policies(spec.root) == {}
    train(
        PolicyConfig.tiny(chunk=5, batch=4),
        TrainConfig(episode_dataset, tmp_path / "run", steps=1),
        on_progress=None,
    )
    shipped = spec.root / "policies" / "can_sorting.pt"
    shipped.parent.mkdir()
    shutil.copyfile(tmp_path / "run" / "last.pt", shipped)
    assert default_policy(spec.root, spec.name, "can_sorting") == shipped
    with pytest.raises(
        PolicyError, match=r"ships no policy for task can_insertion \(it ships policies for can_sorting"
    ):
        cli.eval(task="can_insertion", robot="h1_standin", operator="default", out=tmp_path / "eval")
    app = Studio(
        SessionConfig(
            robot="h1_standin", scene="can_sorting", dataset=str(tmp_path / "ds"), width=64, height=48
        ),
        ServeConfig(policies=tmp_path / "policies"),
    )
    try:
        assert app.checkpoints() == [str(shipped)]
        actor = app.control.issue("api", "API client {n}")
        app.control.take(actor)
        st = app.policy(actor, PolicyCommand.START, str(shipped))
        assert st["checkpoints"] == [str(shipped)] and st["rollout"]["checkpoint"] == str(shipped)
        app.policy(actor, PolicyCommand.STOP)
    finally:
        app._drop_rollout()
        app.session.recorder.close()
