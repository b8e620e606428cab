<?xml version="1.0"?>
<!--
  whirl12 prop-rotor thrust: JSBSim direct thruster (thrust = engine output,
  along the thruster x axis = body x).  Rotor speed is constant by
  construction (Omega = 840 rad/s, Table 1), as in the paper; the rotor
  gyroscopic and aerodynamic whirl loads are applied from Python through
  external_reactions (see aircraft/whirl12/NOTES.md).
-->
<direct name="whirl12_thrust">
</direct>
