<?xml version="1.0"?>
<output name="whirl12.csv" type="CSV" rate="200">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      whirl12 flight log for the stock jsbsim command: the step, the airframe
      state, the whirl properties, the controller's commands and the surfaces.
      An output directive, not a script: it is kept in data_output/, where
      JSBSim keeps its own; give it to the jsbsim command.
    </description>
    <note>
      jsbsim --root=. --script=scripts/whirl12_v50.xml --simulation-rate=400
             --logdirectivefile=data_output/whirl12_output.xml --outputpath="$PWD"
      writes whirl12.csv to the current folder (without --outputpath, to the root).

      --simulation-rate=400 is needed: the jsbsim command of the jsbsim wheel
      (1.3.3) hands JSBSim its own step, 1/120 s unless this option sets
      another, whenever it loads a script, and that step overrides the
      script's run dt="0.0025". 400 Hz is the coupled rate, the one
      pyjsb-whirl runs the scripts at; simulation/dt is logged so that the
      log shows the step the run used.

      rate="200" logs every second step at 400 Hz and every step at 120 Hz:
      JSBSim logs every int(0.5 + 1/(dt rate)) steps, so a rate above 240 Hz
      would log nothing at all at 120 Hz.

      The whirl properties are those pyjsb-whirl writes each step: nacelle
      angles (rad) and rates (rad/s). Stock JSBSim has no whirl dynamics, so
      they stay 0 there. systems/whirl-suppression.xml declares the rates,
      each script the angles.
    </note>
  </fileheader>
  <property> simulation/dt </property>
  <property> velocities/vtrue-fps </property>
  <property> aero/alpha-rad </property>
  <property> aero/beta-rad </property>
  <property> velocities/p-rad_sec </property>
  <property> velocities/q-rad_sec </property>
  <property> velocities/r-rad_sec </property>
  <property> whirl/left/theta-rad </property>
  <property> whirl/left/psi-rad </property>
  <property> whirl/left/theta-dot-rad_sec </property>
  <property> whirl/left/psi-dot-rad_sec </property>
  <property> whirl/right/theta-rad </property>
  <property> whirl/right/psi-rad </property>
  <property> whirl/right/theta-dot-rad_sec </property>
  <property> whirl/right/psi-dot-rad_sec </property>
  <property> whirl/control/aileron-cmd-rad </property>
  <property> whirl/control/rudder-cmd-rad </property>
  <property> fcs/elevator-pos-rad </property>
  <property> fcs/aileron-pos-rad </property>
  <property> fcs/rudder-pos-rad </property>
</output>
