"""What a policy is: its architecture and training settings, as one frozen dataclass.

``PolicyConfig.paper()`` is ACT as Open-TeleVision trains it (DINOv2 ViT-S/14 on both stereo
images of 224x308, a CVAE transformer with 4 encoder and 7 decoder layers, hidden 512,
feedforward 3200, chunk 60, KL weight 10); ``PolicyConfig.tiny()`` is a CPU-sized one for tests
and for training on a laptop (a 3-layer CNN on 64x80 images, width 64).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Literal

from studio.errors import StudioError
from studio.policy.aggregate import M_LIMIT

Backbone = Literal["dinov2_vits14", "resnet18", "tiny_cnn"]
Cameras = Literal["stereo", "left"]
LrSchedule = Literal["constant", "cosine"]
NoiseOn = Literal["all", "arms"]
LagOn = Literal["stage", "all"]
LR_SCHEDULES: tuple[str, ...] = ("constant", "cosine")
BACKBONES: tuple[str, ...] = ("dinov2_vits14", "resnet18", "tiny_cnn")
CAMERAS: tuple[str, ...] = ("stereo", "left")


class PolicyError(StudioError):
    """A policy configuration, checkpoint or dataset the policy code cannot use."""


@dataclass(frozen=True)
class PolicyConfig:
    """ACT's architecture and training settings.

    backbone: image encoder; ``dinov2_vits14`` needs image sides that are multiples of 14.
    cameras: ``stereo`` (both eyes, the paper) or ``left`` (the single-image ablation).
    image_hw: the size images are resized to before the backbone (H, W) px.
    backbone_weights: a local checkpoint for the backbone (DINOv2's ``dinov2_vits14_pretrain.pth``
        or torchvision's ResNet18 state dict); None: random initialisation, with a warning.
    freeze_backbone: keep the backbone's weights fixed (its features are then computed without
        gradients: much cheaper training).
    hidden, ff, heads, enc_layers, dec_layers, dropout: the transformer (the CVAE encoder uses
        ``enc_layers`` too, as ACT does). latent: CVAE latent size. chunk: actions predicted per
        step. kl_weight: the KL term's weight.
    lr, lr_backbone, weight_decay, batch: AdamW and the batch size. lr_schedule: ``constant``
    (the paper's), or ``cosine``: both learning rates fall along a half cosine to 0 at the
    training run's last step (its ``steps``; a run stopped earlier by time ends above 0). augment: the paper's image
    augmentations during training. temporal_m: temporal aggregation's m in w_i = exp(-m i).
    keypoints: 0 gives ACT's image tokens (one per cell of the backbone's feature map); K > 0
        replaces them by K spatial-softmax keypoints per camera (Levine et al. 2016): each
        token is an expected image position (x, y), so a small object's place is read with
        sub-cell precision. The tiny CNN then keeps a stride-4 map (16 x 20 at 64 x 80).
    state_noise: training only, Gaussian noise of this std (in the state's normalised units)
        on the state input, so the policy cannot read the whole motion from the joints alone.
    state_noise_on: ``all`` joints, or the ``arms`` only (the hands and neck exact: whether a
        hand has closed stays known).
    state_lag: training only, seconds: the state input is taken from a random earlier frame (up
        to this far back) while the action chunk stays the one from now, so the first motion of
        a demonstration, already in the state, cannot tell the policy where it is going: only
        the image can (the "copycat" failure of behaviour cloning from proprioception).
    state_lag_on: ``stage``: only in the first ``state_lag`` seconds of each stage of the task
        (the episode's start and each time it advanced to the next object), never reaching back
        before the stage began; ``all``: every frame, half of them lagged.
    state_drop: indices of the state's joints left out of the input, in training and in
        rollouts (their normalised values are zeroed); the actions keep every joint. ``studio
        train --state-drop neck`` fills it with the neck's joints, so a policy cannot read where
        the object is from where the demonstrator's head already points: it must turn the head
        from the image.
    """

    backbone: Backbone = "dinov2_vits14"
    cameras: Cameras = "stereo"
    image_hw: tuple[int, int] = (224, 308)
    backbone_weights: str | None = None
    freeze_backbone: bool = False
    hidden: int = 512
    ff: int = 3200
    heads: int = 8
    enc_layers: int = 4
    dec_layers: int = 7
    dropout: float = 0.1
    latent: int = 32
    chunk: int = 60
    kl_weight: float = 10.0
    lr: float = 5e-5
    lr_backbone: float = 5e-6
    weight_decay: float = 1e-4
    batch: int = 45
    lr_schedule: LrSchedule = "constant"
    augment: bool = True
    temporal_m: float = 0.01
    keypoints: int = 0
    state_noise: float = 0.0
    state_noise_on: NoiseOn = "all"
    state_lag: float = 0.0
    state_lag_on: LagOn = "stage"
    state_drop: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.backbone not in BACKBONES:
            raise PolicyError(f"unknown backbone {self.backbone!r}; backbones: {', '.join(BACKBONES)}")
        if self.lr_schedule not in LR_SCHEDULES:
            raise PolicyError(
                f"unknown lr_schedule {self.lr_schedule!r}; schedules: {', '.join(LR_SCHEDULES)}"
            )
        if self.cameras not in CAMERAS:
            raise PolicyError(f"unknown cameras {self.cameras!r}; cameras: {', '.join(CAMERAS)}")
        h, w = self.image_hw
        if h < 16 or w < 16:
            raise PolicyError(f"image size {h}x{w} is too small (16 px a side at least)")
        if self.backbone == "dinov2_vits14" and (h % 14 or w % 14):
            raise PolicyError(f"DINOv2 ViT-S/14 needs image sides that are multiples of 14, not {h}x{w}")
        if self.hidden % self.heads:
            raise PolicyError(f"hidden {self.hidden} must be a multiple of heads {self.heads}")
        for name in ("hidden", "ff", "heads", "enc_layers", "dec_layers", "latent", "chunk", "batch"):
            if getattr(self, name) < 1:
                raise PolicyError(f"{name} must be at least 1")
        if self.state_noise_on not in ("all", "arms"):
            raise PolicyError(f"state_noise_on is 'all' or 'arms', not {self.state_noise_on!r}")
        if self.state_lag_on not in ("stage", "all"):
            raise PolicyError(f"state_lag_on is 'stage' or 'all', not {self.state_lag_on!r}")
        if self.keypoints < 0 or not self.state_noise >= 0 or not 0 <= self.state_lag < 1e3:
            raise PolicyError(
                "keypoints, state_noise and state_lag must be at least 0 (state_lag in seconds)"
            )
        if any(not isinstance(i, int) or i < 0 for i in self.state_drop) or len(set(self.state_drop)) != len(
            self.state_drop
        ):
            raise PolicyError(f"state_drop holds distinct joint indices (0 or more), not {self.state_drop!r}")
        if not abs(self.temporal_m) <= M_LIMIT:
            raise PolicyError(
                f"temporal_m must be within -{M_LIMIT:g} and {M_LIMIT:g} (negative: the newest predictions weigh more)"
            )

    @staticmethod
    def paper(**changes: Any) -> PolicyConfig:
        """The paper's configuration (Open-TeleVision's ACT)."""
        return replace(PolicyConfig(), **changes)

    @staticmethod
    def tiny(**changes: Any) -> PolicyConfig:
        """A CPU-sized configuration: 3-layer CNN on 64x80, width 64, two layers each side."""
        base = PolicyConfig(
            backbone="tiny_cnn",
            image_hw=(64, 80),
            hidden=64,
            ff=256,
            heads=4,
            enc_layers=2,
            dec_layers=2,
            latent=16,
            chunk=30,
            lr=1e-3,
            lr_backbone=1e-3,
            batch=16,
            dropout=0.0,
        )
        return replace(base, **changes)

    @property
    def n_cameras(self) -> int:
        return 2 if self.cameras == "stereo" else 1

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["image_hw"] = list(self.image_hw)
        return d

    @staticmethod
    def from_dict(d: dict[str, Any]) -> PolicyConfig:
        known = {f.name for f in fields(PolicyConfig)}
        extra = sorted(set(d) - known)
        if extra:
            raise PolicyError(f"unknown policy settings: {', '.join(extra)}")
        d = dict(d)
        if "image_hw" in d:
            d["image_hw"] = tuple(int(v) for v in d["image_hw"])
        if "state_drop" in d:
            d["state_drop"] = tuple(int(v) for v in d["state_drop"])
        return PolicyConfig(**d)
