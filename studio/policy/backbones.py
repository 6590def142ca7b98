"""Image encoders for ACT: DINOv2 ViT-S/14 (the paper), ResNet18 (ACT's own, an ablation) and
a tiny CNN (CPU runs). Each maps ImageNet-normalised images (B, 3, H, W) to a feature map
(B, C, h, w); :func:`build_backbone` also says C."""

from __future__ import annotations

import warnings

import torch
import torch.nn.functional as F
from torch import nn

from studio.policy.config import PolicyConfig
from studio.policy.dinov2 import DinoV2, dinov2_vits14, load_state

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class FrozenBatchNorm2d(nn.Module):
    """Batch norm with fixed statistics and affine terms (ACT's backbones use it: batches of a
    few images make batch statistics noise). Buffer names match ``nn.BatchNorm2d``'s."""

    weight: torch.Tensor
    bias: torch.Tensor
    running_mean: torch.Tensor
    running_var: torch.Tensor

    def __init__(self, n: int) -> None:
        super().__init__()
        self.register_buffer("weight", torch.ones(n))
        self.register_buffer("bias", torch.zeros(n))
        self.register_buffer("running_mean", torch.zeros(n))
        self.register_buffer("running_var", torch.ones(n))
        self.register_buffer("num_batches_tracked", torch.zeros((), dtype=torch.long))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        scale = self.weight * (self.running_var + 1e-5).rsqrt()
        shift = self.bias - self.running_mean * scale
        return x * scale[None, :, None, None] + shift[None, :, None, None]


class _Basic(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = FrozenBatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = FrozenBatchNorm2d(cout)
        self.downsample: nn.Module | None = None
        if stride != 1 or cin != cout:
            self.downsample = nn.Sequential(
                nn.Conv2d(cin, cout, 1, stride, bias=False), FrozenBatchNorm2d(cout)
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = F.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return F.relu(y + (x if self.downsample is None else self.downsample(x)))


class ResNet18(nn.Module):
    """ResNet18 with torchvision's parameter names (its ``resnet18`` state dict loads strictly);
    ``forward`` returns layer4's map (B, 512, H/32, W/32). ``fc`` is kept only for loading."""

    def __init__(self) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(3, 64, 7, 2, 3, bias=False)
        self.bn1 = FrozenBatchNorm2d(64)
        widths = (64, 128, 256, 512)
        cin = 64
        for i, w in enumerate(widths):
            stride = 1 if i == 0 else 2
            setattr(self, f"layer{i + 1}", nn.Sequential(_Basic(cin, w, stride), _Basic(w, w, 1)))
            cin = w
        self.fc = nn.Linear(512, 1000)
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.max_pool2d(F.relu(self.bn1(self.conv1(x))), 3, 2, 1)
        for i in range(1, 5):
            x = getattr(self, f"layer{i}")(x)
        return x


class TinyCNN(nn.Module):
    """Three convolutions (width 64), the first two of stride 2 and the last of ``last_stride``:
    (B, 64, H/8, W/8) by default, (B, 64, H/4, W/4) with 1. For CPU training and tests."""

    def __init__(self, width: int = 64, last_stride: int = 2) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(3, width // 2, 5, 2, 2),
            nn.GroupNorm(8, width // 2),
            nn.ReLU(),
            nn.Conv2d(width // 2, width, 3, 2, 1),
            nn.GroupNorm(8, width),
            nn.ReLU(),
            nn.Conv2d(width, width, 3, last_stride, 1),
            nn.ReLU(),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out: torch.Tensor = self.net(x)
        return out


def _bare(config: PolicyConfig) -> tuple[nn.Module, int]:
    if config.backbone == "dinov2_vits14":
        return DinoV2(), 384
    if config.backbone == "resnet18":
        return ResNet18(), 512
    return TinyCNN(last_stride=1 if config.keypoints else 2), 64


class Backbone(nn.Module):
    """Normalises uint8-range or [0, 1] RGB images and runs the chosen encoder.

    ``forward(images)`` takes (B, 3, H, W) floats in [0, 1] and returns (B, C, h, w).
    """

    mean: torch.Tensor
    std: torch.Tensor

    def __init__(self, config: PolicyConfig, load_weights: bool = True) -> None:
        super().__init__()
        self.frozen = config.freeze_backbone
        w = config.backbone_weights
        self.net: nn.Module
        if not load_weights:  # the weights come from a checkpoint next: build, do not load
            self.net, self.channels = _bare(config)
        elif config.backbone == "dinov2_vits14":
            self.net, self.channels = dinov2_vits14(w), 384
        elif config.backbone == "resnet18":
            self.net, self.channels = ResNet18(), 512
            if w is None:
                warnings.warn(
                    "ResNet18 is randomly initialised (no backbone_weights given): pass "
                    "torchvision's resnet18 ImageNet state dict for pretrained features",
                    stacklevel=2,
                )
            else:
                load_state(self.net, w, "ResNet18")
        else:
            self.net, self.channels = _bare(config)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)
        if self.frozen:
            self.net.requires_grad_(False)
        for name, p in self.net.named_parameters():
            if name.startswith(("fc.", "mask_token")):
                p.requires_grad_(False)  # kept for strict loading; unused here (and by DDP)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        x = (images - self.mean) / self.std
        if self.frozen:
            with torch.no_grad():
                out: torch.Tensor = self.net(x)
            return out
        out = self.net(x)
        return out
