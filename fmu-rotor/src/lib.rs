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
//! Integration: `rotorsim::rotor::reduced::RotorStepper`, exact for inputs held over the step
//! (and for the unbalance force rotating with the rotor at the held speed). While `Omega`
//! changes from step to step, the step matrices come from a table over `|Omega| <= Omega_max`
//! (within 1e-9 of the exact ones; see the stepper's cache policy). The angular
//! acceleration in the unbalance force is the speed change of the previous step divided by its
//! length. Not modelled: housing rotations, gravity (apply it as a station force).

use fmi2_export::{Decl, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use rotorsim::rotor::config::{Role, RotorConfig};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::model::BASE_MOTION;
use rotorsim::rotor::RotorModel;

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

struct DiskIo {
    mass: f64,
    eccentricity: Eccentricity,
}

pub struct RotorFmu {
    stepper: RotorStepper,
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
    modal_force: Vec<f64>,
    unbalance: Vec<(f64, f64)>,
    backup: Vec<f64>,
    /// Station shapes by mode: entry `k * 2S + 2 i (+1)` is the r_z (r_y) of station `i` in mode
    /// `k`, so each mode's column over all stations is contiguous.
    shapes_by_mode: Vec<f64>,
    /// Scratch: station displacements then velocities (`[rz, ry]` per station).
    motion: Vec<f64>,
}

impl std::fmt::Debug for RotorFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RotorFmu({} modes, {} stations, {} disks)", self.stepper.rotor.modes, self.stations.len(), self.disks.len())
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
        let (eta, rate) = self.stepper.state().split_at(self.stepper.rotor.modes);
        // All station displacements and velocities at once, mode by mode: each mode adds its
        // shape column times its coordinate (contiguous, vectorised), instead of one short dot
        // product per output.
        let count = 2 * self.stations.len();
        let (displacement, velocity) = self.motion.split_at_mut(count);
        displacement.fill(0.0);
        velocity.fill(0.0);
        for (k, column) in self.shapes_by_mode.chunks_exact(count).enumerate() {
            let (q, dq) = (eta[k], rate[k]);
            for ((d, v), c) in displacement.iter_mut().zip(velocity.iter_mut()).zip(column) {
                *d += c * q;
                *v += c * dq;
            }
        }
        for (i, s) in self.stations.iter().enumerate() {
            let motion = [displacement[2 * i], displacement[2 * i + 1], velocity[2 * i], velocity[2 * i + 1]];
            for ((var, value), base) in s.outputs.iter().zip(motion).zip(housing) {
                v[*var] = value - base;
            }
        }
        v[self.phi] = self.stepper.angle;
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
        let unbalance = vec![(0.0, 0.0); disks.len()];
        let count = 2 * io.len();
        let mut shapes_by_mode = vec![0.0; modes * count];
        for (i, s) in io.iter().enumerate() {
            for k in 0..modes {
                shapes_by_mode[k * count + 2 * i] = s.shape[k];
                shapes_by_mode[k * count + 2 * i + 1] = s.shape[modes + k];
            }
        }
        Ok((
            t.build(),
            RotorFmu {
                stepper,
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
                backup: vec![0.0; 2 * modes],
                shapes_by_mode,
                motion: vec![0.0; 2 * count],
            },
        ))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        // At rest in the undeformed position, angle 0.
        let zero = vec![0.0; self.stepper.state().len()];
        self.stepper.set_state(&zero);
        self.stepper.angle = 0.0;
        self.stepper.set_speed_table(v[self.omega_max]);
        self.stepper.set_previous_speed(f64::NAN);
        self.previous_omega = f64::NAN;
        self.previous_step = f64::NAN;
        self.write_outputs(v);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        self.write_outputs(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _time: f64, step: f64) -> Result<(), StepError> {
        let omega = v[self.omega];
        self.modal_force.iter_mut().for_each(|f| *f = 0.0);
        for s in &self.stations {
            if let Some((fz, fy)) = s.force {
                let (fz, fy) = (v[fz], v[fy]);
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
        // Keep the last good state (no allocation: a preallocated copy).
        let saved_angle = self.stepper.angle;
        self.backup.copy_from_slice(self.stepper.state());
        self.stepper.step(omega, omega_dot, step, &self.modal_force, &self.unbalance);
        if !self.stepper.state().iter().all(|x| x.is_finite()) {
            self.stepper.set_state(&self.backup);
            self.stepper.angle = saved_angle;
            return Err(StepError::Discard("the rotor state is no longer finite (inputs far outside the model's range)".into()));
        }
        self.previous_omega = omega;
        self.previous_step = step;
        self.write_outputs(v);
        Ok(())
    }

    fn state_len(&self) -> usize {
        self.stepper.state().len() + 3
    }

    fn save_state(&self, out: &mut [f64]) {
        let n = self.stepper.state().len();
        out[..n].copy_from_slice(self.stepper.state());
        out[n] = self.stepper.angle;
        out[n + 1] = self.previous_omega;
        out[n + 2] = self.previous_step;
    }

    fn restore_state(&mut self, _: &Values, state: &[f64]) -> Result<(), String> {
        let n = self.stepper.state().len();
        if !state[..n + 1].iter().all(|x| x.is_finite()) {
            return Err("non-finite rotor state".into());
        }
        // Before the first step both are NaN; after it, a finite speed and a positive step.
        let (previous_omega, previous_step) = (state[n + 1], state[n + 2]);
        if !(previous_omega.is_nan() && previous_step.is_nan() || previous_omega.is_finite() && previous_step > 0.0 && previous_step.is_finite()) {
            return Err(format!("inconsistent previous step in the rotor state: Omega = {previous_omega}, h = {previous_step}"));
        }
        self.stepper.set_state(&state[..n]);
        self.stepper.angle = state[n];
        // The stepper tells a ramp from a fixed speed by the previous speed: restore it too, so
        // the continuation takes the same path (table or exact) as the original run.
        self.stepper.set_previous_speed(previous_omega);
        self.previous_omega = state[n + 1];
        self.previous_step = state[n + 2];
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::RotorFmu);

#[cfg(test)]
mod golden {
    use super::RotorFmu;
    use fmi2_export::instance::define;
    use std::path::Path;

    /// The reviewed golden modelDescription of the default rotor FMUs; regenerate with
    /// `scripts/update-golden` after reviewing the diff.
    #[test]
    fn model_descriptions_equal_the_golden_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for (config, golden) in [("configs/disk.toml", "modelDescription/disk_rotor.xml"), ("configs/rig.toml", "modelDescription/rig_rotor.xml")] {
            let description = std::fs::read_to_string(root.join(config)).unwrap();
            let (definition, _) = define::<RotorFmu>(Some(&description)).unwrap();
            let expected = std::fs::read_to_string(root.join(golden)).unwrap();
            if definition.xml != expected {
                let fresh = root.join("target").join(Path::new(golden).file_name().unwrap()).with_extension("xml.new");
                std::fs::write(&fresh, &definition.xml).unwrap();
                panic!("{golden} differs from the generated XML; see `diff {golden} {}`", fresh.display());
            }
        }
    }

    #[test]
    fn a_rotor_fmu_needs_a_description() {
        let err = define::<RotorFmu>(None).unwrap_err();
        assert!(err.contains("no mass"), "{err}");
    }
}
