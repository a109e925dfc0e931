<PlusConfiguration version="2.1">
  <CoordinateDefinitions>
    <Transform From="Phantom" To="Reference"
      Matrix="
        -0.00479115	0.00329566	-0.999983	22.7064
        -0.0127965	0.999912	0.00335674	-39.7536
        0.999907	0.0128124	-0.00474856	25.6504
        0	0	0	1"
      Error="0.198046" Date="100814_153927" />
    <Transform From="Reference" To="Tracker"
      Matrix="
        2.22045e-016	-1	0	300
        1	2.22045e-016	0	400
        0	0	1	700
        0	0	0	1"
       Date="2011.12.01 11:57:00"/>
    <Transform From="StylusTip" To="Stylus"
      Matrix="
        0.995286	-0.0191825	-0.0950705	100.208
        0.0192698	0.999814	0	1.94012
        0.0950529	-0.00183199	0.995471	9.57013
        0	0	0	1"
       Error="0.579798" Date="081214_190248" />
  </CoordinateDefinitions>


  <PhantomDefinition>
    <Description Name="fCAL" Type="Multi-N" Version="2.0" WiringVersion="2.0" Institution="Queen&apos;s University PerkLab"/>
    <Geometry>
      <Pattern Type="NWire">
        <Wire Name="7:G1_g1" EndPointFront="30.0 0.0 20.0" EndPointBack="30.0 40.0 20.0"/>
        <Wire Name="8:L1_h1" EndPointFront="55.0 0.0 20.0" EndPointBack="35.0 40.0 20.0"/>
        <Wire Name="9:M1_m1" EndPointFront="60.0 0.0 20.0" EndPointBack="60.0 40.0 20.0"/>
      </Pattern>
      <Pattern Type="NWire">
        <Wire Name="4:G3_g3" EndPointFront="30.0 0.0 10.0" EndPointBack="30.0 40.0 10.0"/>
        <Wire Name="5:H3_l3" EndPointFront="35.0 0.0 10.0" EndPointBack="55.0 40.0 10.0"/>
        <Wire Name="6:M3_m3" EndPointFront="60.0 0.0 10.0" EndPointBack="60.0 40.0 10.0"/>
      </Pattern>
      <Pattern Type="NWire">
        <Wire Name="1:H5_h5" EndPointFront="35.0 0.0 0.0" EndPointBack="35.0 40.0 0.0"/>
        <Wire Name="2:L5_i5" EndPointFront="55.0 0.0 0.0" EndPointBack="40.0 40.0 0.0"/>
        <Wire Name="3:M5_m5" EndPointFront="60.0 0.0 0.0" EndPointBack="60.0 40.0 0.0"/>
      </Pattern>
      <Landmarks>
        <Landmark Name="#1" Position="104.3 5.0 20.0"/>
        <Landmark Name="#2" Position="104.3 45.0 20.0"/>
        <Landmark Name="#3" Position="104.3 45.0 0.0"/>
        <Landmark Name="#4" Position="104.3 -5.0 0.0"/>
        <Landmark Name="#5" Position="-34.3 45.0 15.0"/>
        <Landmark Name="#6" Position="-34.3 -5.0 20.0"/>
        <Landmark Name="#7" Position="-34.3 -5.0 0.0"/>
        <Landmark Name="#8" Position="-34.3 45.0 0.0"/>
      </Landmarks>
    </Geometry>
  </PhantomDefinition>
  
  
  <fCal
    PhantomModelId="PhantomModel"
    TransducerModelId="ProbeModel"
    StylusModelId="StylusModel"
    ImageDisplayableObjectId="LiveImage"
    NumberOfStylusCalibrationPointsToAcquire="200"
    ImageCoordinateFrame="Image"
    ProbeCoordinateFrame="Probe"
    ReferenceCoordinateFrame="Reference"
    TransducerOriginCoordinateFrame="TransducerOrigin"
    TransducerOriginPixelCoordinateFrame="TransducerOriginPixel"/>
  
</PlusConfiguration>
