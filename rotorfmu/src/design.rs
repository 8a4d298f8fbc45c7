//! `rotorfmu design ...`: controller design commands on the library's synthesis.

use rotorsim::control::amb_plant::widen_to_sensors;
use rotorsim::control::amb_design::{check_loop, design_amb_hinf, design_amb_hinf_inner_loop, InnerFeedthrough, disk_margin_gain_phase, loop_abscissa, loop_curves_at, LoopCurves, sampled_spectral_radius, sampled_spectral_radius_of, stability_onset, stable_band, least_damped_below, AmbDesignOptions, LoopCheck, LoopMargins};
use rotorsim::control::mu::MultiloopDiskMargin;
use rotorsim::control::amb_plant::{AmbPlantSpec, EffortSignal, HinfWeights};
use rotorsim::control::{hinf_norm, hinf_synthesis, read_plant_json, HinfOptions, StateSpace};
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::path::Path;

pub(crate) fn rows(m: &faer::Mat<f64>) -> serde_json::Value {
    serde_json::Value::Array((0..m.nrows()).map(|r| serde_json::json!((0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<f64>>())).collect())
}

pub(crate) fn system(s: &StateSpace) -> serde_json::Value {
    serde_json::json!({ "A": rows(&s.a), "B": rows(&s.b), "C": rows(&s.c), "D": rows(&s.d) })
}

/// `design hinf <plant.json>`: two-Riccati synthesis with gamma iteration on a generic augmented
/// plant (the read_plant_json format: A, B, C, D as arrays of rows and the channel sizes nw, nu,
/// nz, ny). Writes a JSON report: gamma, the largest gamma rejected, the closed loop's
/// H-infinity norm computed independently (Hamiltonian bisection), its poles' largest real
/// part, and the controller u = K y.
pub fn hinf(plant_path: &Path, output: Option<&Path>) -> Result<(), String> {
    let at = |e: String| format!("{}: {e}", plant_path.display());
    let text = std::fs::read_to_string(plant_path).map_err(|e| at(e.to_string()))?;
    let plant = read_plant_json(&text).map_err(at)?;
    let design = hinf_synthesis(&plant, HinfOptions::default()).map_err(at)?;
    let norm = hinf_norm(&design.closed_loop, 1e-9).map_err(at)?;
    let poles = design.closed_loop.poles().map_err(at)?;
    let abscissa = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    let report = serde_json::json!({
        "plant": plant_path.display().to_string(),
        "gamma": design.gamma,
        "gamma_rejected": design.gamma_infeasible,
        "gamma_values_tried": design.iterations,
        "closed_loop_hinf_norm": norm.value,
        "closed_loop_peak_frequency_rad_s": norm.peak_frequency,
        "closed_loop_spectral_abscissa": abscissa,
        "controller_order": design.controller.a.nrows(),
        "controller": system(&design.controller),
    });
    let text = serde_json::to_string_pretty(&report).expect("plain numbers") + "\n";
    eprintln!("gamma {:.9}, closed-loop H-infinity norm {:.9}, spectral abscissa {:.4e}", design.gamma, norm.value, abscissa);
    match output {
        Some(path) => std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Settings of `design hinf --rotor`.
pub struct RigDesignArgs<'a> {
    pub rotor: &'a Path,
    pub preset: String,
    pub speed: f64,
    pub modes: usize,
    pub order: Option<usize>,
    pub sample_rate: f64,
    /// Modes of the model the design is checked on.
    pub check_modes: usize,
    pub pd_controller: &'a Path,
    pub output: Option<&'a Path>,
    pub report: Option<&'a Path>,
    /// Figure of the loop's frequency responses and stability over speed (`--plot`).
    pub plot: Option<&'a Path>,
    /// The command line, recorded in the controller file's header.
    pub command_line: String,
    /// Changes to the preset's weights.
    pub weight_overrides: WeightOverrides,
    /// Modal damping ratio of the design model and of the check model.
    pub design_damping: f64,
    pub check_damping: f64,
    /// Sensor stations of the controller (`None`: the preset's, docs/CONTROL.md).
    pub sensors: Option<Vec<String>>,
    /// Disturbance stations of the design besides the AMBs (`None`: the preset's).
    pub disturbances: Option<Vec<String>>,
}

/// The design's plant signals: the eight sensor signals and the disk disturbances of
/// `AmbPlantSpec::thesis_rig_hinf` for the `hard` and `soft` presets, the inner sensors alone
/// for the `*-static` ones, each overridable.
pub fn rig_design_spec(args: &RigDesignArgs, damping: f64) -> AmbPlantSpec {
    let mut spec = if HinfWeights::is_static_preset(&args.preset) { AmbPlantSpec::thesis_rig(damping) } else { AmbPlantSpec::thesis_rig_hinf(damping) };
    let angle = spec.sensors[0].axis_angle;
    if let Some(sensors) = &args.sensors {
        spec.sensors = sensors.iter().map(|s| rotorsim::control::amb_plant::PlantSensor { station: s.clone(), axis_angle: angle }).collect();
    }
    if let Some(d) = &args.disturbances {
        spec.disturbance_stations = d.clone();
    }
    spec
}

/// Optional changes to a preset (docs/CONTROL.md, the spillover study).
#[derive(Default)]
pub struct WeightOverrides {
    /// `W_yi` corner [Hz] and high-frequency ratio: a rising `W_yi` bounds `T_o` above the
    /// modelled band (roll-off).
    pub displacement_corner_hz: Option<f64>,
    pub displacement_ratio: Option<f64>,
    pub effort_ratio: Option<f64>,
    pub effort_corner_hz: Option<f64>,
    pub effort_signal: Option<EffortSignal>,
}

impl WeightOverrides {
    fn apply(&self, mut w: HinfWeights) -> HinfWeights {
        let two_pi = 2.0 * std::f64::consts::PI;
        if let Some(f) = self.displacement_corner_hz {
            w.displacement.corner = two_pi * f;
        }
        if let Some(b) = self.displacement_ratio {
            w.displacement.ratio = b;
        }
        if let Some(f) = self.effort_corner_hz {
            w.effort.corner = two_pi * f;
        }
        if let Some(b) = self.effort_ratio {
            w.effort.ratio = b;
        }
        if let Some(e) = self.effort_signal {
            w.effort_signal = e;
        }
        w
    }
}

/// Speeds of the closed-loop checks [rad/s]: standstill, the thesis's 151 and 314 rad/s, and the
/// top of the speed range (SPEC 3: 6000 rpm).
pub const CHECK_SPEEDS: [f64; 4] = [0.0, 151.0, 314.0, 628.0];

pub(crate) fn toml_matrix(name: &str, m: &faer::Mat<f64>) -> String {
    let mut out = format!("{name} = [\n");
    for r in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols()).map(|c| format!("{:?}", m[(r, c)])).collect();
        out.push_str(&format!("  [{}],\n", row.join(", ")));
    }
    out.push_str("]\n");
    out
}

/// The continuous law of a controller description file (PD or state space).
pub fn controller_law(path: &Path) -> Result<(ControllerConfig, StateSpace), String> {
    let at = |e: String| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| at(e.to_string()))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| at(e.to_string()))?;
    let model = table.get("model").ok_or_else(|| at("missing the [model] table".into()))?.clone();
    let config: ControllerConfig = model.try_into().map_err(|e: toml::de::Error| at(e.to_string()))?;
    let lti = Controller::continuous_law(&config).map_err(at)?;
    Ok((config, StateSpace::new(lti.a, lti.b, lti.c, lti.d).map_err(at)?))
}

fn check_json(c: &LoopCheck) -> serde_json::Value {
    serde_json::json!({
        "speed_rad_s": c.speed,
        "modes": c.modes,
        "stable": c.stable(),
        "max_real_part": c.max_real_part,
        "worst_pole": [c.worst_pole.0, c.worst_pole.1],
        "peak_sigma_H_m_per_N": if c.peak_h.is_finite() { serde_json::json!(c.peak_h) } else { serde_json::Value::Null },
        "peak_sigma_H_frequency_rad_s": if c.peak_h_frequency.is_finite() { serde_json::json!(c.peak_h_frequency) } else { serde_json::Value::Null },
        "margins": c.margins.as_ref().map(margins_json),
    })
}

/// A peak and its frequency (`null` for a peak at infinite frequency).
fn peak_json((value, frequency): (f64, f64)) -> serde_json::Value {
    serde_json::json!({"value": value, "frequency_rad_s": if frequency.is_finite() { serde_json::json!(frequency) } else { serde_json::Value::Null }})
}

fn disk_json(alpha: f64) -> serde_json::Value {
    let (gain, phase) = disk_margin_gain_phase(alpha);
    serde_json::json!({"alpha": alpha, "gain_margin": [1.0 / gain, gain], "phase_margin_deg": phase})
}

/// The exact multi-loop disk margin (structured singular value): both bounds, the gap, the
/// critical frequency and the destabilising perturbation there.
fn multiloop_json(m: &MultiloopDiskMargin) -> serde_json::Value {
    serde_json::json!({
        "alpha_lower_bound": disk_json(m.alpha_lower),
        "alpha_upper_bound": disk_json(m.alpha_upper),
        "relative_gap": m.relative_gap(),
        "critical_frequency_rad_s": m.critical_frequency,
        "upper_bound_peak_frequency_rad_s": m.upper_bound_peak_frequency,
        "destabilising_perturbation": m.perturbation.iter().map(|d| [d.re, d.im]).collect::<Vec<_>>(),
        "frequencies_evaluated": m.evaluated_frequencies,
    })
}

pub(crate) fn margins_json(m: &LoopMargins) -> serde_json::Value {
    serde_json::json!({
        "peak_sigma_Jd": peak_json(m.peak_jd),
        "peak_sigma_So": peak_json(m.peak_so),
        "peak_sigma_To": peak_json(m.peak_to),
        "peak_sigma_Si": peak_json(m.peak_si),
        "disk_margin_input_loop_at_a_time": m.disk_margin_input_loop_at_a_time.iter().map(|&a| disk_json(a)).collect::<Vec<_>>(),
        "disk_margin_input_multiloop_lower_bound": disk_json(m.disk_margin_input_multiloop_lower_bound),
        "disk_margin_input_multiloop": multiloop_json(&m.disk_margin_input_multiloop),
        "disk_margin_output_loop_at_a_time": m.disk_margin_output_loop_at_a_time.iter().map(|&a| disk_json(a)).collect::<Vec<_>>(),
        "disk_margin_output_multiloop_lower_bound": disk_json(m.disk_margin_output_multiloop_lower_bound),
        "disk_margin_output_multiloop": multiloop_json(&m.disk_margin_output_multiloop),
    })
}

/// `design hinf --rotor <rotor.toml> --preset hard|soft`: the augmented plant of thesis Fig. 3.8
/// for the rig, synthesis, optional balanced truncation, the controller description for the
/// controller FMU, and a JSON report with the closed-loop checks on the design model and on a
/// model of `check_modes` modes at [`CHECK_SPEEDS`], next to the PD controller's.
/// Optionally with the inner PD loop of thesis Fig. 3.7 (`--inner-pd FILE`, a
/// controller file whose law is closed inside the augmented plant): the synthesis runs on that
/// plant with the PD's feedthrough left to the outer controller (the D11 loop shift,
/// `amb_design::InnerFeedthrough::InController`), and the controller written and checked is the
/// total `K_PD + K_outer` (one LTI state space the controller FMU runs).
pub fn hinf_rig_with_inner_pd(args: &RigDesignArgs, inner_pd: Option<&Path>) -> Result<(), String> {
    let at = |e: String| format!("{}: {e}", args.rotor.display());
    let text = std::fs::read_to_string(args.rotor).map_err(|e| at(e.to_string()))?;
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).map_err(at)?).map_err(at)?;
    let spec = rig_design_spec(args, args.design_damping);
    let check_spec = rig_design_spec(args, args.check_damping);
    let weights = args.weight_overrides.apply(HinfWeights::preset(&args.preset)?);
    let options = AmbDesignOptions { modes: args.modes, speed: args.speed, weights, order: args.order };
    let started = std::time::Instant::now();
    let (design, outer_order) = match inner_pd {
        None => (design_amb_hinf(&model, &spec, &options).map_err(at)?, None),
        Some(path) => {
            let (inner_config, inner) = controller_law(path)?;
            let inner_sensors: Vec<String> = inner_config.sensors.iter().map(|s| s.name.clone()).collect();
            let inner = widen_to_sensors(&inner, &inner_sensors, &spec).map_err(|e| format!("{}: {e}", path.display()))?;
            let (design, outer) = design_amb_hinf_inner_loop(&model, &spec, &options, &inner, InnerFeedthrough::InController).map_err(|e| format!("{} with inner loop {}: {e}", args.rotor.display(), path.display()))?;
            (design, Some(outer.order()))
        }
    };
    let design_seconds = started.elapsed().as_secs_f64();
    let closed_loop_norm = if design.synthesis.closed_loop.is_stable().map_err(at)? { Some(hinf_norm(&design.synthesis.closed_loop, 1e-6).map_err(at)?.value) } else { None };
    let (pd_config, pd) = controller_law(args.pd_controller)?;
    // The PD reference keeps the rig's four inner signals (thesis 3.3.1): as a controller of the
    // design's sensors it ignores the others, so both loops are compared on the same H, S_o, T_o.
    let pd_sensors: Vec<String> = pd_config.sensors.iter().map(|s| s.name.clone()).collect();
    let pd = widen_to_sensors(&pd, &pd_sensors, &spec).map_err(|e| format!("{}: {e}", args.pd_controller.display()))?;
    // What the controller FMU runs at the sample rate (its PD derivative is backward Euler, not a
    // zero-order hold of the continuous law).
    let mut sampled_config = pd_config.clone();
    sampled_config.sample_rate = Some(args.sample_rate);
    let pd_sampled = Controller::sampled_law(&sampled_config).map_err(|e| format!("{}: {e}", args.pd_controller.display()))?;
    let pd_sampled = StateSpace { sample_time: Some(1.0 / args.sample_rate), ..StateSpace::new(pd_sampled.a, pd_sampled.b, pd_sampled.c, pd_sampled.d)? };
    let pd_sampled = widen_to_sensors(&pd_sampled, &pd_sensors, &spec).map_err(|e| format!("{}: {e}", args.pd_controller.display()))?;
    let mut hinf_checks = Vec::new();
    let mut pd_checks = Vec::new();
    let design_check = check_loop(&model, &spec, args.modes, args.speed, &design.controller).map_err(at)?;
    for &speed in &CHECK_SPEEDS {
        hinf_checks.push(check_loop(&model, &check_spec, args.check_modes, speed, &design.controller).map_err(at)?);
        pd_checks.push(check_loop(&model, &check_spec, args.check_modes, speed, &pd).map_err(at)?);
    }
    let sampled: Vec<(f64, f64, f64)> = CHECK_SPEEDS
        .iter()
        .map(|&w| -> Result<(f64, f64, f64), String> {
            let h = sampled_spectral_radius(&model, &check_spec, args.check_modes, w, &design.controller, args.sample_rate)?;
            let p = sampled_spectral_radius_of(&model, &check_spec, args.check_modes, w, &pd_sampled, args.sample_rate)?;
            Ok((w, h, p))
        })
        .collect::<Result<_, _>>()
        .map_err(at)?;
    // Where the LTI design loses stability on the check model, above and below the design speed
    // (SPEC 8 asks for the onset), to 1 rad/s between the design speed and the nearest unstable
    // check speed.
    let mut onsets = serde_json::Map::new();
    let at_design = loop_abscissa(&model, &check_spec, args.check_modes, args.speed, &design.controller).map_err(at)?;
    if at_design < 0.0 {
        let above = hinf_checks.iter().find(|c| c.speed > args.speed && !c.stable());
        let below = hinf_checks.iter().rev().find(|c| c.speed < args.speed && !c.stable());
        for (key, found) in [("above_design_speed_rad_s", above), ("below_design_speed_rad_s", below)] {
            if let Some(c) = found {
                let w = stability_onset(&model, &check_spec, args.check_modes, &design.controller, args.speed, c.speed, 1.0).map_err(at)?;
                eprintln!("  stability lost {} the design speed at about {w:.0} rad/s", if key.starts_with("above") { "above" } else { "below" });
                onsets.insert(key.into(), serde_json::json!(w));
            }
        }
    }
    // The stable band on a 2 rad/s grid of [0, 628] rad/s, and the least damped closed-loop
    // modes below 100 and 200 Hz at the check speeds (issue 18's damping targets), for both loops.
    let grid: Vec<f64> = (0..=314).map(|k| 2.0 * k as f64).collect();
    let band = stable_band(&model, &check_spec, args.check_modes, &design.controller, &grid).map_err(at)?;
    let damping = |k: &StateSpace| -> Result<Vec<serde_json::Value>, String> {
        CHECK_SPEEDS
            .iter()
            .map(|&w| -> Result<serde_json::Value, String> {
                let mut entry = serde_json::json!({ "speed_rad_s": w });
                for hz in [100.0, 200.0] {
                    if let Some((zeta, p)) = least_damped_below(&model, &check_spec, args.check_modes, w, k, hz)? {
                        entry[format!("below_{hz}_hz")] = serde_json::json!({ "damping_ratio": zeta, "pole": [p.re, p.im], "hz": p.im / (2.0 * std::f64::consts::PI) });
                    }
                }
                Ok(entry)
            })
            .collect()
    };
    let hinf_damping = damping(&design.controller).map_err(at)?;
    let pd_damping = damping(&pd).map_err(at)?;
    let unreduced_checks: Vec<LoopCheck> = match design.reduction {
        Some(_) => CHECK_SPEEDS.iter().map(|&w| check_loop(&model, &check_spec, args.check_modes, w, &design.synthesis.controller)).collect::<Result<_, _>>().map_err(at)?,
        None => Vec::new(),
    };
    let report = serde_json::json!({
        "rotor": args.rotor.display().to_string(),
        "command": args.command_line,
        "preset": args.preset,
        "weights": format!("{:?}", weights),
        "design_speed_rad_s": args.speed,
        "design_modes": args.modes,
        "design_modal_damping_ratio": args.design_damping,
        "check_modal_damping_ratio": args.check_damping,
        "augmented_plant_order": design.augmented_order,
        "inner_pd_controller": inner_pd.map(|p| p.display().to_string()),
        "outer_controller_order": outer_order,
        "gamma": design.synthesis.gamma,
        "gamma_rejected": design.synthesis.gamma_infeasible,
        // What the controller achieves, independently of the gamma iteration (Hamiltonian
        // bisection on the augmented closed loop): on the eight-signal plants the iteration stops
        // far above it, where `I - YX/gamma^2` is singular to working precision (docs/CONTROL.md).
        "closed_loop_norm": closed_loop_norm,
        "design_seconds": design_seconds,
        "controller_order_synthesised": design.synthesis.controller.order(),
        "controller_order": design.controller.order(),
        "hankel_singular_values": design.reduction.as_ref().map(|r| r.hankel_singular_values.clone()),
        "reduction_error_bound": design.reduction.as_ref().map(|r| r.error_bound),
        "augmented_closed_loop_max_real_part": design.synthesis.closed_loop.poles().map_err(at)?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max),
        "design_model_check": check_json(&design_check),
        "check_modes": args.check_modes,
        "hinf_checks": hinf_checks.iter().map(check_json).collect::<Vec<_>>(),
        "hinf_unreduced_checks": unreduced_checks.iter().map(check_json).collect::<Vec<_>>(),
        "sampled_loop_spectral_radius": sampled.iter().map(|(w, h, p)| serde_json::json!({"speed_rad_s": w, "hinf": h, "pd": p})).collect::<Vec<_>>(),
        "stability_onset": onsets,
        "stable_bands_rad_s": band.iter().map(|(a, b)| [a, b]).collect::<Vec<_>>(),
        "stable_band_grid": "0 to 628 rad/s every 2 rad/s",
        "sensors": spec.sensors.iter().map(|s| s.station.clone()).collect::<Vec<_>>(),
        "disturbance_stations": spec.disturbance_stations.clone(),
        "hinf_least_damped": hinf_damping,
        "pd_least_damped": pd_damping,
        "pd_controller": args.pd_controller.display().to_string(),
        "pd_checks": pd_checks.iter().map(check_json).collect::<Vec<_>>(),
    });
    eprintln!(
        "gamma {:.6}, closed-loop norm {} (order {} -> {}), design loop max Re {:.3e}; {} modes:",
        design.synthesis.gamma,
        closed_loop_norm.map(|n| format!("{n:.6}")).unwrap_or_else(|| "unstable".into()),
        design.synthesis.controller.order(),
        design.controller.order(),
        design_check.max_real_part,
        args.check_modes
    );
    for ((h, p), s) in hinf_checks.iter().zip(&pd_checks).zip(&sampled) {
        eprintln!(
            "  Omega {:5.0}: H-inf max Re {:10.3e} peak sigma(H) {:.3e} m/N, sampled |z| {:.6} | PD max Re {:10.3e} peak {:.3e} m/N, sampled |z| {:.6}",
            h.speed, h.max_real_part, h.peak_h, s.1, p.max_real_part, p.peak_h, s.2
        );
        for (name, c) in [("H-inf", h), ("PD", p)] {
            if let Some(m) = &c.margins {
                let worst = m.disk_margin_input_loop_at_a_time.iter().copied().fold(f64::INFINITY, f64::min);
                let (gain, phase) = disk_margin_gain_phase(worst);
                eprintln!(
                    "      {name:5}: peak sigma S_o {:.3}, T_o {:.3}, J_d {:.3}; input disk margin (worst channel) {worst:.3}: gain [{:.3}, {gain:.3}], phase {phase:.1} deg; multiloop (mu) in [{:.4}, {:.4}] at {:.1} rad/s (unstructured bound {:.3})",
                    m.peak_so.0,
                    m.peak_to.0,
                    m.peak_jd.0,
                    1.0 / gain,
                    m.disk_margin_input_multiloop.alpha_lower,
                    m.disk_margin_input_multiloop.alpha_upper,
                    m.disk_margin_input_multiloop.critical_frequency,
                    m.disk_margin_input_multiloop_lower_bound
                );
            }
        }
    }
    if let Some(path) = args.plot {
        loop_figure(args, &model, &check_spec, &design.controller, &pd, path)?;
    }
    if let Some(path) = args.report {
        std::fs::write(path, serde_json::to_string_pretty(&report).expect("plain numbers") + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let k = &design.controller;
    let mut out = String::new();
    out.push_str(&format!(
        "# H-infinity controller of the thesis rig (SPEC.md section 7, docs/CONTROL.md), preset \"{}\", generated by\n#   {}\n",
        args.preset, args.command_line
    ));
    out.push_str(&format!(
        "# gamma = {:.6}; designed at Omega = {} rad/s on {} modes of {} with the thesis bearing (k_i = {:.4} N/A,\n# k_s = {:.6e} N/m, low-pass {} rad/s); controller order {} (synthesised {}).\n",
        design.synthesis.gamma,
        args.speed,
        args.modes,
        args.rotor.display(),
        spec.actuators[0].amb.k_i(),
        spec.actuators[0].amb.k_s(),
        spec.actuators[0].amb.omega_cut,
        k.order(),
        design.synthesis.controller.order()
    ));
    let stable_at: Vec<String> = hinf_checks.iter().filter(|c| c.stable()).map(|c| format!("{}", c.speed)).collect();
    let sampled_at: Vec<String> = sampled.iter().filter(|s| s.1 < 1.0).map(|s| format!("{}", s.0)).collect();
    out.push_str(&format!(
        "# Closed loop with {} modes (modal damping {}) stable at Omega = [{}] rad/s of {:?}; sampled at {} Hz: [{}].\n",
        args.check_modes,
        args.check_damping,
        stable_at.join(", "),
        CHECK_SPEEDS,
        args.sample_rate,
        sampled_at.join(", ")
    ));
    if let Some(path) = inner_pd {
        out.push_str(&format!(
            "# Designed with the inner PD loop of thesis Fig. 3.7 ({}): this is the total controller K_PD + K_outer\n# (outer order {}).\n",
            path.display(),
            outer_order.unwrap_or(0)
        ));
    }
    let sensor_names: Vec<&str> = spec.sensors.iter().map(|s| s.station.as_str()).collect();
    out.push_str(&format!("# Inputs: sensor axis signals ({} at axis_angle); outputs: bearing-axis currents. The FMU\n# discretises the continuous law by zero-order hold at sample_rate.\n", sensor_names.join(", ")));
    out.push_str("fmu = \"controller\"\n");
    out.push_str(&format!("model_name = \"Thesis rig H-infinity ({}), gamma {:.4}, {} states, {} Hz\"\n\n", args.preset, design.synthesis.gamma, k.order(), args.sample_rate));
    out.push_str(&format!("[model]\nsample_rate = {:?}\n\n", args.sample_rate));
    for s in &spec.sensors {
        out.push_str(&format!("[[model.sensors]]\nname = \"{}\"\naxis_angle = {:?}\n\n", s.station, s.axis_angle));
    }
    for a in &pd_config.actuators {
        out.push_str(&format!("[[model.actuators]]\nname = \"{}\"\n\n", a.name));
    }
    out.push_str("[model.state_space]\ndomain = \"continuous\"\n");
    out.push_str(&toml_matrix("A", &k.a));
    out.push_str(&toml_matrix("B", &k.b));
    out.push_str(&toml_matrix("C", &k.c));
    out.push_str(&toml_matrix("D", &k.d));
    match args.output {
        Some(path) => std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display())),
        None => {
            print!("{out}");
            Ok(())
        }
    }
}

/// `design hinf --plot`: the H-infinity and the PD loop on the check model at the design speed,
/// side by side: the largest singular value of `H`, `S_o` and `T_o`, `J_d`, the worst input
/// channel's disk margin at each frequency (1 Hz to the Nyquist frequency), and the largest real
/// part of the closed-loop poles over 0 to 628 rad/s (the stable band is where it is negative).
fn loop_figure(args: &RigDesignArgs, model: &RotorModel, spec: &AmbPlantSpec, hinf: &StateSpace, pd: &StateSpace, path: &Path) -> Result<(), String> {
    use crate::plot::{write_figure_with_axes, Axes, Panel, Series, COLORS};
    let at = |e: String| format!("{}: {e}", args.rotor.display());
    let two_pi = 2.0 * std::f64::consts::PI;
    let nyquist_hz = 0.5 * args.sample_rate;
    let hz: Vec<f64> = (0..400).map(|k| nyquist_hz.powf(k as f64 / 399.0)).collect();
    let w: Vec<f64> = hz.iter().map(|f| two_pi * f).collect();
    let mut curves = Vec::new();
    for k in [hinf, pd] {
        match loop_curves_at(model, spec, args.check_modes, args.speed, k, &w) {
            Ok(c) if check_loop(model, spec, args.check_modes, args.speed, k).map_err(at)?.stable() => curves.push(Some(c)),
            Ok(_) => curves.push(None),
            Err(e) => return Err(at(e)),
        }
    }
    let names = [format!("H-inf ({})", args.preset), "PD".to_string()];
    let series = |pick: &dyn Fn(&LoopCurves) -> &Vec<f64>, color: usize, suffix: &str| -> Vec<Series> {
        curves
            .iter()
            .zip(&names)
            .enumerate()
            .filter_map(|(i, (c, name))| {
                c.as_ref().map(|c| Series { label: format!("{name}{suffix}"), points: hz.iter().copied().zip(pick(c).iter().copied()).collect(), color: COLORS[(color + 2 * i) % 4], dashed: i == 1 })
            })
            .collect()
    };
    let speeds: Vec<f64> = (0..=64).map(|k| 628.0 * k as f64 / 64.0).collect();
    let mut abscissa = Vec::new();
    for (i, (k, name)) in [hinf, pd].iter().zip(&names).enumerate() {
        let points = speeds.iter().map(|&s| loop_abscissa(model, spec, args.check_modes, s, k).map(|a| (s, a))).collect::<Result<Vec<_>, _>>().map_err(at)?;
        abscissa.push(Series { label: name.clone(), points, color: COLORS[2 * i], dashed: i == 1 });
    }
    abscissa.push(Series { label: String::new(), points: vec![(0.0, 0.0), (628.0, 0.0)], color: COLORS[3], dashed: true });
    let at_speed = format!("Omega = {} rad/s, {} modes", args.speed, args.check_modes);
    let mut margin_series = series(&|c| &c.input_disk_margin, 0, " worst channel");
    margin_series.extend(series(&|c| &c.input_disk_margin_multiloop, 1, " all channels (mu)"));
    let mut so_to = series(&|c| &c.s_o, 0, " S_o");
    so_to.extend(series(&|c| &c.t_o, 1, " T_o"));
    let panels = [
        Panel { title: format!("sigma_max H, {at_speed}"), x_label: "frequency [Hz]".into(), y_label: "[m/N]".into(), series: series(&|c| &c.h, 0, "") },
        Panel { title: "sigma_max S_o, T_o".into(), x_label: "frequency [Hz]".into(), y_label: "[-]".into(), series: so_to },
        Panel { title: "sigma_max J_d".into(), x_label: "frequency [Hz]".into(), y_label: "[N/N]".into(), series: series(&|c| &c.j_d, 0, "") },
        Panel { title: "input disk margin per frequency".into(), x_label: "frequency [Hz]".into(), y_label: "alpha".into(), series: margin_series },
        Panel { title: "closed loop: max Re(pole)".into(), x_label: "Omega [rad/s]".into(), y_label: "[1/s]".into(), series: abscissa },
    ];
    let log_log = Axes { log_x: true, log_y: true };
    write_figure_with_axes(path, &panels, &[log_log, log_log, log_log, log_log, Axes::default()])?;
    eprintln!("  figure: {}", path.display());
    Ok(())
}

/// `design pd`: decentralised PD gains that make each magnetic bearing the equivalent bearing
/// `k_MB`, `d_MB` (thesis 2.15-2.16 in this project's sign convention, SPEC 5): the current
/// `i = -(k_p r + k_d r')` gives `F = k_i i + k_s r = -(k_i k_p - k_s) r - k_i k_d r'`, so
/// `k_p = (k_MB + k_s) / k_i` and `k_d = d_MB / k_i`. Writes a controller description.
pub fn pd(options: &std::collections::HashMap<String, String>, output: Option<&Path>) -> Result<(), String> {
    let thesis = rotorsim::amb::AmbParameters::thesis();
    let number = |name: &str, default: f64| -> Result<f64, String> {
        match options.get(name) {
            None => Ok(default),
            Some(text) => text
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("design pd: {name} {text}: expected a finite number > 0")),
        }
    };
    let (k_mb, d_mb, tau) = (number("--k-mb", 1.0e6)?, number("--d-mb", 3500.0)?, number("--tau", 8.0e-5)?);
    let (k_i, k_s) = (number("--k-i", thesis.k_i())?, number("--k-s", thesis.k_s())?);
    let rate = number("--sample-rate", 8192.0)?;
    let pairs_text = options.get("--pairs").map(String::as_str).unwrap_or("amb_de:s5,amb_nde:s11");
    let mut pairs = Vec::new();
    for pair in pairs_text.split(',') {
        match pair.split_once(':') {
            Some((a, s)) if !a.is_empty() && !s.is_empty() => pairs.push((a.trim(), s.trim())),
            _ => return Err(format!("design pd: --pairs {pairs_text}: expected actuator:sensor[,actuator:sensor...], not '{pair}'")),
        }
    }
    let (k_p, k_d) = ((k_mb + k_s) / k_i, d_mb / k_i);
    let mut text = format!(
        "# Decentralised PD written by `rotorfmu design pd`: each bearing k_MB = {k_mb:e} N/m, d_MB = {d_mb:e} N s/m\n\
         # with k_i = {k_i} N/A, k_s = {k_s} N/m: k_p = (k_MB + k_s) / k_i, k_d = d_MB / k_i (docs/CONTROLLER.md).\n\
         fmu = \"controller\"\nmodel_name = \"PD: k_MB = {k_mb:e} N/m, d_MB = {d_mb:e} N s/m per bearing, {rate} Hz\"\n\n[model]\nsample_rate = {rate:?}\n"
    );
    let mut sensors: Vec<&str> = Vec::new();
    for (_, s) in &pairs {
        if !sensors.contains(s) {
            sensors.push(s);
        }
    }
    for s in &sensors {
        text += &format!("\n[[model.sensors]]\nname = \"{s}\"\naxis_angle = {:?}\n", thesis.axis_angle);
    }
    for (a, _) in &pairs {
        text += &format!("\n[[model.actuators]]\nname = \"{a}\"\n");
    }
    for (a, s) in &pairs {
        text += &format!("\n[[model.pd]]\nactuator = \"{a}\"\nsensor = \"{s}\"\nk_p = {k_p:?}\nk_d = {k_d:?}\ntau = {tau:?}\n");
    }
    // Refuse what the controller FMU would refuse (names, duplicates), before writing anything.
    let table: toml::Table = toml::from_str(&text).map_err(|e| format!("design pd: {e}"))?;
    let config: ControllerConfig = table["model"].clone().try_into().map_err(|e: toml::de::Error| format!("design pd: {e}"))?;
    rotorsim::controller::Controller::new(&config).map_err(|e| format!("design pd: {e}"))?;
    eprintln!("k_p = {k_p:.6} A/m, k_d = {k_d:.6} A s/m for k_MB = {k_mb:e} N/m, d_MB = {d_mb:e} N s/m");
    match output {
        Some(path) => std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
