<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-25" time="12:00:00">
  <Units>
    <Imperial linearUnit="USSurveyFoot" areaUnit="squareMeter" volumeUnit="cubicMeter" angularUnit="decimal degrees"/>
  </Units>
  <Surfaces>
    <Surface name="Subgrade">
      <Definition surfType="TIN">
        <Pnts>
          <P id="1">6561.666666667 3280.833333333 328.083333333</P>
          <P id="2">6594.475000000 3280.833333333 328.083333333</P>
          <P id="3">6561.666666667 3307.080000000 325.458666667</P>
          <P id="4">6594.475000000 3307.080000000 325.458666667</P>
          <P id="5">6561.666666667 3310.360833333 322.177833333</P>
          <P id="6">6594.475000000 3310.360833333 322.177833333</P>
          <P id="7">6561.666666667 3346.450000000 322.177833333</P>
          <P id="8">6594.475000000 3346.450000000 322.177833333</P>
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
