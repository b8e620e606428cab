<?xml version="1.0"?>
<!--
  whirl12 prop-rotor drive, one per nacelle, used with the direct thruster
  engine/whirl12_thrust.xml.

  The paper (Table 1, eqs 19-20) models each prop-rotor as turning at a
  constant Omega = 840 rad/s (8021.4 RPM) and delivering the trim thrust T0
  along the nacelle axis.  It is modelled the same way here: JSBSim's
  FGElectric output, passed to a direct thruster, IS the thrust:
      thrust [lbf] = (power [W] / 745.7) * 550 * fcs/throttle-pos-norm[i]
  so <power> below is not a shaft power but sets the maximum thrust:
      T_max = 60 N = 13.4885 lbf  ->  power = 13.4885 * 745.7 / 550 = 18.288 W.
  T0 = 60 N * throttle; JSBSim trim (tThrottle) finds it.  Level flight
  needs 7.8 N (30 m/s) .. 46 N (80 m/s) per engine, throttle 0.13 .. 0.77.
  A 16 in prop at 8021 RPM can give this (blade-element estimate for the
  Table 1 blade: CT ~ 0.08 at J = 1.47 -> 47 N at 80 m/s).
-->
<electric_engine name="whirl12_motor">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      whirl12 prop-rotor drive, one per nacelle: an electric engine whose output,
      passed to the direct thruster engine/whirl12_thrust.xml, is the thrust;
      power sets the maximum thrust, 60 N (constant rotor speed, Table 1).
    </description>
  </fileheader>
  <power unit="WATTS"> 18.288 </power>
</electric_engine>
