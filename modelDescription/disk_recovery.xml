<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Disk system contact recovery, 180 rad/s (thesis 5.2.3), feed-forward force only" guid="{f61d4c32-f179-5000-cee9-e6dce1455ca6}" description="Magnetic-bearing controller, decentralised PD, sampled at 8192 Hz (zero-order hold). Inputs: sensor displacements (station frame, relative to the housing), rotated into the sensor axes; outputs: forces on the rotor at the actuator stations [N], as the rotor FMU's force inputs take them. With contact recovery (thesis 5.2-5.4): a synchronous force through disk from the rotating-frame motion at aux." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
      <Description file="resources/description.toml" sha256="1a1b9ae61cd65d5789fd974ed7a58e05a6509f7ebaffe399c47c24f22e256f3b"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="aux.rz" valueReference="0" description="Rotor displacement along z at sensor aux (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="aux.ry" valueReference="1" description="Rotor displacement along y at sensor aux (station frame, relative to the housing)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk.Fz" valueReference="2" description="Control force on the rotor along z at disk" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="disk.Fy" valueReference="3" description="Control force on the rotor along y at disk" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="4" description="Rotor angle (the rotor FMU's phi), for the rotating frame of the recovery logic" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.state" valueReference="5" description="Recovery state: 0 idle, 1 detecting, 2 estimating, 3 recovering, 4 recovered, 5 failed" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="recovery.attempts" valueReference="6" description="Recovery attempts started" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="recovery.force" valueReference="7" description="Amplitude of the recovery force F_r" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.force_phase" valueReference="8" description="Angle of F_r in the rotating frame (5.13); 0 without force" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.contact_phase" valueReference="9" description="Contact point phi_m of the present or last attempt, rotating frame; 0 before" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="recovery.sigma" valueReference="10" description="Standard deviation of the contact phases of the last window with contact; 0 before" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
