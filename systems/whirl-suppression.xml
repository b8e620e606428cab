<?xml version="1.0"?>
<!--
  whirl-suppression: active whirl-flutter suppression FCS for the twin
  prop-rotor aircraft (pyjsb_whirl).  Paper eqs. 25-26:

    delta_aileron_cmd = Kp_a*thetadot + Ki_a*int(thetadot) + Kd_a*d(thetadot)/dt
    delta_rudder_cmd  = Kp_r*psidot   + Ki_r*int(psidot)   + Kd_r*d(psidot)/dt

  thetadot / psidot are the nacelle pitch / yaw rates (rad/s) written every
  step by the Python coupling to whirl/{left,right}/{theta,psi}-dot-rad_sec.

  Signal flow (per axis, pitch -> aileron, yaw -> rudder):

    whirl/left|right rates => [source] => raw => [sensor model, optional]
      => whirl/control/pitch-rate-rad_sec => PID => (x enabled)
      => whirl/control/aileron-cmd-rad => [command shaping, optional]
      => whirl/control/rate-limiter/aileron-rad => [servo lag, optional]
      => whirl/control/servo/aileron-rad  (+ pilot fcs/aileron-cmd-norm * 20 deg)
      = fcs/aileron-cmd-total-rad => clip +-20 deg => actuator (rate limit)
      => backlash (hysteresis) => fcs/aileron-pos-rad

  SIGN CONVENTION (JSBSim / c172x sense):
    aileron: positive fcs/aileron-pos-rad = left aileron trailing edge down,
             right aileron trailing edge up -> positive (right-wing-down)
             rolling moment for a positive Cl_da.  As in c172x:
             fcs/left-aileron-pos-rad  = +fcs/aileron-pos-rad
             fcs/right-aileron-pos-rad = -fcs/aileron-pos-rad
    rudder:  positive fcs/rudder-pos-rad = trailing edge left -> negative
             (nose-left) yawing moment for the usual negative Cn_dr.
    The PID adds its output with a plus sign; the sign of the feedback is
    therefore set by the sign of the gains.

  UNITS OF THE GAINS: surface deflection in rad per (nacelle rate in rad/s)
  for kp, per rad (integral of the rate) for ki, per rad/s^2 for kd.

  All settings are properties with defaults declared below, so the stock
  jsbsim executable loads this file.  NOTE (JSBSim 1.3.3): a <property
  value=...> declared here does NOT override a property that already exists
  (declared earlier, e.g. in the aircraft file); and
  fdm.reset_to_initial_conditions() resets every property declared here back
  to the default below - set gains again after a reset.

  Integrator: FGPID with <ki type="trap"> (trapezoidal rule:
  I += ki*dt*(u[n]+u[n-1])/2).  FGPID's default without a type would be
  Adams-Bashforth 2 (I += ki*dt*(1.5u[n]-0.5u[n-1])), weakly unstable for the
  ~30 Hz whirl signal at coarse dt.  Derivative: backward difference
  (u[n]-u[n-1])/dt.  The PID always runs (its u[n-1] is always current, so
  switching on gives no derivative kick).  Its <trigger> is
  whirl/control/pid-trigger = 0 when enabled, -1 when disabled; a negative
  trigger zeroes and holds the integrator, so no wind-up happens while off
  and switching on starts from a zero integral.  The output is then passed
  through a <switch> on enabled, so whirl/control/*-cmd-rad is exactly 0.0
  when disabled, whatever the rates and gains: enabled=0 gives the open-loop
  (pilot-only) run bit for bit.

  Components run in the order written, every FCS frame.  Properties read
  before they are written in a frame hold the previous frame's value; the
  delay line and the backlash element use that on purpose.
-->
<system name="whirl-suppression">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      Active whirl-flutter suppression (paper eqs 25-26): nacelle-rate sensor
      model, PID from nacelle pitch rate to aileron and from yaw rate to rudder,
      rate-limited actuators, backlash. Every setting is a declared property
      under whirl/control/ with its default.
    </description>
  </fileheader>

  <!-- Inputs written by the Python coupling (declared so stock JSBSim loads). -->
  <property value="0">whirl/left/theta-dot-rad_sec</property>
  <property value="0">whirl/left/psi-dot-rad_sec</property>
  <property value="0">whirl/right/theta-dot-rad_sec</property>
  <property value="0">whirl/right/psi-dot-rad_sec</property>
  <property value="0">whirl/left/theta-rad</property>
  <property value="0">whirl/left/psi-rad</property>
  <property value="0">whirl/right/theta-rad</property>
  <property value="0">whirl/right/psi-rad</property>

  <!-- Controller on/off: 0 = off (PID output exactly 0, integrator reset and
       held), 1 = on.  Values >= 0.5 count as on. -->
  <property value="0">whirl/control/enabled</property>

  <!-- Which nacelle feeds the controller:
         0 = left nacelle, 1 = right nacelle, 2 = mean of both (default).
       (< 0.5 -> left, < 1.5 -> right, otherwise mean.) -->
  <property value="2">whirl/control/source</property>

  <!-- PID gains (rad of surface per rad/s, per rad, per rad/s^2). -->
  <property value="-0.216013">whirl/control/aileron/kp</property>
  <property value="1.44727">whirl/control/aileron/ki</property>
  <property value="0.000840055">whirl/control/aileron/kd</property>
  <property value="-0.0540415">whirl/control/rudder/kp</property>
  <property value="-3.15105">whirl/control/rudder/ki</property>
  <property value="0.00187313">whirl/control/rudder/kd</property>


  <!-- CONTROLLER STRUCTURE (pyjsb_whirl.study.design, docs/control.md):
         0 = paper: the two PIDs of eqs 25-26 on the selected (mean) rates;
         1 = per-side: a static gain matrix from the four nacelle rates
             (left/right theta-dot, psi-dot, rad/s) and the four nacelle angles
             (rad; the integral of the rates) to the surfaces (rad):
               delta_s = sum_j k/s/j-dot * rate_j + k/s/j * angle_j,
               s = aileron, rudder, elevator
             then a roll-off and the sensor model's lag and delay applied to each surface
             command (for a static gain lag and delay commute with it, so this
             is the same as lagging each of the four sensors). Sensor noise and
             quantisation act on each of the four rate sensors, before the gain.
       The elevator is used only with whirl/control/use-elevator = 1
       (set surfaces=aileron,rudder,elevator): its command is added to the
       aircraft's elevator command (aircraft/whirl12/whirl12.xml); it is
       exactly 0 otherwise. -->
  <!-- default 1 (per-side): the design below beats the paper's PIDs on the whole aircraft
       (48.8 against 38.1 m/s, docs/control.md); structure 0 runs the paper's PIDs -->
  <property value="1">whirl/control/structure</property>
  <property value="0">whirl/control/use-elevator</property>
  <!-- per-side roll-off: a first-order low-pass 1/(tau s + 1) on every per-side command,
       tau in s (0 = none). It keeps the loop out of the forward whirl (~540 rad/s) and
       the surfaces' rates down (docs/control.md). -->
  <property value="0.008">whirl/control/per-side/rolloff-s</property>
  <!-- washout of the angle terms, s/(s + w), w in rad/s: the nacelles trim at a static
       deflection (0.1-0.45 deg at 38-60 m/s) that the angle gains must not turn into a
       surface offset when the loop closes -->
  <property value="1">whirl/control/per-side/washout-rad_s</property>
  <!-- AIRSPEED SCHEDULE of the per-side gains (issue 18): every per-side command is multiplied by
       the authority a(V), V the true airspeed (velocities/vt-fps), interpolated linearly between
       the breakpoints (speed1, authority1) and (speed2, authority2), m/s, and held beyond them, as
       a JSBSim table of two rows interpolates. The defaults (authority 1 at both) make a exactly
       1: the unscheduled loop, bit for bit. The linear model takes a at its trim speed. -->
  <property value="0">whirl/control/per-side/schedule/speed1-mps</property>
  <property value="1">whirl/control/per-side/schedule/authority1</property>
  <property value="100">whirl/control/per-side/schedule/speed2-mps</property>
  <property value="1">whirl/control/per-side/schedule/authority2</property>
  <!-- per-side gains, rad of surface per rad/s of nacelle rate: the defaults are the design of
       pyjsb-whirl design (co-rotating, aileron + rudder; docs/control.md) -->
  <property value="0.151586">whirl/control/k/aileron/left-theta-dot</property>
  <property value="0.0528504">whirl/control/k/aileron/left-psi-dot</property>
  <property value="-0.116268">whirl/control/k/aileron/right-theta-dot</property>
  <property value="-0.259925">whirl/control/k/aileron/right-psi-dot</property>
  <property value="0.0692117">whirl/control/k/rudder/left-theta-dot</property>
  <property value="-0.180029">whirl/control/k/rudder/left-psi-dot</property>
  <property value="-0.0778935">whirl/control/k/rudder/right-theta-dot</property>
  <property value="-0.1259">whirl/control/k/rudder/right-psi-dot</property>
  <property value="0">whirl/control/k/elevator/left-theta-dot</property>
  <property value="0">whirl/control/k/elevator/left-psi-dot</property>
  <property value="0">whirl/control/k/elevator/right-theta-dot</property>
  <property value="0">whirl/control/k/elevator/right-psi-dot</property>
  <!-- per-side angle gains, rad of surface per rad of nacelle angle (the integral of the rate) -->
  <property value="0.547437">whirl/control/k/aileron/left-theta</property>
  <property value="-0.299427">whirl/control/k/aileron/left-psi</property>
  <property value="0.270516">whirl/control/k/aileron/right-theta</property>
  <property value="3.86308">whirl/control/k/aileron/right-psi</property>
  <property value="0.369351">whirl/control/k/rudder/left-theta</property>
  <property value="0.765332">whirl/control/k/rudder/left-psi</property>
  <property value="0.490953">whirl/control/k/rudder/right-theta</property>
  <property value="-1.32538">whirl/control/k/rudder/right-psi</property>
  <property value="0">whirl/control/k/elevator/left-theta</property>
  <property value="0">whirl/control/k/elevator/left-psi</property>
  <property value="0">whirl/control/k/elevator/right-theta</property>
  <property value="0">whirl/control/k/elevator/right-psi</property>

  <!-- Actuator rate limit, deg/s (both surfaces; read every frame). -->
  <property value="460">whirl/control/rate-limit-deg_s</property>

  <!-- SERVO MODEL (actuator.bandwidth_hz): a first-order servo of bandwidth f (-3 dB),
       w/(s + w), w = 2 pi f, on the whirl controller's command to each surface (aileron,
       rudder, elevator; lag_filter, Tustin), before the clip and the rate-limited actuator.
       The pilot's commands (trim, the elevator doublet) go around it, so the experiment's
       excitation is the same with any servo. 0 = ideal servo (default: exact bypass). -->
  <property value="0">whirl/control/servo/bandwidth-hz</property>

  <!-- COMMAND SHAPING against the rate limit (issue 18; docs/control.md, "A rate limiter that
       keeps the phase"), on each surface's whirl command before the servo and the actuator:
         whirl/control/rate-limiter   0 = plain (default): the command goes to the actuator
                                      untouched and the actuator's rate limit acts alone;
                                      1 = phase-compensated rate limiter: the command's rate plus a
                                      feedback of the deficit, k (u - y), limited to share x the rate
                                      limit and integrated; it reverses with the command, not when
                                      its output meets the command, so it trades the plain
                                      limiter's phase lag for a gain reduction;
                                      2 = rate-envelope gain: the command times
                                      min(1, share x rate limit / envelope of its rate); the phase
                                      is kept, the amplitude shrinks.
       Below the limit (deficit 0, envelope under share x limit) both are exact pass-throughs,
       so the small-signal loop, and the linear model, are the plain loop's. The limiter
       integrates only while the loop is closed (no state through the trim).
         rate-limiter/share   the fraction of the actuator's rate limit given to the whirl
                              command (the rest is the pilot's), 0 < share <= 1;
         rate-limiter/k-rad_s bandwidth k of the deficit feedback of 1, rad/s (0: none;
                              large: the plain limiter);
         rate-limiter/hold-s  decay time constant of the rate envelope of 2, s. -->
  <property value="0">whirl/control/rate-limiter</property>
  <property value="1">whirl/control/rate-limiter/share</property>
  <property value="50">whirl/control/rate-limiter/k-rad_s</property>
  <property value="0.5">whirl/control/rate-limiter/hold-s</property>

  <!-- Backlash (full hysteresis width, deg) between actuator and surface.
       0 = none (exact pass-through). -->
  <property value="0">whirl/control/aileron/backlash-deg</property>
  <property value="0">whirl/control/rudder/backlash-deg</property>

  <!-- SENSOR MODEL.  JSBSim's <sensor> takes only fixed numbers, so the
       sensor is built from property-driven components instead:
         whirl/control/sensor-model   0 = ideal sensor (default): the
                                      selected rates go to the PID untouched;
                                      1 = apply the effects below, in the
                                      order lag -> noise -> delay -> quantize.
       Each effect is also off (exact bypass) while its parameter is 0:
         whirl/control/sensor/lag-s          first-order lag time constant, s
                                             (1/(tau s + 1), Tustin);
         whirl/control/sensor/noise-rad_sec  std dev of additive Gaussian
                                             noise, rad/s (private generators,
                                             seeds 1 pitch / 2 yaw, so the
                                             FDM's random sequence, e.g.
                                             turbulence, is not touched);
         whirl/control/sensor/delay-frames   transport delay in whole FCS
                                             frames, 0..20 (rounded; more
                                             is clipped to 20); delay in s =
                                             frames * simulation/dt;
         whirl/control/sensor/quantum-rad_sec  quantization step (LSB), rad/s;
                                             rounds to the nearest multiple.
       All may be changed at run time. -->
  <!-- Derivative filter of the PID: D(s) = kd N s / (s + N), the form of
       MATLAB/Simulink's PID Controller block (the paper's tool), whose default
       filter coefficient is N = 100 rad/s. Without it the ideal derivative
       closes an algebraic loop through the surfaces' direct effect on beta'
       (rudder side force) and alpha', which in turn drive the nacelle through
       the inertial terms of eqs 5-6: a fast real pole (~ 2000 1/s) that a
       coarse step hides and a fine one shows. N in rad/s; 0 turns the filter
       off (ideal derivative). -->
  <property value="100">whirl/control/derivative-filter-rad_s</property>

  <property value="0">whirl/control/sensor-model</property>
  <property value="0">whirl/control/sensor/lag-s</property>
  <property value="0">whirl/control/sensor/noise-rad_sec</property>
  <property value="0">whirl/control/sensor/delay-frames</property>
  <property value="0">whirl/control/sensor/quantum-rad_sec</property>

  <channel name="Whirl sensing">

    <!-- lag-filter bandwidth 1/tau (guarded: never divides by 0) -->
    <fcs_function name="whirl/control/per-side/rolloff-c1-rad_sec">
      <function>
        <quotient>
          <value>1.0</value>
          <max>
            <property>whirl/control/per-side/rolloff-s</property>
            <value>1.0e-6</value>
          </max>
        </quotient>
      </function>
    </fcs_function>

    <fcs_function name="whirl/control/sensor/lag-c1-rad_sec">
      <function>
        <quotient>
          <value>1.0</value>
          <max>
            <property>whirl/control/sensor/lag-s</property>
            <value>1.0e-6</value>
          </max>
        </quotient>
      </function>
    </fcs_function>

    <!-- ================= pitch rate (nacelle theta-dot) ================= -->

    <!-- delay line: stage k holds the noisy signal of k frames ago.  Written
         last-stage-first; stage 1 reads whirl/control/sensor/pitch-noisy-rad_sec before it is
         updated this frame, i.e. last frame's value. -->
    <pure_gain name="whirl/control/sensor/pitch-delay20-rad_sec"><input>whirl/control/sensor/pitch-delay19-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay19-rad_sec"><input>whirl/control/sensor/pitch-delay18-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay18-rad_sec"><input>whirl/control/sensor/pitch-delay17-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay17-rad_sec"><input>whirl/control/sensor/pitch-delay16-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay16-rad_sec"><input>whirl/control/sensor/pitch-delay15-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay15-rad_sec"><input>whirl/control/sensor/pitch-delay14-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay14-rad_sec"><input>whirl/control/sensor/pitch-delay13-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay13-rad_sec"><input>whirl/control/sensor/pitch-delay12-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay12-rad_sec"><input>whirl/control/sensor/pitch-delay11-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay11-rad_sec"><input>whirl/control/sensor/pitch-delay10-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay10-rad_sec"><input>whirl/control/sensor/pitch-delay09-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay09-rad_sec"><input>whirl/control/sensor/pitch-delay08-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay08-rad_sec"><input>whirl/control/sensor/pitch-delay07-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay07-rad_sec"><input>whirl/control/sensor/pitch-delay06-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay06-rad_sec"><input>whirl/control/sensor/pitch-delay05-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay05-rad_sec"><input>whirl/control/sensor/pitch-delay04-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay04-rad_sec"><input>whirl/control/sensor/pitch-delay03-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay03-rad_sec"><input>whirl/control/sensor/pitch-delay02-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay02-rad_sec"><input>whirl/control/sensor/pitch-delay01-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/pitch-delay01-rad_sec"><input>whirl/control/sensor/pitch-noisy-rad_sec</input><gain>1.0</gain></pure_gain>

    <fcs_function name="whirl/control/pitch-rate-mean-rad_sec">
      <function>
        <product>
          <value>0.5</value>
          <sum>
            <property>whirl/left/theta-dot-rad_sec</property>
            <property>whirl/right/theta-dot-rad_sec</property>
          </sum>
        </product>
      </function>
    </fcs_function>

    <!-- source: 0 left, 1 right, 2 mean -->
    <switch name="whirl/control/pitch-rate-raw-rad_sec">
      <default value="whirl/control/pitch-rate-mean-rad_sec"/>
      <test value="whirl/left/theta-dot-rad_sec">
        whirl/control/source LT 0.5
      </test>
      <test value="whirl/right/theta-dot-rad_sec">
        whirl/control/source LT 1.5
      </test>
    </switch>

    <lag_filter name="whirl/control/sensor/pitch-lagfilter-rad_sec">
      <input>whirl/control/pitch-rate-raw-rad_sec</input>
      <c1>whirl/control/sensor/lag-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/sensor/pitch-lagged-rad_sec">
      <default value="whirl/control/pitch-rate-raw-rad_sec"/>
      <test value="whirl/control/sensor/pitch-lagfilter-rad_sec">
        whirl/control/sensor/lag-s GT 0
      </test>
    </switch>

    <fcs_function name="whirl/control/sensor/pitch-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/control/sensor/pitch-lagged-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <random seed="1"/>
          </product>
        </sum>
      </function>
    </fcs_function>

    <switch name="whirl/control/sensor/pitch-delayed-rad_sec">
      <default value="whirl/control/sensor/pitch-delay20-rad_sec"/>
      <test value="whirl/control/sensor/pitch-noisy-rad_sec">
        whirl/control/sensor/delay-frames LT 0.5
      </test>
      <test value="whirl/control/sensor/pitch-delay01-rad_sec"> whirl/control/sensor/delay-frames LT 1.5 </test>
      <test value="whirl/control/sensor/pitch-delay02-rad_sec"> whirl/control/sensor/delay-frames LT 2.5 </test>
      <test value="whirl/control/sensor/pitch-delay03-rad_sec"> whirl/control/sensor/delay-frames LT 3.5 </test>
      <test value="whirl/control/sensor/pitch-delay04-rad_sec"> whirl/control/sensor/delay-frames LT 4.5 </test>
      <test value="whirl/control/sensor/pitch-delay05-rad_sec"> whirl/control/sensor/delay-frames LT 5.5 </test>
      <test value="whirl/control/sensor/pitch-delay06-rad_sec"> whirl/control/sensor/delay-frames LT 6.5 </test>
      <test value="whirl/control/sensor/pitch-delay07-rad_sec"> whirl/control/sensor/delay-frames LT 7.5 </test>
      <test value="whirl/control/sensor/pitch-delay08-rad_sec"> whirl/control/sensor/delay-frames LT 8.5 </test>
      <test value="whirl/control/sensor/pitch-delay09-rad_sec"> whirl/control/sensor/delay-frames LT 9.5 </test>
      <test value="whirl/control/sensor/pitch-delay10-rad_sec"> whirl/control/sensor/delay-frames LT 10.5 </test>
      <test value="whirl/control/sensor/pitch-delay11-rad_sec"> whirl/control/sensor/delay-frames LT 11.5 </test>
      <test value="whirl/control/sensor/pitch-delay12-rad_sec"> whirl/control/sensor/delay-frames LT 12.5 </test>
      <test value="whirl/control/sensor/pitch-delay13-rad_sec"> whirl/control/sensor/delay-frames LT 13.5 </test>
      <test value="whirl/control/sensor/pitch-delay14-rad_sec"> whirl/control/sensor/delay-frames LT 14.5 </test>
      <test value="whirl/control/sensor/pitch-delay15-rad_sec"> whirl/control/sensor/delay-frames LT 15.5 </test>
      <test value="whirl/control/sensor/pitch-delay16-rad_sec"> whirl/control/sensor/delay-frames LT 16.5 </test>
      <test value="whirl/control/sensor/pitch-delay17-rad_sec"> whirl/control/sensor/delay-frames LT 17.5 </test>
      <test value="whirl/control/sensor/pitch-delay18-rad_sec"> whirl/control/sensor/delay-frames LT 18.5 </test>
      <test value="whirl/control/sensor/pitch-delay19-rad_sec"> whirl/control/sensor/delay-frames LT 19.5 </test>
    </switch>

    <fcs_function name="whirl/control/sensor/pitch-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/sensor/pitch-delayed-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>

    <switch name="whirl/control/sensor/pitch-quantized-rad_sec">
      <default value="whirl/control/sensor/pitch-delayed-rad_sec"/>
      <test value="whirl/control/sensor/pitch-quantfn-rad_sec">
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>

    <!-- sensed signal fed to the PID -->
    <switch name="whirl/control/pitch-rate-rad_sec">
      <default value="whirl/control/pitch-rate-raw-rad_sec"/>
      <test value="whirl/control/sensor/pitch-quantized-rad_sec">
        whirl/control/sensor-model GE 0.5
      </test>
    </switch>

    <!-- ================= yaw rate (nacelle psi-dot) ================= -->

    <!-- delay line: stage k holds the noisy signal of k frames ago.  Written
         last-stage-first; stage 1 reads whirl/control/sensor/yaw-noisy-rad_sec before it is
         updated this frame, i.e. last frame's value. -->
    <pure_gain name="whirl/control/sensor/yaw-delay20-rad_sec"><input>whirl/control/sensor/yaw-delay19-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay19-rad_sec"><input>whirl/control/sensor/yaw-delay18-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay18-rad_sec"><input>whirl/control/sensor/yaw-delay17-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay17-rad_sec"><input>whirl/control/sensor/yaw-delay16-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay16-rad_sec"><input>whirl/control/sensor/yaw-delay15-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay15-rad_sec"><input>whirl/control/sensor/yaw-delay14-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay14-rad_sec"><input>whirl/control/sensor/yaw-delay13-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay13-rad_sec"><input>whirl/control/sensor/yaw-delay12-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay12-rad_sec"><input>whirl/control/sensor/yaw-delay11-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay11-rad_sec"><input>whirl/control/sensor/yaw-delay10-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay10-rad_sec"><input>whirl/control/sensor/yaw-delay09-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay09-rad_sec"><input>whirl/control/sensor/yaw-delay08-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay08-rad_sec"><input>whirl/control/sensor/yaw-delay07-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay07-rad_sec"><input>whirl/control/sensor/yaw-delay06-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay06-rad_sec"><input>whirl/control/sensor/yaw-delay05-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay05-rad_sec"><input>whirl/control/sensor/yaw-delay04-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay04-rad_sec"><input>whirl/control/sensor/yaw-delay03-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay03-rad_sec"><input>whirl/control/sensor/yaw-delay02-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay02-rad_sec"><input>whirl/control/sensor/yaw-delay01-rad_sec</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/sensor/yaw-delay01-rad_sec"><input>whirl/control/sensor/yaw-noisy-rad_sec</input><gain>1.0</gain></pure_gain>

    <fcs_function name="whirl/control/yaw-rate-mean-rad_sec">
      <function>
        <product>
          <value>0.5</value>
          <sum>
            <property>whirl/left/psi-dot-rad_sec</property>
            <property>whirl/right/psi-dot-rad_sec</property>
          </sum>
        </product>
      </function>
    </fcs_function>

    <!-- source: 0 left, 1 right, 2 mean -->
    <switch name="whirl/control/yaw-rate-raw-rad_sec">
      <default value="whirl/control/yaw-rate-mean-rad_sec"/>
      <test value="whirl/left/psi-dot-rad_sec">
        whirl/control/source LT 0.5
      </test>
      <test value="whirl/right/psi-dot-rad_sec">
        whirl/control/source LT 1.5
      </test>
    </switch>

    <lag_filter name="whirl/control/sensor/yaw-lagfilter-rad_sec">
      <input>whirl/control/yaw-rate-raw-rad_sec</input>
      <c1>whirl/control/sensor/lag-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/sensor/yaw-lagged-rad_sec">
      <default value="whirl/control/yaw-rate-raw-rad_sec"/>
      <test value="whirl/control/sensor/yaw-lagfilter-rad_sec">
        whirl/control/sensor/lag-s GT 0
      </test>
    </switch>

    <fcs_function name="whirl/control/sensor/yaw-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/control/sensor/yaw-lagged-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <random seed="2"/>
          </product>
        </sum>
      </function>
    </fcs_function>

    <switch name="whirl/control/sensor/yaw-delayed-rad_sec">
      <default value="whirl/control/sensor/yaw-delay20-rad_sec"/>
      <test value="whirl/control/sensor/yaw-noisy-rad_sec">
        whirl/control/sensor/delay-frames LT 0.5
      </test>
      <test value="whirl/control/sensor/yaw-delay01-rad_sec"> whirl/control/sensor/delay-frames LT 1.5 </test>
      <test value="whirl/control/sensor/yaw-delay02-rad_sec"> whirl/control/sensor/delay-frames LT 2.5 </test>
      <test value="whirl/control/sensor/yaw-delay03-rad_sec"> whirl/control/sensor/delay-frames LT 3.5 </test>
      <test value="whirl/control/sensor/yaw-delay04-rad_sec"> whirl/control/sensor/delay-frames LT 4.5 </test>
      <test value="whirl/control/sensor/yaw-delay05-rad_sec"> whirl/control/sensor/delay-frames LT 5.5 </test>
      <test value="whirl/control/sensor/yaw-delay06-rad_sec"> whirl/control/sensor/delay-frames LT 6.5 </test>
      <test value="whirl/control/sensor/yaw-delay07-rad_sec"> whirl/control/sensor/delay-frames LT 7.5 </test>
      <test value="whirl/control/sensor/yaw-delay08-rad_sec"> whirl/control/sensor/delay-frames LT 8.5 </test>
      <test value="whirl/control/sensor/yaw-delay09-rad_sec"> whirl/control/sensor/delay-frames LT 9.5 </test>
      <test value="whirl/control/sensor/yaw-delay10-rad_sec"> whirl/control/sensor/delay-frames LT 10.5 </test>
      <test value="whirl/control/sensor/yaw-delay11-rad_sec"> whirl/control/sensor/delay-frames LT 11.5 </test>
      <test value="whirl/control/sensor/yaw-delay12-rad_sec"> whirl/control/sensor/delay-frames LT 12.5 </test>
      <test value="whirl/control/sensor/yaw-delay13-rad_sec"> whirl/control/sensor/delay-frames LT 13.5 </test>
      <test value="whirl/control/sensor/yaw-delay14-rad_sec"> whirl/control/sensor/delay-frames LT 14.5 </test>
      <test value="whirl/control/sensor/yaw-delay15-rad_sec"> whirl/control/sensor/delay-frames LT 15.5 </test>
      <test value="whirl/control/sensor/yaw-delay16-rad_sec"> whirl/control/sensor/delay-frames LT 16.5 </test>
      <test value="whirl/control/sensor/yaw-delay17-rad_sec"> whirl/control/sensor/delay-frames LT 17.5 </test>
      <test value="whirl/control/sensor/yaw-delay18-rad_sec"> whirl/control/sensor/delay-frames LT 18.5 </test>
      <test value="whirl/control/sensor/yaw-delay19-rad_sec"> whirl/control/sensor/delay-frames LT 19.5 </test>
    </switch>

    <fcs_function name="whirl/control/sensor/yaw-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/sensor/yaw-delayed-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>

    <switch name="whirl/control/sensor/yaw-quantized-rad_sec">
      <default value="whirl/control/sensor/yaw-delayed-rad_sec"/>
      <test value="whirl/control/sensor/yaw-quantfn-rad_sec">
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>

    <!-- sensed signal fed to the PID -->
    <switch name="whirl/control/yaw-rate-rad_sec">
      <default value="whirl/control/yaw-rate-raw-rad_sec"/>
      <test value="whirl/control/sensor/yaw-quantized-rad_sec">
        whirl/control/sensor-model GE 0.5
      </test>
    </switch>

  </channel>

  <channel name="Whirl per-side">

    <!-- 1 while the per-side structure is on and the loop closed, else 0 -->
    <switch name="whirl/control/per-side/on">
      <default value="0"/>
      <test logic="AND" value="1">
        whirl/control/enabled GE 0.5
        whirl/control/structure GE 0.5
      </test>
    </switch>


    <!-- the gains' authority a(V) (per-side.schedule.*): authority1 + (authority2 - authority1)
         x clip((V - speed1) / (speed2 - speed1), 0, 1), V = 0.3048 vt-fps m/s (a two-row table;
         speed2 <= speed1 is a step at speed1) -->
    <fcs_function name="whirl/control/per-side/authority">
      <function>
        <sum>
          <property>whirl/control/per-side/schedule/authority1</property>
          <product>
            <difference><property>whirl/control/per-side/schedule/authority2</property><property>whirl/control/per-side/schedule/authority1</property></difference>
            <max>
              <value>0</value>
              <min>
                <value>1</value>
                <quotient>
                  <difference>
                    <product><value>0.3048</value><property>velocities/vt-fps</property></product>
                    <property>whirl/control/per-side/schedule/speed1-mps</property>
                  </difference>
                  <max>
                    <difference><property>whirl/control/per-side/schedule/speed2-mps</property><property>whirl/control/per-side/schedule/speed1-mps</property></difference>
                    <value>1.0e-9</value>
                  </max>
                </quotient>
              </min>
            </max>
          </product>
        </sum>
      </function>
    </fcs_function>

    <!-- angle terms: each nacelle angle through the washout s/(s + w) -->
    <washout_filter name="whirl/control/per-side/left-theta-washed-rad">
      <input>whirl/left/theta-rad</input>
      <c1>whirl/control/per-side/washout-rad_s</c1>
    </washout_filter>
    <washout_filter name="whirl/control/per-side/left-psi-washed-rad">
      <input>whirl/left/psi-rad</input>
      <c1>whirl/control/per-side/washout-rad_s</c1>
    </washout_filter>
    <washout_filter name="whirl/control/per-side/right-theta-washed-rad">
      <input>whirl/right/theta-rad</input>
      <c1>whirl/control/per-side/washout-rad_s</c1>
    </washout_filter>
    <washout_filter name="whirl/control/per-side/right-psi-washed-rad">
      <input>whirl/right/psi-rad</input>
      <c1>whirl/control/per-side/washout-rad_s</c1>
    </washout_filter>

    <!-- the four rate sensors: noise (private generators, seeds 3-6) then quantisation, while
         the sensor model is on; exact pass-through otherwise (rate + 0). The angle terms read
         the nacelle angles, noise-free (a real system would integrate the sensed rates: a
         random walk of sigma sqrt(dt t) rad, which the washout bounds; not modelled). -->
    <switch name="whirl/control/per-side/sensor-on">
      <default value="0"/>
      <test value="1">
        whirl/control/sensor-model GE 0.5
      </test>
    </switch>
    <fcs_function name="whirl/control/per-side/left-theta-dot-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/left/theta-dot-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <property>whirl/control/per-side/sensor-on</property>
            <random seed="3"/>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/per-side/left-theta-dot-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/per-side/left-theta-dot-noisy-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>
    <switch name="whirl/control/per-side/left-theta-dot-sensed-rad_sec">
      <default value="whirl/control/per-side/left-theta-dot-noisy-rad_sec"/>
      <test logic="AND" value="whirl/control/per-side/left-theta-dot-quantfn-rad_sec">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>
    <fcs_function name="whirl/control/per-side/left-psi-dot-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/left/psi-dot-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <property>whirl/control/per-side/sensor-on</property>
            <random seed="4"/>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/per-side/left-psi-dot-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/per-side/left-psi-dot-noisy-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>
    <switch name="whirl/control/per-side/left-psi-dot-sensed-rad_sec">
      <default value="whirl/control/per-side/left-psi-dot-noisy-rad_sec"/>
      <test logic="AND" value="whirl/control/per-side/left-psi-dot-quantfn-rad_sec">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>
    <fcs_function name="whirl/control/per-side/right-theta-dot-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/right/theta-dot-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <property>whirl/control/per-side/sensor-on</property>
            <random seed="5"/>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/per-side/right-theta-dot-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/per-side/right-theta-dot-noisy-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>
    <switch name="whirl/control/per-side/right-theta-dot-sensed-rad_sec">
      <default value="whirl/control/per-side/right-theta-dot-noisy-rad_sec"/>
      <test logic="AND" value="whirl/control/per-side/right-theta-dot-quantfn-rad_sec">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>
    <fcs_function name="whirl/control/per-side/right-psi-dot-noisy-rad_sec">
      <function>
        <sum>
          <property>whirl/right/psi-dot-rad_sec</property>
          <product>
            <property>whirl/control/sensor/noise-rad_sec</property>
            <property>whirl/control/per-side/sensor-on</property>
            <random seed="6"/>
          </product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/per-side/right-psi-dot-quantfn-rad_sec">
      <function>
        <roundmultiple>
          <property>whirl/control/per-side/right-psi-dot-noisy-rad_sec</property>
          <max>
            <property>whirl/control/sensor/quantum-rad_sec</property>
            <value>1.0e-12</value>
          </max>
        </roundmultiple>
      </function>
    </fcs_function>
    <switch name="whirl/control/per-side/right-psi-dot-sensed-rad_sec">
      <default value="whirl/control/per-side/right-psi-dot-noisy-rad_sec"/>
      <test logic="AND" value="whirl/control/per-side/right-psi-dot-quantfn-rad_sec">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/quantum-rad_sec GT 0
      </test>
    </switch>

    <!-- ===== aileron: gain matrix row, then the sensor model (lag, delay) ===== -->
    <fcs_function name="whirl/control/per-side/aileron-raw-rad">
      <function>
        <product>
          <property>whirl/control/per-side/on</property>
          <property>whirl/control/per-side/authority</property>
          <sum>
          <product><property>whirl/control/k/aileron/left-theta-dot</property><property>whirl/control/per-side/left-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/aileron/left-psi-dot</property><property>whirl/control/per-side/left-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/aileron/right-theta-dot</property><property>whirl/control/per-side/right-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/aileron/right-psi-dot</property><property>whirl/control/per-side/right-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/aileron/left-theta</property><property>whirl/control/per-side/left-theta-washed-rad</property></product>
          <product><property>whirl/control/k/aileron/left-psi</property><property>whirl/control/per-side/left-psi-washed-rad</property></product>
          <product><property>whirl/control/k/aileron/right-theta</property><property>whirl/control/per-side/right-theta-washed-rad</property></product>
          <product><property>whirl/control/k/aileron/right-psi</property><property>whirl/control/per-side/right-psi-washed-rad</property></product>
          </sum>
        </product>
      </function>
    </fcs_function>

    <lag_filter name="whirl/control/per-side/aileron-rollofffilter-rad">
      <input>whirl/control/per-side/aileron-raw-rad</input>
      <c1>whirl/control/per-side/rolloff-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/aileron-rolledoff-rad">
      <default value="whirl/control/per-side/aileron-raw-rad"/>
      <test value="whirl/control/per-side/aileron-rollofffilter-rad">
        whirl/control/per-side/rolloff-s GT 0
      </test>
    </switch>

    <lag_filter name="whirl/control/per-side/aileron-lagfilter-rad">
      <input>whirl/control/per-side/aileron-rolledoff-rad</input>
      <c1>whirl/control/sensor/lag-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/aileron-lagged-rad">
      <default value="whirl/control/per-side/aileron-rolledoff-rad"/>
      <test logic="AND" value="whirl/control/per-side/aileron-lagfilter-rad">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/lag-s GT 0
      </test>
    </switch>
    <pure_gain name="whirl/control/per-side/aileron-delay20-rad"><input>whirl/control/per-side/aileron-delay19-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay19-rad"><input>whirl/control/per-side/aileron-delay18-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay18-rad"><input>whirl/control/per-side/aileron-delay17-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay17-rad"><input>whirl/control/per-side/aileron-delay16-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay16-rad"><input>whirl/control/per-side/aileron-delay15-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay15-rad"><input>whirl/control/per-side/aileron-delay14-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay14-rad"><input>whirl/control/per-side/aileron-delay13-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay13-rad"><input>whirl/control/per-side/aileron-delay12-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay12-rad"><input>whirl/control/per-side/aileron-delay11-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay11-rad"><input>whirl/control/per-side/aileron-delay10-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay10-rad"><input>whirl/control/per-side/aileron-delay09-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay09-rad"><input>whirl/control/per-side/aileron-delay08-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay08-rad"><input>whirl/control/per-side/aileron-delay07-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay07-rad"><input>whirl/control/per-side/aileron-delay06-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay06-rad"><input>whirl/control/per-side/aileron-delay05-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay05-rad"><input>whirl/control/per-side/aileron-delay04-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay04-rad"><input>whirl/control/per-side/aileron-delay03-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay03-rad"><input>whirl/control/per-side/aileron-delay02-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay02-rad"><input>whirl/control/per-side/aileron-delay01-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/aileron-delay01-rad"><input>whirl/control/per-side/aileron-lagged-rad</input><gain>1.0</gain></pure_gain>

    <!-- delayed command: the first test that holds wins, so the longest delay is tested first -->
    <switch name="whirl/control/per-side/aileron-cmd-rad">
      <default value="whirl/control/per-side/aileron-lagged-rad"/>
      <test logic="AND" value="whirl/control/per-side/aileron-delay20-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 19.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay19-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 18.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay18-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 17.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay17-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 16.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay16-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 15.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay15-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 14.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay14-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 13.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay13-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 12.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay12-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 11.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay11-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 10.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay10-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 9.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay09-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 8.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay08-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 7.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay07-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 6.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay06-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 5.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay05-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 4.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay04-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 3.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay03-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 2.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay02-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 1.5 </test>
      <test logic="AND" value="whirl/control/per-side/aileron-delay01-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 0.5 </test>
    </switch>

    <!-- ===== rudder: gain matrix row, then the sensor model (lag, delay) ===== -->
    <fcs_function name="whirl/control/per-side/rudder-raw-rad">
      <function>
        <product>
          <property>whirl/control/per-side/on</property>
          <property>whirl/control/per-side/authority</property>
          <sum>
          <product><property>whirl/control/k/rudder/left-theta-dot</property><property>whirl/control/per-side/left-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/rudder/left-psi-dot</property><property>whirl/control/per-side/left-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/rudder/right-theta-dot</property><property>whirl/control/per-side/right-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/rudder/right-psi-dot</property><property>whirl/control/per-side/right-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/rudder/left-theta</property><property>whirl/control/per-side/left-theta-washed-rad</property></product>
          <product><property>whirl/control/k/rudder/left-psi</property><property>whirl/control/per-side/left-psi-washed-rad</property></product>
          <product><property>whirl/control/k/rudder/right-theta</property><property>whirl/control/per-side/right-theta-washed-rad</property></product>
          <product><property>whirl/control/k/rudder/right-psi</property><property>whirl/control/per-side/right-psi-washed-rad</property></product>
          </sum>
        </product>
      </function>
    </fcs_function>

    <lag_filter name="whirl/control/per-side/rudder-rollofffilter-rad">
      <input>whirl/control/per-side/rudder-raw-rad</input>
      <c1>whirl/control/per-side/rolloff-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/rudder-rolledoff-rad">
      <default value="whirl/control/per-side/rudder-raw-rad"/>
      <test value="whirl/control/per-side/rudder-rollofffilter-rad">
        whirl/control/per-side/rolloff-s GT 0
      </test>
    </switch>

    <lag_filter name="whirl/control/per-side/rudder-lagfilter-rad">
      <input>whirl/control/per-side/rudder-rolledoff-rad</input>
      <c1>whirl/control/sensor/lag-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/rudder-lagged-rad">
      <default value="whirl/control/per-side/rudder-rolledoff-rad"/>
      <test logic="AND" value="whirl/control/per-side/rudder-lagfilter-rad">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/lag-s GT 0
      </test>
    </switch>
    <pure_gain name="whirl/control/per-side/rudder-delay20-rad"><input>whirl/control/per-side/rudder-delay19-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay19-rad"><input>whirl/control/per-side/rudder-delay18-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay18-rad"><input>whirl/control/per-side/rudder-delay17-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay17-rad"><input>whirl/control/per-side/rudder-delay16-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay16-rad"><input>whirl/control/per-side/rudder-delay15-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay15-rad"><input>whirl/control/per-side/rudder-delay14-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay14-rad"><input>whirl/control/per-side/rudder-delay13-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay13-rad"><input>whirl/control/per-side/rudder-delay12-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay12-rad"><input>whirl/control/per-side/rudder-delay11-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay11-rad"><input>whirl/control/per-side/rudder-delay10-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay10-rad"><input>whirl/control/per-side/rudder-delay09-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay09-rad"><input>whirl/control/per-side/rudder-delay08-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay08-rad"><input>whirl/control/per-side/rudder-delay07-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay07-rad"><input>whirl/control/per-side/rudder-delay06-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay06-rad"><input>whirl/control/per-side/rudder-delay05-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay05-rad"><input>whirl/control/per-side/rudder-delay04-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay04-rad"><input>whirl/control/per-side/rudder-delay03-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay03-rad"><input>whirl/control/per-side/rudder-delay02-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay02-rad"><input>whirl/control/per-side/rudder-delay01-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/rudder-delay01-rad"><input>whirl/control/per-side/rudder-lagged-rad</input><gain>1.0</gain></pure_gain>

    <!-- delayed command: the first test that holds wins, so the longest delay is tested first -->
    <switch name="whirl/control/per-side/rudder-cmd-rad">
      <default value="whirl/control/per-side/rudder-lagged-rad"/>
      <test logic="AND" value="whirl/control/per-side/rudder-delay20-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 19.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay19-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 18.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay18-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 17.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay17-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 16.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay16-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 15.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay15-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 14.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay14-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 13.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay13-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 12.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay12-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 11.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay11-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 10.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay10-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 9.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay09-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 8.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay08-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 7.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay07-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 6.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay06-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 5.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay05-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 4.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay04-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 3.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay03-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 2.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay02-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 1.5 </test>
      <test logic="AND" value="whirl/control/per-side/rudder-delay01-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 0.5 </test>
    </switch>

    <!-- ===== elevator: gain matrix row, then the sensor model (lag, delay) ===== -->
    <fcs_function name="whirl/control/per-side/elevator-raw-rad">
      <function>
        <product>
          <property>whirl/control/per-side/on</property>
          <property>whirl/control/use-elevator</property>
          <property>whirl/control/per-side/authority</property>
          <sum>
          <product><property>whirl/control/k/elevator/left-theta-dot</property><property>whirl/control/per-side/left-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/elevator/left-psi-dot</property><property>whirl/control/per-side/left-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/elevator/right-theta-dot</property><property>whirl/control/per-side/right-theta-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/elevator/right-psi-dot</property><property>whirl/control/per-side/right-psi-dot-sensed-rad_sec</property></product>
          <product><property>whirl/control/k/elevator/left-theta</property><property>whirl/control/per-side/left-theta-washed-rad</property></product>
          <product><property>whirl/control/k/elevator/left-psi</property><property>whirl/control/per-side/left-psi-washed-rad</property></product>
          <product><property>whirl/control/k/elevator/right-theta</property><property>whirl/control/per-side/right-theta-washed-rad</property></product>
          <product><property>whirl/control/k/elevator/right-psi</property><property>whirl/control/per-side/right-psi-washed-rad</property></product>
          </sum>
        </product>
      </function>
    </fcs_function>

    <lag_filter name="whirl/control/per-side/elevator-rollofffilter-rad">
      <input>whirl/control/per-side/elevator-raw-rad</input>
      <c1>whirl/control/per-side/rolloff-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/elevator-rolledoff-rad">
      <default value="whirl/control/per-side/elevator-raw-rad"/>
      <test value="whirl/control/per-side/elevator-rollofffilter-rad">
        whirl/control/per-side/rolloff-s GT 0
      </test>
    </switch>

    <lag_filter name="whirl/control/per-side/elevator-lagfilter-rad">
      <input>whirl/control/per-side/elevator-rolledoff-rad</input>
      <c1>whirl/control/sensor/lag-c1-rad_sec</c1>
    </lag_filter>

    <switch name="whirl/control/per-side/elevator-lagged-rad">
      <default value="whirl/control/per-side/elevator-rolledoff-rad"/>
      <test logic="AND" value="whirl/control/per-side/elevator-lagfilter-rad">
        whirl/control/sensor-model GE 0.5
        whirl/control/sensor/lag-s GT 0
      </test>
    </switch>
    <pure_gain name="whirl/control/per-side/elevator-delay20-rad"><input>whirl/control/per-side/elevator-delay19-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay19-rad"><input>whirl/control/per-side/elevator-delay18-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay18-rad"><input>whirl/control/per-side/elevator-delay17-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay17-rad"><input>whirl/control/per-side/elevator-delay16-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay16-rad"><input>whirl/control/per-side/elevator-delay15-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay15-rad"><input>whirl/control/per-side/elevator-delay14-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay14-rad"><input>whirl/control/per-side/elevator-delay13-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay13-rad"><input>whirl/control/per-side/elevator-delay12-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay12-rad"><input>whirl/control/per-side/elevator-delay11-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay11-rad"><input>whirl/control/per-side/elevator-delay10-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay10-rad"><input>whirl/control/per-side/elevator-delay09-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay09-rad"><input>whirl/control/per-side/elevator-delay08-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay08-rad"><input>whirl/control/per-side/elevator-delay07-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay07-rad"><input>whirl/control/per-side/elevator-delay06-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay06-rad"><input>whirl/control/per-side/elevator-delay05-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay05-rad"><input>whirl/control/per-side/elevator-delay04-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay04-rad"><input>whirl/control/per-side/elevator-delay03-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay03-rad"><input>whirl/control/per-side/elevator-delay02-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay02-rad"><input>whirl/control/per-side/elevator-delay01-rad</input><gain>1.0</gain></pure_gain>
    <pure_gain name="whirl/control/per-side/elevator-delay01-rad"><input>whirl/control/per-side/elevator-lagged-rad</input><gain>1.0</gain></pure_gain>

    <!-- delayed command: the first test that holds wins, so the longest delay is tested first -->
    <switch name="whirl/control/per-side/elevator-cmd-rad">
      <default value="whirl/control/per-side/elevator-lagged-rad"/>
      <test logic="AND" value="whirl/control/per-side/elevator-delay20-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 19.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay19-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 18.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay18-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 17.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay17-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 16.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay16-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 15.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay15-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 14.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay14-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 13.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay13-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 12.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay12-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 11.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay11-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 10.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay10-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 9.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay09-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 8.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay08-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 7.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay07-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 6.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay06-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 5.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay05-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 4.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay04-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 3.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay03-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 2.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay02-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 1.5 </test>
      <test logic="AND" value="whirl/control/per-side/elevator-delay01-rad"> whirl/control/sensor-model GE 0.5
        whirl/control/sensor/delay-frames GE 0.5 </test>
    </switch>


  </channel>

  <channel name="Whirl PID">

    <!-- 0 while enabled (integrate), -1 while disabled (integrator reset
         to 0 and held). -->
    <switch name="whirl/control/pid-trigger">
      <default value="-1"/>
      <test value="0">
        whirl/control/enabled GE 0.5
      </test>
    </switch>

    <!-- derivative-filter bandwidth, guarded like the sensor lag (never 0 in the filter) -->
    <fcs_function name="whirl/control/derivative-filter-c1-rad_s">
      <function>
        <max>
          <property>whirl/control/derivative-filter-rad_s</property>
          <value>1.0e-6</value>
        </max>
      </function>
    </fcs_function>

    <!-- paper eq. 25: P and I on the sensed rate, D on its filtered copy -->
    <pid name="whirl/control/aileron-pi-rad">
      <input>whirl/control/pitch-rate-rad_sec</input>
      <kp>whirl/control/aileron/kp</kp>
      <ki type="trap">whirl/control/aileron/ki</ki>
      <trigger>whirl/control/pid-trigger</trigger>
    </pid>

    <lag_filter name="whirl/control/pitch-rate-dfilter-rad_sec">
      <input>whirl/control/pitch-rate-rad_sec</input>
      <c1>whirl/control/derivative-filter-c1-rad_s</c1>
    </lag_filter>

    <switch name="whirl/control/pitch-rate-for-d-rad_sec">
      <default value="whirl/control/pitch-rate-rad_sec"/>
      <test value="whirl/control/pitch-rate-dfilter-rad_sec">
        whirl/control/derivative-filter-rad_s GT 0
      </test>
    </switch>

    <!-- previous frame's D output: read before it is recomputed below -->
    <pure_gain name="whirl/control/aileron-d-prev-rad">
      <input>whirl/control/aileron-d-rad</input>
      <gain>1.0</gain>
    </pure_gain>

    <pid name="whirl/control/aileron-d-rad">
      <input>whirl/control/pitch-rate-for-d-rad_sec</input>
      <kd>whirl/control/aileron/kd</kd>
    </pid>

    <!-- a backward difference is the derivative half a frame back; the output is
         held over the next frame: extrapolate it half a frame, to the frame time
         (3/2 d - 1/2 d_prev), like the second-order integrators around it -->
    <fcs_function name="whirl/control/aileron-d-lead-rad">
      <function>
        <difference>
          <product><value>1.5</value><property>whirl/control/aileron-d-rad</property></product>
          <product><value>0.5</value><property>whirl/control/aileron-d-prev-rad</property></product>
        </difference>
      </function>
    </fcs_function>

    <summer name="whirl/control/aileron-pid-rad">
      <input>whirl/control/aileron-pi-rad</input>
      <input>whirl/control/aileron-d-lead-rad</input>
    </summer>

    <switch name="whirl/control/aileron-cmd-rad">
      <default value="0"/>
      <test logic="AND" value="whirl/control/aileron-pid-rad">
        whirl/control/enabled GE 0.5
        whirl/control/structure LT 0.5
      </test>
      <test value="whirl/control/per-side/aileron-cmd-rad">
        whirl/control/per-side/on GE 0.5
      </test>
    </switch>

    <!-- paper eq. 26: P and I on the sensed rate, D on its filtered copy -->
    <pid name="whirl/control/rudder-pi-rad">
      <input>whirl/control/yaw-rate-rad_sec</input>
      <kp>whirl/control/rudder/kp</kp>
      <ki type="trap">whirl/control/rudder/ki</ki>
      <trigger>whirl/control/pid-trigger</trigger>
    </pid>

    <lag_filter name="whirl/control/yaw-rate-dfilter-rad_sec">
      <input>whirl/control/yaw-rate-rad_sec</input>
      <c1>whirl/control/derivative-filter-c1-rad_s</c1>
    </lag_filter>

    <switch name="whirl/control/yaw-rate-for-d-rad_sec">
      <default value="whirl/control/yaw-rate-rad_sec"/>
      <test value="whirl/control/yaw-rate-dfilter-rad_sec">
        whirl/control/derivative-filter-rad_s GT 0
      </test>
    </switch>

    <!-- previous frame's D output: read before it is recomputed below -->
    <pure_gain name="whirl/control/rudder-d-prev-rad">
      <input>whirl/control/rudder-d-rad</input>
      <gain>1.0</gain>
    </pure_gain>

    <pid name="whirl/control/rudder-d-rad">
      <input>whirl/control/yaw-rate-for-d-rad_sec</input>
      <kd>whirl/control/rudder/kd</kd>
    </pid>

    <!-- a backward difference is the derivative half a frame back; the output is
         held over the next frame: extrapolate it half a frame, to the frame time
         (3/2 d - 1/2 d_prev), like the second-order integrators around it -->
    <fcs_function name="whirl/control/rudder-d-lead-rad">
      <function>
        <difference>
          <product><value>1.5</value><property>whirl/control/rudder-d-rad</property></product>
          <product><value>0.5</value><property>whirl/control/rudder-d-prev-rad</property></product>
        </difference>
      </function>
    </fcs_function>

    <summer name="whirl/control/rudder-pid-rad">
      <input>whirl/control/rudder-pi-rad</input>
      <input>whirl/control/rudder-d-lead-rad</input>
    </summer>

    <switch name="whirl/control/rudder-cmd-rad">
      <default value="0"/>
      <test logic="AND" value="whirl/control/rudder-pid-rad">
        whirl/control/enabled GE 0.5
        whirl/control/structure LT 0.5
      </test>
      <test value="whirl/control/per-side/rudder-cmd-rad">
        whirl/control/per-side/on GE 0.5
      </test>
    </switch>

  </channel>

  <channel name="Whirl command shaping">

    <!-- the whirl command's share of the actuator's rate, as a step per frame: R dt, rad -->
    <fcs_function name="whirl/control/rate-limiter/step-max-rad">
      <function>
        <product>
          <property>whirl/control/rate-limiter/share</property>
          <property>whirl/control/rate-limit-deg_s</property>
          <value>0.017453292519943295</value>
          <property>simulation/dt</property>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/rate-max-rad_sec">
      <function>
        <product>
          <property>whirl/control/rate-limiter/share</property>
          <property>whirl/control/rate-limit-deg_s</property>
          <value>0.017453292519943295</value>
        </product>
      </function>
    </fcs_function>
    <!-- deficit feedback per frame, k dt; the envelope's decay per frame, exp(-dt/hold) -->
    <fcs_function name="whirl/control/rate-limiter/kdt">
      <function>
        <product>
          <property>whirl/control/rate-limiter/k-rad_s</property>
          <property>simulation/dt</property>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/decay">
      <function>
        <exp>
          <quotient>
            <product><value>-1.0</value><property>simulation/dt</property></product>
            <max>
              <property>whirl/control/rate-limiter/hold-s</property>
              <value>1.0e-6</value>
            </max>
          </quotient>
        </exp>
      </function>
    </fcs_function>
    <!-- 1 while the loop is closed and the mode selected, else 0 (the states held at 0) -->
    <switch name="whirl/control/rate-limiter/pc-on">
      <default value="0"/>
      <test logic="AND" value="1">
        whirl/control/enabled GE 0.5
        whirl/control/rate-limiter GE 0.5
        whirl/control/rate-limiter LT 1.5
      </test>
    </switch>
    <switch name="whirl/control/rate-limiter/envelope-on">
      <default value="0"/>
      <test logic="AND" value="1">
        whirl/control/enabled GE 0.5
        whirl/control/rate-limiter GE 1.5
      </test>
    </switch>

    <!-- ===== aileron: u = whirl/control/aileron-cmd-rad ===== -->
    <!-- the step the command asks for, plus the deficit feedback: d = u - u_prev + k dt e_prev -->
    <fcs_function name="whirl/control/rate-limiter/aileron-demand-rad">
      <function>
        <sum>
          <property>whirl/control/aileron-cmd-rad</property>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/aileron-u-prev-rad</property></product>
          <product><property>whirl/control/rate-limiter/kdt</property><property>whirl/control/rate-limiter/aileron-deficit-rad</property></product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/aileron-step-rad">
      <function>
        <max>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/step-max-rad</property></product>
          <min>
            <property>whirl/control/rate-limiter/aileron-demand-rad</property>
            <property>whirl/control/rate-limiter/step-max-rad</property>
          </min>
        </max>
      </function>
    </fcs_function>
    <!-- deficit e = (1 - k dt) e_prev + (d - step): exactly 0 while the limit is not reached -->
    <fcs_function name="whirl/control/rate-limiter/aileron-deficit-rad">
      <function>
        <product>
          <property>whirl/control/rate-limiter/pc-on</property>
          <sum>
            <product>
              <difference><value>1.0</value><property>whirl/control/rate-limiter/kdt</property></difference>
              <property>whirl/control/rate-limiter/aileron-deficit-rad</property>
            </product>
            <difference><property>whirl/control/rate-limiter/aileron-demand-rad</property><property>whirl/control/rate-limiter/aileron-step-rad</property></difference>
          </sum>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/aileron-pc-rad">
      <function>
        <difference>
          <property>whirl/control/aileron-cmd-rad</property>
          <property>whirl/control/rate-limiter/aileron-deficit-rad</property>
        </difference>
      </function>
    </fcs_function>
    <!-- the rate envelope: a peak hold of |u - u_prev| / dt decaying as exp(-t/hold) -->
    <fcs_function name="whirl/control/rate-limiter/aileron-envelope-rad_sec">
      <function>
        <product>
          <property>whirl/control/rate-limiter/envelope-on</property>
          <max>
            <quotient>
              <abs><difference><property>whirl/control/aileron-cmd-rad</property><property>whirl/control/rate-limiter/aileron-u-prev-rad</property></difference></abs>
              <property>simulation/dt</property>
            </quotient>
            <product><property>whirl/control/rate-limiter/decay</property><property>whirl/control/rate-limiter/aileron-envelope-rad_sec</property></product>
          </max>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/aileron-envelope-gain">
      <function>
        <quotient>
          <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          <max>
            <property>whirl/control/rate-limiter/aileron-envelope-rad_sec</property>
            <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          </max>
        </quotient>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/aileron-envelope-rad">
      <function>
        <product>
          <property>whirl/control/aileron-cmd-rad</property>
          <property>whirl/control/rate-limiter/aileron-envelope-gain</property>
        </product>
      </function>
    </fcs_function>
    <!-- this frame's command, read as u_prev next frame -->
    <pure_gain name="whirl/control/rate-limiter/aileron-u-prev-rad">
      <input>whirl/control/aileron-cmd-rad</input>
      <gain>1.0</gain>
    </pure_gain>
    <switch name="whirl/control/rate-limiter/aileron-rad">
      <default value="whirl/control/aileron-cmd-rad"/>
      <test logic="AND" value="whirl/control/rate-limiter/aileron-pc-rad">
        whirl/control/rate-limiter GE 0.5
        whirl/control/rate-limiter LT 1.5
      </test>
      <test value="whirl/control/rate-limiter/aileron-envelope-rad">
        whirl/control/rate-limiter GE 1.5
      </test>
    </switch>

    <!-- ===== rudder: u = whirl/control/rudder-cmd-rad ===== -->
    <!-- the step the command asks for, plus the deficit feedback: d = u - u_prev + k dt e_prev -->
    <fcs_function name="whirl/control/rate-limiter/rudder-demand-rad">
      <function>
        <sum>
          <property>whirl/control/rudder-cmd-rad</property>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/rudder-u-prev-rad</property></product>
          <product><property>whirl/control/rate-limiter/kdt</property><property>whirl/control/rate-limiter/rudder-deficit-rad</property></product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/rudder-step-rad">
      <function>
        <max>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/step-max-rad</property></product>
          <min>
            <property>whirl/control/rate-limiter/rudder-demand-rad</property>
            <property>whirl/control/rate-limiter/step-max-rad</property>
          </min>
        </max>
      </function>
    </fcs_function>
    <!-- deficit e = (1 - k dt) e_prev + (d - step): exactly 0 while the limit is not reached -->
    <fcs_function name="whirl/control/rate-limiter/rudder-deficit-rad">
      <function>
        <product>
          <property>whirl/control/rate-limiter/pc-on</property>
          <sum>
            <product>
              <difference><value>1.0</value><property>whirl/control/rate-limiter/kdt</property></difference>
              <property>whirl/control/rate-limiter/rudder-deficit-rad</property>
            </product>
            <difference><property>whirl/control/rate-limiter/rudder-demand-rad</property><property>whirl/control/rate-limiter/rudder-step-rad</property></difference>
          </sum>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/rudder-pc-rad">
      <function>
        <difference>
          <property>whirl/control/rudder-cmd-rad</property>
          <property>whirl/control/rate-limiter/rudder-deficit-rad</property>
        </difference>
      </function>
    </fcs_function>
    <!-- the rate envelope: a peak hold of |u - u_prev| / dt decaying as exp(-t/hold) -->
    <fcs_function name="whirl/control/rate-limiter/rudder-envelope-rad_sec">
      <function>
        <product>
          <property>whirl/control/rate-limiter/envelope-on</property>
          <max>
            <quotient>
              <abs><difference><property>whirl/control/rudder-cmd-rad</property><property>whirl/control/rate-limiter/rudder-u-prev-rad</property></difference></abs>
              <property>simulation/dt</property>
            </quotient>
            <product><property>whirl/control/rate-limiter/decay</property><property>whirl/control/rate-limiter/rudder-envelope-rad_sec</property></product>
          </max>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/rudder-envelope-gain">
      <function>
        <quotient>
          <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          <max>
            <property>whirl/control/rate-limiter/rudder-envelope-rad_sec</property>
            <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          </max>
        </quotient>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/rudder-envelope-rad">
      <function>
        <product>
          <property>whirl/control/rudder-cmd-rad</property>
          <property>whirl/control/rate-limiter/rudder-envelope-gain</property>
        </product>
      </function>
    </fcs_function>
    <!-- this frame's command, read as u_prev next frame -->
    <pure_gain name="whirl/control/rate-limiter/rudder-u-prev-rad">
      <input>whirl/control/rudder-cmd-rad</input>
      <gain>1.0</gain>
    </pure_gain>
    <switch name="whirl/control/rate-limiter/rudder-rad">
      <default value="whirl/control/rudder-cmd-rad"/>
      <test logic="AND" value="whirl/control/rate-limiter/rudder-pc-rad">
        whirl/control/rate-limiter GE 0.5
        whirl/control/rate-limiter LT 1.5
      </test>
      <test value="whirl/control/rate-limiter/rudder-envelope-rad">
        whirl/control/rate-limiter GE 1.5
      </test>
    </switch>

    <!-- ===== elevator: u = whirl/control/per-side/elevator-cmd-rad ===== -->
    <!-- the step the command asks for, plus the deficit feedback: d = u - u_prev + k dt e_prev -->
    <fcs_function name="whirl/control/rate-limiter/elevator-demand-rad">
      <function>
        <sum>
          <property>whirl/control/per-side/elevator-cmd-rad</property>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/elevator-u-prev-rad</property></product>
          <product><property>whirl/control/rate-limiter/kdt</property><property>whirl/control/rate-limiter/elevator-deficit-rad</property></product>
        </sum>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/elevator-step-rad">
      <function>
        <max>
          <product><value>-1.0</value><property>whirl/control/rate-limiter/step-max-rad</property></product>
          <min>
            <property>whirl/control/rate-limiter/elevator-demand-rad</property>
            <property>whirl/control/rate-limiter/step-max-rad</property>
          </min>
        </max>
      </function>
    </fcs_function>
    <!-- deficit e = (1 - k dt) e_prev + (d - step): exactly 0 while the limit is not reached -->
    <fcs_function name="whirl/control/rate-limiter/elevator-deficit-rad">
      <function>
        <product>
          <property>whirl/control/rate-limiter/pc-on</property>
          <sum>
            <product>
              <difference><value>1.0</value><property>whirl/control/rate-limiter/kdt</property></difference>
              <property>whirl/control/rate-limiter/elevator-deficit-rad</property>
            </product>
            <difference><property>whirl/control/rate-limiter/elevator-demand-rad</property><property>whirl/control/rate-limiter/elevator-step-rad</property></difference>
          </sum>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/elevator-pc-rad">
      <function>
        <difference>
          <property>whirl/control/per-side/elevator-cmd-rad</property>
          <property>whirl/control/rate-limiter/elevator-deficit-rad</property>
        </difference>
      </function>
    </fcs_function>
    <!-- the rate envelope: a peak hold of |u - u_prev| / dt decaying as exp(-t/hold) -->
    <fcs_function name="whirl/control/rate-limiter/elevator-envelope-rad_sec">
      <function>
        <product>
          <property>whirl/control/rate-limiter/envelope-on</property>
          <max>
            <quotient>
              <abs><difference><property>whirl/control/per-side/elevator-cmd-rad</property><property>whirl/control/rate-limiter/elevator-u-prev-rad</property></difference></abs>
              <property>simulation/dt</property>
            </quotient>
            <product><property>whirl/control/rate-limiter/decay</property><property>whirl/control/rate-limiter/elevator-envelope-rad_sec</property></product>
          </max>
        </product>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/elevator-envelope-gain">
      <function>
        <quotient>
          <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          <max>
            <property>whirl/control/rate-limiter/elevator-envelope-rad_sec</property>
            <property>whirl/control/rate-limiter/rate-max-rad_sec</property>
          </max>
        </quotient>
      </function>
    </fcs_function>
    <fcs_function name="whirl/control/rate-limiter/elevator-envelope-rad">
      <function>
        <product>
          <property>whirl/control/per-side/elevator-cmd-rad</property>
          <property>whirl/control/rate-limiter/elevator-envelope-gain</property>
        </product>
      </function>
    </fcs_function>
    <!-- this frame's command, read as u_prev next frame -->
    <pure_gain name="whirl/control/rate-limiter/elevator-u-prev-rad">
      <input>whirl/control/per-side/elevator-cmd-rad</input>
      <gain>1.0</gain>
    </pure_gain>
    <switch name="whirl/control/rate-limiter/elevator-rad">
      <default value="whirl/control/per-side/elevator-cmd-rad"/>
      <test logic="AND" value="whirl/control/rate-limiter/elevator-pc-rad">
        whirl/control/rate-limiter GE 0.5
        whirl/control/rate-limiter LT 1.5
      </test>
      <test value="whirl/control/rate-limiter/elevator-envelope-rad">
        whirl/control/rate-limiter GE 1.5
      </test>
    </switch>

  </channel>

  <channel name="Whirl servo">

    <!-- servo bandwidth w = 2 pi f, rad/s (guarded: never 0) -->
    <fcs_function name="whirl/control/servo/c1-rad_sec">
      <function>
        <product>
          <value>6.283185307179586</value>
          <max>
            <property>whirl/control/servo/bandwidth-hz</property>
            <value>1.0e-6</value>
          </max>
        </product>
      </function>
    </fcs_function>

    <lag_filter name="whirl/control/servo/aileron-lagfilter-rad">
      <input>whirl/control/rate-limiter/aileron-rad</input>
      <c1>whirl/control/servo/c1-rad_sec</c1>
    </lag_filter>
    <switch name="whirl/control/servo/aileron-rad">
      <default value="whirl/control/rate-limiter/aileron-rad"/>
      <test value="whirl/control/servo/aileron-lagfilter-rad">
        whirl/control/servo/bandwidth-hz GT 0
      </test>
    </switch>

    <lag_filter name="whirl/control/servo/rudder-lagfilter-rad">
      <input>whirl/control/rate-limiter/rudder-rad</input>
      <c1>whirl/control/servo/c1-rad_sec</c1>
    </lag_filter>
    <switch name="whirl/control/servo/rudder-rad">
      <default value="whirl/control/rate-limiter/rudder-rad"/>
      <test value="whirl/control/servo/rudder-lagfilter-rad">
        whirl/control/servo/bandwidth-hz GT 0
      </test>
    </switch>

    <lag_filter name="whirl/control/servo/elevator-lagfilter-rad">
      <input>whirl/control/rate-limiter/elevator-rad</input>
      <c1>whirl/control/servo/c1-rad_sec</c1>
    </lag_filter>
    <switch name="whirl/control/servo/elevator-rad">
      <default value="whirl/control/rate-limiter/elevator-rad"/>
      <test value="whirl/control/servo/elevator-lagfilter-rad">
        whirl/control/servo/bandwidth-hz GT 0
      </test>
    </switch>

    <!-- the elevator's whirl command in deg, added in the aircraft's pitch channel
         (this system loads, and runs, before the aircraft's flight_control) -->
    <pure_gain name="whirl/control/elevator-cmd-deg">
      <input>whirl/control/servo/elevator-rad</input>
      <gain>57.29577951308232</gain>
    </pure_gain>

  </channel>

  <channel name="Roll">

    <!-- pilot: cmd-norm -1..1 times the maximum deflection, 20 deg -->
    <pure_gain name="fcs/aileron-cmd-pilot-rad">
      <input>fcs/aileron-cmd-norm</input>
      <gain>0.3490658503988659</gain>
    </pure_gain>

    <summer name="fcs/aileron-cmd-total-rad">
      <input>fcs/aileron-cmd-pilot-rad</input>
      <input>whirl/control/servo/aileron-rad</input>
    </summer>

    <!-- clip BEFORE the actuator: FGActuator rate-limits before it clips, so
         an unclipped command beyond the stop would wind the rate limiter up
         past the stop and delay the return. -->
    <pure_gain name="fcs/aileron-cmd-limited-rad">
      <input>fcs/aileron-cmd-total-rad</input>
      <gain>1.0</gain>
      <clipto>
        <min>-0.3490658503988659</min>
        <max>0.3490658503988659</max>
      </clipto>
    </pure_gain>

    <pure_gain name="whirl/control/rate-limit-rad_sec">
      <input>whirl/control/rate-limit-deg_s</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>

    <!-- servo: rate limit from whirl/control/rate-limit-deg_s (property,
         read every frame).  FGActuator applies no rate limit on its first
         frame and during trim (it jumps to the command). -->
    <actuator name="fcs/aileron-actuator">
      <input>fcs/aileron-cmd-limited-rad</input>
      <rate_limit>whirl/control/rate-limit-rad_sec</rate_limit>
      <clipto>
        <min>-0.3490658503988659</min>
        <max>0.3490658503988659</max>
      </clipto>
      <output>fcs/aileron-actuator-pos-rad</output>
    </actuator>

    <pure_gain name="whirl/control/aileron/backlash-half-rad">
      <input>whirl/control/aileron/backlash-deg</input>
      <gain>0.008726646259971648</gain>
    </pure_gain>

    <!-- backlash = hysteresis of full width backlash-deg (same law as
         FGActuator's hysteresis_width, but property-driven):
           pos = clamp(previous pos, act - w/2, act + w/2)
         It reads fcs/aileron-pos-rad before writing it (= last frame).
         With width 0 it is exactly pos = act. -->
    <fcs_function name="fcs/aileron-pos-rad">
      <function>
        <max>
          <min>
            <property>fcs/aileron-pos-rad</property>
            <sum>
              <property>fcs/aileron-actuator-pos-rad</property>
              <property>whirl/control/aileron/backlash-half-rad</property>
            </sum>
          </min>
          <difference>
            <property>fcs/aileron-actuator-pos-rad</property>
            <property>whirl/control/aileron/backlash-half-rad</property>
          </difference>
        </max>
      </function>
    </fcs_function>


    <!-- fcs/aileron-pos-* are ours (FGFCS has no centre aileron). -->
    <pure_gain name="fcs/aileron-pos-deg">
      <input>fcs/aileron-pos-rad</input>
      <gain>57.29577951308232</gain>
    </pure_gain>

    <pure_gain name="fcs/aileron-pos-norm">
      <input>fcs/aileron-pos-rad</input>
      <gain>2.864788975654116</gain>
    </pure_gain>

    <!-- c172x convention: left = +aileron, right = -aileron.  The -deg
         of each side follows its -rad (tied in FGFCS, see the rudder). -->
    <pure_gain name="fcs/left-aileron-pos-rad">
      <input>fcs/aileron-pos-rad</input>
      <gain>1.0</gain>
    </pure_gain>
    <pure_gain name="fcs/right-aileron-pos-rad">
      <input>-fcs/aileron-pos-rad</input>
      <gain>1.0</gain>
    </pure_gain>
    <pure_gain name="fcs/left-aileron-pos-norm">
      <input>fcs/aileron-pos-norm</input>
      <gain>1.0</gain>
    </pure_gain>
    <pure_gain name="fcs/right-aileron-pos-norm">
      <input>-fcs/aileron-pos-norm</input>
      <gain>1.0</gain>
    </pure_gain>

  </channel>

  <channel name="Yaw">

    <!-- pilot: cmd-norm -1..1 times the maximum deflection, 25 deg -->
    <pure_gain name="fcs/rudder-cmd-pilot-rad">
      <input>fcs/rudder-cmd-norm</input>
      <gain>0.4363323129985824</gain>
    </pure_gain>

    <summer name="fcs/rudder-cmd-total-rad">
      <input>fcs/rudder-cmd-pilot-rad</input>
      <input>whirl/control/servo/rudder-rad</input>
    </summer>

    <!-- clip BEFORE the actuator: FGActuator rate-limits before it clips, so
         an unclipped command beyond the stop would wind the rate limiter up
         past the stop and delay the return. -->
    <pure_gain name="fcs/rudder-cmd-limited-rad">
      <input>fcs/rudder-cmd-total-rad</input>
      <gain>1.0</gain>
      <clipto>
        <min>-0.4363323129985824</min>
        <max>0.4363323129985824</max>
      </clipto>
    </pure_gain>

    <!-- servo: rate limit from whirl/control/rate-limit-deg_s (property,
         read every frame).  FGActuator applies no rate limit on its first
         frame and during trim (it jumps to the command). -->
    <actuator name="fcs/rudder-actuator">
      <input>fcs/rudder-cmd-limited-rad</input>
      <rate_limit>whirl/control/rate-limit-rad_sec</rate_limit>
      <clipto>
        <min>-0.4363323129985824</min>
        <max>0.4363323129985824</max>
      </clipto>
      <output>fcs/rudder-actuator-pos-rad</output>
    </actuator>

    <pure_gain name="whirl/control/rudder/backlash-half-rad">
      <input>whirl/control/rudder/backlash-deg</input>
      <gain>0.008726646259971648</gain>
    </pure_gain>

    <!-- backlash = hysteresis of full width backlash-deg (same law as
         FGActuator's hysteresis_width, but property-driven):
           pos = clamp(previous pos, act - w/2, act + w/2)
         It reads fcs/rudder-pos-rad before writing it (= last frame).
         With width 0 it is exactly pos = act. -->
    <fcs_function name="fcs/rudder-pos-rad">
      <function>
        <max>
          <min>
            <property>fcs/rudder-pos-rad</property>
            <sum>
              <property>fcs/rudder-actuator-pos-rad</property>
              <property>whirl/control/rudder/backlash-half-rad</property>
            </sum>
          </min>
          <difference>
            <property>fcs/rudder-actuator-pos-rad</property>
            <property>whirl/control/rudder/backlash-half-rad</property>
          </difference>
        </max>
      </function>
    </fcs_function>


    <!-- JSBSIM QUIRK: fcs/rudder-pos-rad, -deg, -norm (and left/right-
         aileron-pos-*) are tied by FGFCS to ONE stored value per unit:
         writing -rad also sets -deg (= rad*180/pi), but writing -deg would
         overwrite -rad with deg*pi/180 (round-off).  So -deg is NOT written
         here; it follows -rad.  -norm is not updated by FGFCS from -rad, so
         it is written below. -->

    <pure_gain name="fcs/rudder-pos-norm">
      <input>fcs/rudder-pos-rad</input>
      <gain>2.291831180523293</gain>
    </pure_gain>

  </channel>

</system>
