<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0" modelName="drive" guid="{5d1f0c2a-7b1e-4c55-9a0e-3f1d2c4b6a01}" description="Integrator with a bounded input, hand-written C (tests/data/drive_fmu/drive.c)" author="rotorfmu tests" version="1.0" generationTool="hand-written" generationDateAndTime="2026-12-22T12:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="drive" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canBeInstantiatedOnlyOncePerProcess="false" maxOutputDerivativeOrder="0">
    <SourceFiles>
      <File name="drive.c"/>
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Gain" description="an integrator gain">
      <Real unit="1/s" min="0" max="10"/>
    </SimpleType>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="off" value="0"/>
        <Item name="on" value="1" description="integrating"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="refused calls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <VendorAnnotations>
    <Tool name="rotorfmu-tests">
      <Corpus base="true"/>
    </Tool>
  </VendorAnnotations>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
  <ModelVariables>
    <ScalarVariable name="gain" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Gain" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="the driven input">
      <Real unit="m" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
      <Annotations>
        <Tool name="rotorfmu-tests"/>
      </Annotations>
    </ScalarVariable>
    <ScalarVariable name="order" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="9" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="enabled" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <String start="drive &amp; co"/>
    </ScalarVariable>
  </ModelVariables>
</fmiModelDescription>
