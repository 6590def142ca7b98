"""DINOv2's ViT-S/14, written here with the official parameter names.

No PyPI package ships DINOv2's weights and the hub loaders download them, so the network is
defined here so that the official checkpoint (``dinov2_vits14_pretrain.pth``, from
facebookresearch/dinov2) loads *strictly* from a local file: ``patch_embed.proj``,
``cls_token``, ``pos_embed``, ``mask_token``, ``blocks.<i>.{norm1, attn.qkv, attn.proj,
ls1.gamma, norm2, mlp.fc1, mlp.fc2, ls2.gamma}``, ``norm``. The checkpoint was trained at 518 px
(a 37x37 grid of position embeddings); other input sizes get the grid interpolated bicubically
as the official code does (with its 0.1 offset, no antialiasing).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

from studio.policy.config import PolicyError

PATCH = 14


class _PatchEmbed(nn.Module):
    def __init__(self, dim: int) -> None:
        super().__init__()
        self.proj = nn.Conv2d(3, dim, kernel_size=PATCH, stride=PATCH)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.proj(x).flatten(2).transpose(1, 2)  # (B, h*w, D), row-major over the grid


class _Attention(nn.Module):
    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.heads = heads
        self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, N, D = x.shape
        qkv = self.qkv(x).reshape(B, N, 3, self.heads, D // self.heads).permute(2, 0, 3, 1, 4)
        y = F.scaled_dot_product_attention(qkv[0], qkv[1], qkv[2])
        return self.proj(y.transpose(1, 2).reshape(B, N, D))


class _Mlp(nn.Module):
    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc2(F.gelu(self.fc1(x)))


class _LayerScale(nn.Module):
    def __init__(self, dim: int, init: float) -> None:
        super().__init__()
        self.gamma = nn.Parameter(torch.full((dim,), init))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.gamma


class _Block(nn.Module):
    def __init__(self, dim: int, heads: int, mlp_ratio: float, ls_init: float) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, eps=1e-6)
        self.attn = _Attention(dim, heads)
        self.ls1 = _LayerScale(dim, ls_init)
        self.norm2 = nn.LayerNorm(dim, eps=1e-6)
        self.mlp = _Mlp(dim, int(dim * mlp_ratio))
        self.ls2 = _LayerScale(dim, ls_init)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x + self.ls1(self.attn(self.norm1(x)))
        return x + self.ls2(self.mlp(self.norm2(x)))


class DinoV2(nn.Module):
    """A DINOv2 vision transformer (ViT-S/14 by default: 384 wide, 12 blocks, 6 heads).

    ``forward(x)`` takes images (B, 3, H, W), ImageNet-normalised, H and W multiples of 14, and
    returns the final-normed patch tokens as a feature map (B, D, H/14, W/14).
    """

    def __init__(
        self,
        dim: int = 384,
        depth: int = 12,
        heads: int = 6,
        mlp_ratio: float = 4.0,
        train_size: int = 518,
        ls_init: float = 1.0,
    ) -> None:
        super().__init__()
        self.dim = dim
        grid = train_size // PATCH
        self.patch_embed = _PatchEmbed(dim)
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, 1 + grid * grid, dim))
        self.mask_token = nn.Parameter(torch.zeros(1, dim))  # used by DINOv2's own training only
        self.blocks = nn.ModuleList(_Block(dim, heads, mlp_ratio, ls_init) for _ in range(depth))
        self.norm = nn.LayerNorm(dim, eps=1e-6)
        nn.init.trunc_normal_(self.pos_embed, std=0.02)
        nn.init.normal_(self.cls_token, std=1e-6)
        for m in self.modules():
            if isinstance(m, nn.Linear):
                nn.init.trunc_normal_(m.weight, std=0.02)
                nn.init.zeros_(m.bias)

    def interpolate_pos_encoding(self, h: int, w: int) -> torch.Tensor:
        """Position embeddings (1, 1 + h*w, D) for an h x w patch grid."""
        n = self.pos_embed.shape[1] - 1
        m = int(math.sqrt(n))
        if h == w == m:
            return self.pos_embed
        pos = self.pos_embed.float()
        grid = pos[:, 1:].reshape(1, m, m, self.dim).permute(0, 3, 1, 2)
        # the official code scales by (side + 0.1) / m to avoid a floating-point off-by-one
        grid = F.interpolate(
            grid, scale_factor=((h + 0.1) / m, (w + 0.1) / m), mode="bicubic", antialias=False
        )
        if grid.shape[-2:] != (h, w):
            raise PolicyError(f"position grid interpolated to {tuple(grid.shape[-2:])}, not {(h, w)}")
        grid = grid.permute(0, 2, 3, 1).reshape(1, h * w, self.dim)
        return torch.cat([pos[:, :1], grid], dim=1).to(self.pos_embed.dtype)

    def tokens(self, x: torch.Tensor) -> torch.Tensor:
        """All output tokens (B, 1 + h*w, D), the class token first."""
        B, _, H, W = x.shape
        if H % PATCH or W % PATCH:
            raise PolicyError(f"image {H}x{W}: sides must be multiples of {PATCH}")
        t = self.patch_embed(x)
        t = torch.cat([self.cls_token.expand(B, -1, -1), t], dim=1)
        t = t + self.interpolate_pos_encoding(H // PATCH, W // PATCH)
        for blk in self.blocks:
            t = blk(t)
        return self.norm(t)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, _, H, W = x.shape
        patches = self.tokens(x)[:, 1:]
        # tokens run row-major over the (H/14, W/14) grid: reshape as (h, w), then channels first
        # (Open-TeleVision's code reshaped as (w, h), scrambling the grid)
        return patches.reshape(B, H // PATCH, W // PATCH, self.dim).permute(0, 3, 1, 2)


def load_state(module: nn.Module, path: str | Path, what: str) -> None:
    """Load a local state dict strictly into ``module``, with errors that say what is wrong."""
    p = Path(path).expanduser()
    if not p.is_file():
        raise PolicyError(f"{what} weights {p} not found")
    try:
        state = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # torch raises several kinds on a bad file
        raise PolicyError(f"{what} weights {p} cannot be read: {e}") from e
    if isinstance(state, dict) and "model" in state and isinstance(state["model"], dict):
        state = state["model"]
    try:
        module.load_state_dict(state, strict=True)
    except RuntimeError as e:
        raise PolicyError(f"{what} weights {p} do not fit: {e}") from e


#: Where facebookresearch/dinov2 publishes the ViT-S/14 checkpoint (for online users).
DINOV2_VITS14_URL = "https://dl.fbaipublicfiles.com/dinov2/dinov2_vits14/dinov2_vits14_pretrain.pth"


def dinov2_vits14(weights: str | Path | None = None) -> DinoV2:
    """ViT-S/14 with the official checkpoint's weights from ``weights`` (a local file, or an
    http(s) URL such as :data:`DINOV2_VITS14_URL`, fetched into torch's hub cache), or randomly
    initialised with a warning when None."""
    net = DinoV2()
    if isinstance(weights, str) and weights.startswith(("http://", "https://")):
        try:
            state = torch.hub.load_state_dict_from_url(weights, map_location="cpu")
        except Exception as e:  # no network, a bad URL
            raise PolicyError(f"DINOv2 weights could not be fetched from {weights}: {e}") from e
        net.load_state_dict(state, strict=True)
        return net
    if weights is None:
        warnings.warn(
            "DINOv2 ViT-S/14 is randomly initialised (no backbone_weights given): download "
            "dinov2_vits14_pretrain.pth from facebookresearch/dinov2 and pass its path for the "
            "paper's pretrained features",
            stacklevel=2,
        )
    else:
        load_state(net, weights, "DINOv2")
    return net
