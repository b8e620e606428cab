"""Coupled critical whirl-flutter speed: bracket and refine on the identified damping.

``zeta(V)`` of the whirl response is smooth and close to linear near its zero,
so a secant step from the two latest runs lands near the root; two runs
``tol`` apart around that estimate then prove the bracket. Typical cost:
5-7 runs to 0.05 m/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from ..core.errors import UserError


class NoBoundary(UserError):
    """The search found no stability boundary: no zero crossing in range, or no identifiable damping."""
MIN_TOL_MPS = 1e-4      # speeds are rounded to 1e-6 m/s: a narrower bracket could never be proven


def check_tol(tol, name: str = "tol") -> float:
    """A bracket width the search can reach: finite and at least :data:`MIN_TOL_MPS` (else it never ends)."""
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not math.isfinite(tol) or tol < MIN_TOL_MPS:
        raise UserError(f"{name} must be a finite bracket width of at least {MIN_TOL_MPS:g} m/s, got {tol!r}")
    return float(tol)


@dataclass
class BoundaryResult:
    critical_speed_mps: float
    frequency_rad_s: float
    bracket: tuple[float, float]
    simulations: int
    history: list = field(default_factory=list)   # (speed, zeta, omega)


def find_boundary(evaluate: Callable[[float], tuple[float, float]], guess: float,
                  lo: float, hi: float, tol: float = 0.05, step: float = 2.0,
                  max_runs: int = 30) -> BoundaryResult:
    """Root of ``zeta(V)`` (positive below, negative above) in [lo, hi].

    Parameters
    ----------
    evaluate : callable
        speed (m/s) -> (zeta, omega_rad_s) of one simulation.
    guess : float
        First speed to try, m/s.
    tol : float
        Width of the final bracket, m/s.
    """
    tol = check_tol(tol)
    cache: dict[float, tuple[float, float]] = {}
    hist = []

    def snap(v: float) -> float:
        """Speeds are clipped to [lo, hi] and rounded to 1e-6 m/s, so the cache keys are exact."""
        return round(min(max(v, lo), hi), 6)

    def f(v: float) -> float:
        if v not in cache:
            if len(cache) >= max_runs:
                raise NoBoundary(f"boundary search did not converge in {max_runs} runs")
            z, w = evaluate(v)
            if math.isnan(z):
                raise NoBoundary(f"damping could not be identified at {v:g} m/s")
            cache[v] = (z, w)
            hist.append((v, z, w))
        return cache[v][0]

    # 1. bracket
    a = snap(guess)
    za = f(a)
    b = snap(a + step if za > 0 else a - step)
    zb = f(b)
    while (za > 0) == (zb > 0):
        if (b >= hi and zb > 0) or (b <= lo and zb <= 0):
            raise NoBoundary(f"no damping zero crossing between {lo:g} and {hi:g} m/s")
        # secant extrapolation outward, between half a step and four steps
        width = b - a
        est = b - zb * width / (zb - za) if zb != za else b + width
        reach = (est - b) / width
        nxt = b + width * min(max(reach, 0.5), 4.0)
        a, za = b, zb
        b = snap(nxt)
        zb = f(b)
    lo_v, hi_v = (a, b) if za > 0 else (b, a)        # zeta(lo_v) > 0 >= zeta(hi_v)
    # 2. refine: secant estimate, then prove a bracket of width tol around it;
    #    bisect when a secant pass did not halve the bracket (zeta kinks, e.g. saturation)
    use_secant = True
    while abs(hi_v - lo_v) > tol:
        width = abs(hi_v - lo_v)
        zl, zh = cache[lo_v][0], cache[hi_v][0]
        est = lo_v + zl * (hi_v - lo_v) / (zl - zh) if use_secant else 0.5 * (lo_v + hi_v)
        half = tol / 2 * (1 if hi_v > lo_v else -1)
        probes = [est - half * 0.98, est + half * 0.98] if use_secant else [est]
        for v in map(snap, probes):
            if (v - lo_v) * (v - hi_v) < 0:
                if f(v) > 0:
                    lo_v = v
                else:
                    hi_v = v
        use_secant = abs(hi_v - lo_v) <= 0.5 * width
    (zl, wl), (zh, wh) = cache[lo_v], cache[hi_v]
    vc = lo_v + zl * (hi_v - lo_v) / (zl - zh)
    freq = wl + (wh - wl) * (vc - lo_v) / (hi_v - lo_v) if hi_v != lo_v else wl
    return BoundaryResult(vc, freq, (min(lo_v, hi_v), max(lo_v, hi_v)), len(cache), hist)
