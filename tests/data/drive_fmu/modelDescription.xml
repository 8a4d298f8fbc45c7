<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="drive" guid="{5d1f0c2a-7b1e-4c55-9a0e-3f1d2c4b6a01}" description="Integrator with a bounded input, hand-written C (tests/data/drive_fmu/drive.c)" generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="drive" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canBeInstantiatedOnlyOncePerProcess="false"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="gain" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous">
      <Real min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real/>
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
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
