<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Thesis rig PD with contact recovery through amb_nde, 151 rad/s" guid="{65e363b2-b279-b5d0-8959-fcacf1b8e4f7}" description="Magnetic-bearing controller, decentralised PD, sampled at 8192 Hz (zero-order hold). Inputs: sensor displacements (station frame, relative to the housing), rotated into the sensor axes; outputs: control currents of the bearing axes, as the amb FMU takes them. With contact recovery (thesis 5.2-5.4): a synchronous force through amb_nde from the rotating-frame motion at nde." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="controller" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
      <DisplayUnit name="um" factor="1000000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
      <Description file="resources/description.toml" sha256="584a71b575cb0ea69fb363e8d0cf4d9129595d0c24167d92f1bf633f8b7b50af"/>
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
    <ScalarVariable name="nde.rz" valueReference="4" description="Rotor displacement along z at sensor nde (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nde.ry" valueReference="5" description="Rotor displacement along y at sensor nde (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_z" valueReference="6" description="Control current of bearing axis 1 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.i_y" valueReference="7" description="Control current of bearing axis 2 at amb_de" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_z" valueReference="8" description="Control current of bearing axis 1 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.i_y" valueReference="9" description="Control current of bearing axis 2 at amb_nde" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="10" description="Rotor angle (the rotor FMU's phi), for the rotating frame of the recovery logic" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.state" valueReference="11" description="Recovery state: 0 idle, 1 detecting, 2 estimating, 3 recovering, 4 recovered, 5 failed" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="recovery.attempts" valueReference="12" description="Recovery attempts started" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="recovery.force" valueReference="13" description="Amplitude of the recovery force F_r" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.force_phase" valueReference="14" description="Angle of F_r in the rotating frame (5.13); 0 without force" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.contact_phase" valueReference="15" description="Contact point phi_m of the present or last attempt, rotating frame; 0 before" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.sigma" valueReference="16" description="Standard deviation of the contact phases of the last window with contact; 0 before" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="1 2"/>
      <Unknown index="8" dependencies="1 2"/>
      <Unknown index="9" dependencies="3 4"/>
      <Unknown index="10" dependencies="3 4"/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
