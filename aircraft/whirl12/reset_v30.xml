<?xml version="1.0"?>
<!-- whirl12: level flight at 30 m/s true airspeed, 300 m (984.25 ft) altitude, wings level,
     standard atmosphere (sea-level density differs from 1.225 by 3 % at 300 m).
     Engines running; trim after loading sets alpha, throttle and elevator. -->
<initialize name="reset_v30">
  <fileheader>
    <author> pyjsb_whirl developers </author>
    <license licenseName="MIT" licenseURL="https://opensource.org/licenses/MIT"/>
    <filecreationdate> 2026-12-14 </filecreationdate>
    <version> 1.0 </version>
    <description>
      whirl12 initial condition: level flight at 30 m/s true airspeed, 300 m,
      wings level, standard atmosphere, engines running; the trim event of
      the script that loads it sets alpha, throttle and elevator.
    </description>
  </fileheader>
  <ubody unit="FT/SEC"> 98.4252 </ubody>
  <vbody unit="FT/SEC"> 0.0 </vbody>
  <wbody unit="FT/SEC"> 0.0 </wbody>
  <latitude unit="DEG"> 0.0 </latitude>
  <longitude unit="DEG"> 0.0 </longitude>
  <phi unit="DEG"> 0.0 </phi>
  <theta unit="DEG"> 0.0 </theta>
  <psi unit="DEG"> 0.0 </psi>
  <altitude unit="FT"> 984.252 </altitude>
  <running> -1 </running>
</initialize>
