//! H-infinity design for a rotor in AMBs from its description, and the closed-loop checks of
//! SPEC 7: poles and the peak of `H` (disturbance forces -> sensor displacements) with a model
//! of more modes than the design used (spillover), at several speeds.

use super::amb_plant::{amb_plant, balance_states, augmented_plant, closed_loop, disturbance_to_sensors, AmbPlant, AmbPlantSpec, HinfWeights};
use super::balred::{balanced_truncation, c2d_zoh, BalancedReduction};
use super::hinf::{hinf_synthesis, HinfDesign, HinfOptions};
use super::statespace::{hinf_norm, StateSpace};
use crate::rotor::model::RotorModel;
use crate::rotor::reduced::{ReducedRotor, Reduction};

#[derive(Clone, Debug)]
pub struct AmbDesignOptions {
    /// Modes of the design model.
    pub modes: usize,
    /// Design speed [rad/s].
    pub speed: f64,
    pub weights: HinfWeights,
    /// Balanced truncation of the controller to this order.
    pub order: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct AmbDesign {
    pub synthesis: HinfDesign,
    /// The controller to run: the synthesised one, or its balanced truncation.
    pub controller: StateSpace,
    pub reduction: Option<BalancedReduction>,
    /// The design plant (unweighted) at the design speed.
    pub plant: AmbPlant,
    pub augmented_order: usize,
}

/// The plant of `spec` on the first `modes` modes of `model` at `speed`.
pub fn plant_with_modes(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64) -> Result<AmbPlant, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    amb_plant(&rotor, model, spec, speed)
}

/// Synthesis on the augmented plant of Fig. 3.8 and optional balanced truncation.
pub fn design_amb_hinf(model: &RotorModel, spec: &AmbPlantSpec, options: &AmbDesignOptions) -> Result<AmbDesign, String> {
    let plant = plant_with_modes(model, spec, options.modes, options.speed)?;
    let mut augmented = augmented_plant(&plant, &options.weights)?;
    augmented.sys = balance_states(&augmented.sys);
    let synthesis = hinf_synthesis(&augmented, HinfOptions::default())?;
    let (controller, reduction) = match options.order {
        Some(k) if k < synthesis.controller.order() => {
            let r = balanced_truncation(&synthesis.controller, k).map_err(|e| format!("controller reduction: {e}"))?;
            (r.reduced.clone(), Some(r))
        }
        _ => (synthesis.controller.clone(), None),
    };
    Ok(AmbDesign { synthesis, controller, reduction, plant, augmented_order: augmented.sys.order() })
}

/// One closed-loop check.
#[derive(Clone, Debug)]
pub struct LoopCheck {
    pub speed: f64,
    pub modes: usize,
    /// Largest real part of the closed-loop poles [1/s].
    pub max_real_part: f64,
    /// The pole with the largest real part.
    pub worst_pole: (f64, f64),
    /// H-infinity norm of `H`, the peak of its largest singular value (stable loops only, else NaN)
    /// [m/N], and its frequency [rad/s].
    pub peak_h: f64,
    pub peak_h_frequency: f64,
}

impl LoopCheck {
    pub fn stable(&self) -> bool {
        self.max_real_part < 0.0
    }
}

/// Closes `i = K y` around the plant of `spec` on `modes` modes at `speed`.
pub fn check_loop(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace) -> Result<LoopCheck, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let plant = amb_plant(&rotor, model, spec, speed)?;
    // Balanced before the eigenvalues: unscaled, rounding moved lightly damped poles by ~0.5 1/s.
    let cl = balance_states(&closed_loop(&plant, controller)?);
    let poles = cl.poles()?;
    let worst = poles.iter().copied().fold(None, |acc: Option<faer::c64>, p| match acc {
        Some(q) if q.re >= p.re => Some(q),
        _ => Some(p),
    });
    let worst = worst.map(|p| (p.re, p.im)).unwrap_or((f64::NEG_INFINITY, 0.0));
    let (peak_h, peak_h_frequency) = if worst.0 < 0.0 {
        // Hamiltonian bisection, not a grid: a grid misses the peaks of lightly damped poles.
        let norm = hinf_norm(&disturbance_to_sensors(&cl, plant.sensors), 1e-4)?;
        (norm.value, norm.peak_frequency)
    } else {
        (f64::NAN, f64::NAN)
    };
    Ok(LoopCheck { speed, modes: rotor.modes, max_real_part: worst.0, worst_pole: worst, peak_h, peak_h_frequency })
}

/// Largest pole magnitude of the sampled loop the controller FMU runs: plant and controller both
/// discretised by zero-order hold at `sample_rate` [Hz] (the current is held between samples,
/// the controller's `D` acts on the present sample, as `rotorsim::controller` does). Stable
/// when below 1.
pub fn sampled_spectral_radius(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace, sample_rate: f64) -> Result<f64, String> {
    let ts = 1.0 / sample_rate;
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let mut plant = amb_plant(&rotor, model, spec, speed)?;
    plant.sys = c2d_zoh(&plant.sys, ts)?;
    let cl = balance_states(&closed_loop(&plant, &c2d_zoh(controller, ts)?)?);
    Ok(cl.poles()?.iter().map(|p| p.norm()).fold(0.0, f64::max))
}

/// Largest real part of the closed-loop poles (no norm computed), for speed scans.
pub fn loop_abscissa(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace) -> Result<f64, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let plant = amb_plant(&rotor, model, spec, speed)?;
    let cl = balance_states(&closed_loop(&plant, controller)?);
    Ok(cl.poles()?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max))
}

/// The speed between `stable_speed` (stable loop) and `unstable_speed` (unstable loop) where
/// stability is lost, by bisection to `tolerance` rad/s; it assumes one crossing between them.
pub fn stability_onset(
    model: &RotorModel,
    spec: &AmbPlantSpec,
    modes: usize,
    controller: &StateSpace,
    stable_speed: f64,
    unstable_speed: f64,
    tolerance: f64,
) -> Result<f64, String> {
    let (mut good, mut bad) = (stable_speed, unstable_speed);
    while (bad - good).abs() > tolerance {
        let mid = 0.5 * (good + bad);
        if loop_abscissa(model, spec, modes, mid, controller)? < 0.0 {
            good = mid;
        } else {
            bad = mid;
        }
    }
    Ok(0.5 * (good + bad))
}
