"""ACT: action chunking with transformers (Zhao et al. 2023), as Open-TeleVision trains it.

A conditional VAE. Training: a transformer encoder reads [CLS, state, the action chunk] and
gives the latent style z's mean and log-variance; the policy's transformer then encodes
[z, state, image tokens of every camera] and decodes ``chunk`` queries into ``chunk`` absolute
joint-position actions. Inference uses z = 0. The loss is L1 on the (unpadded) actions plus
``kl_weight`` times the KL term. Position embeddings are added to queries and keys in every
layer (DETR's post-norm layers, as ACT builds them).

Two differences from the original code, on purpose: every configured decoder layer counts (the
original builds 7 but, through DETR's intermediate-output indexing, only the first one's output
reached the loss), and the image patch grid keeps its (h, w) layout (see ``dinov2.py``).

State and actions are normalised inside the module with the dataset's mean and std (saved in its
state dict), so a checkpoint is used with raw joint positions in and out.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from studio.policy.backbones import Backbone
from studio.policy.config import PolicyConfig, PolicyError


def sine_table(n: int, dim: int) -> torch.Tensor:
    """The fixed 1D sinusoidal position table (n, dim) of "Attention is all you need"."""
    pos = torch.arange(n, dtype=torch.float32)[:, None]
    i = torch.arange(dim, dtype=torch.float32)[None, :]
    angle = pos / torch.pow(10000.0, 2 * torch.div(i, 2, rounding_mode="floor") / dim)
    return torch.where(i.long() % 2 == 0, torch.sin(angle), torch.cos(angle))


def sine_2d(h: int, w: int, dim: int) -> torch.Tensor:
    """DETR's normalised 2D sine embedding of an h x w grid, (h*w, dim): half the channels for
    the row, half for the column."""
    half = dim // 2
    scale = 2 * math.pi
    y = (torch.arange(1, h + 1, dtype=torch.float32) / (h + 1e-6) * scale)[:, None].expand(h, w)
    x = (torch.arange(1, w + 1, dtype=torch.float32) / (w + 1e-6) * scale)[None, :].expand(h, w)
    t = torch.arange(half, dtype=torch.float32)
    t = 10000.0 ** (2 * torch.div(t, 2, rounding_mode="floor") / half)
    px, py = x[..., None] / t, y[..., None] / t
    px = torch.stack([px[..., 0::2].sin(), px[..., 1::2].cos()], dim=3).flatten(2)
    py = torch.stack([py[..., 0::2].sin(), py[..., 1::2].cos()], dim=3).flatten(2)
    return torch.cat([py, px], dim=2).reshape(h * w, dim)


class _EncoderLayer(nn.Module):
    def __init__(self, c: PolicyConfig) -> None:
        super().__init__()
        self.attn = nn.MultiheadAttention(c.hidden, c.heads, dropout=c.dropout, batch_first=True)
        self.ff = nn.Sequential(
            nn.Linear(c.hidden, c.ff), nn.ReLU(), nn.Dropout(c.dropout), nn.Linear(c.ff, c.hidden)
        )
        self.norm1, self.norm2 = nn.LayerNorm(c.hidden), nn.LayerNorm(c.hidden)
        self.drop = nn.Dropout(c.dropout)

    def forward(self, x: torch.Tensor, pos: torch.Tensor, pad: torch.Tensor | None = None) -> torch.Tensor:
        q = x + pos
        x = self.norm1(x + self.drop(self.attn(q, q, x, key_padding_mask=pad, need_weights=False)[0]))
        return self.norm2(x + self.drop(self.ff(x)))


class _DecoderLayer(nn.Module):
    def __init__(self, c: PolicyConfig) -> None:
        super().__init__()
        self.self_attn = nn.MultiheadAttention(c.hidden, c.heads, dropout=c.dropout, batch_first=True)
        self.cross_attn = nn.MultiheadAttention(c.hidden, c.heads, dropout=c.dropout, batch_first=True)
        self.ff = nn.Sequential(
            nn.Linear(c.hidden, c.ff), nn.ReLU(), nn.Dropout(c.dropout), nn.Linear(c.ff, c.hidden)
        )
        self.norm1, self.norm2, self.norm3 = (nn.LayerNorm(c.hidden) for _ in range(3))
        self.drop = nn.Dropout(c.dropout)

    def forward(
        self, x: torch.Tensor, memory: torch.Tensor, pos: torch.Tensor, query_pos: torch.Tensor
    ) -> torch.Tensor:
        q = x + query_pos
        x = self.norm1(x + self.drop(self.self_attn(q, q, x, need_weights=False)[0]))
        a = self.cross_attn(x + query_pos, memory + pos, memory, need_weights=False)[0]
        x = self.norm2(x + self.drop(a))
        return self.norm3(x + self.drop(self.ff(x)))


class SpatialSoftmax(nn.Module):
    """K keypoints from a feature map: a 1x1 convolution gives K score maps, a softmax over
    each map's cells (with a learned temperature) weighs the cells' centres in [-1, 1], and
    ``forward`` returns the expected positions (B, K, 2) as (x, y)."""

    def __init__(self, channels: int, k: int) -> None:
        super().__init__()
        self.score = nn.Conv2d(channels, k, 1)
        self.log_temp = nn.Parameter(torch.zeros(()))

    def forward(self, feats: torch.Tensor) -> torch.Tensor:
        h, w = feats.shape[-2:]
        logits = self.score(feats).flatten(2) / self.log_temp.exp()  # (B, K, h*w)
        weights = logits.softmax(dim=-1)
        ys = torch.linspace(-1.0, 1.0, h, device=feats.device, dtype=feats.dtype)
        xs = torch.linspace(-1.0, 1.0, w, device=feats.device, dtype=feats.dtype)
        grid = torch.stack(torch.meshgrid(xs, ys, indexing="xy"), dim=-1).reshape(h * w, 2)
        return weights @ grid


class ACT(nn.Module):
    """The ACT policy for a robot with ``n_joints`` joints in its action layout.

    ``forward(state, images, actions, is_pad)`` (training) returns (predicted actions
    (B, chunk, n) normalised, mu, logvar); :meth:`loss` the training loss; :meth:`predict`
    (inference) raw actions (B, chunk, n) from raw state (B, n) and images (B, cams, 3, H, W) in
    [0, 1].
    """

    state_mean: torch.Tensor
    state_std: torch.Tensor
    noise_mask: torch.Tensor
    state_keep: torch.Tensor
    action_mean: torch.Tensor
    action_std: torch.Tensor
    cvae_pos: torch.Tensor

    def __init__(self, config: PolicyConfig, n_joints: int, load_weights: bool = True) -> None:
        super().__init__()
        self.config, self.n = config, n_joints
        c = config
        self.backbone = Backbone(c, load_weights)
        self.input_proj: nn.Module
        if c.keypoints:  # one token per keypoint: its position, projected, plus its identity
            self.keypoints = SpatialSoftmax(self.backbone.channels, c.keypoints)
            self.input_proj = nn.Linear(2, c.hidden)
            self.keypoint_embed = nn.Parameter(torch.zeros(c.keypoints, c.hidden))
            nn.init.normal_(self.keypoint_embed, std=0.02)
        else:
            self.input_proj = nn.Conv2d(self.backbone.channels, c.hidden, 1)
        self.camera_embed = nn.Parameter(torch.zeros(c.n_cameras, c.hidden))
        # the CVAE encoder
        self.cls_embed = nn.Parameter(torch.zeros(1, 1, c.hidden))
        self.enc_state_proj = nn.Linear(n_joints, c.hidden)
        self.enc_action_proj = nn.Linear(n_joints, c.hidden)
        self.cvae = nn.ModuleList(_EncoderLayer(c) for _ in range(c.enc_layers))
        self.latent_proj = nn.Linear(c.hidden, 2 * c.latent)
        self.register_buffer("cvae_pos", sine_table(2 + c.chunk, c.hidden)[None], persistent=False)
        # the policy transformer
        self.latent_out_proj = nn.Linear(c.latent, c.hidden)
        self.state_proj = nn.Linear(n_joints, c.hidden)
        self.extra_pos = nn.Parameter(torch.zeros(2, c.hidden))  # for the latent and state tokens
        self.encoder = nn.ModuleList(_EncoderLayer(c) for _ in range(c.enc_layers))
        self.decoder = nn.ModuleList(_DecoderLayer(c) for _ in range(c.dec_layers))
        self.decoder_norm = nn.LayerNorm(c.hidden)
        self.query_embed = nn.Parameter(torch.zeros(c.chunk, c.hidden))
        self.action_head = nn.Linear(c.hidden, n_joints)
        for p in (self.camera_embed, self.cls_embed, self.extra_pos, self.query_embed):
            nn.init.normal_(p, std=0.02)
        # normalisation (set from the dataset's stats before training; saved with the weights)
        for name in ("state_mean", "action_mean"):
            self.register_buffer(name, torch.zeros(n_joints))
        for name in ("state_std", "action_std"):
            self.register_buffer(name, torch.ones(n_joints))
        # which state inputs get training noise (config.state_noise); set by the trainer
        self.register_buffer("noise_mask", torch.ones(n_joints), persistent=False)
        # which state inputs the policy sees at all (config.state_drop: the rest are zeroed)
        out = [i for i in c.state_drop if i >= n_joints]
        if out:
            raise PolicyError(f"state_drop {out} out of range for a state of {n_joints} joints")
        keep = torch.ones(n_joints)
        keep[list(c.state_drop)] = 0.0
        self.register_buffer("state_keep", keep, persistent=False)

    def set_stats(
        self, state_mean: np.ndarray, state_std: np.ndarray, action_mean: np.ndarray, action_std: np.ndarray
    ) -> None:
        """Normalisation from the dataset (arrays of n_joints); tiny stds are clipped."""
        for name, v in zip(
            ("state_mean", "state_std", "action_mean", "action_std"),
            (state_mean, state_std, action_mean, action_std),
            strict=True,
        ):
            t = torch.as_tensor(v, dtype=torch.float32).reshape(self.n)
            if not torch.isfinite(t).all():
                raise PolicyError(f"normalisation {name} is not finite")
            if name.endswith("std"):
                t = t.clamp(min=1e-2)
            getattr(self, name).copy_(t)

    def _image_tokens(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        B, n_cam = images.shape[:2]
        if n_cam != self.config.n_cameras:
            raise PolicyError(f"policy takes {self.config.n_cameras} camera image(s), got {n_cam}")
        if self.config.keypoints:
            xy = self.keypoints(self.backbone(images.flatten(0, 1)))  # (B*K, P, 2)
            tokens = self.input_proj(xy) + self.keypoint_embed[None]
            P, D = tokens.shape[1:]
            pos = self.camera_embed[:, None, :].expand(n_cam, P, D).reshape(1, n_cam * P, D)
            return tokens.reshape(B, n_cam * P, D), pos.expand(B, -1, -1)
        feats = self.input_proj(self.backbone(images.flatten(0, 1)))  # (B*K, D, h, w)
        _, D, h, w = feats.shape
        feats = feats.reshape(B, n_cam, D, h * w).permute(0, 1, 3, 2)  # (B, K, h*w, D)
        pos = sine_2d(h, w, D).to(feats)[None, None] + self.camera_embed[None, :, None, :]
        return feats.reshape(B, n_cam * h * w, D), pos.expand(B, -1, -1, -1).reshape(B, n_cam * h * w, D)

    def forward(
        self,
        state: torch.Tensor,
        images: torch.Tensor,
        actions: torch.Tensor | None = None,
        is_pad: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        c = self.config
        B = state.shape[0]
        s = (state - self.state_mean) / self.state_std
        if self.training and c.state_noise > 0:
            s = s + c.state_noise * self.noise_mask * torch.randn_like(s)
        if c.state_drop:
            s = s * self.state_keep
        if actions is not None:
            a = (actions - self.action_mean) / self.action_std
            x = torch.cat(
                [self.cls_embed.expand(B, -1, -1), self.enc_state_proj(s)[:, None], self.enc_action_proj(a)],
                dim=1,
            )
            pad = None
            if is_pad is not None:
                pad = torch.cat([torch.zeros(B, 2, dtype=torch.bool, device=state.device), is_pad], dim=1)
            pos = self.cvae_pos.expand(B, -1, -1)
            for layer in self.cvae:
                x = layer(x, pos, pad)
            mu, logvar = self.latent_proj(x[:, 0]).chunk(2, dim=-1)
            z = mu + torch.randn_like(mu) * (0.5 * logvar).exp()
        else:
            mu = logvar = None
            z = torch.zeros(B, c.latent, device=state.device, dtype=state.dtype)
        img, img_pos = self._image_tokens(images)
        mem = torch.cat([self.latent_out_proj(z)[:, None], self.state_proj(s)[:, None], img], dim=1)
        pos = torch.cat([self.extra_pos[None].expand(B, -1, -1), img_pos], dim=1)
        for layer in self.encoder:
            mem = layer(mem, pos)
        q = torch.zeros(B, c.chunk, c.hidden, device=state.device, dtype=mem.dtype)
        qpos = self.query_embed[None].expand(B, -1, -1)
        for dec in self.decoder:
            q = dec(q, mem, pos, qpos)
        return self.action_head(self.decoder_norm(q)), mu, logvar

    def loss(
        self, state: torch.Tensor, images: torch.Tensor, actions: torch.Tensor, is_pad: torch.Tensor
    ) -> tuple[torch.Tensor, dict[str, float]]:
        """L1 over the real (unpadded) actions in normalised units plus kl_weight x KL."""
        pred, mu, logvar = self(state, images, actions, is_pad)
        return self.loss_terms(pred, mu, logvar, actions, is_pad)

    def loss_terms(
        self,
        pred: torch.Tensor,
        mu: torch.Tensor | None,
        logvar: torch.Tensor | None,
        actions: torch.Tensor,
        is_pad: torch.Tensor,
    ) -> tuple[torch.Tensor, dict[str, float]]:
        """The loss from a training forward's outputs (used under DistributedDataParallel too)."""
        if mu is None or logvar is None:
            raise PolicyError("the loss needs a training forward (with actions)")
        err, count = self.l1_sum(pred, actions, is_pad)
        l1 = err / count.clamp(min=1.0)
        kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp())).sum(-1).mean()
        total = l1 + self.config.kl_weight * kl
        return total, {"loss": float(total.detach()), "l1": float(l1.detach()), "kl": float(kl.detach())}

    def l1_sum(
        self, pred: torch.Tensor, actions: torch.Tensor, is_pad: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The summed absolute error of normalised predictions against raw ``actions`` over the
        real (unpadded) ones, and how many values it sums: the L1 is their ratio."""
        target = (actions - self.action_mean) / self.action_std
        valid = (~is_pad).unsqueeze(-1).to(pred.dtype)
        return ((pred - target).abs() * valid).sum(), valid.sum() * self.n

    @torch.no_grad()
    def predict(self, state: torch.Tensor, images: torch.Tensor) -> torch.Tensor:
        """Raw joint-position actions (B, chunk, n) from raw state (B, n) and images."""
        pred, _, _ = self(state, images)
        return pred * self.action_std + self.action_mean

    def param_groups(self) -> list[dict[str, object]]:
        """AdamW groups: the backbone at its own learning rate (ACT's lr_backbone)."""
        bb = [p for p in self.backbone.parameters() if p.requires_grad]
        ids = {id(p) for p in self.backbone.parameters()}
        rest = [p for p in self.parameters() if p.requires_grad and id(p) not in ids]
        groups: list[dict[str, object]] = [{"params": rest, "lr": self.config.lr}]
        if bb:
            groups.append({"params": bb, "lr": self.config.lr_backbone})
        return groups
