<?xml version="1.0" encoding="utf-8"?>
<runscript xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSimScript.xsd"
    name="whirl12: trimmed level flight at 35 m/s, 0.25 deg elevator doublet">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      The paper's experiment at 35 m/s: level-flight trim, then a 0.25 deg
      elevator doublet. pyjsb-whirl run adds the whirl dynamics; the stock
      jsbsim command runs the airframe and the FCS alone.
    </description>
    <note>
      dt = 0.0025 s is the coupled rate (400 Hz). The jsbsim command of the
      jsbsim wheel (1.3.3) overrides it with its own step, 1/120 s, unless
      given --simulation-rate=400; data_output/whirl12_output.xml logs a run:
      jsbsim --root=. --script=scripts/whirl12_v35.xml --simulation-rate=400
             --logdirectivefile=data_output/whirl12_output.xml --outputpath="$PWD"
    </note>
  </fileheader>
  <description>
    Paper experiment at 35 m/s true airspeed, 300 m: trim in level flight, then a
    0.25 deg elevator doublet, 0.1 s up and 0.1 s down, from t = 1.0 s; 6 s in all.
    With the stock jsbsim command the whirl dynamics are absent (the nacelle
    properties stay 0); "pyjsb-whirl run" adds them.
  </description>
  <use aircraft="whirl12" initialize="reset_v35"/>
  <run start="0.0" end="6.0" dt="0.0025">
    <!-- The nacelle angles pyjsb-whirl writes each step, declared here so that
         stock JSBSim can log them (data_output/whirl12_output.xml); the rates are
         declared by systems/whirl-suppression.xml. -->
    <property value="0"> whirl/left/theta-rad </property>
    <property value="0"> whirl/left/psi-rad </property>
    <property value="0"> whirl/right/theta-rad </property>
    <property value="0"> whirl/right/psi-rad </property>
    <event name="trim">
      <description>Level-flight trim at the initial speed.</description>
      <condition>simulation/sim-time-sec ge 0.0</condition>
      <set name="simulation/do_simple_trim" value="1"/>
    </event>
    <event name="doublet up">
      <condition>simulation/sim-time-sec ge 1.0</condition>
      <set name="fcs/elevator-doublet-deg" value="0.25"/>
    </event>
    <event name="doublet down">
      <condition>simulation/sim-time-sec ge 1.1</condition>
      <set name="fcs/elevator-doublet-deg" value="-0.25"/>
    </event>
    <event name="doublet end">
      <condition>simulation/sim-time-sec ge 1.2</condition>
      <set name="fcs/elevator-doublet-deg" value="0.0"/>
    </event>
  </run>
</runscript>
