<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Thesis test rig rotor, free: the AMB forces come in at amb_de and amb_nde" guid="{87355c44-4a1e-bcc2-3cdd-96c12085d6df}" description="Flexible rotor finite-element model (Timoshenko beams, rigid disks, linear bearings, gyroscopics, internal damping), modally reduced on the Omega = 0 basis with speed-dependent reduced matrices and integrated exactly over each communication step. Forces are those acting on the rotor; displacements are relative to the housing." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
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
      <Description file="resources/description.toml" sha256="be549d2465a147c56104bb82315d9a297e4b8491d447a48523120068fa42decd"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="Omega" valueReference="0" description="Rotor speed; positive turns the rotor from +z towards +y" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_max" valueReference="1" description="Largest |Omega| of the run-up table: a changing speed within it steps as fast as a fixed one; beyond it each step computes its own matrices (slow); 0 switches the table off" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="rpm" min="0" max="100000" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.eps" valueReference="2" description="Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.eps_phase" valueReference="3" description="Angle of the eccentricity from +z at phi = 0, in the spin sense" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.eps" valueReference="4" description="Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.eps_phase" valueReference="5" description="Angle of the eccentricity from +z at phi = 0, in the spin sense" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.eps" valueReference="6" description="Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.eps_phase" valueReference="7" description="Angle of the eccentricity from +z at phi = 0, in the spin sense" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.eps" valueReference="8" description="Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.eps_phase" valueReference="9" description="Angle of the eccentricity from +z at phi = 0, in the spin sense" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.Fz" valueReference="10" description="Force on the rotor along z at the load (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.Fy" valueReference="11" description="Force on the rotor along y at the load (node 1)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.Fz" valueReference="12" description="Force on the rotor along z at the magnetic bearing (node 4)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.Fy" valueReference="13" description="Force on the rotor along y at the magnetic bearing (node 4)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.Fz" valueReference="14" description="Force on the rotor along z at the magnetic bearing (node 12)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.Fy" valueReference="15" description="Force on the rotor along y at the magnetic bearing (node 12)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nde.Fz" valueReference="16" description="Force on the rotor along z at the auxiliary bearing (node 15)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="nde.Fy" valueReference="17" description="Force on the rotor along y at the auxiliary bearing (node 15)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.Fz" valueReference="18" description="Force on the rotor along z at the disk (node 2)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.Fy" valueReference="19" description="Force on the rotor along y at the disk (node 2)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.Fz" valueReference="20" description="Force on the rotor along z at the disk (node 6)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.Fy" valueReference="21" description="Force on the rotor along y at the disk (node 6)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.Fz" valueReference="22" description="Force on the rotor along z at the disk (node 9)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.Fy" valueReference="23" description="Force on the rotor along y at the disk (node 9)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.Fz" valueReference="24" description="Force on the rotor along z at the disk (node 14)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.Fy" valueReference="25" description="Force on the rotor along y at the disk (node 14)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.rz" valueReference="26" description="Housing displacement along z (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.ry" valueReference="27" description="Housing displacement along y (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.vz" valueReference="28" description="Housing velocity along z (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="base.vy" valueReference="29" description="Housing velocity along y (absolute; the outputs are relative to it)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.rz" valueReference="30" description="Displacement along z at station coupling (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.ry" valueReference="31" description="Displacement along y at station coupling (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.vz" valueReference="32" description="Velocity along z at station coupling (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="coupling.vy" valueReference="33" description="Velocity along y at station coupling (node 1), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.rz" valueReference="34" description="Displacement along z at station amb_de (node 4), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.ry" valueReference="35" description="Displacement along y at station amb_de (node 4), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.vz" valueReference="36" description="Velocity along z at station amb_de (node 4), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="amb_de.vy" valueReference="37" description="Velocity along y at station amb_de (node 4), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="s5.rz" valueReference="38" description="Displacement along z at station s5 (node 5), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="s5.ry" valueReference="39" description="Displacement along y at station s5 (node 5), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="s5.vz" valueReference="40" description="Velocity along z at station s5 (node 5), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="s5.vy" valueReference="41" description="Velocity along y at station s5 (node 5), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="s11.rz" valueReference="42" description="Displacement along z at station s11 (node 11), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="s11.ry" valueReference="43" description="Displacement along y at station s11 (node 11), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="s11.vz" valueReference="44" description="Velocity along z at station s11 (node 11), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="s11.vy" valueReference="45" description="Velocity along y at station s11 (node 11), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.rz" valueReference="46" description="Displacement along z at station amb_nde (node 12), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.ry" valueReference="47" description="Displacement along y at station amb_nde (node 12), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.vz" valueReference="48" description="Velocity along z at station amb_nde (node 12), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="amb_nde.vy" valueReference="49" description="Velocity along y at station amb_nde (node 12), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="nde.rz" valueReference="50" description="Displacement along z at station nde (node 15), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="nde.ry" valueReference="51" description="Displacement along y at station nde (node 15), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="nde.vz" valueReference="52" description="Velocity along z at station nde (node 15), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="nde.vy" valueReference="53" description="Velocity along y at station nde (node 15), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.rz" valueReference="54" description="Displacement along z at station disk1 (node 2), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.ry" valueReference="55" description="Displacement along y at station disk1 (node 2), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.vz" valueReference="56" description="Velocity along z at station disk1 (node 2), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk1.vy" valueReference="57" description="Velocity along y at station disk1 (node 2), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.rz" valueReference="58" description="Displacement along z at station disk2 (node 6), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.ry" valueReference="59" description="Displacement along y at station disk2 (node 6), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.vz" valueReference="60" description="Velocity along z at station disk2 (node 6), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk2.vy" valueReference="61" description="Velocity along y at station disk2 (node 6), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.rz" valueReference="62" description="Displacement along z at station disk3 (node 9), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.ry" valueReference="63" description="Displacement along y at station disk3 (node 9), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.vz" valueReference="64" description="Velocity along z at station disk3 (node 9), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk3.vy" valueReference="65" description="Velocity along y at station disk3 (node 9), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.rz" valueReference="66" description="Displacement along z at station disk4 (node 14), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.ry" valueReference="67" description="Displacement along y at station disk4 (node 14), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="um"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.vz" valueReference="68" description="Velocity along z at station disk4 (node 14), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="disk4.vy" valueReference="69" description="Velocity along y at station disk4 (node 14), relative to the housing" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="70" description="Rotor angle, the integral of Omega from 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="nde.Fcz" valueReference="71" description="Contact force on the rotor along z, the negated (2.21) (auxiliary bearing at node 15, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="nde.Fcy" valueReference="72" description="Contact force on the rotor along y, the negated (2.21) (auxiliary bearing at node 15, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="nde.Fr" valueReference="73" description="Radial contact force F_cr &gt;= 0 (2.17 or the penalty law, with damping) (auxiliary bearing at node 15, integrated inside the FMU)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="nde.in_contact" valueReference="74" description="Journal beyond the clearance circle: |r - r^AJ| &gt; s_c" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="31" dependencies="27"/>
      <Unknown index="32" dependencies="28"/>
      <Unknown index="33" dependencies="29"/>
      <Unknown index="34" dependencies="30"/>
      <Unknown index="35" dependencies="27"/>
      <Unknown index="36" dependencies="28"/>
      <Unknown index="37" dependencies="29"/>
      <Unknown index="38" dependencies="30"/>
      <Unknown index="39" dependencies="27"/>
      <Unknown index="40" dependencies="28"/>
      <Unknown index="41" dependencies="29"/>
      <Unknown index="42" dependencies="30"/>
      <Unknown index="43" dependencies="27"/>
      <Unknown index="44" dependencies="28"/>
      <Unknown index="45" dependencies="29"/>
      <Unknown index="46" dependencies="30"/>
      <Unknown index="47" dependencies="27"/>
      <Unknown index="48" dependencies="28"/>
      <Unknown index="49" dependencies="29"/>
      <Unknown index="50" dependencies="30"/>
      <Unknown index="51" dependencies="27"/>
      <Unknown index="52" dependencies="28"/>
      <Unknown index="53" dependencies="29"/>
      <Unknown index="54" dependencies="30"/>
      <Unknown index="55" dependencies="27"/>
      <Unknown index="56" dependencies="28"/>
      <Unknown index="57" dependencies="29"/>
      <Unknown index="58" dependencies="30"/>
      <Unknown index="59" dependencies="27"/>
      <Unknown index="60" dependencies="28"/>
      <Unknown index="61" dependencies="29"/>
      <Unknown index="62" dependencies="30"/>
      <Unknown index="63" dependencies="27"/>
      <Unknown index="64" dependencies="28"/>
      <Unknown index="65" dependencies="29"/>
      <Unknown index="66" dependencies="30"/>
      <Unknown index="67" dependencies="27"/>
      <Unknown index="68" dependencies="28"/>
      <Unknown index="69" dependencies="29"/>
      <Unknown index="70" dependencies="30"/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies="1 27 28 29 30"/>
      <Unknown index="73" dependencies="1 27 28 29 30"/>
      <Unknown index="74" dependencies="27 28 29 30"/>
      <Unknown index="75" dependencies="27 28"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="31" dependencies="27"/>
      <Unknown index="32" dependencies="28"/>
      <Unknown index="33" dependencies="29"/>
      <Unknown index="34" dependencies="30"/>
      <Unknown index="35" dependencies="27"/>
      <Unknown index="36" dependencies="28"/>
      <Unknown index="37" dependencies="29"/>
      <Unknown index="38" dependencies="30"/>
      <Unknown index="39" dependencies="27"/>
      <Unknown index="40" dependencies="28"/>
      <Unknown index="41" dependencies="29"/>
      <Unknown index="42" dependencies="30"/>
      <Unknown index="43" dependencies="27"/>
      <Unknown index="44" dependencies="28"/>
      <Unknown index="45" dependencies="29"/>
      <Unknown index="46" dependencies="30"/>
      <Unknown index="47" dependencies="27"/>
      <Unknown index="48" dependencies="28"/>
      <Unknown index="49" dependencies="29"/>
      <Unknown index="50" dependencies="30"/>
      <Unknown index="51" dependencies="27"/>
      <Unknown index="52" dependencies="28"/>
      <Unknown index="53" dependencies="29"/>
      <Unknown index="54" dependencies="30"/>
      <Unknown index="55" dependencies="27"/>
      <Unknown index="56" dependencies="28"/>
      <Unknown index="57" dependencies="29"/>
      <Unknown index="58" dependencies="30"/>
      <Unknown index="59" dependencies="27"/>
      <Unknown index="60" dependencies="28"/>
      <Unknown index="61" dependencies="29"/>
      <Unknown index="62" dependencies="30"/>
      <Unknown index="63" dependencies="27"/>
      <Unknown index="64" dependencies="28"/>
      <Unknown index="65" dependencies="29"/>
      <Unknown index="66" dependencies="30"/>
      <Unknown index="67" dependencies="27"/>
      <Unknown index="68" dependencies="28"/>
      <Unknown index="69" dependencies="29"/>
      <Unknown index="70" dependencies="30"/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies="1 27 28 29 30"/>
      <Unknown index="73" dependencies="1 27 28 29 30"/>
      <Unknown index="74" dependencies="27 28 29 30"/>
      <Unknown index="75" dependencies="27 28"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
