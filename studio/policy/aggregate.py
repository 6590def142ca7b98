"""ACT's temporal aggregation (temporal ensembling) of overlapping action chunks.

At every policy step t the policy predicts a chunk for steps t .. t+k-1. The action executed at
step t is the weighted mean of every prediction made for t so far, the oldest first, with
weights w_i = exp(-m i) (i = 0 for the oldest): a larger m weighs the older predictions more
(as in ACT, where a smaller m incorporates new observations faster), m = 0 averages evenly, and
a negative m (beyond ACT) weighs the newest more, for a policy that must follow what it sees
now. As in ACT, the weights are normalised to sum to one.
"""

from __future__ import annotations

from collections import deque

import numpy as np

#: the decays m may take: at |m| = 1 a 30-step chunk's weights already span 13 orders of magnitude
M_LIMIT = 1.0


class TemporalAggregator:
    """Keeps the chunks that still cover a future step and blends them.

    Args:
        chunk: actions per prediction (k). m: the weights' decay (ACT and the paper: 0.01).
    """

    def __init__(self, chunk: int, m: float = 0.01) -> None:
        if chunk < 1 or not abs(m) <= M_LIMIT:
            raise ValueError(f"chunk must be >= 1 and m within -{M_LIMIT:g} and {M_LIMIT:g}, not {m}")
        self.chunk, self.m = chunk, m
        self._chunks: deque[tuple[int, np.ndarray]] = deque()

    def reset(self) -> None:
        self._chunks.clear()

    def add(self, t: int, actions: np.ndarray) -> None:
        """The chunk predicted at step t: (k, n) actions for steps t .. t+k-1."""
        a = np.asarray(actions, dtype=float)
        if a.ndim != 2 or a.shape[0] != self.chunk or not np.isfinite(a).all():
            raise ValueError(f"a chunk is ({self.chunk}, n) finite actions, not {a.shape}")
        if self._chunks and t <= self._chunks[-1][0]:
            raise ValueError(f"chunk for step {t} after one for step {self._chunks[-1][0]}")
        self._chunks.append((t, a))
        while self._chunks and self._chunks[0][0] + self.chunk <= t:
            self._chunks.popleft()

    def __call__(self, t: int) -> np.ndarray:
        """The action for step t (n,), from every chunk that covers it."""
        preds = [a[t - t0] for t0, a in self._chunks if t0 <= t < t0 + self.chunk]
        if not preds:
            raise ValueError(f"no chunk covers step {t}")
        w = np.exp(-self.m * np.arange(len(preds)))
        return (w / w.sum()) @ np.stack(preds)
