//! The `rotor` FMU: the flexible rotor of a rotor description file (SPEC.md sections 2, 3, 12).
//!
//! One generic binary; the exporter writes the modelDescription from the description (its
//! `[model]` table) and puts the description into `resources/`. Ports, named after the stations:
//! inputs `<station>.Fz`, `<station>.Fy` (force on the rotor) for every station that is not a
//! pure sensor, `Omega`, and `<disk>.eps`, `<disk>.eps_phase` for every named disk (a step in
//! `eps` is a mass loss), and the housing motion `base.rz`, `base.ry` [m], `base.vz`, `base.vy`
//! [m/s]; outputs `<station>.rz`, `.ry`, `.vz`, `.vy` for every station, relative to the housing,
//! and the rotor angle `phi`.
//!
//! Base motion (2.50)-(2.53): the rotor is integrated in absolute coordinates; the linear bearings
//! of the description act on the displacement relative to the housing, so the housing motion
//! enters as the force `K_b u_b + D_b v_b`, and every output is the absolute motion minus the
//! housing's. The housing velocity is an input of its own rather than a difference of
//! displacements, so a master that knows it (a shaker, a ship model) passes it exactly.
//! Housing rotations are not modelled. The outputs of a station depend on the housing inputs
//! directly (`rz - base.rz`), and ModelStructure says so; everything else is a state.
//!
//! Auxiliary bearings listed in `[[model.contacts]]` are integrated inside `fmi2DoStep`
//! (`rotorsim::rotor::contact_stepper`, docs/CONTACT.md "Contact inside the rotor FMU"): their
//! stations get the outputs `<station>.Fcz`, `.Fcy`, `.Fr`, `.in_contact`; a step the contact
//! scheme cannot complete returns fmi2Discard with the reason and keeps the last good state.
//! Without contacts the interface and the stepping are those of the linear rotor.
//!
//! Integration: `rotorsim::rotor::reduced::RotorStepper`, exact for inputs held over the step
//! (and for the unbalance force rotating with the rotor at the held speed). While `Omega`
//! changes from step to step, the step matrices come from a table over `|Omega| <= Omega_max`
//! (within 1e-9 of the exact ones; see the stepper's cache policy). The angular
//! acceleration in the unbalance force is the speed change of the previous step divided by its
//! length. Not modelled: housing rotations, gravity (apply it as a station force).

use fmi2_export::{BooleanVar, Decl, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use rotorsim::rotor::contact_stepper::{contacts_of, ContactRotorStepper, EventTrack, StepInputs};
use rotorsim::rotor::config::{Role, RotorConfig};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::model::BASE_MOTION;
use rotorsim::rotor::RotorModel;
use rotorsim::linalg::PanelMatrix;

struct StationIo {
    /// The mode-shape rows of the station's r_z and r_y, contiguous (`[rz; ry]`, 2N): the
    /// modal force of a station force and the station motion from the modal state.
    shape: Vec<f64>,
    force: Option<(RealVar, RealVar)>,
    outputs: [RealVar; 4],
}


/// Unbalance of one disk: inputs when the disk is named, constants otherwise.
enum Eccentricity {
    Inputs { eps: RealVar, phase: RealVar },
    Fixed { eps: f64, phase: f64 },
}

/// Outputs of an auxiliary bearing integrated inside the FMU (`[[model.contacts]]`).
struct ContactIo {
    fcz: RealVar,
    fcy: RealVar,
    fr: RealVar,
    in_contact: BooleanVar,
}

struct DiskIo {
    mass: f64,
    eccentricity: Eccentricity,
}

/// The longest step, in radians of the fastest mode or of the spin (see `do_step`).
const MAX_PHASE_PER_STEP: f64 = 4096.0;
/// The longest step during a speed ramp, as h Omega_max in radians (see `do_step`): about a
/// second of work on the disk, a step of 64 ms at the default Omega_max.
const MAX_RUN_UP_TABLE_SPAN: f64 = 64.0;

pub struct RotorFmu {
    stepper: ContactRotorStepper,
    contacts: Vec<ContactIo>,
    stations: Vec<StationIo>,
    disks: Vec<DiskIo>,
    omega: RealVar,
    omega_max: RealVar,
    phi: RealVar,
    /// Housing motion inputs in the order of `BASE_MOTION` and their modal forces per unit.
    base: [RealVar; 4],
    base_modal: [Vec<f64>; 4],
    /// Speed and length of the previous step (for the angular acceleration); NaN before the first.
    previous_omega: f64,
    previous_step: f64,
    /// Largest natural frequency of the retained modes [rad/s] (for the step limit of `do_step`).
    fastest_mode: f64,
    modal_force: Vec<f64>,
    unbalance: Vec<(f64, f64)>,
    /// Station shapes (2S x N): row `2 i` (`2 i + 1`) is the r_z (r_y) of station `i` in each
    /// mode, in the panel layout of the products.
    station_shapes: PanelMatrix,
    /// Scratch: station displacements then velocities (`[rz, ry]` per station).
    motion: Vec<f64>,
}

impl std::fmt::Debug for RotorFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RotorFmu({} modes, {} stations, {} disks)", self.stepper.linear.rotor.modes, self.stations.len(), self.disks.len())
    }
}

fn describe_role(role: Role) -> &'static str {
    match role {
        Role::Amb => "magnetic bearing",
        Role::Sensor => "sensor",
        Role::Aux => "auxiliary bearing",
        Role::Load => "load",
        Role::Disk => "disk",
    }
}

impl RotorFmu {
    fn write_outputs(&mut self, v: &mut Values) {
        let housing = self.base.map(|b| v[b]);
        let (eta, rate) = self.stepper.linear.state().split_at(self.stepper.linear.rotor.modes);
        // All station displacements and velocities at once: two products with the station
        // shapes, instead of one short dot product per output.
        let count = 2 * self.stations.len();
        let (displacement, velocity) = self.motion.split_at_mut(count);
        self.station_shapes.mul_vec(0, eta, displacement, 1.0, false);
        self.station_shapes.mul_vec(0, rate, velocity, 1.0, false);
        for (i, s) in self.stations.iter().enumerate() {
            let motion = [displacement[2 * i], displacement[2 * i + 1], velocity[2 * i], velocity[2 * i + 1]];
            for ((var, value), base) in s.outputs.iter().zip(motion).zip(housing) {
                v[*var] = value - base;
            }
        }
        v[self.phi] = self.stepper.linear.angle;
        for (io, force) in self.contacts.iter().zip(&self.stepper.forces) {
            v[io.fcz] = force.on_rotor[0];
            v[io.fcy] = force.on_rotor[1];
            v[io.fr] = force.radial;
            v[io.in_contact] = force.in_contact;
        }
    }

    fn housing(&self, v: &Values) -> [f64; 4] {
        self.base.map(|b| v[b])
    }
}

impl Model for RotorFmu {
    type Config = RotorConfig;
    const MODEL_IDENTIFIER: &'static str = "rotor";

    fn info(_: &RotorConfig) -> ModelInfo {
        ModelInfo {
            model_name: "Flexible rotor".into(),
            model_identifier: Self::MODEL_IDENTIFIER,
            description: "Flexible rotor finite-element model (Timoshenko beams, rigid disks, linear bearings, gyroscopics, \
                          internal damping), modally reduced on the Omega = 0 basis with speed-dependent reduced matrices and \
                          integrated exactly over each communication step. Forces are those acting on the rotor; displacements \
                          are relative to the housing."
                .into(),
            version: env!("CARGO_PKG_VERSION"),
            default_step: 1.0 / 8192.0,
            default_stop: 1.0,
            description_digest: None,
        }
    }

    fn declare(config: &RotorConfig) -> Result<(VariableTable, Self), String> {
        let model = RotorModel::assemble(config)?;
        let reduced = ReducedRotor::new(&model, Reduction::from_config(config))?;
        let stepper = RotorStepper::new(reduced);
        let contact_models = contacts_of(config, &model)?;
        let mut t = TableBuilder::new();
        let omega = t.real(Decl::input("Omega", "Rotor speed; positive turns the rotor from +z towards +y").unit("rad/s").display("rpm").start(0.0));
        let omega_max = t.real(
            Decl::parameter(
                "Omega_max",
                "Largest |Omega| of the run-up table: a changing speed within it steps as fast as a fixed one; beyond it each step computes its own matrices (slow); 0 switches the table off",
            )
            .unit("rad/s")
            .display("rpm")
            .start(1000.0)
            .range(0.0, 1e5),
        );
        let mut disks = Vec::new();
        for (d, u) in config.disks.iter().zip(&model.unbalances) {
            let eccentricity = match &d.name {
                Some(name) => Eccentricity::Inputs {
                    eps: t.real(
                        Decl::input(&format!("{name}.eps"), "Unbalance eccentricity of the disk's centre of mass (a step is a mass loss)")
                            .unit("m")
                            .display("um")
                            .start(u.eps),
                    ),
                    phase: t.real(
                        Decl::input(&format!("{name}.eps_phase"), "Angle of the eccentricity from +z at phi = 0, in the spin sense")
                            .unit("rad")
                            .display("deg")
                            .start(u.eps_phase),
                    ),
                },
                None => Eccentricity::Fixed { eps: u.eps, phase: u.eps_phase },
            };
            disks.push(DiskIo { mass: u.mass, eccentricity });
        }
        let mut stations = Vec::new();
        for s in &model.stations {
            let role = config.stations.iter().find(|c| c.name == s.name).map(|c| c.role).unwrap_or(s.role);
            let force = (role != Role::Sensor).then(|| {
                let what = describe_role(role);
                (
                    t.real(Decl::input(&format!("{}.Fz", s.name), &format!("Force on the rotor along z at the {what} (node {})", s.node)).unit("N").start(0.0)),
                    t.real(Decl::input(&format!("{}.Fy", s.name), &format!("Force on the rotor along y at the {what} (node {})", s.node)).unit("N").start(0.0)),
                )
            });
            stations.push((s.clone(), force));
        }
        let base_what = ["Housing displacement along z", "Housing displacement along y", "Housing velocity along z", "Housing velocity along y"];
        let base_units = [("m", "um"), ("m", "um"), ("m/s", "mm/s"), ("m/s", "mm/s")];
        let base: [RealVar; 4] = std::array::from_fn(|k| {
            let (unit, display) = base_units[k];
            t.real(Decl::input(&format!("base.{}", BASE_MOTION[k]), &format!("{} (absolute; the outputs are relative to it)", base_what[k])).unit(unit).display(display).start(0.0))
        });
        let modes = stepper.rotor.modes;
        let base_modal = model.base_influence.clone().map(|influence| {
            let mut modal = vec![0.0; modes];
            for (dof, f) in influence.iter().enumerate().filter(|(_, f)| **f != 0.0) {
                stepper.add_force(dof, *f, &mut modal);
            }
            modal
        });
        let mut io = Vec::new();
        for (s, force) in stations {
            let out = |t: &mut TableBuilder, q: &str, unit: &str, display: &str, what: &str, housing: &str| {
                t.real(
                    Decl::output(&format!("{}.{q}", s.name), &format!("{what} at station {} (node {}), relative to the housing", s.name, s.node))
                        .unit(unit)
                        .display(display)
                        .feedthrough(&[housing])
                        .initially_depends_on(&[housing]),
                )
            };
            let outputs = [
                out(&mut t, "rz", "m", "um", "Displacement along z", "base.rz"),
                out(&mut t, "ry", "m", "um", "Displacement along y", "base.ry"),
                out(&mut t, "vz", "m/s", "mm/s", "Velocity along z", "base.vz"),
                out(&mut t, "vy", "m/s", "mm/s", "Velocity along y", "base.vy"),
            ];
            let mut shape = vec![0.0; 2 * modes];
            stepper.add_force(s.rz, 1.0, &mut shape[..modes]);
            stepper.add_force(s.ry, 1.0, &mut shape[modes..]);
            io.push(StationIo { shape, force, outputs });
        }
        let phi = t.real(Decl::output("phi", "Rotor angle, the integral of Omega from 0").unit("rad").initially_depends_on::<&str>(&[]));
        // Contact outputs last, so that a rotor without contacts keeps its interface.
        let housing_position = ["base.rz", "base.ry"];
        let housing_motion = ["base.rz", "base.ry", "base.vz", "base.vy"];
        let contacts = config
            .contacts
            .iter()
            .map(|c| {
                let node = model.station(&c.station).map_or(0, |s| s.node);
                // Functions of the state and of the held housing motion (the rings move with
                // the housing); friction also of the spin (slip 2.19).
                let real = |t: &mut TableBuilder, q: &str, what: &str, inputs: &[&str]| {
                    t.real(
                        Decl::output(&format!("{}.{q}", c.station), &format!("{what} (auxiliary bearing at node {node}, integrated inside the FMU)"))
                            .unit("N")
                            .feedthrough(inputs)
                            .initially_depends_on(inputs),
                    )
                };
                let with_spin = ["Omega", "base.rz", "base.ry", "base.vz", "base.vy"];
                ContactIo {
                    fcz: real(&mut t, "Fcz", "Contact force on the rotor along z, the negated (2.21)", &with_spin),
                    fcy: real(&mut t, "Fcy", "Contact force on the rotor along y, the negated (2.21)", &with_spin),
                    fr: real(&mut t, "Fr", "Radial contact force F_cr >= 0 (2.17 or the penalty law, with damping)", &housing_motion),
                    in_contact: t.boolean(
                        // Boolean: FMI 2.0 allows `continuous` only for Reals.
                        Decl::output(&format!("{}.in_contact", c.station), "Journal beyond the clearance circle: |r - r^AJ| > s_c")
                            .discrete()
                            .feedthrough(&housing_position)
                            .initially_depends_on(&housing_position),
                    ),
                }
            })
            .collect();
        let unbalance = vec![(0.0, 0.0); disks.len()];
        let count = 2 * io.len();
        let station_shapes = PanelMatrix::from_fn(count, modes, |r, k| io[r / 2].shape[(r % 2) * modes + k]);
        Ok((
            t.build(),
            RotorFmu {
                fastest_mode: stepper.rotor.frequencies.iter().fold(0.0f64, |m, &w| m.max(w.abs())),
                stepper: ContactRotorStepper::new(stepper, contact_models),
                contacts,
                stations: io,
                disks,
                omega,
                omega_max,
                phi,
                base,
                base_modal,
                previous_omega: f64::NAN,
                previous_step: f64::NAN,
                modal_force: vec![0.0; modes],
                unbalance,
                station_shapes,
                motion: vec![0.0; 2 * count],
            },
        ))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        // At rest in the undeformed position, angle 0.
        let zero = vec![0.0; self.stepper.linear.state().len()];
        self.stepper.linear.set_state(&zero);
        self.stepper.linear.angle = 0.0;
        self.stepper.linear.set_speed_table(v[self.omega_max]);
        self.stepper.linear.set_previous_speed(f64::NAN);
        self.previous_omega = f64::NAN;
        self.previous_step = f64::NAN;
        self.stepper.contact_work = 0.0;
        self.stepper.impulse.iter_mut().for_each(|i| *i = [0.0; 2]);
        self.stepper.reset_tracks();
        self.stepper.update_forces(v[self.omega], self.housing(v))?;
        self.write_outputs(v);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        // The contact force depends on the housing inputs (the rings move with it).
        if !self.contacts.is_empty() {
            self.stepper.update_forces(v[self.omega], self.housing(v))?;
        }
        self.write_outputs(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _time: f64, step: f64) -> Result<(), StepError> {
        let omega = v[self.omega];
        // Refused before anything changes: the contact check splits a step into up to 2^30
        // chunks and a matrix exponential of h = 1e308 overflows, so a huge h from a careless
        // master never returned (h = 300 s took 12 s). 2^12 rad of the fastest motion is 650 periods.
        let fastest = self.fastest_mode.max(omega.abs());
        if step * fastest > MAX_PHASE_PER_STEP {
            return Err(StepError::Discard(format!(
                "h = {step} s covers {:e} rad of the fastest motion ({fastest:e} rad/s), more than the {MAX_PHASE_PER_STEP:e} rad one step may take",
                step * fastest
            )));
        }
        // During a ramp the stepper builds a run-up table for this h, with a number of grid
        // speeds proportional to h Omega_max (about 16 s of work per second of h on the disk at the
        // default 1000 rad/s): h = 1 s took longer than the fuzz's 20 s hang limit.
        let omega_max = v[self.omega_max];
        let ramp = !self.previous_omega.is_nan() && self.previous_omega.to_bits() != omega.to_bits();
        if ramp && omega.abs() <= omega_max && step * omega_max > MAX_RUN_UP_TABLE_SPAN {
            return Err(StepError::Discard(format!(
                "during a speed ramp, h = {step} s times Omega_max = {omega_max} rad/s is {:e} rad, more than the {MAX_RUN_UP_TABLE_SPAN} rad \
                 the run-up table is built for: take shorter steps or set Omega_max = 0",
                step * omega_max
            )));
        }
        self.modal_force.iter_mut().for_each(|f| *f = 0.0);
        for s in &self.stations {
            if let Some((fz, fy)) = s.force {
                let (fz, fy) = (v[fz], v[fy]);
                // Most station forces are zero in a closed loop (free disks, loads): adding
                // their zero modal force would change nothing but the sign of a zero.
                if fz == 0.0 && fy == 0.0 {
                    continue;
                }
                let (z, y) = s.shape.split_at(self.modal_force.len());
                for ((f, a), b) in self.modal_force.iter_mut().zip(z).zip(y) {
                    *f += a * fz + b * fy;
                }
            }
        }
        for (input, modal) in self.base.iter().zip(&self.base_modal) {
            let motion = v[*input];
            if motion != 0.0 {
                self.modal_force.iter_mut().zip(modal).for_each(|(f, m)| *f += motion * m);
            }
        }
        for (slot, d) in self.unbalance.iter_mut().zip(&self.disks) {
            let (eps, phase) = match d.eccentricity {
                Eccentricity::Inputs { eps, phase } => (v[eps], v[phase]),
                Eccentricity::Fixed { eps, phase } => (eps, phase),
            };
            *slot = (d.mass * eps, phase);
        }
        let omega_dot = if self.previous_omega.is_nan() { 0.0 } else { (omega - self.previous_omega) / self.previous_step };
        // On failure the stepper keeps the last good state (preallocated copies, no allocation).
        let inputs = StepInputs { omega, omega_dot, modal_force: &self.modal_force, unbalance: &self.unbalance, housing: self.base.map(|b| v[b]) };
        self.stepper.step(step, inputs).map_err(StepError::Discard)?;
        self.previous_omega = omega;
        self.previous_step = step;
        self.write_outputs(v);
        Ok(())
    }

    fn state_len(&self) -> usize {
        // Modal state, angle, previous speed and step; with contacts also the contact work and
        // impulses (bookkeeping only) and what the event location keeps of the last kicks (so a
        // restored run continues exactly as the original).
        let bookkeeping = if self.contacts.is_empty() { 0 } else { 1 + (2 + EventTrack::LEN) * self.contacts.len() };
        self.stepper.linear.state().len() + 3 + bookkeeping
    }

    fn save_state(&self, out: &mut [f64]) {
        let n = self.stepper.linear.state().len();
        out[..n].copy_from_slice(self.stepper.linear.state());
        out[n] = self.stepper.linear.angle;
        out[n + 1] = self.previous_omega;
        out[n + 2] = self.previous_step;
        if !self.contacts.is_empty() {
            out[n + 3] = self.stepper.contact_work;
            let count = self.contacts.len();
            for (slot, impulse) in out[n + 4..].chunks_exact_mut(2).zip(&self.stepper.impulse) {
                slot.copy_from_slice(impulse);
            }
            for (slot, track) in out[n + 4 + 2 * count..].chunks_exact_mut(EventTrack::LEN).zip(&self.stepper.tracks) {
                track.save(slot);
            }
        }
    }

    fn restore_state(&mut self, v: &Values, state: &[f64]) -> Result<(), String> {
        let n = self.stepper.linear.state().len();
        if !state[..n + 1].iter().all(|x| x.is_finite()) {
            return Err("non-finite rotor state".into());
        }
        // Before the first step both are NaN; after it, a finite speed and a positive step.
        let (previous_omega, previous_step) = (state[n + 1], state[n + 2]);
        if !(previous_omega.is_nan() && previous_step.is_nan() || previous_omega.is_finite() && previous_step > 0.0 && previous_step.is_finite()) {
            return Err(format!("inconsistent previous step in the rotor state: Omega = {previous_omega}, h = {previous_step}"));
        }
        let tracks_at = n + 4 + 2 * self.contacts.len();
        if !self.contacts.is_empty() {
            if let Some(Err(e)) = state[tracks_at..].chunks_exact(EventTrack::LEN).map(EventTrack::restore).find(|t| t.is_err()) {
                return Err(e);
            }
        }
        self.stepper.linear.set_state(&state[..n]);
        self.stepper.linear.angle = state[n];
        // The stepper tells a ramp from a fixed speed by the previous speed: restore it too, so
        // the continuation takes the same path (table or exact) as the original run.
        self.stepper.linear.set_previous_speed(previous_omega);
        self.previous_omega = state[n + 1];
        self.previous_step = state[n + 2];
        if !self.contacts.is_empty() {
            self.stepper.contact_work = state[n + 3];
            for (track, slot) in self.stepper.tracks.iter_mut().zip(state[tracks_at..].chunks_exact(EventTrack::LEN)) {
                *track = EventTrack::restore(slot)?;
            }
            for (impulse, slot) in self.stepper.impulse.iter_mut().zip(state[n + 4..].chunks_exact(2)) {
                impulse.copy_from_slice(slot);
            }
            self.stepper.update_forces(v[self.omega], self.housing(v))?;
        }
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::RotorFmu);

#[cfg(test)]
mod golden {
    use super::RotorFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use fmi2_export::instance::define;
    use std::path::Path;

    /// The reviewed golden modelDescription of the default rotor FMUs (the crate's entries in the
    /// catalogue `configs/fmus.toml`); regenerate with `scripts/update-golden` after reviewing the
    /// diff.
    #[test]
    fn model_descriptions_equal_the_golden_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<RotorFmu>(&root, env!("CARGO_PKG_NAME"));
    }

    /// configs/rig-contact.toml is configs/rig.toml (generated by scripts/calibrate_rig.py)
    /// verbatim plus the contact table: regenerating rig.toml must be copied over.
    #[test]
    fn the_rig_with_contact_is_the_rig_plus_its_contact_table() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let rig = std::fs::read_to_string(root.join("configs/rig.toml")).unwrap();
        let with_contact = std::fs::read_to_string(root.join("configs/rig-contact.toml")).unwrap();
        let rest = with_contact.strip_prefix(&rig).expect("rig-contact.toml starts with rig.toml verbatim");
        let extra: toml::Table = toml::from_str(rest).unwrap();
        assert_eq!(extra.keys().collect::<Vec<_>>(), ["model"]);
        let model = extra["model"].as_table().unwrap();
        assert_eq!(model.keys().collect::<Vec<_>>(), ["contacts"], "only [[model.contacts]] is added");
        let a = rotorsim::rotor::RotorConfig::from_toml(&rig).unwrap();
        let b = rotorsim::rotor::RotorConfig::from_toml(&with_contact).unwrap();
        assert_eq!(rotorsim::rotor::RotorConfig { contacts: Vec::new(), ..b.clone() }, a);
        assert_eq!((b.contacts[0].station.as_str(), b.contacts[0].clearance), ("nde", 0.825e-3));
        assert_eq!(b.stations.iter().find(|s| s.name == "nde").unwrap().node, 15);
    }

    #[test]
    fn a_rotor_fmu_needs_a_description() {
        let err = define::<RotorFmu>(None).unwrap_err();
        assert!(err.contains("no mass"), "{err}");
    }
}
