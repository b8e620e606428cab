<?xml version="1.0"?>
<?xml-stylesheet type="text/xsl" href="http://jsbsim.sourceforge.net/JSBSim.xsl"?>
<fdm_config name="whirl12" version="2.0" release="ALPHA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author> pyjsb_whirl project </author>
    <filecreationdate> 2024-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      12 kg twin prop-rotor model aircraft for whirl-flutter studies
      (paper "Active whirl flutter suppression using control surfaces",
      Table 1).  Conventional layout: straight wing, fuselage, aft tail,
      one tractor prop-rotor nacelle on each wing, 0.36 m outboard and
      0.19 m ahead of the CG.  Rigid airframe; the nacelle pitch/yaw
      (Reed) dynamics are added from Python through external_reactions.
    </description>
    <note>
      Structural frame: inches, x aft from the nose tip, y right, z up.
      Derivatives are Aerosonde-class small-UAV values (Beard and McLain,
      "Small Unmanned Aircraft", Princeton 2012, App. E) re-estimated for
      this wing (S = 0.9516 m^2, b = 2.208 m, AR = 5.12) with DATCOM /
      Roskam handbook formulas; each coefficient names its source.
      See aircraft/whirl12/NOTES.md.
    </note>
    <reference refID="BM2012" author="R.W. Beard, T.W. McLain"
               title="Small Unmanned Aircraft: Theory and Practice, App. E (Aerosonde)" date="2012"/>
    <reference refID="DATCOM" author="USAF" title="USAF Stability and Control DATCOM" date="1978"/>
    <reference refID="Roskam" author="J. Roskam"
               title="Airplane Flight Dynamics and Automatic Flight Controls, Part I; Airplane Design Part V/VI" date="1979-1985"/>
  </fileheader>

  <metrics>
    <!-- Table 1: b = 2.208 m, MAC = 0.431 m; S = b * MAC (rectangular-equivalent wing). -->
    <wingarea unit="M2"> 0.951648 </wingarea>
    <wingspan unit="M"> 2.208 </wingspan>
    <chord unit="M"> 0.431 </chord>
    <!-- Horizontal tail: volume ratio V_H = 0.50 with l_t = 1.00 m (DATCOM-style sizing),
         S_ht = V_H * S * c / l_t.  Vertical tail: V_V = 0.05, S_vt = V_V * S * b / l_v. -->
    <htailarea unit="M2"> 0.2051 </htailarea>
    <htailarm unit="M"> 1.00 </htailarm>
    <vtailarea unit="M2"> 0.1051 </vtailarea>
    <vtailarm unit="M"> 1.00 </vtailarm>
    <!-- The aerodynamic coefficients below are written about the CG (Table 1:
         1.06 m aft of the nose tip), so AERORP = CG.  Static margin is
         -Cmalpha/CLalpha. -->
    <location name="AERORP" unit="IN">
      <x> 41.7323 </x>
      <y> 0.0 </y>
      <z> 0.0 </z>
    </location>
    <location name="EYEPOINT" unit="IN">
      <x> 20.0 </x>
      <y> 0.0 </y>
      <z> 3.0 </z>
    </location>
    <location name="VRP" unit="IN">
      <x> 41.7323 </x>
      <y> 0.0 </y>
      <z> 0.0 </z>
    </location>
  </metrics>

  <mass_balance>
    <!-- Airframe without the two nacelle point masses.
         Target totals (kg m^2, about the CG, incl. nacelles):
           Ixx = 0.4261  Aerosonde 0.8244 (BM2012) * (12/13.5) * (2.208/2.8956)^2
           Iyy = 1.6896  Aerosonde 1.135 * (12/13.5) * (L/1.7 m)^2, L = 2.2 m fuselage
           Izz = 1.8993  (Izz/(Ixx+Iyy))_Aerosonde * (Ixx + Iyy)
           Ixz = 0.1056  Aerosonde 0.1204 * (12/13.5) * (b L)/(2.8956 * 1.7)
         Empty values = totals - nacelle parallel-axis terms - empty-CG offset term
         (see NOTES.md).  ixz, checked numerically in JSBSim 1.3.3 (tests/test_airframe.py): the XML
         value IS the inertia-tensor element J13 used in I*omega_dot = M (body
         axes x fwd, z down), i.e. -integral(x z dm); inertia/ixz-slugs_ft2 reads
         the same value.  Aerosonde-like nose-down principal axis:
         integral(x z dm) = +0.1056 kg m^2 (BM2012 Jxz > 0)  ->  ixz = -0.10561. -->
    <ixx unit="KG*M2"> 0.30946 </ixx>
    <iyy unit="KG*M2"> 1.65450 </iyy>
    <izz unit="KG*M2"> 1.74757 </izz>
    <ixz unit="KG*M2"> -0.10561 </ixz>
    <!-- 12 kg total (Table 1) minus 2 x 0.45 kg nacelles. -->
    <emptywt unit="KG"> 11.1 </emptywt>
    <!-- Empty CG placed so that the total CG is at 1.06 m (41.7323 in) aft of the nose:
         x_e = (12*41.7323 - 0.9*34.2520)/11.1 -->
    <location name="CG" unit="IN">
      <x> 42.3388 </x>
      <y> 0.0 </y>
      <z> 0.0 </z>
    </location>
    <!-- Nacelle (motor + rotor + mount) point masses, m_p = 0.45 kg each (a ~100 mm
         outrunner 0.30 kg, 16 in prop and hub 0.05 kg, mount and cowl 0.10 kg).
         Table 1: engine at [0.19, +-0.36, 0] m from the CG, i.e. 0.19 m forward:
         x = (1.06 - 0.19)/0.0254 = 34.2520 in, y = +-0.36/0.0254 = +-14.1732 in. -->
    <pointmass name="nacelle-left">
      <weight unit="KG"> 0.45 </weight>
      <location unit="IN">
        <x> 34.2520 </x>
        <y> -14.1732 </y>
        <z> 0.0 </z>
      </location>
    </pointmass>
    <pointmass name="nacelle-right">
      <weight unit="KG"> 0.45 </weight>
      <location unit="IN">
        <x> 34.2520 </x>
        <y> 14.1732 </y>
        <z> 0.0 </z>
      </location>
    </pointmass>
  </mass_balance>

  <ground_reactions>
    <!-- Minimal tricycle gear of BOGEY contacts so that JSBSim has a ground model;
         the project only flies in air.  Springs: 26.5 lbf weight, ~1 in static
         deflection shared by three legs. -->
    <contact type="BOGEY" name="NOSE">
      <location unit="IN">
        <x> 8.0 </x>
        <y> 0.0 </y>
        <z> -10.0 </z>
      </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.05 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 150.0 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC"> 15.0 </damping_coeff>
      <max_steer unit="DEG"> 20.0 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="IN">
        <x> 45.0 </x>
        <y> -12.0 </y>
        <z> -10.0 </z>
      </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.05 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 150.0 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC"> 15.0 </damping_coeff>
      <max_steer unit="DEG"> 0.0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="IN">
        <x> 45.0 </x>
        <y> 12.0 </y>
        <z> -10.0 </z>
      </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.05 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 150.0 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC"> 15.0 </damping_coeff>
      <max_steer unit="DEG"> 0.0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="STRUCTURE" name="TAIL">
      <location unit="IN">
        <x> 86.0 </x>
        <y> 0.0 </y>
        <z> -2.0 </z>
      </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="LBS/FT"> 300.0 </spring_coeff>
      <damping_coeff unit="LBS/FT/SEC"> 30.0 </damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <!-- Engine 0 = left, engine 1 = right, at the nacelle positions, thrust along
         body x.  Constant-speed prop-rotors (Omega = 840 rad/s, Table 1) are
         represented by their thrust only (electric "engine" + direct thruster:
         thrust = 60 N * fcs/throttle-pos-norm[i]); no RPM state, no torque
         reaction (paper eq 20: M_x = 0), no JSBSim gyroscopic term.  Why: see
         NOTES.md (FGPropeller with the Table 1 rotor inertia cannot be trimmed
         by JSBSim 1.3.3). -->
    <engine file="whirl12_motor">
      <!-- engine 0: left nacelle hub axis, thrust T0 along body x -->
      <thruster file="whirl12_thrust">
        <location unit="IN">
          <x> 34.2520 </x>
          <y> -14.1732 </y>
          <z> 0.0 </z>
        </location>
        <orient unit="DEG">
          <roll> 0.0 </roll>
          <pitch> 0.0 </pitch>
          <yaw> 0.0 </yaw>
        </orient>
      </thruster>
    </engine>
    <engine file="whirl12_motor">
      <!-- engine 1: right nacelle hub axis, thrust T0 along body x -->
      <thruster file="whirl12_thrust">
        <location unit="IN">
          <x> 34.2520 </x>
          <y> 14.1732 </y>
          <z> 0.0 </z>
        </location>
        <orient unit="DEG">
          <roll> 0.0 </roll>
          <pitch> 0.0 </pitch>
          <yaw> 0.0 </yaw>
        </orient>
      </thruster>
    </engine>
  </propulsion>

  <external_reactions>
    <!-- Hub forces and pivot moments of the two flexibly mounted nacelles (Reed model,
         paper eqs 19-24), written by pyjsb_whirl before every fdm.run().
         Forces:  external_reactions/hub-left/magnitude  [lbf], direction .../x .../y .../z
                  (BODY frame, NOT normalized when written at run time).
         Moments: external_reactions/pivot-left/magnitude-lbsft [lbf*ft],
                  direction .../l .../m .../n (BODY frame).
         JSBSim adds r x F of the hub forces about the CG itself. -->
    <force name="hub-left" frame="BODY">
      <location unit="IN">
        <x> 34.2520 </x>
        <y> -14.1732 </y>
        <z> 0.0 </z>
      </location>
      <direction>
        <x> 1.0 </x>
        <y> 0.0 </y>
        <z> 0.0 </z>
      </direction>
    </force>
    <force name="hub-right" frame="BODY">
      <location unit="IN">
        <x> 34.2520 </x>
        <y> 14.1732 </y>
        <z> 0.0 </z>
      </location>
      <direction>
        <x> 1.0 </x>
        <y> 0.0 </y>
        <z> 0.0 </z>
      </direction>
    </force>
    <moment name="pivot-left" frame="BODY">
      <direction>
        <x> 0.0 </x>
        <y> 1.0 </y>
        <z> 0.0 </z>
      </direction>
    </moment>
    <moment name="pivot-right" frame="BODY">
      <direction>
        <x> 0.0 </x>
        <y> 1.0 </y>
        <z> 0.0 </z>
      </direction>
    </moment>
  </external_reactions>

  <flight_control name="whirl12 FCS">
    <!-- Elevator channel only; aileron and rudder channels are in
         systems/whirl-suppression.xml (included below).
         Sign (JSBSim c172x convention): positive fcs/elevator-pos-rad = trailing
         edge down = nose-down pitching moment.  The JSBSim trim routine drives
         fcs/pitch-trim-cmd-norm, so it is summed with fcs/elevator-cmd-norm.
         Throttle: JSBSim copies fcs/throttle-cmd-norm[i] to fcs/throttle-pos-norm[i]. -->
    <!-- Elevator doublet input in degrees, written by scripts (added to the command). -->
    <property value="0.0"> fcs/elevator-doublet-deg </property>
    <channel name="Pitch">
      <summer name="fcs/pitch-trim-sum">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
        <clipto>
          <min> -1.0 </min>
          <max> 1.0 </max>
        </clipto>
      </summer>
      <pure_gain name="fcs/elevator-cmd-pilot-deg">
        <description> +-1 stick = +-20 deg elevator (contract maximum). </description>
        <input> fcs/pitch-trim-sum </input>
        <gain> 20.0 </gain>
      </pure_gain>
      <summer name="fcs/elevator-cmd-deg">
        <description> Pilot/trim command plus the script-driven doublet plus the whirl
          suppression's elevator command (deg; systems/whirl-suppression.xml, exactly 0
          unless its per-side structure uses the elevator, so the pilot/trim path is
          unchanged bit for bit: x + 0.0 = x). The system is loaded, and runs, before
          this flight_control, so its command is the current frame's. </description>
        <input> fcs/elevator-cmd-pilot-deg </input>
        <input> fcs/elevator-doublet-deg </input>
        <input> whirl/control/elevator-cmd-deg </input>
      </summer>
      <pure_gain name="fcs/elevator-cmd-rad">
        <input> fcs/elevator-cmd-deg </input>
        <gain> 0.0174532925 </gain>
      </pure_gain>
      <actuator name="fcs/elevator-actuator">
        <description> Servo: 460 deg/s = 8.0285 rad/s rate limit, +-20 deg travel. </description>
        <input> fcs/elevator-cmd-rad </input>
        <rate_limit> 8.0285 </rate_limit>
        <clipto>
          <min> -0.34906585 </min>
          <max> 0.34906585 </max>
        </clipto>
        <output> fcs/elevator-pos-rad </output>
      </actuator>
      <pure_gain name="fcs/elevator-pos-deg">
        <input> fcs/elevator-pos-rad </input>
        <gain> 57.2957795 </gain>
      </pure_gain>
    </channel>
  </flight_control>

  <!-- Aileron and rudder: pilot + whirl-suppression PID -> actuators ->
       fcs/aileron-pos-rad (+ = left TE down / right TE up, roll right, c172x convention),
       fcs/left-aileron-pos-rad, fcs/right-aileron-pos-rad,
       fcs/rudder-pos-rad (+ = TE left, nose-left yawing moment). -->
  <system file="whirl-suppression"/>

  <aerodynamics>

    <!-- Total lift coefficient, used by the lift axis and by the induced drag. -->
    <function name="aero/function/CL-total">
      <description> Total lift coefficient (nondimensional) </description>
      <sum>
        <!-- CL0 = 0.10: wing incidence/camber chosen so the 30..80 m/s trim CL
             (0.22..0.03) is flown near zero alpha. Design choice. -->
        <value> 0.10 </value>
        <!-- CLalpha = 4.4 /rad: DATCOM/Helmbold wing slope for AR 5.12
             (2 pi A/(2 + sqrt(4 + A^2/0.95^2)) = 4.15) + tail contribution 0.25. -->
        <product>
          <value> 4.4 </value>
          <property> aero/alpha-rad </property>
        </product>
        <!-- CLq = 4.0: 2 eta a_t V_H (DATCOM tail estimate, a_t = 4.0, V_H = 0.5). -->
        <product>
          <value> 4.0 </value>
          <property> aero/ci2vel </property>
          <property> velocities/q-aero-rad_sec </property>
        </product>
        <!-- CLalphadot = 1.3: 2 eta a_t V_H d(eps)/d(alpha), d(eps)/d(alpha) = 0.35 (DATCOM). -->
        <product>
          <value> 1.3 </value>
          <property> aero/ci2vel </property>
          <property> aero/alphadot-rad_sec </property>
        </product>
        <!-- CLde = 0.31 /rad: tau a_t eta S_t/S = 0.45*3.5*0.9*0.216; BM2012 magnitude 0.36. -->
        <product>
          <value> 0.31 </value>
          <property> fcs/elevator-pos-rad </property>
        </product>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/Lift">
        <description> Lift = qbar S CL-total </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/function/CL-total </property>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/Drag_basic">
        <description> Zero-lift drag, CD0 = 0.025 (Raymer-style component build-up:
          wing 0.010, fuselage+tail 0.010, nacelles/gear/misc 0.005, on S = 0.95 m^2;
          BM2012 Aerosonde CD0 0.03 on S = 0.55 m^2). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <value> 0.025 </value>
        </product>
      </function>
      <function name="aero/force/Drag_induced">
        <description> Induced drag k CL^2, k = 1/(pi e AR) = 1/(pi 0.8 5.12) = 0.0777 </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/function/CL-total </property>
          <property> aero/function/CL-total </property>
          <value> 0.0777 </value>
        </product>
      </function>
      <function name="aero/force/Drag_beta">
        <description> Drag due to sideslip, CD_beta2 = 0.15 /rad^2 (Roskam Part VI style estimate). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property>
          <property> aero/beta-rad </property>
          <value> 0.15 </value>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/Side_beta">
        <description> Side force due to sideslip, CYbeta = -0.45 /rad
          (fin a_v S_v/S = 3.0*0.110 = 0.33 plus fuselage 0.12; BM2012 -0.98 on S = 0.55 m^2). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property>
          <value> -0.45 </value>
        </product>
      </function>
      <function name="aero/force/Side_roll_rate">
        <description> Side force due to roll rate, CYp = -0.03 (fin above the CG, DATCOM 7.4.2). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/bi2vel </property>
          <property> velocities/p-aero-rad_sec </property>
          <value> -0.03 </value>
        </product>
      </function>
      <function name="aero/force/Side_yaw_rate">
        <description> Side force due to yaw rate, CYr = 0.25 (2 a_v (S_v/S)(l_v/b), DATCOM 7.4.2). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/bi2vel </property>
          <property> velocities/r-aero-rad_sec </property>
          <value> 0.25 </value>
        </product>
      </function>
      <function name="aero/force/Side_rudder">
        <description> Side force due to rudder, CYdr = 0.15 /rad (tau a_v S_v/S = 0.45*3.0*0.110;
          positive rudder = TE left gives force to the right; BM2012 magnitude 0.17). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> 0.15 </value>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/moment/Roll_beta">
        <description> Roll moment due to sideslip (dihedral effect), Clbeta = -0.08 /rad
          (about 3 deg effective dihedral, DATCOM 5.1.2; BM2012 -0.12). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> -0.08 </value>
        </product>
      </function>
      <function name="aero/moment/Roll_damp">
        <description> Roll damping, Clp = -0.45 (strip theory -CLalpha_w (1+3 lambda)/(12 (1+lambda)),
          AR 5.12, lambda 0.7; BM2012 -0.26 for AR 15). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/p-aero-rad_sec </property>
          <value> -0.45 </value>
        </product>
      </function>
      <function name="aero/moment/Roll_yaw">
        <description> Roll moment due to yaw rate, Clr = 0.06 (CL/4 at cruise CL 0.12 plus fin 0.03,
          Roskam Part VI; BM2012 0.14). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/r-aero-rad_sec </property>
          <value> 0.06 </value>
        </product>
      </function>
      <function name="aero/moment/Roll_aileron">
        <description> Roll moment due to aileron, Clda = 0.20 /rad (strip theory, outer 35 % span
          ailerons, tau = 0.45; c172x uses 0.23).  Positive fcs/aileron-pos-rad = left TE down /
          right TE up gives a positive (right-wing-down) rolling moment. </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-pos-rad </property>
          <value> 0.20 </value>
        </product>
      </function>
      <function name="aero/moment/Roll_rudder">
        <description> Roll moment due to rudder, Cldr = 0.012 /rad (CYdr * z_v/b, fin centre
          0.18 m above the CG). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> 0.012 </value>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/Pitch_basic">
        <description> Pitch moment at zero alpha about the CG, Cm0 = 0.005 (design choice:
          near-zero trim elevator at CL = CL0). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <value> 0.005 </value>
        </product>
      </function>
      <function name="aero/moment/Pitch_alpha">
        <description> Pitch moment due to alpha, Cmalpha = -0.53 /rad = -CLalpha * 0.12
          (static margin 12 % MAC). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/alpha-rad </property>
          <value> -0.53 </value>
        </product>
      </function>
      <function name="aero/moment/Pitch_damp">
        <description> Pitch damping, Cmq = -7.0 (-2 eta a_t V_H l_t/c = -2*0.9*3.5*0.5*2.3 = -7.2,
          DATCOM 7.1.1; BM2012 -3.6 for its shorter chord ratio). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/ci2vel </property>
          <property> velocities/q-aero-rad_sec </property>
          <value> -7.0 </value>
        </product>
      </function>
      <function name="aero/moment/Pitch_alphadot">
        <description> Pitch moment due to alpha rate, Cmalphadot = -2.5 (Cmq-tail * d(eps)/d(alpha),
          d(eps)/d(alpha) = 0.35, DATCOM 7.1.1). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/ci2vel </property>
          <property> aero/alphadot-rad_sec </property>
          <value> -2.5 </value>
        </product>
      </function>
      <function name="aero/moment/Pitch_elevator">
        <description> Pitch moment due to elevator, Cmde = -0.71 /rad (-CLde l_t/c = -0.31*2.3;
          BM2012 -0.5). Positive elevator (TE down) pitches nose down. </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> fcs/elevator-pos-rad </property>
          <value> -0.71 </value>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/moment/Yaw_beta">
        <description> Yaw moment due to sideslip (weathercock), Cnbeta = 0.08 /rad
          (fin a_v V_V = 3.0*0.05*1.25 sidewash factor = 0.19... less fuselage -0.11,
          DATCOM 5.2.3 / Roskam Part VI; BM2012 0.25). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> 0.08 </value>
        </product>
      </function>
      <function name="aero/moment/Yaw_roll_rate">
        <description> Adverse yaw due to roll rate, Cnp = -0.02 (-CL/8 wing term at cruise CL,
          Etkin/Roskam). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/p-aero-rad_sec </property>
          <value> -0.02 </value>
        </product>
      </function>
      <function name="aero/moment/Yaw_damp">
        <description> Yaw damping, Cnr = -0.14 (fin -2 a_v V_V l_v/b = -0.136 plus wing
          -CD0/4, DATCOM 7.4.2; BM2012 -0.35). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/r-aero-rad_sec </property>
          <value> -0.14 </value>
        </product>
      </function>
      <function name="aero/moment/Yaw_aileron">
        <description> Adverse yaw due to aileron, Cnda = -0.01 /rad (about -0.4 CL Clda at
          cruise, Roskam Part VI). </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-pos-rad </property>
          <value> -0.01 </value>
        </product>
      </function>
      <function name="aero/moment/Yaw_rudder">
        <description> Yaw moment due to rudder, Cndr = -0.07 /rad (-tau a_v V_V = -0.45*3.0*0.05;
          c172x -0.0645).  Positive rudder (TE left) yaws nose left. </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> -0.07 </value>
        </product>
      </function>
    </axis>

  </aerodynamics>

</fdm_config>
