"""One nacelle's per-step arithmetic, reduced by hand for the coupled run's inner loop.

The coupled run evaluates eqs 5-14 several times per JSBSim step for each
nacelle (loads, a mid-step rate for the FCS, four RK4 stages). ``nacelle.py``
codes them as printed, through named tuples and helper calls; here the same
equations are written out once in scalars, which makes the whole step about
four times cheaper in CPython. ``nacelle.py`` stays the reference:
``tests/test_kernel.py`` checks every function here against it (to rounding).

The reduction (sense +1, m0 = N_b/2 K_a R, w = Omega, a = pivot ratio):
substituting eqs 11-14 into the pivot moments M_theta = -M_y + aR F_z,
M_psi = M_z + aR F_y (eq 20) makes the a*A2 rate terms cancel:

    M_theta = K1 theta* - K2 psi* - D theta*'
    M_psi   = K2 theta* + K1 psi* - D psi*'
    K1 = m0 a A1',  K2 = m0 A2',  D = m0 (A3 + a^2 A1) / w

(the same terms as :func:`pyjsb_whirl.nacelle.structural_matrices`). Rotation
sense -1 is the mirror image in y, as in ``nacelle.py``.
"""
from __future__ import annotations

from typing import NamedTuple

from .aero import a_integrals
from .params import NacelleParams


class StepCoefficients(NamedTuple):
    """The load and moment derivatives of one flight condition (airspeed, density)."""

    fy_ps: float     # F_y = fy_ps psi* - fy_psd psi*' + fy_thd theta*'       (eq 11)
    fy_psd: float
    fy_thd: float    # also -F_z's psi*' term (eq 12)
    my_ps: float     # M_y = my_ps psi* - my_psd psi*' + my_thd theta*'       (eq 13)
    my_psd: float
    my_thd: float    # also -M_z's psi*' term (eq 14)
    k1: float        # pivot moments, see the module docstring
    k2: float
    d: float


class NacelleKernel:
    """Eqs 5-14 of one nacelle in scalars; ``x = (theta, psi, theta', psi')`` as in ``nacelle.py``.

    Base motion ``b = (alpha, alpha', alpha'', beta, beta', beta'')``, paper sense.
    """

    __slots__ = ("params", "s", "inv_in", "h", "k_th", "k_ps", "c_th", "c_ps", "ar",
                 "f0_per_rho", "radius", "omega", "omega_r", "a", "chord_ratio")

    def __init__(self, p: NacelleParams):
        self.params = p
        self.s = float(p.sense)
        self.inv_in = 1.0 / p.i_n
        self.h = p.i_x * p.omega
        self.k_th, self.k_ps, self.c_th, self.c_ps = p.k_theta, p.k_psi, p.c_theta, p.c_psi
        self.a, self.radius, self.omega = p.pivot_ratio, p.radius, p.omega
        self.ar = p.pivot_ratio * p.radius
        self.omega_r = p.omega * p.radius
        self.chord_ratio = p.blade_chord / p.radius
        # N_b/2 K_a per unit density, K_a = rho/2 a R^4 Omega^2 (eq 15)
        self.f0_per_rho = 0.25 * p.n_blades * p.cl_alpha * p.radius ** 4 * p.omega ** 2

    def coefficients(self, speed: float, rho: float) -> StepCoefficients:
        """Eqs 15-18 at true airspeed ``speed`` (m/s) and density ``rho`` (kg/m^3)."""
        lam = max(speed, 0.0) / self.omega_r
        a1, a2, a3 = a_integrals(lam, self.chord_ratio)
        f0 = self.f0_per_rho * rho
        m0 = f0 * self.radius
        a, w = self.a, self.omega
        return StepCoefficients(f0 * lam * a1, f0 * a * a1 / w, f0 * a2 / w,
                                m0 * lam * a2, m0 * a * a2 / w, m0 * a3 / w,
                                m0 * a * lam * a1, m0 * lam * a2, m0 * (a3 + a * a * a1) / w)

    def loads(self, c: StepCoefficients, x, b) -> tuple[float, float, float, float, float, float]:
        """(F_y, F_z, M_y, M_z, M_theta, M_psi) as :func:`pyjsb_whirl.nacelle.loads`."""
        s = self.s
        the, pse = x[0] + b[0], s * (x[1] + b[3])                       # eqs 7-8
        thde, psde = x[2] + b[1], s * (x[3] + b[4])                     # eqs 9-10
        fy = c.fy_ps * pse - c.fy_psd * psde + c.fy_thd * thde          # eq 11
        fz = c.fy_ps * the - c.fy_psd * thde - c.fy_thd * psde          # eq 12
        my = c.my_ps * pse - c.my_psd * psde + c.my_thd * thde          # eq 13
        mz = c.my_ps * the - c.my_psd * thde - c.my_thd * psde          # eq 14
        ar = self.ar
        return s * fy, fz, my, s * mz, -my + ar * fz, s * (mz + ar * fy)    # eq 20

    def acceleration(self, c: StepCoefficients, x, b) -> tuple[float, float]:
        """(theta'', psi'') of eqs 5-10, as the last two entries of :func:`pyjsb_whirl.nacelle.derivative`."""
        return self._accel(c.k1, c.k2, c.d, x[0], x[1], x[2], x[3], b[0], b[1], b[2], b[3], b[4], b[5])

    def _accel(self, k1, k2, d, th, ps, thd, psd, al, ald, aldd, be, bed, bedd):
        s = self.s
        the, pse, thde, psde = th + al, s * (ps + be), thd + ald, s * (psd + bed)    # eqs 7-10
        thdd = (self.h * psde - self.c_th * thd - self.k_th * th
                + k1 * the - k2 * pse - d * thde) * self.inv_in - aldd                  # eqs 5, 7
        psdd = (s * (-self.h * thde + k2 * the + k1 * pse - d * psde)
                - self.c_ps * psd - self.k_ps * ps) * self.inv_in - bedd               # eqs 6, 8
        return thdd, psdd

    def step(self, c: StepCoefficients, x, dt: float, b) -> tuple[float, float, float, float]:
        """RK4 over ``dt`` with the quadratic base motion of ``b``, as :func:`pyjsb_whirl.nacelle.step`."""
        k1, k2, d = c.k1, c.k2, c.d
        th, ps, thd, psd = x
        al, ald, aldd, be, bed, bedd = b
        h = 0.5 * dt
        acc = self._accel
        # base motion at the RK4 nodes tau = 0, dt/2, dt
        alh, aldh = al + h * (ald + 0.5 * h * aldd), ald + h * aldd
        beh, bedh = be + h * (bed + 0.5 * h * bedd), bed + h * bedd
        al1, ald1 = al + dt * (ald + 0.5 * dt * aldd), ald + dt * aldd
        be1, bed1 = be + dt * (bed + 0.5 * dt * bedd), bed + dt * bedd
        a2, a3 = acc(k1, k2, d, th, ps, thd, psd, al, ald, aldd, be, bed, bedd)
        b0, b1 = thd + h * a2, psd + h * a3
        b2, b3 = acc(k1, k2, d, th + h * thd, ps + h * psd, b0, b1, alh, aldh, aldd, beh, bedh, bedd)
        c0, c1 = thd + h * b2, psd + h * b3
        c2, c3 = acc(k1, k2, d, th + h * b0, ps + h * b1, c0, c1, alh, aldh, aldd, beh, bedh, bedd)
        d0, d1 = thd + dt * c2, psd + dt * c3
        d2, d3 = acc(k1, k2, d, th + dt * c0, ps + dt * c1, d0, d1, al1, ald1, aldd, be1, bed1, bedd)
        k = dt / 6.0
        return (th + k * (thd + 2.0 * b0 + 2.0 * c0 + d0), ps + k * (psd + 2.0 * b1 + 2.0 * c1 + d1),
                thd + k * (a2 + 2.0 * b2 + 2.0 * c2 + d2), psd + k * (a3 + 2.0 * b3 + 2.0 * c3 + d3))
