<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-25" time="12:00:00">
  <Units>
    <Imperial linearUnit="foot" areaUnit="squareMeter" volumeUnit="cubicMeter" angularUnit="decimal degrees"/>
  </Units>
  <Surfaces>
    <Surface name="Subgrade">
      <Definition surfType="TIN">
        <Pnts>
          <P id="1">6561.679790026 3280.839895013 328.083989501</P>
          <P id="2">6594.488188976 3280.839895013 328.083989501</P>
          <P id="3">6561.679790026 3307.086614173 325.459317585</P>
          <P id="4">6594.488188976 3307.086614173 325.459317585</P>
          <P id="5">6561.679790026 3310.367454068 322.178477690</P>
          <P id="6">6594.488188976 3310.367454068 322.178477690</P>
          <P id="7">6561.679790026 3346.456692913 322.178477690</P>
          <P id="8">6594.488188976 3346.456692913 322.178477690</P>
        </Pnts>
        <Faces>
          <F>1 3 4</F>
          <F>1 4 2</F>
          <F>3 5 6</F>
          <F>3 6 4</F>
          <F>5 7 8</F>
          <F>5 8 6</F>
        </Faces>
      </Definition>
    </Surface>
  </Surfaces>
</LandXML>
