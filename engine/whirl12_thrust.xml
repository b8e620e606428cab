<?xml version="1.0"?>
<!--
  whirl12 prop-rotor thrust: JSBSim direct thruster (thrust = engine output,
  along the thruster x axis = body x).  Rotor speed is constant by
  construction (Omega = 840 rad/s, Table 1), as in the paper; the rotor
  gyroscopic and aerodynamic whirl loads are applied from Python through
  external_reactions (see aircraft/whirl12/NOTES.md).
-->
<direct name="whirl12_thrust">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      whirl12 prop-rotor thrust: a direct thruster (thrust = engine output along
      body x). The rotor's whirl loads come from pyjsb_whirl through
      external_reactions.
    </description>
  </fileheader>
</direct>
