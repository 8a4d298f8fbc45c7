//! The `amb` FMU: one radial active magnetic bearing (SPEC.md section 4, thesis 2.2).
//!
//! A thin mapping of FMU variables onto [`rotorsim::amb`]; all physics lives there.
//! Inputs `i_z`, `i_y` (control currents of bearing axes 1 and 2), `rz`, `ry` (rotor displacement
//! at the bearing, station frame, relative to the housing); outputs `Fz`, `Fy`, the force on the
//! rotor. The outputs are the low-pass state, so they have no direct feedthrough.

use fmi2_export::{BooleanVar, Decl, IntegerVar, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use rotorsim::amb::{Amb, AmbParameters, ForceLaw};
use std::f64::consts::PI;

/// Value handles of every variable, in declaration order.
#[derive(Clone, Copy, Debug)]
struct Vars {
    alpha_m: RealVar,
    a_fe: RealVar,
    n_c: IntegerVar,
    s0: RealVar,
    i0: RealVar,
    i_g: RealVar,
    i_max: RealVar,
    f_sat: RealVar,
    omega_cut: RealVar,
    axis_angle: RealVar,
    linearised: BooleanVar,
    saturate: BooleanVar,
    start_in_equilibrium: BooleanVar,
    k_m: RealVar,
    k_i: RealVar,
    k_s: RealVar,
    f_g: RealVar,
    i_z: RealVar,
    i_y: RealVar,
    rz: RealVar,
    ry: RealVar,
    fz: RealVar,
    fy: RealVar,
}

#[derive(Debug)]
pub struct AmbFmu {
    vars: Vars,
    amb: Amb,
}

const PARAMETERS: &[&str] = &[
    "alpha_M", "A_Fe", "n_c", "s0", "i0", "i_g", "i_max", "F_sat", "omega_cut", "axis_angle", "linearised", "saturate",
    "start_in_equilibrium",
];
const INPUTS: &[&str] = &["i_z", "i_y", "rz", "ry"];

fn declare_table() -> (VariableTable, Vars) {
    let thesis = AmbParameters::thesis();
    let mut t = TableBuilder::new();
    let alpha_m = t.real(
        Decl::parameter("alpha_M", "Half angle between the two poles of one magnet (Table 2.2, eq. 2.6)")
            .unit("rad")
            .display("deg")
            .start(thesis.alpha_m)
            .range(0.0, 1.5),
    );
    let a_fe = t.real(
        Decl::parameter("A_Fe", "Cross-section of one pole (Table 2.2)").unit("m2").display("cm2").start(thesis.a_fe).range(1e-8, 1.0),
    );
    let n_c = t.integer(Decl::parameter("n_c", "Turns per magnet (Table 2.2)").start(thesis.n_c as i32).range(1.0, 1e6));
    let s0 = t.real(Decl::parameter("s0", "Nominal air gap (Table 2.2)").unit("m").display("mm").start(thesis.s0).range(1e-6, 0.1));
    let i0 = t.real(Decl::parameter("i0", "Bias current (Table 2.2, eq. 2.7)").unit("A").start(thesis.i0).range(1e-6, 1e4));
    let i_g = t.real(
        Decl::parameter("i_g", "Gravity-compensation current, applied to both bearing axes (Table 2.2, eq. 2.7)")
            .unit("A")
            .start(thesis.i_g)
            .range(-1e4, 1e4),
    );
    let i_max = t.real(
        Decl::parameter("i_max", "Amplifier limit: coil currents stay in [0, i_max] (Table 2.2)").unit("A").start(thesis.i_max).range(1e-6, 1e4),
    );
    let f_sat = t.real(
        Decl::parameter("F_sat", "Core saturation force of F_sat tanh(F/F_sat) (Table 2.2, eq. 2.14)")
            .unit("N")
            .start(thesis.f_sat)
            .range(1e-3, 1e9),
    );
    let omega_cut = t.real(
        Decl::parameter("omega_cut", "Cut-off of the force low-pass omega_cut/(s + omega_cut) (eq. 2.13; identified 3000 rad/s)")
            .unit("rad/s")
            .display("Hz")
            .start(thesis.omega_cut)
            .range(1e-3, 1e9),
    );
    let axis_angle = t.real(
        Decl::parameter(
            "axis_angle",
            "Rotation of bearing axes 1, 2 from the station's z (vertical, up), y axes about x; -45 deg on the rig, where both axes lean 45 deg from the vertical",
        )
            .unit("rad")
            .display("deg")
            .start(thesis.axis_angle)
            .range(-2.0 * PI, 2.0 * PI),
    );
    let linearised =
        t.boolean(Decl::parameter("linearised", "Use the linearised force F_g + k_i i + k_s r (eq. 2.10) instead of the nonlinear law (2.8)").start(false));
    let saturate = t.boolean(Decl::parameter("saturate", "Apply the core saturation F_sat tanh(F/F_sat) (eq. 2.14)").start(true));
    let start_in_equilibrium = t.boolean(
        Decl::parameter("start_in_equilibrium", "Start the low-pass at the steady force of the initial inputs (else at zero force)").start(true),
    );
    let geometry = ["alpha_M", "A_Fe", "n_c"];
    let k_m = t.real(
        Decl::calculated("k_M", "Bearing constant mu0 A_Fe n_c^2 cos(alpha_M)/4 (eq. 2.6)").unit("N.m2/A2").initially_depends_on(&geometry),
    );
    let with = |extra: &[&'static str]| geometry.iter().copied().chain(extra.iter().copied()).collect::<Vec<_>>();
    let k_i = t.real(Decl::calculated("k_i", "Current gain 4 k_M i0/s0^2 (eq. 2.11)").unit("N/A").initially_depends_on(&with(&["s0", "i0"])));
    let k_s = t.real(
        Decl::calculated("k_s", "Negative stiffness 4 k_M (i0^2 + i_g^2)/s0^3 (eq. 2.11): force grows by k_s r towards r")
            .unit("N/m")
            .initially_depends_on(&with(&["s0", "i0", "i_g"])),
    );
    let f_g = t.real(
        Decl::calculated("F_g", "Gravity-compensation force 4 k_M i0 i_g/s0^2 per bearing axis (eq. 2.12)")
            .unit("N")
            .initially_depends_on(&with(&["s0", "i0", "i_g"])),
    );
    let i_z = t.real(Decl::input("i_z", "Control current of bearing axis 1 (the z axis when axis_angle = 0)").unit("A").start(0.0));
    let i_y = t.real(Decl::input("i_y", "Control current of bearing axis 2 (the y axis when axis_angle = 0)").unit("A").start(0.0));
    let rz = t.real(Decl::input("rz", "Rotor displacement at the bearing along z, relative to the housing").unit("m").display("mm").start(0.0));
    let ry = t.real(Decl::input("ry", "Rotor displacement at the bearing along y, relative to the housing").unit("m").display("mm").start(0.0));
    // At initialization the force depends on the parameters and (in equilibrium) on all inputs,
    // since the axis rotation mixes z and y. While stepping it is the low-pass state only.
    let knowns: Vec<&str> = PARAMETERS.iter().chain(INPUTS).copied().collect();
    let fz = t.real(Decl::output("Fz", "Force on the rotor along z (low-pass output)").unit("N").initially_depends_on(&knowns));
    let fy = t.real(Decl::output("Fy", "Force on the rotor along y (low-pass output)").unit("N").initially_depends_on(&knowns));
    let vars = Vars {
        alpha_m,
        a_fe,
        n_c,
        s0,
        i0,
        i_g,
        i_max,
        f_sat,
        omega_cut,
        axis_angle,
        linearised,
        saturate,
        start_in_equilibrium,
        k_m,
        k_i,
        k_s,
        f_g,
        i_z,
        i_y,
        rz,
        ry,
        fz,
        fy,
    };
    (t.build(), vars)
}

impl AmbFmu {
    fn parameters(&self, v: &Values) -> AmbParameters {
        let h = &self.vars;
        AmbParameters {
            alpha_m: v[h.alpha_m],
            a_fe: v[h.a_fe],
            n_c: v[h.n_c] as f64,
            s0: v[h.s0],
            i0: v[h.i0],
            i_g: v[h.i_g],
            i_max: v[h.i_max],
            f_sat: v[h.f_sat],
            omega_cut: v[h.omega_cut],
            axis_angle: v[h.axis_angle],
            force_law: if v[h.linearised] { ForceLaw::Linearised } else { ForceLaw::Nonlinear },
            saturate: v[h.saturate],
        }
    }

    fn inputs(&self, v: &Values) -> ([f64; 2], [f64; 2]) {
        let h = &self.vars;
        ([v[h.i_z], v[h.i_y]], [v[h.rz], v[h.ry]])
    }

    fn write_outputs(&self, v: &mut Values) {
        let [fz, fy] = self.amb.force_on_rotor();
        v[self.vars.fz] = fz;
        v[self.vars.fy] = fy;
    }
}

impl Model for AmbFmu {
    type Config = ();
    const MODEL_IDENTIFIER: &'static str = "amb";

    fn info(_: &()) -> ModelInfo {
        ModelInfo {
            model_name: "Active magnetic bearing".into(),
            model_identifier: Self::MODEL_IDENTIFIER,
            description: "Radial active magnetic bearing, one differential magnet pair per axis: nonlinear force (2.8) or its \
                          linearisation (2.10), amplifier current limits, core saturation (2.14) and a first-order force low-pass \
                          (2.13) integrated exactly. Defaults: the thesis bearing, Table 2.2."
                .into(),
            version: env!("CARGO_PKG_VERSION"),
            default_step: 1.0 / 8192.0,
            default_stop: 1.0,
            description_digest: None,
        }
    }

    fn declare(_: &()) -> Result<(VariableTable, Self), String> {
        let (table, vars) = declare_table();
        let amb = Amb::new(AmbParameters::thesis()).map_err(|e| e.to_string())?;
        Ok((table, AmbFmu { vars, amb }))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let params = self.parameters(v);
        let mut amb = Amb::new(params.clone()).map_err(|e| e.to_string())?;
        let (currents, displacement) = self.inputs(v);
        if v[self.vars.start_in_equilibrium] {
            amb.settle(currents, displacement).map_err(|e| e.to_string())?;
        }
        self.amb = amb;
        let h = self.vars;
        v[h.k_m] = params.k_m();
        v[h.k_i] = params.k_i();
        v[h.k_s] = params.k_s();
        v[h.f_g] = params.f_g();
        self.write_outputs(v);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        // The forces are the low-pass state: no input reaches them before the next step.
        self.write_outputs(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _time: f64, step: f64) -> Result<(), StepError> {
        let (currents, displacement) = self.inputs(v);
        self.amb.step(currents, displacement, step).map_err(|e| StepError::Discard(e.to_string()))?;
        self.write_outputs(v);
        Ok(())
    }

    fn state_len(&self) -> usize {
        2
    }

    fn save_state(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.amb.state());
    }

    fn restore_state(&mut self, v: &Values, state: &[f64]) -> Result<(), String> {
        let mut amb = Amb::new(self.parameters(v)).map_err(|e| e.to_string())?;
        amb.set_state([state[0], state[1]]).map_err(|e| e.to_string())?;
        self.amb = amb;
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::AmbFmu);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::instance::define;

    #[test]
    fn default_description_exports() {
        let (definition, _) = define::<AmbFmu>(None).unwrap();
        assert!(definition.xml.contains("modelIdentifier=\"amb\""));
        assert_eq!(definition.table.variables().len(), 23);
    }

    #[test]
    fn description_file_overrides_are_checked() {
        let ok = "fmu = \"amb\"\n[parameters]\ns0 = 1.0e-3\nlinearised = true\n";
        let (d, _) = define::<AmbFmu>(Some(ok)).unwrap();
        assert!(d.xml.contains("start=\"0.001\""));
        let (default, _) = define::<AmbFmu>(None).unwrap();
        assert_ne!(d.guid, default.guid, "a changed start value must change the GUID");

        let err = define::<AmbFmu>(Some("fmu = \"amb\"\n[parameters]\ns0 = -1.0\n")).unwrap_err();
        assert!(err.contains("parameters.s0") && err.contains("-1"), "{err}");
        let err = define::<AmbFmu>(Some("fmu = \"amb\"\n[parameters]\nsnot = 1.0\n")).unwrap_err();
        assert!(err.contains("snot"), "{err}");
        let err = define::<AmbFmu>(Some("fmu = \"amb\"\n[parameters]\nn_c = 3.5\n")).unwrap_err();
        assert!(err.contains("n_c"), "{err}");
        let err = define::<AmbFmu>(Some("fmu = \"rotor\"\n")).unwrap_err();
        assert!(err.contains("rotor"), "{err}");
        // Each value in range, but together outside the amplifier range.
        let err = define::<AmbFmu>(Some("fmu = \"amb\"\n[parameters]\ni_g = 6.0\n")).unwrap_err();
        assert!(err.contains("i_g"), "{err}");
    }
}

/// The reviewed golden modelDescription of the default FMU (`modelDescription/amb.xml`, the
/// crate's entry in the catalogue `configs/fmus.toml`).
/// Any change to the interface shows up as a diff to review; after reviewing, regenerate with
/// `scripts/update-golden`.
#[cfg(test)]
mod golden {
    use super::AmbFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use fmi2_export::instance::define;
    use std::path::Path;

    #[test]
    fn model_description_equals_the_golden_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<AmbFmu>(&root, env!("CARGO_PKG_NAME"));
        let golden = std::fs::read_to_string(root.join("modelDescription/amb.xml")).unwrap();
        // The default binary with no resources has the same variables; only the digest of the
        // description (and so the GUID) differs.
        let (default, _) = define::<AmbFmu>(None).unwrap();
        assert!(!default.xml.contains("VendorAnnotations") && golden.contains("VendorAnnotations"));
        let variables = |xml: &str| xml[xml.find("<ModelVariables>").unwrap()..].to_string();
        assert_eq!(variables(&default.xml), variables(&golden));
    }
}
