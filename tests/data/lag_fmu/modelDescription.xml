<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="lag" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" description="First-order lag, hand-written C (tests/data/lag_fmu/lag.c)" generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="lag" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canBeInstantiatedOnlyOncePerProcess="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Real start="2"/>
    </ScalarVariable>
    <ScalarVariable name="tau" valueReference="1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" displayUnit="ms" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input" variability="continuous">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="positive" valueReference="0" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="3"/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
