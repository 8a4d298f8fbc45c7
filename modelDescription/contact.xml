<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Rig auxiliary bearing, non-driven end (node 15)" guid="{2ff8a76f-0356-dfad-8d5f-56b75b336ff8}" description="Auxiliary bearing contact (thesis 2.2.4): radial force from the Keogh-Cole line contact (2.17), solved by safeguarded Newton, or a linear / Hunt-Crossley penalty, with hysteretic damping designed for a restitution beta; contact angle (2.18), slip (2.19), Coulomb friction (2.20) regularised by tanh(v_rel/v_eps); force on the rotor, the negated (2.21). No state: the outputs are an algebraic map of the inputs (direct feedthrough). The contact stiffness (~1e9 N/m) makes the coupled loop stiff. Stability of an explicit coupling needs h &lt;&lt; 2/omega_c, omega_c = sqrt(k_c/m) with m the apparent mass at the contact (1.2e4 rad/s on the rig's non-driven end, 8.7 kg with 20 modes; 5.0e3 rad/s for the 50 kg disk system, at 10 um penetration): 1.7e-4 s and 4.0e-4 s. A zero-order-hold coupling also injects energy, multiplying each rebound speed by about exp(pi h omega_c / 4): the designed restitution beta = 0.98 holds within 10 % of its loss only for h &lt;= 0.0025/omega_c = 2e-7 s (rig), 5e-7 s (disk). Contact at coarser steps belongs inside the rotor FMU with sub-steps (docs/CONTACT.md)." version="0.1.0" generationTool="rotorfmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="contact" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="N/mm" factor="0.001"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="GPa" factor="0.000000001"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="Hz" factor="0.15915494309189535"/>
      <DisplayUnit name="rpm" factor="9.549296585513721"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the FMU continued"/>
    <Category name="logStatusDiscard" description="A step could not be completed; the last good state is kept"/>
    <Category name="logStatusError" description="Rejected calls and invalid values; the FMU state is unchanged"/>
    <Category name="logStatusFatal" description="Internal failures; the instance must be freed"/>
    <Category name="logCalls" description="Every fmi2 call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="2e-7"/>
  <VendorAnnotations>
    <Tool name="rotorfmu">
      <Description file="resources/description.toml" sha256="8a15d76cefa47d391598fbde972a7bc17f6097a9bdf52ad009c4ddb238a2bf5c"/>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="clearance" valueReference="0" description="Radial clearance s_c between journal and auxiliary bearing (thesis 2.2.4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="1e-7" max="0.1" start="8.25e-4"/>
    </ScalarVariable>
    <ScalarVariable name="rz_AJ" valueReference="1" description="Bearing centre offset r_z^AJ from the housing datum (eccentric bearing, 2.18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="-0.1" max="0.1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ry_AJ" valueReference="2" description="Bearing centre offset r_y^AJ from the housing datum (eccentric bearing, 2.18)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="-0.1" max="0.1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="R_s" valueReference="3" description="Journal radius R_s of the slip velocity (2.19)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="1e-4" max="10" start="0.025"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="4" description="Coulomb friction coefficient (2.20)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="v_eps" valueReference="5" description="Friction regularisation speed: sgn(v_rel) of (2.20) is tanh(v_rel/v_eps)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="1e-9" max="10" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="law" valueReference="6" description="Radial force law: 1 Keogh-Cole line contact (2.17), 2 linear penalty k_c u, 3 Hunt-Crossley k_c u^n_c" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="E" valueReference="7" description="Young's modulus of journal and bearing (law 1, eq. 2.17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="GPa" min="1000000" max="1e13" start="2.064e11"/>
    </ScalarVariable>
    <ScalarVariable name="nu" valueReference="8" description="Poisson's ratio of journal and bearing (law 1, eq. 2.17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-0.99" max="0.49" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="l_AJ" valueReference="9" description="Axial length of the contact patch (law 1, eq. 2.17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="1e-5" max="10" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="k_c" valueReference="10" description="Penalty stiffness (laws 2 and 3; for law 3 in N/m^n_c)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.001" max="1e20" start="1e9"/>
    </ScalarVariable>
    <ScalarVariable name="n_c" valueReference="11" description="Hunt-Crossley exponent (law 3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1" max="10" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="12" description="Coefficient of restitution realised by the hysteretic damping at speed v_impact (thesis chapter 4: 0.98)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="1" start="0.98"/>
    </ScalarVariable>
    <ScalarVariable name="v_impact" valueReference="13" description="Radial impact speed at which the restitution is beta" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="1e-6" max="100" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="d_c" valueReference="14" description="Viscous contact damping, F_r += d_c du/dt (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="1e12" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_c" valueReference="15" description="Hysteretic damping of F_r = F_el(u) (1 + alpha_c du/dt) + d_c du/dt, exact for beta at v_impact" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s/m"/>
    </ScalarVariable>
    <ScalarVariable name="rz" valueReference="16" description="Journal displacement along z at the contact station, relative to the housing" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ry" valueReference="17" description="Journal displacement along y at the contact station, relative to the housing" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="vz" valueReference="18" description="Journal velocity along z, relative to the housing" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="19" description="Journal velocity along y, relative to the housing" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega" valueReference="20" description="Rotor speed (slip velocity 2.19)" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="rpm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Fz" valueReference="21" description="Contact force on the rotor along z (normal and friction, the negated (2.21))" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Fy" valueReference="22" description="Contact force on the rotor along y (normal and friction, the negated (2.21))" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="Fr" valueReference="23" description="Radial contact force F_cr &gt;= 0 (2.17 or the penalty law, with damping)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="in_contact" valueReference="24" description="Journal beyond the clearance circle: |r - r^AJ| &gt; s_c" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="22" dependencies="17 18 19 20 21"/>
      <Unknown index="23" dependencies="17 18 19 20 21"/>
      <Unknown index="24" dependencies="17 18 19 20"/>
      <Unknown index="25" dependencies="17 18"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="16" dependencies="13 14"/>
      <Unknown index="22" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 20 21"/>
      <Unknown index="23" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 20 21"/>
      <Unknown index="24" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 20 21"/>
      <Unknown index="25" dependencies="1 2 3 17 18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
