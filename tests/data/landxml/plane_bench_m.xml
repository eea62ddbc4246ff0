<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-25" time="12:00:00">
  <Units>
    <Metric linearUnit="meter" areaUnit="squareMeter" volumeUnit="cubicMeter" angularUnit="decimal degrees"/>
  </Units>
  <Surfaces>
    <Surface name="Subgrade">
      <Definition surfType="TIN">
        <Pnts>
          <P id="1">2000.000 1000.000 100.000</P>
          <P id="2">2010.000 1000.000 100.000</P>
          <P id="3">2000.000 1008.000 99.200</P>
          <P id="4">2010.000 1008.000 99.200</P>
          <P id="5">2000.000 1009.000 98.200</P>
          <P id="6">2010.000 1009.000 98.200</P>
          <P id="7">2000.000 1020.000 98.200</P>
          <P id="8">2010.000 1020.000 98.200</P>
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
