//! The `controller` FMU: a rotor-bearing controller from a controller description (SPEC.md
//! sections 2, 5, 7, 8). A thin mapping of ports onto [`rotorsim::controller::Controller`],
//! where the laws, the sampling and the limits live.
//!
//! Ports: inputs `<sensor>.rz`, `<sensor>.ry` [m] for every configured sensor, `Omega` [rad/s]
//! for a scheduled (LPV) controller, `integrator_on` (Boolean) when a PD law has an integrator;
//! outputs `<actuator>.i_z`, `<actuator>.i_y` [A], the control currents of bearing axes 1 and 2
//! (the AMB FMU's inputs). A sampled controller's outputs are held samples: no direct
//! feedthrough. A continuous one with a direct term `D` declares exactly the sensors each
//! output depends on.
//!
//! With `[model.recovery]` (docs/RECOVERY.md) the FMU also takes the rotor angle `phi` [rad]
//! and outputs the recovery logic's status (Real, discrete, whole numbers for the first two): `recovery.state` (0 idle, 1 detecting,
//! 2 estimating, 3 recovering, 4 recovered, 5 failed), `recovery.attempts`, `recovery.force`
//! [N], `recovery.force_phase` and `recovery.contact_phase` [rad] (rotating frame) and
//! `recovery.sigma` [rad]; without it the FMU is unchanged.

use fmi2_export::{BooleanVar, Decl, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use rotorsim::controller::{ActuatorOutput, Controller, ControllerConfig};

pub struct ControllerFmu {
    controller: Controller,
    sensors: Vec<(RealVar, RealVar)>,
    omega: Option<RealVar>,
    integrator_on: Option<BooleanVar>,
    currents: Vec<RealVar>,
    /// `phi` input and status outputs of the recovery logic, when configured.
    recovery: Option<RecoveryPorts>,
    /// Scratch: the sensor displacements of the present input.
    displacements: Vec<[f64; 2]>,
    /// 1 / sample_rate of a sampled controller.
    sample_period: Option<f64>,
    /// After fmi2SetFMUstate: the restored state, whose sample clock the next step checks.
    restored: Option<Vec<f64>>,
}

/// A step covering more samples than this is refused: the controller takes every sample in
/// turn, so a huge `h` (1e300 s from a careless master) would never return. 1e6 samples are
/// two minutes at 8192 Hz, far beyond any communication step, and well under a second of work.
const MAX_SAMPLES_PER_STEP: f64 = 1e6;

#[derive(Clone, Copy, Debug)]
struct RecoveryPorts {
    phi: RealVar,
    /// Real with discrete variability, holding whole numbers: fmi2-export declares an output's
    /// type from its start value, and a calculated output has none.
    state: RealVar,
    attempts: RealVar,
    force: RealVar,
    force_phase: RealVar,
    contact_phase: RealVar,
    sigma: RealVar,
}

impl std::fmt::Debug for ControllerFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ControllerFmu({} sensors, {} currents)", self.sensors.len(), self.currents.len())
    }
}

impl ControllerFmu {
    fn read_inputs(&mut self, v: &Values) -> Result<(f64, bool), String> {
        for (slot, (rz, ry)) in self.displacements.iter_mut().zip(&self.sensors) {
            *slot = [v[*rz], v[*ry]];
        }
        self.controller.set_input(&self.displacements);
        if let Some(r) = &self.recovery {
            if !v[r.phi].is_finite() {
                return Err(format!("phi = {}: the rotor angle must be finite", v[r.phi]));
            }
            self.controller.set_phi(v[r.phi]);
        }
        let omega = self.omega.map_or(0.0, |w| v[w]);
        Ok((omega, self.integrator_on.is_none_or(|b| v[b])))
    }

    fn write_outputs(&self, v: &mut Values) {
        for (var, value) in self.currents.iter().zip(self.controller.output()) {
            v[*var] = *value;
        }
        if let (Some(p), Some(r)) = (&self.recovery, self.controller.recovery()) {
            let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
            v[p.state] = r.state() as i32 as f64;
            v[p.attempts] = f64::from(r.attempts());
            v[p.force] = r.amplitude();
            v[p.force_phase] = if r.amplitude() > 0.0 { r.force_phase() } else { 0.0 };
            v[p.contact_phase] = finite_or_zero(r.contact_phase());
            v[p.sigma] = finite_or_zero(r.last_window().1);
        }
    }
}

impl Model for ControllerFmu {
    type Config = ControllerConfig;
    const MODEL_IDENTIFIER: &'static str = "controller";

    fn info(config: &ControllerConfig) -> ModelInfo {
        let law = if !config.pd.is_empty() {
            "decentralised PD"
        } else if config.lpv.is_some() {
            "gain-scheduled (LPV) state-space"
        } else {
            "state-space"
        };
        let timing = match config.sample_rate {
            Some(rate) => format!("sampled at {rate} Hz (zero-order hold)"),
            None => "continuous, integrated exactly over each step".to_string(),
        };
        let recovery = config.recovery.as_ref().map_or(String::new(), |r| {
            format!(" With contact recovery (thesis 5.2-5.4): a synchronous force through {} from the rotating-frame motion at {}.", r.actuator, r.sensor)
        });
        let forces = config.actuators.iter().filter(|a| a.output == ActuatorOutput::Force).count();
        let outputs = match forces {
            0 => "control currents of the bearing axes, as the amb FMU takes them",
            n if n == config.actuators.len() => "forces on the rotor at the actuator stations [N], as the rotor FMU's force inputs take them",
            _ => "control currents of the bearing axes (as the amb FMU takes them) and, for force actuators, forces on the rotor [N]",
        };
        ModelInfo {
            model_name: "Rotor-bearing controller".into(),
            model_identifier: Self::MODEL_IDENTIFIER,
            description: format!(
                "Magnetic-bearing controller, {law}, {timing}. Inputs: sensor displacements (station frame, relative to the \
                 housing), rotated into the sensor axes; outputs: {outputs}.{recovery}"
            ),
            version: env!("CARGO_PKG_VERSION"),
            default_step: 1.0 / 8192.0,
            default_stop: 1.0,
            description_digest: None,
        }
    }

    fn declare(config: &ControllerConfig) -> Result<(VariableTable, Self), String> {
        let controller = Controller::new(config)?;
        let mut t = TableBuilder::new();
        let mut sensors = Vec::new();
        for s in &controller.sensors {
            let input = |t: &mut TableBuilder, q: &str| {
                t.real(
                    Decl::input(&format!("{}.{q}", s.name), &format!("Rotor displacement along {} at sensor {} (station frame, relative to the housing)", &q[1..], s.name))
                        .unit("m")
                        .display("um")
                        .start(0.0),
                )
            };
            sensors.push((input(&mut t, "rz"), input(&mut t, "ry")));
        }
        let omega = controller
            .uses_speed
            .then(|| t.real(Decl::input("Omega", "Rotor speed, the scheduling parameter").unit("rad/s").display("rpm").start(0.0)));
        let integrator_on = controller.has_integrator.then(|| {
            t.boolean(Decl::input("integrator_on", "Integral action on (true) or held (false)").discrete().start(true))
        });
        let mut currents = Vec::new();
        for (i, a) in controller.actuators.iter().enumerate() {
            let (suffixes, unit) = a.output.names();
            for (axis, q) in suffixes.iter().enumerate() {
                let r = 2 * i + axis;
                let mut depends: Vec<String> = controller
                    .sensors
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| controller.direct[r][*k])
                    .flat_map(|(_, s)| [format!("{}.rz", s.name), format!("{}.ry", s.name)])
                    .collect();
                if controller.uses_speed && !depends.is_empty() {
                    depends.push("Omega".into());
                }
                let depends: Vec<&str> = depends.iter().map(String::as_str).collect();
                // A sampled output is a held sample: it follows the inputs only at the first
                // sample, taken in Initialization Mode.
                let while_stepping: &[&str] = if controller.feedthrough { &depends } else { &[] };
                let limit = a.i_max.map_or(String::new(), |l| format!(", limited to +-{l} {unit}"));
                let what = match a.output {
                    ActuatorOutput::Current => format!("Control current of bearing axis {} at {}{limit}", axis + 1, a.name),
                    ActuatorOutput::Force => format!("Control force on the rotor along {} at {}{limit}", ["z", "y"][axis], a.name),
                };
                currents.push(
                    t.real(
                        Decl::output(&format!("{}.{q}", a.name), &what)
                            .unit(unit)
                            .feedthrough(while_stepping)
                            .initially_depends_on(&depends),
                    ),
                );
            }
        }
        let recovery = controller.has_recovery().then(|| {
            let none: &[&str] = &[];
            let status = |t: &mut TableBuilder, name: &str, what: &str, unit: &str| {
                t.real(Decl::output(&format!("recovery.{name}"), what).unit(unit).initially_depends_on(none))
            };
            RecoveryPorts {
                phi: t.real(Decl::input("phi", "Rotor angle (the rotor FMU's phi), for the rotating frame of the recovery logic").unit("rad").start(0.0)),
                state: t.real(
                    Decl::output("recovery.state", "Recovery state: 0 idle, 1 detecting, 2 estimating, 3 recovering, 4 recovered, 5 failed")
                        .discrete()
                        .initially_depends_on(none),
                ),
                attempts: t.real(Decl::output("recovery.attempts", "Recovery attempts started").discrete().initially_depends_on(none)),
                force: status(&mut t, "force", "Amplitude of the recovery force F_r", "N"),
                force_phase: status(&mut t, "force_phase", "Angle of F_r in the rotating frame (5.13); 0 without force", "rad"),
                contact_phase: status(&mut t, "contact_phase", "Contact point phi_m of the present or last attempt, rotating frame; 0 before", "rad"),
                sigma: status(&mut t, "sigma", "Standard deviation of the contact phases of the last window with contact; 0 before", "rad"),
            }
        });
        let displacements = vec![[0.0; 2]; sensors.len()];
        let sample_period = config.sample_rate.map(|rate| 1.0 / rate);
        Ok((t.build(), ControllerFmu { controller, sensors, omega, integrator_on, currents, recovery, displacements, sample_period, restored: None }))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let (omega, integrate) = self.read_inputs(v)?;
        self.controller.initialize(omega, integrate);
        self.write_outputs(v);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        if self.controller.feedthrough {
            let (omega, _) = self.read_inputs(v)?;
            self.controller.refresh_output(omega);
            self.write_outputs(v);
        }
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, time: f64, step: f64) -> Result<(), StepError> {
        if let Some(period) = self.sample_period {
            if step / period > MAX_SAMPLES_PER_STEP {
                // Refused before anything changes: the last good state is kept.
                return Err(StepError::Discard(format!(
                    "h = {step} s spans {:e} samples of {period} s, more than the {MAX_SAMPLES_PER_STEP:e} one step may take",
                    step / period
                )));
            }
            // At t = 1e280 a sample period is below the resolution of t: the next sample time
            // never passes the end of the step and the sampling loop never ends.
            if 4.0 * f64::EPSILON * time.abs().max((time + step).abs()) >= period {
                return Err(StepError::Discard(format!("t = {time} s is too large to resolve the sample period of {period} s")));
            }
            // A restored state carries its sample clock (next sample index, start time; the
            // last two entries): one a master crafted may lie 1e308 s away from this step.
            if let Some(saved) = &self.restored {
                let (next, start) = (saved[saved.len() - 2], saved[saved.len() - 1]);
                let due = (time + step - start) / period - next;
                if !start.is_nan() && !(due <= MAX_SAMPLES_PER_STEP) {
                    return Err(StepError::Discard(format!(
                        "the restored sample clock (start {start} s, next sample {next}) is {due:e} samples away from this step"
                    )));
                }
                self.restored = None;
            }
        }
        let (omega, integrate) = self.read_inputs(v).map_err(StepError::Error)?;
        self.controller.step(time, step, omega, integrate);
        if !self.controller.output().iter().all(|x| x.is_finite()) {
            return Err(StepError::Error("the controller output is no longer finite".into()));
        }
        self.write_outputs(v);
        Ok(())
    }

    fn state_len(&self) -> usize {
        self.controller.state_len()
    }

    fn save_state(&self, out: &mut [f64]) {
        self.controller.save_state(out);
    }

    fn restore_state(&mut self, _: &Values, state: &[f64]) -> Result<(), String> {
        self.controller.restore_state(state)?;
        self.restored = Some(state.to_vec());
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::ControllerFmu);

#[cfg(test)]
mod golden {
    use super::ControllerFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use std::path::Path;

    /// The reviewed golden modelDescription of the default controller FMUs (the crate's entries
    /// with a golden file in the catalogue `configs/fmus.toml`); regenerate with
    /// `scripts/update-golden` after reviewing the diff.
    #[test]
    fn model_descriptions_equal_the_golden_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<ControllerFmu>(&root, env!("CARGO_PKG_NAME"));
    }
}
