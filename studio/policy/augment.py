"""The paper's image augmentations, on batches of tensors: colour jitter, a random perspective
and affine warp, and Gaussian blur. Every camera of a sample gets the same draw, so the stereo
pair stays consistent (the same warp and colours in both eyes)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F


@dataclass(frozen=True)
class Augment:
    """brightness, contrast, saturation: jitter factors drawn from 1 +- these. hue: a rotation
    of up to this fraction of a turn. perspective: corner displacement (fraction of the half
    side). degrees, translate, scale: the affine part. blur_sigma: a Gaussian blur's sigma range
    (px), applied with probability blur_p."""

    brightness: float = 0.3
    contrast: float = 0.3
    saturation: float = 0.3
    hue: float = 0.03
    perspective: float = 0.1
    degrees: float = 5.0
    translate: float = 0.05
    scale: tuple[float, float] = (0.95, 1.05)
    blur_sigma: tuple[float, float] = (0.1, 1.5)
    blur_p: float = 0.5

    def __call__(self, images: torch.Tensor, gen: torch.Generator | None = None) -> torch.Tensor:
        """images (B, K, 3, H, W) in [0, 1] -> the same shape, augmented."""
        B, K, C, H, W = images.shape
        x = images
        x = self._colour(x, gen)
        x = self._warp(x.reshape(B, K * C, H, W), gen).reshape(B, K, C, H, W)
        x = self._blur(x, gen)
        return x.clamp(0.0, 1.0)

    def _u(self, n: int, lo: float, hi: float, gen: torch.Generator | None) -> torch.Tensor:
        return lo + (hi - lo) * torch.rand(n, generator=gen)

    def _colour(self, x: torch.Tensor, gen: torch.Generator | None) -> torch.Tensor:
        B = x.shape[0]
        v = (B, 1, 1, 1, 1)
        b = self._u(B, 1 - self.brightness, 1 + self.brightness, gen).view(v)
        c = self._u(B, 1 - self.contrast, 1 + self.contrast, gen).view(v)
        s = self._u(B, 1 - self.saturation, 1 + self.saturation, gen).view(v)
        x = x * b
        gray = (0.299 * x[:, :, 0:1] + 0.587 * x[:, :, 1:2] + 0.114 * x[:, :, 2:3]).clamp(0, 1)
        x = (x - gray.mean(dim=(-2, -1), keepdim=True)) * c + gray.mean(dim=(-2, -1), keepdim=True)
        x = (x - gray) * s + gray
        # hue: rotate the chroma plane of YIQ
        a = self._u(B, -self.hue, self.hue, gen) * 2 * math.pi
        yiq = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
        rot = torch.zeros(B, 3, 3)
        rot[:, 0, 0] = 1
        rot[:, 1, 1], rot[:, 1, 2] = a.cos(), -a.sin()
        rot[:, 2, 1], rot[:, 2, 2] = a.sin(), a.cos()
        m = torch.linalg.inv(yiq) @ rot @ yiq  # (B, 3, 3)
        return torch.einsum("bij,bkjhw->bkihw", m.to(x), x)

    def _warp(self, x: torch.Tensor, gen: torch.Generator | None) -> torch.Tensor:
        B, _, H, W = x.shape
        # perspective: where the output's corners come from (normalised coordinates)
        src = torch.tensor([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]).expand(B, 4, 2)
        dst = src + self.perspective * (2 * torch.rand(B, 4, 2, generator=gen) - 1)
        Hm = _homography(src, dst)
        # then the affine part
        ang = self._u(B, -self.degrees, self.degrees, gen) * math.pi / 180
        sc = self._u(B, self.scale[0], self.scale[1], gen)
        t = self.translate * 2 * (2 * torch.rand(B, 2, generator=gen) - 1)
        A = torch.zeros(B, 3, 3)
        A[:, 0, 0], A[:, 0, 1] = ang.cos() / sc, -ang.sin() / sc
        A[:, 1, 0], A[:, 1, 1] = ang.sin() / sc, ang.cos() / sc
        A[:, :2, 2], A[:, 2, 2] = t, 1
        M = A @ Hm
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, H), torch.linspace(-1, 1, W), indexing="ij")
        pts = torch.stack([xs, ys, torch.ones_like(xs)], dim=-1).reshape(1, -1, 3)
        p = pts @ M.transpose(1, 2)
        grid = (p[..., :2] / p[..., 2:].clamp(min=1e-6)).reshape(B, H, W, 2)
        return F.grid_sample(x, grid.to(x), mode="bilinear", padding_mode="border", align_corners=True)

    def _blur(self, x: torch.Tensor, gen: torch.Generator | None) -> torch.Tensor:
        B, K, C, H, W = x.shape
        sigma = self._u(B, *self.blur_sigma, gen)
        on = torch.rand(B, generator=gen) < self.blur_p
        r = torch.arange(-2, 3, dtype=torch.float32)
        k = torch.exp(-(r[None] ** 2) / (2 * sigma[:, None] ** 2))
        k = k / k.sum(1, keepdim=True)
        k = torch.where(on[:, None], k, torch.tensor([0.0, 0.0, 1.0, 0.0, 0.0]))  # identity when off
        y = x.reshape(1, B * K * C, H, W)
        kk = k.repeat_interleave(K * C, dim=0).to(x)
        y = F.conv2d(F.pad(y, (2, 2, 0, 0), mode="replicate"), kk[:, None, None, :], groups=B * K * C)
        y = F.conv2d(F.pad(y, (0, 0, 2, 2), mode="replicate"), kk[:, None, :, None], groups=B * K * C)
        return y.reshape(B, K, C, H, W)


def _homography(src: torch.Tensor, dst: torch.Tensor) -> torch.Tensor:
    """The (B, 3, 3) homographies taking the 4 points ``src`` to ``dst`` (B, 4, 2)."""
    B = src.shape[0]
    rows = []
    for i in range(4):
        x, y = src[:, i, 0], src[:, i, 1]
        u, v = dst[:, i, 0], dst[:, i, 1]
        z, o = torch.zeros_like(x), torch.ones_like(x)
        rows.append(torch.stack([x, y, o, z, z, z, -u * x, -u * y], dim=1))
        rows.append(torch.stack([z, z, z, x, y, o, -v * x, -v * y], dim=1))
    A = torch.stack(rows, dim=1)
    b = dst.reshape(B, 8)
    h = torch.linalg.solve(A, b)
    return torch.cat([h, torch.ones(B, 1)], dim=1).reshape(B, 3, 3)
