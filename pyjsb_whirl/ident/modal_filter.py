"""Modal filtering: each whirl mode's damping from the logged states projected on the linear model's mode shapes.

The nacelle coordinates of a run (each site's theta, psi and their rates) are
a sum of the modes' contributions, ``y(t) = Phi eta(t)``: ``Phi`` holds the
mode shapes (eigenvectors) restricted to the logged channels, ``eta`` the
modal coordinates. With the shapes of the linear model at the run's speed
(:func:`pyjsb_whirl.linear.modes.whirl_basis`) the logged channels are
projected on them, ``eta = Phi^+ y`` (the modal filter of Meirovitch & Baruh,
"Control of self-adjoint distributed-parameter systems", J. Guidance 5(1),
1982, 60-66; Zhang, Allemang & Brown, "A modal parameter identification
method using the modal filter", 1990), so that two modes the coordinates
(L + R)/2 and (L - R)/2 see mixed come apart: each modal coordinate holds one
mode, ``eta_k(t) ~ c_k exp(lambda_k t)``, plus whatever of the other modes
the linear shapes do not remove.

Each coordinate's pole is identified by the matrix pencil
(:func:`pyjsb_whirl.ident.damping.pencil_poles`) on its real and imaginary
parts (two channels, common poles): what the filter leaves of other modes
and of the airframe's motion gets poles of its own; the mode's pole is the
one nearest the linear model's. Its confidence interval is the asymptotic
one of the nonlinear least-squares fit of the exponential model to the
coordinate (the Gauss-Newton covariance ``s^2 (J^T J)^-1`` of amplitudes
and poles, e.g. Bates & Watts, "Nonlinear regression analysis and its
applications", Wiley 1988, ch. 2), the residual variance inflated by the
residual's lag-one autocorrelation rho by (1 + rho) / (1 - rho) (the
variance of the mean of an AR(1) sequence, Bartlett 1946), since the
residual left by the fit is coloured rather than white. A simulated record has
no noise, and what is uncertain in it is the fit's model: the interval is
widened to the spread of the same estimate from three later starts of the
window (:func:`fit_coordinate`) where that is wider.

A check of the shapes: a least-squares fit of the logged channels on the
identified poles gives the record's mode shape at each (its complex
amplitude per channel), compared with the linear model's shape by the
modal assurance criterion (MAC, Allemang & Brown 1982).

numpy only; no JSBSim, no linear model (the shapes come in as arrays).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import damping

#: the two-sided normal quantile of the 95 % interval
Z95 = 1.959963984540054
#: Student's t, 97.5 % point, 3 degrees of freedom (the four windows of :func:`fit_coordinate`)
T3_975 = 3.182446305284263
#: the shortest decimated window a coordinate is fitted on, samples (the latest window keeps 5/8 of it)
WINDOW_SAMPLES = 48
#: the later windows of a decaying mode start within the time it takes to decay by this many decades
DECADES_SEEN = 3.0
#: poles in the mode's band with less than this share of the band's most energetic pole are noise
MIN_SHARE = 1e-6
#: poles of a coordinate with less energy than this share of its most energetic one stay out of the interval's model
MODEL_SHARE = 1e-4
#: a modal coordinate below this fraction of its peak has decayed to the rounding level
FLOOR = 1e-6
#: a pole of the channels' pencil this close (relative) to an identified mode's is that mode
SAME_POLE = 0.02
#: two modes whose exponentials correlate above this over the record have shapes no fit parts
#: (measured: the two backward modes of counter-rotating rotors at 38 m/s over 4.4 s, 0.999; at
#: 40 m/s closed loop, 0.977; the co-rotating pair of the tests, 0.45)
UNRESOLVED_CORRELATION = 0.95
#: the residual's autocorrelation is clamped here (the inflation then 39x in variance)
MAX_RHO = 0.95


@dataclass(frozen=True)
class ModalEstimate:
    """One mode's identified pole from its modal coordinate.

    Attributes
    ----------
    name : str
        The mode, named as the linear model names it.
    linear_pole : complex
        The linear model's eigenvalue at the run's speed, 1/s.
    pole : complex
        The identified pole, 1/s (NaN when ``ok`` is False).
    zeta, zeta_lo, zeta_hi : float
        Damping ratio and its 95 % confidence interval.
    sigma_std_1_s : float
        Standard error of the identified growth rate Re(pole), 1/s.
    mac : float
        MAC between the linear shape and the shape the record has at the identified pole
        (:func:`identified_shapes`; NaN when no pole was identified, or when another mode's
        exponential is nearly the same over the record, :func:`exponential_correlation` above
        :data:`UNRESOLVED_CORRELATION`: then no fit can part their shapes).
    peak : float
        Largest |eta| in the window (the shape's units: the mode's excitation).
    ok : bool
    reason : str
    """

    name: str
    linear_pole: complex
    pole: complex
    zeta: float
    zeta_lo: float
    zeta_hi: float
    sigma_std_1_s: float
    mac: float
    peak: float
    ok: bool
    reason: str = ""

    @property
    def decided(self) -> bool:
        """Whether the interval excludes zero damping: the mode's stability is told by the record."""
        return self.ok and (self.zeta_lo > 0.0 or self.zeta_hi < 0.0)

    def to_dict(self) -> dict:
        return {"zeta": self.zeta, "zeta_ci": [self.zeta_lo, self.zeta_hi], "decided": self.decided,
                "sigma_1_s": self.pole.real, "sigma_std_1_s": self.sigma_std_1_s,
                "frequency_rad_s": self.pole.imag, "linear_zeta": _zeta(self.linear_pole),
                "mac": self.mac, "peak": self.peak, "ok": self.ok, "reason": self.reason}


@dataclass(frozen=True)
class ModalBasis:
    """The linear model's whirl modes at one speed, on the logged channels: what the filter projects on.

    ``channels`` are log column names (each site's theta, psi and their rates), ``shapes`` the
    eigenvectors' entries there (channels x modes, one of each conjugate pair, Im pole > 0),
    ``symmetry`` each mode's name among the run's mode coordinates (``symmetric``,
    ``antisymmetric``; :func:`pyjsb_whirl.linear.modes.mode_table` assigns them by the shares of the
    coordinates) and ``direction`` its whirl direction.
    """

    channels: tuple
    names: tuple
    symmetry: tuple
    direction: tuple
    poles: tuple
    shapes: np.ndarray

    def identify(self, t, y) -> dict[str, ModalEstimate]:
        """:func:`identify` of the channels ``y`` (rows in the order of ``channels``)."""
        return identify(t, y, self.names, self.poles, self.shapes)


def _zeta(s: complex) -> float:
    return -s.real / abs(s) if abs(s) > 0 else math.nan


def _failed(name: str, lam: complex, reason: str, peak: float = math.nan) -> ModalEstimate:
    nan = math.nan
    return ModalEstimate(name, lam, complex(nan, nan), nan, nan, nan, nan, nan, peak, False, reason)


def modal_coordinates(y: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Modal coordinates ``eta`` (modes x samples, complex) of the channels ``y`` (channels x samples).

    ``shapes`` (channels x modes, complex) holds every mode's shape and its conjugate's, so that a
    real ``y`` has conjugate coordinates; least squares (``Phi^+ y``) when there are more channels
    than modes.
    """
    return np.linalg.lstsq(np.asarray(shapes, complex), np.asarray(y, float).astype(complex), rcond=None)[0]


def pole_covariance(t: np.ndarray, eta: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """The 2x2 covariance of (Re s, Im s) of the first of ``poles`` in the model
    ``eta(t) ~ sum_j c_j exp(s_j t)`` fitted to ``eta``.

    The model's parameters are each pole's (Re c, Im c, Re s, Im s); with the Jacobian J of the
    residual (real and imaginary parts stacked) the Gauss-Newton covariance is ``s^2 (J^T J)^-1``
    (module docstring). The first pole's block is taken as ``s^2 (R^T R)^-1``, R its four columns
    with their projection on the other poles' columns removed (the Schur complement of the others'
    block): the same numbers, but computed by least squares, so that other poles that are nearly
    collinear among themselves (an over-fitted pencil's) do not make the inverse indeterminate.
    """
    tt, basis = exponentials(t, poles)                                   # n x p
    c = np.linalg.lstsq(basis, eta, rcond=None)[0]
    resid = eta - basis @ c
    cols = []
    for j in range(poles.size):
        e = basis[:, j]
        cols += [e, 1j * e, tt[:, j] * c[j] * e, 1j * tt[:, j] * c[j] * e]
    jac = np.array(cols).T
    jr = np.vstack([jac.real, jac.imag])
    n, p = jr.shape
    den = float(np.sum(np.abs(resid) ** 2))
    s2 = den / max(n - p, 1)
    rho = float(np.real(np.vdot(resid[:-1], resid[1:])) / den) if den > 0 else 0.0
    rho = min(max(rho, 0.0), MAX_RHO)
    mine, rest = jr[:, :4], jr[:, 4:]
    if rest.shape[1]:
        mine = mine - rest @ np.linalg.lstsq(rest, mine, rcond=None)[0]
    info = mine.T @ mine
    cov = np.linalg.pinv(info) * s2 * (1.0 + rho) / (1.0 - rho)
    return cov[2:4, 2:4]


def _pencil_pick(td: np.ndarray, z: np.ndarray, lam: complex, noise: float):
    """(pick, poles, energies) of the decimated coordinate ``z``: the pencil of its real and imaginary
    parts, and the pole nearest ``lam`` among those within a factor 2 of its frequency (None if none)."""
    s, _, energy = damping.pencil_poles(np.array([z.real, z.imag]), float(td[1] - td[0]), noise_level=noise,
                                        max_order=40)
    finite = np.isfinite(s)
    s, energy = s[finite], energy[finite]
    in_band = (s.imag >= 0.5 * lam.imag) & (s.imag <= 2.0 * lam.imag)
    if not np.any(in_band):
        return None, s, energy
    band = s[in_band & (energy >= MIN_SHARE * np.max(energy[in_band]))]
    return complex(band[np.argmin(np.abs(band - lam))]), s, energy


def fit_coordinate(t: np.ndarray, eta: np.ndarray, lam: complex, name: str = "") -> ModalEstimate:
    """The pole of one modal coordinate ``eta`` (complex) nearest the linear model's ``lam``, with its interval.

    The coordinate is decimated as the pencil's channels are (:func:`~pyjsb_whirl.ident.damping.decimation_factor`
    for a band up to 2 |lam|), its real and imaginary parts fitted together by the matrix pencil,
    and the pole nearest ``lam`` taken if it lies within a factor 2 of its frequency.

    The 95 % interval is the wider of two: the fit's own (:func:`pole_covariance`, the noise in the
    record) and the spread of the same estimate from records that start later, by 1/8, 2/8 and 3/8
    of the window, or of the time the mode takes to decay by :data:`DECADES_SEEN` decades if that
    is shorter (Student's t with 3 degrees of freedom on the four estimates): a simulated record
    has no noise, and what is uncertain in it is the model (the other poles' fit, the excitation's
    transient), which the window's start shows.
    """
    t = np.asarray(t, float)
    eta = np.asarray(eta, complex)
    peak = float(np.max(np.abs(eta))) if eta.size else 0.0
    if eta.size < 64 or not np.all(np.isfinite(eta)):
        return _failed(name, lam, "record too short or not finite", peak)
    if peak == 0.0:
        return _failed(name, lam, "mode not excited", peak)
    # a mode that decayed to the rounding level carries nothing after: the record ends there (a
    # numerical pole fitted to that floor, growing, would take the fit's energy)
    live = np.flatnonzero(np.abs(eta) > FLOOR * peak)
    end = max(int(live[-1]) + 1, 64)
    t, eta = t[:end], eta[:end]
    dt = float(np.median(np.diff(t)))
    q = damping.decimation_factor(eta.size, dt, 2.0 * abs(lam))
    z = damping._decimate(eta.real / peak, q) + 1j * damping._decimate(eta.imag / peak, q)
    if z.size < 4 * WINDOW_SAMPLES // 3:
        return _failed(name, lam, f"too short after decimation by {q}", peak)
    td = t[0] + dt * q * (np.arange(z.size) + (10 if q > 1 else 0))
    noise = max(damping.noise_std(eta.real / peak), damping.noise_std(eta.imag / peak)) / math.sqrt(q)
    pick, s, energy = _pencil_pick(td, z, lam, noise)
    if pick is None:
        return _failed(name, lam, "no pole near the linear model's", peak)
    # the fit's interval: its model is the pick and the other poles that carry the coordinate (at
    # least MODEL_SHARE of the most energetic one) and that the record tells apart from the pick;
    # one it does not (a near-duplicate of an over-fitted pencil) is left to the residual, which
    # widens the interval. The coordinate is complex: each pole once, not in conjugate pairs.
    me = int(np.argmin(np.abs(s - pick)))
    corr = exponential_correlation(td, np.concatenate([[pick], s]))[0, 1:]
    others = [j for j in range(s.size) if j != me and energy[j] >= MODEL_SHARE * np.max(energy)
              and corr[j] <= UNRESOLVED_CORRELATION]
    cov = pole_covariance(td, z, np.concatenate([[pick], s[others]]))
    sig, w = pick.real, pick.imag
    grad = np.array([-w * w, sig * w]) / abs(pick) ** 3                 # d zeta / d (sigma, omega)
    zeta = _zeta(pick)
    half = Z95 * math.sqrt(max(float(grad @ cov @ grad), 0.0))
    # the window's interval
    # (starts within the span over which the mode itself decays by DECADES_SEEN: past it a decaying
    # mode has left the record to the other poles)
    span = float(td[-1] - td[0])
    if pick.real < 0:
        span = min(span, math.log(10.0 ** DECADES_SEEN) / -pick.real)
    later = []
    for k in (1, 2, 3):
        cut = int(np.searchsorted(td, td[0] + k * span / 8.0))
        p = _pencil_pick(td[cut:], z[cut:], lam, noise)[0] if z.size - cut >= 32 else None
        later.append(_zeta(p) if p is not None else math.nan)
    spread = np.array([zeta, *later])
    if np.all(np.isfinite(spread)):
        half = max(half, T3_975 * float(np.std(spread, ddof=1)))    # one estimate, not their mean
    else:
        half = math.inf                 # a later window lost the pole: the estimate is not stable
    return ModalEstimate(name, lam, pick, zeta, zeta - half, zeta + half, math.sqrt(max(float(cov[0, 0]), 0.0)),
                         math.nan, peak, True)


def mac(u: np.ndarray, v: np.ndarray) -> float:
    """Modal assurance criterion |u^H v|^2 / (|u|^2 |v|^2): 1 for the same shape, 0 for orthogonal ones."""
    den = float(np.vdot(u, u).real * np.vdot(v, v).real)
    return float(abs(np.vdot(u, v)) ** 2 / den) if den > 0 else math.nan


def identified_shapes(t: np.ndarray, y: np.ndarray, poles) -> np.ndarray:
    """Each identified pole's shape in the channels ``y`` (channels x samples): its complex amplitude
    per channel (channels x poles).

    A least-squares fit of every channel on ``poles`` (the modal coordinates' identified poles,
    with their conjugates) and on the other poles the channels hold: those of the multi-channel
    matrix pencil of the channels (:func:`~pyjsb_whirl.ident.damping.pencil_poles`: the airframe's
    and the controller's motion in the band), less the one nearest each of ``poles`` if within
    :data:`SAME_POLE` of it (the same mode, found again). So the shapes are the record's, not the linear model's, and close
    poles that one pencil of the channels cannot part (the two backward whirl modes of
    counter-rotating rotors, 0.1 rad/s apart) are still told apart.
    """
    poles = np.asarray(poles, complex)
    y = np.asarray(y, float)
    dt = float(np.median(np.diff(t)))
    q = damping.decimation_factor(y.shape[1], dt, 2.0 * float(np.max(np.abs(poles))))
    yd = np.array([damping._decimate(c, q) for c in y])
    scale = float(np.max(np.abs(yd))) or 1.0
    found = damping.pencil_poles(yd / scale, dt * q, max_order=40)[0] if yd.shape[1] >= 32 else np.array([], complex)
    same = set()
    for p in np.concatenate([poles, poles.conj()]):
        d = np.abs(found - p)
        if d.size and d.min() <= SAME_POLE * abs(p):
            same.add(int(np.argmin(d)))
    both = np.concatenate([poles, poles.conj(), np.delete(found, sorted(same))])
    # the fit on the decimated samples, as the pencil's own amplitudes (powers of z = exp(s q dt))
    td = dt * q * np.arange(yd.shape[1])
    _, basis = exponentials(td, both)
    amps = np.linalg.lstsq(basis, yd.T.astype(complex), rcond=None)[0]
    return amps[:poles.size].T


def exponentials(t: np.ndarray, poles):
    """Each pole's exponential over the record, ``exp(s (t - t_ref))``, with t_ref the start for a
    decaying pole and the end for a growing one, so that no column exceeds 1 (a growing pole of a
    60 s record would overflow from the start). A column's scale is an amplitude's: the fits and
    correlations built on these do not depend on it. Returns (t - t_ref per column, columns)."""
    t = np.asarray(t, float)
    poles = np.asarray(poles, complex)
    ref = np.where(poles.real > 0, t[-1], t[0])
    tt = t[:, None] - ref[None, :]
    return tt, np.exp(tt * poles[None, :])


def exponential_correlation(t: np.ndarray, poles) -> np.ndarray:
    """|<e_j, e_k>| / (|e_j| |e_k|) of the modes' exponentials e_j(t) = exp(s_j t) over the record:
    1 for poles no record of this length tells apart (Delta s T << 1), small for well-separated ones."""
    e = exponentials(t, poles)[1]
    e = e / np.linalg.norm(e, axis=0)
    return np.abs(e.conj().T @ e)


def identify(t, y, names, poles, shapes) -> dict[str, ModalEstimate]:
    """Every mode's :class:`ModalEstimate` from the channels ``y`` (channels x samples, deviations).

    ``names``, ``poles`` and ``shapes`` are the linear model's modes (one of each conjugate pair,
    Im > 0; ``shapes`` channels x modes on the rows of ``y``); the conjugates are added here. The
    channels are scaled alike for the MAC (each row of ``y`` and of the shapes by the largest |y|
    of the row), so that angles and rates weigh alike.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    shapes = np.asarray(shapes, complex)
    poles = np.asarray(poles, complex)
    full = np.hstack([shapes, shapes.conj()])
    eta = modal_coordinates(y, full)
    out = {name: fit_coordinate(t, eta[k], complex(lam), name) for k, (name, lam) in enumerate(zip(names, poles))}
    fitted = [k for k, name in enumerate(names) if out[name].ok]
    if fitted:
        # the MAC in channels scaled alike (each row by its largest |y|), so angles and rates weigh alike
        row = np.max(np.abs(y), axis=1)
        row = np.where(row > 0, row, 1.0)
        picks = np.array([out[names[k]].pole for k in fitted])
        found = identified_shapes(t, y / row[:, None], picks)
        corr = exponential_correlation(t, picks)
        for j, k in enumerate(fitted):
            # two modes whose exponentials are nearly collinear over the record share their shapes in any fit
            if np.any(np.delete(corr[j], j) > UNRESOLVED_CORRELATION):
                out[names[k]] = replace(out[names[k]], reason="shape unresolved: another mode's exponential "
                                        f"correlates above {UNRESOLVED_CORRELATION} over the record")
            else:
                out[names[k]] = replace(out[names[k]], mac=mac(found[:, j], shapes[:, k] / row))
    return out
