"""Hands-free commands read from the operator's hands.

The ending gesture closes a recorded episode without touching a keyboard, as in the paper's data
collection flow: **both hands open, palms up, held for a second** (a "that's it" shrug). It was
chosen because it never happens while manipulating: grasping closes the fingers and a working
palm faces down or sideways. With controllers standing in for hands (no finger joints) the palms
alone count, with the triggers released.

Engaging (start following) is the headset page's two-hand pinch, see ``web/xr/xr.js``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from studio.frames import xr_to_robot
from studio.hands import TIPS
from studio.operator import HandInput, OperatorInput, check_hand

# joints at the base of each finger's first phalanx (index..pinky), WebXR order
_KNUCKLES = (6, 11, 16, 21)


def palm_up(hand: HandInput, min_cos: float = 0.7) -> bool:
    """The palm faces up: the back of the hand (the wrist frame's z, robot convention) points
    down to within acos(min_cos)."""
    T = xr_to_robot(np.asarray(hand.wrist))
    return bool(T[2, 2] < -min_cos)


def fingers_open(hand: HandInput, min_ratio: float = 1.6) -> bool:
    """The four fingers are extended: each tip is at least ``min_ratio`` times as far from the
    wrist as its knuckle (about 2.0 for a flat hand, 1.2 for a fist; independent of hand size).
    A controller (no finger joints) counts as open while its trigger is released."""
    if hand.pinch is not None:
        return hand.pinch < 0.1
    p = np.asarray(hand.joints)[:, :3, 3]
    d = np.linalg.norm(p - p[0], axis=1)
    ratios = d[list(TIPS[1:])] / np.maximum(d[list(_KNUCKLES)], 1e-6)
    return bool(np.all(ratios > min_ratio))


@dataclass
class EndingGesture:
    """Detects the ending gesture in a stream of operator samples.

    ``update`` returns True once per gesture, when it has been held for ``hold`` seconds; the
    hands must leave the pose before it can fire again. ``since`` is the stamp at which the
    current hold began (a recorder trims the episode there: the frames after it show the
    operator turning their hands, not the task).
    """

    hold: float = 1.0
    since: float | None = None
    _fired: bool = field(default=False, repr=False)

    def reset(self) -> None:
        self.since, self._fired = None, False

    def active(self, inp: OperatorInput) -> bool:
        """Both hands valid, open, palms up."""
        for hand in inp.hands:
            if hand is None or check_hand(hand) is not None:
                return False
            if not (palm_up(hand) and fingers_open(hand)):
                return False
        return True

    def update(self, inp: OperatorInput | None) -> bool:
        if inp is None or not self.active(inp):
            self.since, self._fired = None, False
            return False
        if self.since is None:
            self.since = inp.stamp
        if not self._fired and inp.stamp - self.since >= self.hold:
            self._fired = True
            return True
        return False

    def fraction(self, now: float) -> float:
        """0..1 of the hold completed at stamp ``now``."""
        if self.since is None:
            return 0.0
        return float(min(1.0, (now - self.since) / self.hold))
