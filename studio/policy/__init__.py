"""Policies: ACT with a DINOv2 (or ResNet18, or tiny CNN) stereo backbone, its training, and
rollouts with temporal aggregation. Training and running one needs torch (the ``learn`` extra);
this package imports nothing itself, so that what needs no torch (:mod:`studio.policy.files`:
which policies there are) works without it."""
