"""First-order filters the controller structures share (:mod:`pyjsb_whirl.linear.structures`): lags in
series and the servo's time constant."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control


def lags(*taus) -> control.StateSpace:
    """First-order lags 1/(tau s + 1) in series (those with tau > 0), SISO."""
    import control
    sys = control.ss([], [], [], [[1.0]])
    for tau in taus:
        if tau > 0:
            sys = control.series(sys, control.tf2ss(control.tf([1.0], [tau, 1.0])))
    return sys


def servo_tau(settings: dict) -> float:
    """The servo's time constant 1/(2 pi f), s, of ``servo.bandwidth-hz`` f (0: ideal servo)."""
    f = settings.get("servo.bandwidth-hz", 0.0)
    return 1.0 / (2.0 * np.pi * f) if f > 0 else 0.0
