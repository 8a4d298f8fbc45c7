<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Thesis rig LPV H-infinity (soft), gamma 2.1208, 36 states, 8192 Hz" guid="{e32c3bd7-f3ee-511c-26c2-ff886ca23ee1}" description="Magnetic-bearing controller, gain-scheduled (LPV) state-space, sampled at 8192 Hz (zero-order hold). Inputs: sensor displacements (station frame, relative to the housing), rotated into the sensor axes; outputs: control currents of the bearing axes, as the amb FMU takes them." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
      <Description file="resources/description.toml" sha256="2964fdd54cedf300336ffec70f56f78dcc92c1222bed4810d8c699bedccfec5e"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="coupling.rz" valueReference="0" description="Rotor displacement along z at sensor coupling (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.ry" valueReference="1" description="Rotor displacement along y at sensor coupling (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s5.rz" valueReference="2" description="Rotor displacement along z at sensor s5 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s5.ry" valueReference="3" description="Rotor displacement along y at sensor s5 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s11.rz" valueReference="4" description="Rotor displacement along z at sensor s11 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="s11.ry" valueReference="5" description="Rotor displacement along y at sensor s11 (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nde.rz" valueReference="6" description="Rotor displacement along z at sensor nde (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nde.ry" valueReference="7" description="Rotor displacement along y at sensor nde (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega" valueReference="8" description="Rotor speed, the scheduling parameter" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_z" valueReference="9" description="Control current of bearing axis 1 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_y" valueReference="10" description="Control current of bearing axis 2 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_z" valueReference="11" description="Control current of bearing axis 1 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_y" valueReference="12" description="Control current of bearing axis 2 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
