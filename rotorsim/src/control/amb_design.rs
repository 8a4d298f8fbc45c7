//! H-infinity design for a rotor in AMBs from its description, and the closed-loop checks of
//! SPEC 7: poles and the peak of `H` (disturbance forces -> sensor displacements) with a model
//! of more modes than the design used (spillover), at several speeds.

use super::amb_plant::{amb_plant, balance_states, augmented_plant, closed_loop, disturbance_to_sensors, AmbPlant, AmbPlantSpec, HinfWeights};
use super::balred::{balanced_truncation, c2d_zoh, BalancedReduction};
use super::hinf::{hinf_synthesis, HinfDesign, HinfOptions};
use super::mu::{multiloop_disk_margin, mu_upper_curve, MultiloopDiskMargin};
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
    /// Sensitivities and margins (stable loops only).
    pub margins: Option<LoopMargins>,
}

/// The closed-loop transfer functions of SPEC 7 beyond `H`, and disk margins (Seiler, Packard
/// and Gahinet, "An introduction to disk margins", IEEE Control Systems 40(5), 2020), for the
/// loop `i = K y`. Peaks are H-infinity norms by Hamiltonian bisection, with their frequencies
/// [rad/s].
#[derive(Clone, Debug)]
pub struct LoopMargins {
    /// `J_d`: disturbance forces (station frame, at the bearings) -> bearing forces
    /// `k_i i + k_s r_b` (the force law (2.12), before the force low-pass).
    pub peak_jd: (f64, f64),
    /// Output sensitivity `S_o = (I - G K)^-1` at the sensors (`G`: currents -> sensor
    /// displacements), and `T_o = I - S_o`, the output complementary sensitivity.
    pub peak_so: (f64, f64),
    pub peak_to: (f64, f64),
    /// Input sensitivity `S_i = (I - K G)^-1` at the coil currents.
    pub peak_si: (f64, f64),
    /// Symmetric (skew 0) disk margin of each actuator channel, loop at a time (the others
    /// closed): `alpha_k = 1 / ||(S_i)_kk - 1/2||`, since `(S_i)_kk` is that channel's SISO
    /// sensitivity with the other loops closed.
    pub disk_margin_input_loop_at_a_time: Vec<f64>,
    /// Symmetric disk margin for simultaneous, independent perturbations of all actuator channels,
    /// a lower bound from the unstructured norm: `alpha >= 1 / ||S_i - I/2||` (the structured value
    /// is at least this).
    pub disk_margin_input_multiloop_lower_bound: f64,
    /// The exact multi-loop input disk margin, `1 / sup_w mu(S_i - I/2)` with one complex
    /// scalar per actuator channel (`control::mu`), bracketed by the bounds of mu.
    pub disk_margin_input_multiloop: MultiloopDiskMargin,
    /// The same at the sensors, from `S_o`.
    pub disk_margin_output_loop_at_a_time: Vec<f64>,
    pub disk_margin_output_multiloop_lower_bound: f64,
    pub disk_margin_output_multiloop: MultiloopDiskMargin,
}

/// Gain margins `[1/g, g]` and phase margin [deg] guaranteed by a symmetric disk margin
/// `alpha < 2`: `g = (1 + alpha/2) / (1 - alpha/2)`, `phase = 2 atan(alpha / 2)`.
pub fn disk_margin_gain_phase(alpha: f64) -> (f64, f64) {
    let half = 0.5 * alpha;
    let gain = if half < 1.0 { (1.0 + half) / (1.0 - half) } else { f64::INFINITY };
    (gain, (2.0 * half.atan()).to_degrees())
}

/// The closed-loop transfer functions of a loop `i = K y` (SPEC 7), as systems: `H`
/// (disturbance forces -> sensor displacements), `S_o`, `T_o = I - S_o`, `S_i` and `J_d` as in
/// [`LoopMargins`]. Their frequency responses are the curves of `design hinf --plot`.
#[derive(Clone, Debug)]
pub struct LoopTransfers {
    pub h: StateSpace,
    pub s_o: StateSpace,
    pub t_o: StateSpace,
    pub s_i: StateSpace,
    pub j_d: StateSpace,
}

/// The systems of [`LoopTransfers`] for the loop `i = K y` around `plant`.
pub fn loop_transfers(plant: &AmbPlant, controller: &StateSpace) -> Result<LoopTransfers, String> {
    use super::dense::*;
    use faer::Mat;
    let (na, ns) = (plant.actuators, plant.sensors);
    let (nd, ny, nu) = (2 * na, 2 * ns, 2 * na);
    let g = &plant.sys;
    let n = g.order();
    let b_d = sub(&g.b, 0, n, 0, nd);
    let b_i = sub(&g.b, 0, n, nd, nu);
    let c_y = sub(&g.c, 0, ny, 0, n);
    let c_rb = sub(&g.c, ny, nd, 0, n);
    // Output sensitivity: y_m = G i + d_o, i = K y_m; inputs [d_o; i], outputs [y_m; y_m].
    let p_out = StateSpace::new(
        g.a.clone(),
        blocks(&[&[&zeros(n, ny), &b_i]]),
        blocks(&[&[&c_y], &[&c_y]]),
        blocks(&[&[&eye(ny), &zeros(ny, nu)], &[&eye(ny), &zeros(ny, nu)]]),
    )?;
    let s_o = super::statespace::lft_lower(&p_out, nu, ny, controller)?;
    // Input sensitivity: u = d_i + K y, y = G u; inputs [d_i; i_K], outputs [u; y].
    let p_in = StateSpace::new(
        g.a.clone(),
        blocks(&[&[&b_i, &b_i]]),
        blocks(&[&[&zeros(nu, n)], &[&c_y]]),
        blocks(&[&[&eye(nu), &eye(nu)], &[&zeros(ny, nu), &zeros(ny, nu)]]),
    )?;
    let s_i = super::statespace::lft_lower(&p_in, nu, ny, controller)?;
    // J_d: inputs [d; i], outputs [k_i i + k_s r_b; y].
    let ks = Mat::<f64>::from_fn(nu, nu, |r, c| if r == c { plant.k_s[r / 2] } else { 0.0 });
    let ki = Mat::<f64>::from_fn(nu, nu, |r, c| if r == c { plant.k_i[r / 2] } else { 0.0 });
    let p_jd = StateSpace::new(
        g.a.clone(),
        blocks(&[&[&b_d, &b_i]]),
        blocks(&[&[&(&ks * &c_rb)], &[&c_y]]),
        blocks(&[&[&zeros(nu, nd), &ki], &[&zeros(ny, nd), &zeros(ny, nu)]]),
    )?;
    let j_d = super::statespace::lft_lower(&p_jd, nu, ny, controller)?;
    let t_o = StateSpace { d: &eye(s_o.outputs()) - &s_o.d, c: -&s_o.c, ..s_o.clone() };
    let h = disturbance_to_sensors(&closed_loop(plant, controller)?, plant.sensors);
    Ok(LoopTransfers { h, s_o, t_o, s_i, j_d })
}

/// `S - I/2` restricted to channel `k`: its inverse magnitude at `w` is the channel's symmetric
/// disk margin at that frequency (the disk margin is the least over frequency).
fn disk_margin_system(s: &StateSpace, k: usize) -> StateSpace {
    use super::dense::*;
    StateSpace { b: sub(&s.b, 0, s.order(), k, 1), c: sub(&s.c, k, 1, 0, s.order()), d: scale(&eye(1), s.d[(k, k)] - 0.5), ..s.clone() }
}

/// The transfer functions and margins of [`LoopMargins`] for a stable loop.
pub fn loop_margins(plant: &AmbPlant, controller: &StateSpace) -> Result<LoopMargins, String> {
    use super::dense::*;
    let tol = 1e-4;
    let norm = |sys: &StateSpace| -> Result<(f64, f64), String> {
        let h = hinf_norm(&balance_states(sys), tol)?;
        Ok((h.value, h.peak_frequency))
    };
    let LoopTransfers { s_o, t_o, s_i, j_d, .. } = loop_transfers(plant, controller)?;
    let minus_half = |s: &StateSpace| StateSpace { d: &s.d - &scale(&eye(s.outputs()), 0.5), ..s.clone() };
    let loop_at_a_time = |s: &StateSpace| -> Result<Vec<f64>, String> { (0..s.outputs()).map(|k| norm(&disk_margin_system(s, k)).map(|(v, _)| 1.0 / v)).collect() };
    Ok(LoopMargins {
        peak_jd: norm(&j_d)?,
        peak_so: norm(&s_o)?,
        peak_to: norm(&t_o)?,
        peak_si: norm(&s_i)?,
        disk_margin_input_loop_at_a_time: loop_at_a_time(&s_i)?,
        disk_margin_input_multiloop_lower_bound: 1.0 / norm(&minus_half(&s_i))?.0,
        disk_margin_input_multiloop: multiloop_disk_margin(&balance_states(&s_i))?,
        disk_margin_output_loop_at_a_time: loop_at_a_time(&s_o)?,
        disk_margin_output_multiloop_lower_bound: 1.0 / norm(&minus_half(&s_o))?.0,
        disk_margin_output_multiloop: multiloop_disk_margin(&balance_states(&s_o))?,
    })
}

/// Frequency responses of a loop on a grid, for plots: the largest singular value of each
/// transfer function of [`LoopTransfers`], and the worst channel's symmetric input disk margin
/// at each frequency, `min_k 1 / |(S_i)_kk(jw) - 1/2|` (loop at a time), and the multi-loop one,
/// `1 / mu(S_i(jw) - I/2)` from the upper bound of mu (a guaranteed margin at that frequency).
#[derive(Clone, Debug)]
pub struct LoopCurves {
    /// [rad/s]
    pub frequencies: Vec<f64>,
    pub h: Vec<f64>,
    pub s_o: Vec<f64>,
    pub t_o: Vec<f64>,
    pub j_d: Vec<f64>,
    pub input_disk_margin: Vec<f64>,
    pub input_disk_margin_multiloop: Vec<f64>,
}

pub fn loop_curves(plant: &AmbPlant, controller: &StateSpace, frequencies: &[f64]) -> Result<LoopCurves, String> {
    let t = loop_transfers(plant, controller)?;
    let sigma = |s: &StateSpace| -> Result<Vec<f64>, String> {
        let s = balance_states(s);
        frequencies.iter().map(|&w| s.sigma_max_at(w)).collect()
    };
    let channels: Vec<StateSpace> = (0..t.s_i.outputs()).map(|k| balance_states(&disk_margin_system(&t.s_i, k))).collect();
    let input_disk_margin = frequencies
        .iter()
        .map(|&w| -> Result<f64, String> {
            let mut worst = f64::INFINITY;
            for c in &channels {
                worst = worst.min(1.0 / c.sigma_max_at(w)?);
            }
            Ok(worst)
        })
        .collect::<Result<_, _>>()?;
    let input_disk_margin_multiloop = mu_upper_curve(&balance_states(&t.s_i), frequencies)?.iter().map(|mu| 1.0 / mu).collect();
    Ok(LoopCurves { frequencies: frequencies.to_vec(), h: sigma(&t.h)?, s_o: sigma(&t.s_o)?, t_o: sigma(&t.t_o)?, j_d: sigma(&t.j_d)?, input_disk_margin, input_disk_margin_multiloop })
}

/// [`loop_curves`] on the plant of `spec` with `modes` modes at `speed`.
pub fn loop_curves_at(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace, frequencies: &[f64]) -> Result<LoopCurves, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let plant = amb_plant(&rotor, model, spec, speed)?;
    loop_curves(&plant, controller, frequencies)
}

impl LoopCheck {
    pub fn stable(&self) -> bool {
        self.max_real_part < 0.0
    }
}

/// Closes `i = K y` around the plant of `spec` on `modes` modes at `speed`.
pub fn check_loop(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace) -> Result<LoopCheck, String> {
    check_loop_with(model, spec, modes, speed, controller, true)
}

/// [`check_loop`], with the margins (the structured singular values cost most of it) only when
/// `with_margins`.
pub fn check_loop_with(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace, with_margins: bool) -> Result<LoopCheck, String> {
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
    let (peak_h, peak_h_frequency, margins) = if worst.0 < 0.0 {
        // Hamiltonian bisection, not a grid: a grid misses the peaks of lightly damped poles.
        let norm = hinf_norm(&disturbance_to_sensors(&cl, plant.sensors), 1e-4)?;
        let margins = if with_margins { Some(loop_margins(&plant, controller)?) } else { None };
        (norm.value, norm.peak_frequency, margins)
    } else {
        (f64::NAN, f64::NAN, None)
    };
    Ok(LoopCheck { speed, modes: rotor.modes, max_real_part: worst.0, worst_pole: worst, peak_h, peak_h_frequency, margins })
}

/// Largest pole magnitude of the sampled loop the controller FMU runs: plant and controller both
/// discretised by zero-order hold at `sample_rate` [Hz] (the current is held between samples,
/// the controller's `D` acts on the present sample, as `rotorsim::controller` does). Stable
/// when below 1.
pub fn sampled_spectral_radius(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace, sample_rate: f64) -> Result<f64, String> {
    sampled_spectral_radius_of(model, spec, modes, speed, &c2d_zoh(controller, 1.0 / sample_rate)?, sample_rate)
}

/// [`sampled_spectral_radius`] with the controller given already sampled (`Phi, Gamma, C, D` at
/// `sample_rate`), e.g. `Controller::sampled_law` of a PD, whose derivative is not a zero-order
/// hold of its continuous law.
pub fn sampled_spectral_radius_of(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, sampled_controller: &StateSpace, sample_rate: f64) -> Result<f64, String> {
    let ts = 1.0 / sample_rate;
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let mut plant = amb_plant(&rotor, model, spec, speed)?;
    plant.sys = c2d_zoh(&plant.sys, ts)?;
    let cl = balance_states(&closed_loop(&plant, sampled_controller)?);
    Ok(cl.poles()?.iter().map(|p| p.norm()).fold(0.0, f64::max))
}

/// Largest real part of the closed-loop poles (no norm computed), for speed scans.
pub fn loop_abscissa(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace) -> Result<f64, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let plant = amb_plant(&rotor, model, spec, speed)?;
    let cl = balance_states(&closed_loop(&plant, controller)?);
    Ok(cl.poles()?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max))
}

/// The least damped closed-loop pole below `max_hz` (poles with positive imaginary part below
/// `2 pi max_hz`): `(damping ratio -Re/|p|, pole)`. `None` when there is no such pole.
pub fn least_damped_below(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, speed: f64, controller: &StateSpace, max_hz: f64) -> Result<Option<(f64, faer::c64)>, String> {
    let rotor = ReducedRotor::new(model, Reduction::Modes(modes))?;
    let plant = amb_plant(&rotor, model, spec, speed)?;
    let cl = balance_states(&closed_loop(&plant, controller)?);
    let limit = 2.0 * std::f64::consts::PI * max_hz;
    Ok(cl.poles()?.iter().filter(|p| p.im > 0.0 && p.im < limit).map(|p| (-p.re / p.norm(), *p)).fold(None, |acc: Option<(f64, faer::c64)>, x| match acc {
        Some(a) if a.0 <= x.0 => Some(a),
        _ => Some(x),
    }))
}

/// The stable bands of a speed grid: `(first, last)` of every run of consecutive grid speeds with
/// a stable loop on the given model, in grid order.
pub fn stable_band(model: &RotorModel, spec: &AmbPlantSpec, modes: usize, controller: &StateSpace, speeds: &[f64]) -> Result<Vec<(f64, f64)>, String> {
    let mut runs: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<f64> = None;
    let mut last = f64::NAN;
    for &w in speeds {
        if loop_abscissa(model, spec, modes, w, controller)? < 0.0 {
            open.get_or_insert(w);
            last = w;
        } else if let Some(start) = open.take() {
            runs.push((start, last));
        }
    }
    if let Some(start) = open {
        runs.push((start, last));
    }
    Ok(runs)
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

/// Where the inner loop's feedthrough goes in [`design_amb_hinf_inner_loop`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InnerFeedthrough {
    /// Only the strictly proper part `(A, B, C, 0)` of the inner controller is closed inside the
    /// plant; its feedthrough `D` is left to the outer controller. This is the D11 loop shift of
    /// Safonov, Limebeer and Chiang applied to the cancellable part `D12 D_inner D21` of the
    /// inner-loop plant's `D11`: that part is removed before synthesis and the synthesised
    /// controller carries it (the outer `D` absorbs it).
    InController,
    /// The whole inner controller in the plant, as `amb_plant::with_inner_loop(p, K_inner)`.
    InPlant,
}

/// The design of thesis Fig. 3.7: the augmented plant of Fig. 3.8 with an inner loop
/// `u_total = K_inner y + u` closed inside it, the synthesis on that plant, and the controller
/// to run, `K_inner + K_outer` (before optional balanced truncation of the total). A change of
/// controller variable, so the optimal gamma equals [`design_amb_hinf`]'s.
pub fn design_amb_hinf_inner_loop(model: &RotorModel, spec: &AmbPlantSpec, options: &AmbDesignOptions, inner: &StateSpace, feedthrough: InnerFeedthrough) -> Result<(AmbDesign, StateSpace), String> {
    use super::amb_plant::{parallel, with_inner_loop};
    use super::dense::zeros;
    let plant = plant_with_modes(model, spec, options.modes, options.speed)?;
    let augmented = augmented_plant(&plant, &options.weights)?;
    let in_plant = match feedthrough {
        InnerFeedthrough::InPlant => inner.clone(),
        InnerFeedthrough::InController => StateSpace { d: zeros(inner.outputs(), inner.inputs()), ..inner.clone() },
    };
    let mut shifted = with_inner_loop(&augmented, &in_plant)?;
    shifted.sys = balance_states(&shifted.sys);
    let synthesis = hinf_synthesis(&shifted, HinfOptions::default())?;
    let total = parallel(&in_plant, &synthesis.controller)?;
    let (controller, reduction) = match options.order {
        Some(k) if k < total.order() => {
            let r = balanced_truncation(&total, k).map_err(|e| format!("controller reduction: {e}"))?;
            (r.reduced.clone(), Some(r))
        }
        _ => (total, None),
    };
    let outer = synthesis.controller.clone();
    Ok((AmbDesign { synthesis, controller, reduction, plant, augmented_order: shifted.sys.order() }, outer))
}
