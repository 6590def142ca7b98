"""Policies: ACT with a DINOv2 (or ResNet18, or tiny CNN) stereo backbone, its training, and
rollouts with temporal aggregation. Needs torch (the ``learn`` extra)."""

from studio.policy.aggregate import TemporalAggregator
from studio.policy.checkpoint import load_policy, read_checkpoint, save_checkpoint
from studio.policy.config import PolicyConfig, PolicyError

__all__ = [
    "PolicyConfig",
    "PolicyError",
    "TemporalAggregator",
    "load_policy",
    "read_checkpoint",
    "save_checkpoint",
]
