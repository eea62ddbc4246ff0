<?xml version="1.0" encoding="UTF-8"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2" date="2026-12-25" time="12:00:00">
  <Surfaces>
    <Surface name="Subgrade">
      <Definition surfType="TIN">
        <Pnts>
          <P id="1">2000.000 1000.000 100.000</P>
          <P id="2">2000.000 1010.000 100.000</P>
          <P id="3">2010.000 1000.000 100.000</P>
          <P id="4">2010.000 1010.000 100.000</P>
        </Pnts>
        <Faces>
          <F>1 2 4</F>
          <F>1 4 3</F>
        </Faces>
      </Definition>
    </Surface>
  </Surfaces>
</LandXML>
