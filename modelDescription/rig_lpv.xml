<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Thesis rig LPV H-infinity (hard-static), gamma 0.5825, 44 states, 8192 Hz" guid="{947b69b5-0955-8449-e23c-5481884da761}" description="Magnetic-bearing controller, gain-scheduled (LPV) state-space, sampled at 8192 Hz (zero-order hold). Inputs: sensor displacements (station frame, relative to the housing), rotated into the sensor axes; outputs: control currents of the bearing axes, as the amb FMU takes them." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="controller" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
      <DisplayUnit name="um" factor="1000000"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="Hz" factor="0.15915494309189535"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the FMU continued"/>
    <Category name="logStatusDiscard" description="A step could not be completed; the last good state is kept"/>
    <Category name="logStatusError" description="Rejected calls and invalid values; the FMU state is unchanged"/>
    <Category name="logStatusFatal" description="Internal failures; the instance must be freed"/>
    <Category name="logCalls" description="Every fmi2 call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="1.220703125e-4"/>
  <VendorAnnotations>
    <Tool name="rotorfmu">
      <Description file="resources/description.toml" sha256="c89fc2347ea9ad537fa8d79f626137e842cc12c7aa6c7263998a93e162c46932"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="s5.rz" valueReference="0" description="Rotor displacement along z at sensor s5 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s5.ry" valueReference="1" description="Rotor displacement along y at sensor s5 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s11.rz" valueReference="2" description="Rotor displacement along z at sensor s11 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s11.ry" valueReference="3" description="Rotor displacement along y at sensor s11 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega" valueReference="4" description="Rotor speed, the scheduling parameter" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_z" valueReference="5" description="Control current of bearing axis 1 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_y" valueReference="6" description="Control current of bearing axis 2 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_z" valueReference="7" description="Control current of bearing axis 1 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_y" valueReference="8" description="Control current of bearing axis 2 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
