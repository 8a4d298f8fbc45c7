<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Disk system of thesis 4.3 with auxiliary-bearing contact (s_c = 0.8 mm, mu = 0.15)" guid="{77eed359-7f26-28de-15c9-b41e26b1a340}" description="Flexible rotor finite-element model (Timoshenko beams, rigid disks, linear bearings, gyroscopics, internal damping), modally reduced on the Omega = 0 basis with speed-dependent reduced matrices and integrated exactly over each communication step. Forces are those acting on the rotor; displacements are relative to the housing." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="rotor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
      <DisplayUnit name="um" factor="1000000"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
      <Description file="resources/description.toml" sha256="dcff79c6449f0a111713a400df4555ba99476c26c1929a59ede6a83e078393ea"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="Omega" valueReference="0" description="Rotor speed; positive turns the rotor from +z towards +y" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_max" valueReference="1" description="Largest |Omega| of the run-up table: a changing speed within it steps as fast as a fixed one; beyond it each step computes its own matrices (slow); 0 switches the table off" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0" max="100000" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="disk.eps" valueReference="2" description="Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk.eps_phase" valueReference="3" description="Angle of the eccentricity from +z at phi = 0, in the spin sense" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk.Fz" valueReference="4" description="Force on the rotor along z at the disk (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk.Fy" valueReference="5" description="Force on the rotor along y at the disk (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="aux.Fz" valueReference="6" description="Force on the rotor along z at the auxiliary bearing (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="aux.Fy" valueReference="7" description="Force on the rotor along y at the auxiliary bearing (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.rz" valueReference="8" description="Housing displacement along z (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.ry" valueReference="9" description="Housing displacement along y (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.vz" valueReference="10" description="Housing velocity along z (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.vy" valueReference="11" description="Housing velocity along y (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk.rz" valueReference="12" description="Displacement along z at station disk (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk.ry" valueReference="13" description="Displacement along y at station disk (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk.vz" valueReference="14" description="Velocity along z at station disk (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk.vy" valueReference="15" description="Velocity along y at station disk (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="aux.rz" valueReference="16" description="Displacement along z at station aux (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="aux.ry" valueReference="17" description="Displacement along y at station aux (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="aux.vz" valueReference="18" description="Velocity along z at station aux (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="aux.vy" valueReference="19" description="Velocity along y at station aux (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="20" description="Rotor angle, the integral of Omega from 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="aux.Fcz" valueReference="21" description="Contact force on the rotor along z, the negated (2.21) (auxiliary bearing at node 1, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="aux.Fcy" valueReference="22" description="Contact force on the rotor along y, the negated (2.21) (auxiliary bearing at node 1, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="aux.Fr" valueReference="23" description="Radial contact force F_cr &gt;= 0 (2.17 or the penalty law, with damping) (auxiliary bearing at node 1, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="aux.in_contact" valueReference="24" description="Journal beyond the clearance circle: |r - r^AJ| &gt; s_c" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="13" dependencies="9"/>
      <Unknown index="14" dependencies="10"/>
      <Unknown index="15" dependencies="11"/>
      <Unknown index="16" dependencies="12"/>
      <Unknown index="17" dependencies="9"/>
      <Unknown index="18" dependencies="10"/>
      <Unknown index="19" dependencies="11"/>
      <Unknown index="20" dependencies="12"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies="1 9 10 11 12"/>
      <Unknown index="23" dependencies="1 9 10 11 12"/>
      <Unknown index="24" dependencies="9 10 11 12"/>
      <Unknown index="25" dependencies="9 10"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13" dependencies="9"/>
      <Unknown index="14" dependencies="10"/>
      <Unknown index="15" dependencies="11"/>
      <Unknown index="16" dependencies="12"/>
      <Unknown index="17" dependencies="9"/>
      <Unknown index="18" dependencies="10"/>
      <Unknown index="19" dependencies="11"/>
      <Unknown index="20" dependencies="12"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies="1 9 10 11 12"/>
      <Unknown index="23" dependencies="1 9 10 11 12"/>
      <Unknown index="24" dependencies="9 10 11 12"/>
      <Unknown index="25" dependencies="9 10"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
