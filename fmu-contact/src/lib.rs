//! The `contact` FMU: one auxiliary bearing (SPEC.md section 6, thesis 2.2.4).
//!
//! A thin mapping of FMU variables onto [`rotorsim::contact`]; all physics lives there.
//! Inputs `rz`, `ry` (journal displacement at the contact station, relative to the housing),
//! `vz`, `vy` (its velocity), `Omega` (spin); outputs `Fz`, `Fy` (force on the rotor), `Fr`
//! (radial contact force) and `in_contact`. The FMU has no state: its outputs are an algebraic
//! map of the current inputs (direct feedthrough, declared in ModelStructure), recomputed
//! whenever an input is set.

use fmi2_export::{BooleanVar, Decl, IntegerVar, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use rotorsim::contact::{hysteretic_damping_for_restitution, Contact, ContactParameters, RadialLaw, DEFAULT_IMPACT_SPEED, THESIS_RESTITUTION};

/// Value handles of every variable, in declaration order.
#[derive(Clone, Copy, Debug)]
struct Vars {
    clearance: RealVar,
    rz_aj: RealVar,
    ry_aj: RealVar,
    r_s: RealVar,
    mu: RealVar,
    v_eps: RealVar,
    law: IntegerVar,
    e_modulus: RealVar,
    nu: RealVar,
    l_aj: RealVar,
    k_c: RealVar,
    n_c: RealVar,
    beta: RealVar,
    v_impact: RealVar,
    d_c: RealVar,
    alpha_c: RealVar,
    rz: RealVar,
    ry: RealVar,
    vz: RealVar,
    vy: RealVar,
    omega: RealVar,
    fz: RealVar,
    fy: RealVar,
    fr: RealVar,
    in_contact: BooleanVar,
}

#[derive(Debug)]
pub struct ContactFmu {
    vars: Vars,
    contact: Contact,
}

/// Law selector values of the `law` parameter.
const KEOGH_COLE: i32 = 1;
const LINEAR: i32 = 2;
const HUNT_CROSSLEY: i32 = 3;
/// Defaults of the penalty laws (used only when `law` selects them): the Keogh-Cole law's
/// secant stiffness at 10 um penetration, 10.6 kN / 10 um ~ 1e9 N/m, and the Hertzian 3/2.
const DEFAULT_PENALTY_STIFFNESS: f64 = 1e9;
const DEFAULT_HUNT_CROSSLEY_EXPONENT: f64 = 1.5;

const PARAMETERS: &[&str] =
    &["clearance", "rz_AJ", "ry_AJ", "R_s", "mu", "v_eps", "law", "E", "nu", "l_AJ", "k_c", "n_c", "beta", "v_impact", "d_c"];
const INPUTS: &[&str] = &["rz", "ry", "vz", "vy", "Omega"];

fn declare_table() -> (VariableTable, Vars) {
    let rig = ContactParameters::rig_nde();
    let RadialLaw::KeoghCole { e_modulus, poisson, length } = rig.law else { unreachable!("the default law is Keogh-Cole") };
    let mut t = TableBuilder::new();
    let clearance = t.real(
        Decl::parameter("clearance", "Radial clearance s_c between journal and auxiliary bearing (thesis 2.2.4)")
            .unit("m")
            .display("mm")
            .start(rig.clearance)
            .range(1e-7, 0.1),
    );
    let rz_aj = t.real(
        Decl::parameter("rz_AJ", "Bearing centre offset r_z^AJ from the housing datum (eccentric bearing, 2.18)").unit("m").display("mm").start(0.0).range(-0.1, 0.1),
    );
    let ry_aj = t.real(
        Decl::parameter("ry_AJ", "Bearing centre offset r_y^AJ from the housing datum (eccentric bearing, 2.18)").unit("m").display("mm").start(0.0).range(-0.1, 0.1),
    );
    let r_s = t.real(Decl::parameter("R_s", "Journal radius R_s of the slip velocity (2.19)").unit("m").display("mm").start(rig.journal_radius).range(1e-4, 10.0));
    let mu = t.real(Decl::parameter("mu", "Coulomb friction coefficient (2.20)").unit("1").start(rig.mu).range(0.0, 10.0));
    let v_eps = t.real(
        Decl::parameter("v_eps", "Friction regularisation speed: sgn(v_rel) of (2.20) is tanh(v_rel/v_eps)").unit("m/s").display("mm/s").start(rig.v_eps).range(1e-9, 10.0),
    );
    let law = t.integer(
        Decl::parameter("law", "Radial force law: 1 Keogh-Cole line contact (2.17), 2 linear penalty k_c u, 3 Hunt-Crossley k_c u^n_c")
            .start(KEOGH_COLE)
            .range(1.0, 3.0),
    );
    let e = t.real(Decl::parameter("E", "Young's modulus of journal and bearing (law 1, eq. 2.17)").unit("Pa").display("GPa").start(e_modulus).range(1e6, 1e13));
    let nu = t.real(Decl::parameter("nu", "Poisson's ratio of journal and bearing (law 1, eq. 2.17)").unit("1").start(poisson).range(-0.99, 0.49));
    let l_aj = t.real(Decl::parameter("l_AJ", "Axial length of the contact patch (law 1, eq. 2.17)").unit("m").display("mm").start(length).range(1e-5, 10.0));
    let k_c = t.real(
        Decl::parameter("k_c", "Penalty stiffness (laws 2 and 3; for law 3 in N/m^n_c)").unit("N/m").start(DEFAULT_PENALTY_STIFFNESS).range(1e-3, 1e20),
    );
    let n_c = t.real(Decl::parameter("n_c", "Hunt-Crossley exponent (law 3)").unit("1").start(DEFAULT_HUNT_CROSSLEY_EXPONENT).range(1.0, 10.0));
    let beta = t.real(
        Decl::parameter("beta", "Coefficient of restitution realised by the hysteretic damping at speed v_impact (thesis chapter 4: 0.98)")
            .unit("1")
            .start(THESIS_RESTITUTION)
            .range(1e-3, 1.0),
    );
    let v_impact = t.real(
        Decl::parameter("v_impact", "Radial impact speed at which the restitution is beta").unit("m/s").display("mm/s").start(DEFAULT_IMPACT_SPEED).range(1e-6, 100.0),
    );
    let d_c = t.real(Decl::parameter("d_c", "Viscous contact damping, F_r += d_c du/dt (0: off)").unit("N.s/m").start(0.0).range(0.0, 1e12));
    let alpha_c = t.real(
        Decl::calculated("alpha_c", "Hysteretic damping of F_r = F_el(u) (1 + alpha_c du/dt) + d_c du/dt, exact for beta at v_impact")
            .unit("s/m")
            .initially_depends_on(&["beta", "v_impact"]),
    );
    let rz = t.real(Decl::input("rz", "Journal displacement along z at the contact station, relative to the housing").unit("m").display("mm").start(0.0));
    let ry = t.real(Decl::input("ry", "Journal displacement along y at the contact station, relative to the housing").unit("m").display("mm").start(0.0));
    let vz = t.real(Decl::input("vz", "Journal velocity along z, relative to the housing").unit("m/s").display("mm/s").start(0.0));
    let vy = t.real(Decl::input("vy", "Journal velocity along y, relative to the housing").unit("m/s").display("mm/s").start(0.0));
    let omega = t.real(Decl::input("Omega", "Rotor speed (slip velocity 2.19)").unit("rad/s").display("rpm").start(0.0));
    let knowns: Vec<&str> = PARAMETERS.iter().chain(INPUTS).copied().collect();
    let all_inputs = INPUTS;
    let radial_inputs = &["rz", "ry", "vz", "vy"];
    let fz = t.real(
        Decl::output("Fz", "Contact force on the rotor along z (normal and friction, the negated (2.21))").unit("N").feedthrough(all_inputs).initially_depends_on(&knowns),
    );
    let fy = t.real(
        Decl::output("Fy", "Contact force on the rotor along y (normal and friction, the negated (2.21))").unit("N").feedthrough(all_inputs).initially_depends_on(&knowns),
    );
    let fr = t.real(
        Decl::output("Fr", "Radial contact force F_cr >= 0 (2.17 or the penalty law, with damping)")
            .unit("N")
            .feedthrough(radial_inputs)
            .initially_depends_on(&knowns),
    );
    let in_contact = t.boolean(
        // Boolean: FMI 2.0 allows `continuous` only for Reals.
        Decl::output("in_contact", "Journal beyond the clearance circle: |r - r^AJ| > s_c")
            .discrete()
            .feedthrough(&["rz", "ry"])
            .initially_depends_on(&["clearance", "rz_AJ", "ry_AJ", "rz", "ry"]),
    );
    let vars = Vars {
        clearance,
        rz_aj,
        ry_aj,
        r_s,
        mu,
        v_eps,
        law,
        e_modulus: e,
        nu,
        l_aj,
        k_c,
        n_c,
        beta,
        v_impact,
        d_c,
        alpha_c,
        rz,
        ry,
        vz,
        vy,
        omega,
        fz,
        fy,
        fr,
        in_contact,
    };
    (t.build(), vars)
}

impl ContactFmu {
    fn parameters(&self, v: &Values) -> Result<ContactParameters, String> {
        let h = &self.vars;
        let law = match v[h.law] {
            KEOGH_COLE => RadialLaw::KeoghCole { e_modulus: v[h.e_modulus], poisson: v[h.nu], length: v[h.l_aj] },
            LINEAR => RadialLaw::Linear { stiffness: v[h.k_c] },
            HUNT_CROSSLEY => RadialLaw::HuntCrossley { stiffness: v[h.k_c], exponent: v[h.n_c] },
            other => return Err(format!("law = {other}: must be 1 (Keogh-Cole), 2 (linear) or 3 (Hunt-Crossley)")),
        };
        Ok(ContactParameters {
            clearance: v[h.clearance],
            centre: [v[h.rz_aj], v[h.ry_aj]],
            journal_radius: v[h.r_s],
            mu: v[h.mu],
            v_eps: v[h.v_eps],
            law,
            alpha_c: hysteretic_damping_for_restitution(v[h.beta], v[h.v_impact]),
            d_c: v[h.d_c],
        })
    }

    /// The algebraic map inputs -> outputs. Allocates only when refusing non-finite inputs.
    fn write_outputs(&self, v: &mut Values) -> Result<(), String> {
        let h = self.vars;
        let force = self.contact.force([v[h.rz], v[h.ry]], [v[h.vz], v[h.vy]], v[h.omega]).map_err(|e| e.to_string())?;
        v[h.fz] = force.on_rotor[0];
        v[h.fy] = force.on_rotor[1];
        v[h.fr] = force.radial;
        v[h.in_contact] = force.in_contact;
        Ok(())
    }
}

impl Model for ContactFmu {
    type Config = ();
    const MODEL_IDENTIFIER: &'static str = "contact";

    fn info(_: &()) -> ModelInfo {
        ModelInfo {
            model_name: "Auxiliary bearing contact".into(),
            model_identifier: Self::MODEL_IDENTIFIER,
            description: "Auxiliary bearing contact (thesis 2.2.4): radial force from the Keogh-Cole line contact (2.17), solved \
                          by safeguarded Newton, or a linear / Hunt-Crossley penalty, with hysteretic damping designed for a \
                          restitution beta; contact angle (2.18), slip (2.19), Coulomb friction (2.20) regularised by \
                          tanh(v_rel/v_eps); force on the rotor, the negated (2.21). No state: the outputs are an algebraic map \
                          of the inputs (direct feedthrough). The contact stiffness (~1e9 N/m) makes the coupled loop \
                          stiff. Stability of an explicit coupling needs h << 2/omega_c, omega_c = sqrt(k_c/m) with m the \
                          apparent mass at the contact (1.2e4 rad/s on the rig's non-driven end, 8.7 kg with 20 modes; \
                          5.0e3 rad/s for the 50 kg disk system, at 10 um penetration): 1.7e-4 s and 4.0e-4 s. A \
                          zero-order-hold coupling also injects energy, multiplying each rebound speed by about \
                          exp(pi h omega_c / 4): the designed restitution beta = 0.98 holds within 10 % of its loss only \
                          for h <= 0.0025/omega_c = 2e-7 s (rig), 5e-7 s (disk). Contact at coarser steps belongs inside \
                          the rotor FMU with sub-steps (docs/CONTACT.md)."
                .into(),
            version: env!("CARGO_PKG_VERSION"),
            default_step: 2e-7,
            default_stop: 1.0,
            description_digest: None,
        }
    }

    fn declare(_: &()) -> Result<(VariableTable, Self), String> {
        let (table, vars) = declare_table();
        let contact = Contact::new(ContactParameters::rig_nde()).map_err(|e| e.to_string())?;
        Ok((table, ContactFmu { vars, contact }))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let params = self.parameters(v)?;
        v[self.vars.alpha_c] = params.alpha_c;
        self.contact = Contact::new(params).map_err(|e| e.to_string())?;
        self.write_outputs(v)
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        self.write_outputs(v)
    }

    fn do_step(&mut self, v: &mut Values, _time: f64, _step: f64) -> Result<(), StepError> {
        // Nothing to integrate: the outputs at t + h are the map of the inputs held over the step.
        self.write_outputs(v).map_err(StepError::Error)
    }

    fn state_len(&self) -> usize {
        0
    }

    fn save_state(&self, _out: &mut [f64]) {}

    fn restore_state(&mut self, v: &Values, _state: &[f64]) -> Result<(), String> {
        self.contact = Contact::new(self.parameters(v)?).map_err(|e| e.to_string())?;
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::ContactFmu);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::instance::define;

    #[test]
    fn default_description_declares_the_feedthrough() {
        let (definition, _) = define::<ContactFmu>(None).unwrap();
        let xml = &definition.xml;
        assert!(xml.contains("modelIdentifier=\"contact\""));
        assert_eq!(definition.table.variables().len(), 25);
        let index = |name: &str| definition.table.index_of(name).unwrap();
        let inputs = |names: &[&str]| names.iter().map(|n| index(n).to_string()).collect::<Vec<_>>().join(" ");
        let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
        for (output, deps) in [
            ("Fz", inputs(INPUTS)),
            ("Fy", inputs(INPUTS)),
            ("Fr", inputs(&["rz", "ry", "vz", "vy"])),
            ("in_contact", inputs(&["rz", "ry"])),
        ] {
            let entry = format!("<Unknown index=\"{}\" dependencies=\"{deps}\"", index(output));
            assert!(outputs.contains(&entry), "{output}: expected {entry} in {outputs}");
        }
    }

    #[test]
    fn description_file_overrides_are_checked() {
        let ok = "fmu = \"contact\"\n[parameters]\nclearance = 0.8e-3\nlaw = 2\n";
        let (d, _) = define::<ContactFmu>(Some(ok)).unwrap();
        assert!(d.xml.contains("name=\"clearance\"") && d.xml.contains("start=\"8e-4\""), "0.8 mm in exponent form");
        let err = define::<ContactFmu>(Some("fmu = \"contact\"\n[parameters]\nclearance = -1.0\n")).unwrap_err();
        assert!(err.contains("parameters.clearance") && err.contains("-1"), "{err}");
        let err = define::<ContactFmu>(Some("fmu = \"contact\"\n[parameters]\nlaw = 4\n")).unwrap_err();
        assert!(err.contains("law") && err.contains('4'), "{err}");
        let err = define::<ContactFmu>(Some("fmu = \"contact\"\n[parameters]\nmu = \"high\"\n")).unwrap_err();
        assert!(err.contains("mu"), "{err}");
    }
}

/// The reviewed golden modelDescription of the default FMU (`modelDescription/contact.xml`, the
/// crate's entry with a golden file in the catalogue `configs/fmus.toml`).
/// Any change to the interface shows up as a diff to review; after reviewing, regenerate with
/// `scripts/update-golden`.
#[cfg(test)]
mod golden {
    use super::ContactFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use fmi2_export::instance::define;
    use std::path::Path;

    #[test]
    fn model_description_equals_the_golden_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<ContactFmu>(&root, env!("CARGO_PKG_NAME"));
        let golden = std::fs::read_to_string(root.join("modelDescription/contact.xml")).unwrap();
        // The default binary with no resources has the same variables; only the digest of the
        // description (and so the GUID) differs.
        let (default, _) = define::<ContactFmu>(None).unwrap();
        assert!(!default.xml.contains("VendorAnnotations") && golden.contains("VendorAnnotations"));
        let variables = |xml: &str| xml[xml.find("<ModelVariables>").unwrap()..].to_string();
        assert_eq!(variables(&default.xml), variables(&golden));
    }
}
