"""A test pilot for long disturbed runs: holds speed, pitch attitude and wings level (option ``pilot=hold``).

A flutter test point is flown at a speed. Without a pilot the 12 kg twin
left alone in 60 s of moderate turbulence wanders through its phugoid and
spiral (measured, open loop at 35 m/s, seed 2: 30 to 41 m/s and 17 deg of
bank in 26 s, where it then fluttered, above the 38.1 m/s boundary): the
run no longer says anything about the speed it was started at. The pilot
here does what the test pilot does, slowly beside the whirl (its loops
cross over near 1-2 rad/s, against 40-70 rad/s of the whirl modes and the
whirl controller):

* pitch attitude hold on the elevator: ``d elevator = K_theta (theta -
  theta_trim) + K_q q`` (phugoid damped),
* airspeed hold on the throttle, PI on ``V_trim - V``,
* wings leveller on the aileron: ``d aileron = K_phi phi + K_p p``.

The elevator's and the aileron's increments pass through two first-order
lags of :data:`LAG_S` (a pilot's neuromuscular lag): the body rates carry
the whirl modes' motion, and a pilot loop that answered at 55 rad/s would
be a second whirl controller (measured: unfiltered, this pilot made the
default closed loop diverge at 47 m/s, below its 49.1 m/s boundary). At
55 rad/s the lags take the loops down 30 times; at the 1-2 rad/s of the
holds they cost about 15 deg of phase.

Each command is the trimmed pilot command plus the loop's increment,
written to the pilot's inputs (``fcs/elevator-cmd-norm``,
``fcs/throttle-cmd-norm[i]``, ``fcs/aileron-cmd-norm``) before every step;
the whirl suppression adds to them in the FCS as before. The rudder and the
heading are left free. Gains (:data:`GAINS`) were chosen by trial on this
aircraft (tests/test_disturbance.py checks the hold in turbulence).
"""
from __future__ import annotations

from .units import M_PER_FT

#: loop gains, per unit of normalised command (elevator 20 deg, aileron 20 deg per unit)
GAINS = {
    "elevator_per_rad": 3.0,          # theta error -> elevator-cmd-norm (positive: trailing edge down)
    "elevator_per_rad_s": 0.6,        # q -> elevator-cmd-norm
    "throttle_per_mps": 0.08,         # speed error -> throttle
    "throttle_per_m": 0.04,           # integral of the speed error -> throttle
    "aileron_per_rad": -1.5,          # bank -> aileron-cmd-norm
    "aileron_per_rad_s": -0.3,        # roll rate -> aileron-cmd-norm
}


LAG_S = 0.1                           # each of the two lags on the elevator and aileron increments, s


class Pilot:
    """The hold loops of the module docstring on a trimmed ``fdm`` (references: its state now)."""

    def __init__(self, fdm, dt: float, engines: int):
        pm = fdm.get_property_manager()
        node = lambda name: pm.get_node(name, True)
        self.dt = dt
        self._theta, self._q = node("attitude/theta-rad").get_double_value, node("velocities/q-rad_sec").get_double_value
        self._phi, self._p = node("attitude/phi-rad").get_double_value, node("velocities/p-rad_sec").get_double_value
        self._vt = node("velocities/vt-fps").get_double_value
        self.theta0, self.v0 = self._theta(), self._vt() * M_PER_FT
        self.elev = node("fcs/elevator-cmd-norm")
        self.ail = node("fcs/aileron-cmd-norm")
        self.thr = [node(f"fcs/throttle-cmd-norm[{i}]") for i in range(engines)]
        self.elev0, self.ail0 = self.elev.get_double_value(), self.ail.get_double_value()
        self.thr0 = [n.get_double_value() for n in self.thr]
        self.integral = 0.0
        self._lag = [[0.0, 0.0], [0.0, 0.0]]     # (elevator, aileron) x two first-order stages
        self._k = min(dt / LAG_S, 1.0)
        self.aileron_extra = 0.0          # a surface pulse on the aileron adds here
        # what before_step uses, looked up once (it runs every step)
        g = GAINS
        self._gains = (g["elevator_per_rad"], g["elevator_per_rad_s"], g["throttle_per_mps"], g["throttle_per_m"],
                       g["aileron_per_rad"], g["aileron_per_rad_s"])
        self._set_elev, self._set_ail = self.elev.set_double_value, self.ail.set_double_value
        self._set_thr = tuple(zip((n.set_double_value for n in self.thr), self.thr0))

    def before_step(self) -> None:
        """Write the three loops' commands for the next step.

        Each lag stage: ``y += k (u - y)``, ``k = dt / LAG_S``; the elevator's
        and the aileron's increments through two of them. (The compiled run
        loop restates this, :func:`pyjsb_whirl.core.fastkernel.pilot_commands`.)
        """
        theta, q, vt, phi = self._theta(), self._q(), self._vt(), self._phi()
        k_theta, k_q, k_v, k_int, k_phi, k_p = self._gains
        k = self._k
        stage = self._lag[0]                                  # pitch attitude -> elevator, lagged
        stage[0] += k * (k_theta * (theta - self.theta0) + k_q * q - stage[0])
        stage[1] += k * (stage[0] - stage[1])
        self._set_elev(self.elev0 + stage[1])
        err = self.v0 - vt * M_PER_FT                         # airspeed -> throttle, PI
        self.integral += err * self.dt
        d = k_v * err + k_int * self.integral
        for setter, t0 in self._set_thr:
            setter(min(max(t0 + d, 0.0), 1.0))
        stage = self._lag[1]                                  # bank -> aileron, lagged
        stage[0] += k * (k_phi * phi + k_p * self._p() - stage[0])
        stage[1] += k * (stage[0] - stage[1])
        self._set_ail(self.ail0 + self.aileron_extra + stage[1])
