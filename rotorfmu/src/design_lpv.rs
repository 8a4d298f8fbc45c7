//! `rotorfmu design lpv`: gain-scheduled H-infinity synthesis (SPEC 8, thesis 3.5-3.6) by LMIs
//! (`rotorsim-lmi`) or from one Riccati pair (`rotorsim::control::hinf_lpv`), for a generic
//! polytope of augmented plants or for the rig on [0, Omega_max].

use crate::design::{controller_law, system as json_system, toml_matrix};
use rotorsim::control::amb_design::{check_loop_with, loop_abscissa, plant_with_modes, sampled_spectral_radius};
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::hinf_lpv::{central_scheduled_synthesis, riccati_lpv_synthesis, CentralScheduledOptions, RiccatiLpvDesign, RiccatiLpvOptions};
use rotorsim::control::{hinf_norm, lft_lower, read_plant_json, AugmentedPlant, StateSpace};
use rotorsim::rotor::{RotorConfig, RotorModel};
use rotorsim_lmi::lpv::{bounded_real_lmi, interpolate, lpv_synthesis, segment_weights, LmiOptions, LpvDesign};
use std::path::{Path, PathBuf};

pub const USAGE: &str = "\
  rotorfmu design lpv <vertex0.json> <vertex1.json> ... [--method lmi|riccati|central] [--decay-rate A]
                      [--gamma-factor F] [-o <report.json>]
      Polytopic H-infinity synthesis (docs/CONTROL.md): vertex plants in the `design hinf` JSON
      format sharing B2, C2, D12, D21 (D22 = 0). `lmi` (default): the LMIs on Clarabel's PSD
      cone, any number of vertices. `riccati`: two vertices differing in A only, one Riccati
      pair with a bound on the speed dependence, closed-loop poles left of -A (default 0.5 1/s).
      `central`: two vertices differing in A only, the central controller of the centre plant's
      Riccati pair at F times its optimum (default 1.05) with each vertex's A inside, designed
      for decay rate A (default 2 1/s); certified only if a common Lyapunov matrix is found,
      otherwise for frozen speeds as checked. Reports gamma, the vertex controllers and, for two
      vertices, the scheduled loop at 21 points of the segment (stability, norm, and for `lmi`
      the common Lyapunov certificate).
  rotorfmu design lpv --rotor <rotor.toml> --preset hard|soft [--omega-max W] [--modes N]
                      [--method central|riccati|lmi] [--decay-rate A] [--gamma-factor F]
                      [--damping Z] [--check-damping Z] [--check-modes M] [--grid-points G]
                      [--sample-rate HZ] [--pd-controller <pd.toml>] [--report <r.json>] [-o <controller.toml>]
      The rig's LPV controller on [0, W] (default 628 rad/s, 18 modes, method central): vertex
      plants at 0 and W (only A depends on the speed), written as a controller description with
      [model.lpv] scheduled on the Omega input, and a report with the loop at 21 speeds on the
      design model and on M modes (default 40), and the spectral abscissa on M modes at G speeds
      (default 315, every 2 rad/s on [0, 628]). Z: modal damping ratio of the design and check
      models (default 0). `riccati` is certified on 4 or 10 modes but spills over onto the
      unmodelled bending modes; the LMI method fails on the rig (docs/CONTROL.md).
";

/// What every method delivers: vertex controllers with a level, certified by a common Lyapunov
/// matrix or (the `central` method without one) the larger frozen-speed vertex norm.
struct Scheduled {
    gamma: f64,
    certified: bool,
    controllers: Vec<StateSpace>,
    report: serde_json::Value,
}

fn riccati_json(d: &RiccatiLpvDesign, options: &RiccatiLpvOptions, seconds: f64) -> serde_json::Value {
    serde_json::json!({
        "method": "riccati",
        "gamma": d.gamma,
        "gamma_certified": d.gamma,
        "riccati_gamma": d.riccati_gamma,
        "vertex_lti_optima": d.vertex_optima,
        "vertex_norms": d.vertex_norms,
        "decay_rate_per_s": options.decay_rate,
        "uncertainty_scale": d.scale,
        "rank_of_dA": d.rank,
        "certificate": d.certificate.iter().map(|c| serde_json::json!({"largest_eigenvalue": c.largest, "rounding_bound": c.rounding})).collect::<Vec<_>>(),
        "riccati_pairs_tried": d.evaluations,
        "seconds": seconds,
        "controller_order": d.controllers[0].order(),
    })
}

fn lmi_scheduled(vertices: &[AugmentedPlant]) -> Result<(Scheduled, LpvDesign), String> {
    let design = lpv_synthesis(vertices, &LmiOptions::default())?;
    let mut report = design_json(&design);
    report["method"] = serde_json::json!("lmi");
    Ok((Scheduled { gamma: design.gamma_controllers, certified: true, controllers: design.controllers.clone(), report }, design))
}

fn riccati_scheduled(vertices: &[AugmentedPlant], options: &std::collections::HashMap<&str, String>) -> Result<Scheduled, String> {
    let decay_rate = match options.get("--decay-rate") {
        Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite() && *x >= 0.0).ok_or_else(|| format!("design lpv: --decay-rate must be a number >= 0 [1/s], got '{v}'"))?,
        None => RiccatiLpvOptions::default().decay_rate,
    };
    let ropts = RiccatiLpvOptions { decay_rate, ..RiccatiLpvOptions::default() };
    let started = std::time::Instant::now();
    let design = riccati_lpv_synthesis(vertices, &ropts)?;
    let report = riccati_json(&design, &ropts, started.elapsed().as_secs_f64());
    Ok(Scheduled { gamma: design.gamma, certified: true, controllers: design.controllers, report })
}

fn nonnegative(options: &std::collections::HashMap<&str, String>, name: &str, default: f64) -> Result<f64, String> {
    match options.get(name) {
        Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite() && *x >= 0.0).ok_or_else(|| format!("design lpv: {name} must be a number >= 0, got '{v}'")),
        None => Ok(default),
    }
}

fn central_scheduled(vertices: &[AugmentedPlant], options: &std::collections::HashMap<&str, String>) -> Result<Scheduled, String> {
    let defaults = CentralScheduledOptions::default();
    let decay_rate = nonnegative(options, "--decay-rate", defaults.decay_rate)?;
    let gamma_factor = match options.get("--gamma-factor") {
        Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 1.0).ok_or_else(|| format!("design lpv: --gamma-factor must be a number > 1, got '{v}'"))?,
        None => defaults.gamma_factor,
    };
    let copts = CentralScheduledOptions { gamma_factor, decay_rate };
    let started = std::time::Instant::now();
    let design = central_scheduled_synthesis(vertices, &copts)?;
    let seconds = started.elapsed().as_secs_f64();
    let frozen = design.vertex_norms.iter().copied().fold(0.0, f64::max);
    let (gamma, certified, certificate) = match &design.certificate {
        Ok((level, _)) => (*level, true, serde_json::json!({"certified": true, "level": level})),
        Err(why) => (frozen, false, serde_json::json!({"certified": false, "why": why})),
    };
    let report = serde_json::json!({
        "method": "central",
        "gamma": gamma,
        "gamma_certified": if certified { serde_json::json!(gamma) } else { serde_json::Value::Null },
        "centre_lti_optimum": design.centre_optimum,
        "riccati_gamma": design.riccati_gamma,
        "gamma_factor": gamma_factor,
        "vertex_norms": design.vertex_norms,
        "decay_rate_per_s": decay_rate,
        "certificate": certificate,
        "seconds": seconds,
        "controller_order": design.controllers[0].order(),
    });
    Ok(Scheduled { gamma, certified, controllers: design.controllers, report })
}

fn scheduled(method: &str, vertices: &[AugmentedPlant], options: &std::collections::HashMap<&str, String>) -> Result<(Scheduled, Option<LpvDesign>), String> {
    match method {
        "lmi" => lmi_scheduled(vertices).map(|(s, d)| (s, Some(d))),
        "riccati" => Ok((riccati_scheduled(vertices, options)?, None)),
        _ => Ok((central_scheduled(vertices, options)?, None)),
    }
}

/// `--method lmi` in a build without the `lmi` feature (Clarabel and the system OpenBLAS).
const NO_LMI: &str = "design lpv: --method lmi (the default for vertex files) needs the LMI solver, which this build of rotorfmu leaves out: rebuild with `cargo build --release -p rotorfmu --features lmi` (needs Debian's libopenblas-dev), or use --method riccati or central";

/// `--method`: `lmi`, `riccati` or `central`, or the default.
fn method<'a>(options: &'a std::collections::HashMap<&str, String>, default: &'a str) -> Result<&'a str, String> {
    match options.get("--method").map(String::as_str).unwrap_or(default) {
        "lmi" if !cfg!(feature = "lmi") => Err(NO_LMI.to_string()),
        m @ ("lmi" | "riccati" | "central") => Ok(m),
        other => Err(format!("design lpv: --method {other}: lmi, riccati or central")),
    }
}

fn design_json(d: &LpvDesign) -> serde_json::Value {
    serde_json::json!({
        "gamma": d.gamma,
        "gamma_certified": d.gamma_controllers,
        "riccati_lower_bound": d.riccati_lower_bound,
        "solver_status": d.status,
        "solver_iterations": d.iterations,
        "solver_seconds": d.seconds,
        "problem_scaling": {"frequency_rad_s": d.scaling.frequency, "control": d.scaling.control, "measurement": d.scaling.measurement},
        "controller_order": d.controllers[0].order(),
    })
}

/// The scheduled loop at `points` points of a two-vertex segment: spectral abscissa, norm
/// (Hamiltonian bisection) and the bounded-real LMI with the common Lyapunov matrix.
fn segment_checks(vertices: &[AugmentedPlant], controllers: &[StateSpace], lmi: Option<&LpvDesign>, points: usize) -> Result<Vec<serde_json::Value>, String> {
    let mut out = Vec::new();
    for k in 0..points {
        let theta = k as f64 / (points - 1) as f64;
        let w = segment_weights(theta, 0.0, 1.0);
        let mut plant = vertices[0].clone();
        plant.sys.a = &rotorsim::control::dense::scale(&vertices[0].sys.a, w[0]) + &rotorsim::control::dense::scale(&vertices[1].sys.a, w[1]);
        plant.sys.b = &rotorsim::control::dense::scale(&vertices[0].sys.b, w[0]) + &rotorsim::control::dense::scale(&vertices[1].sys.b, w[1]);
        plant.sys.c = &rotorsim::control::dense::scale(&vertices[0].sys.c, w[0]) + &rotorsim::control::dense::scale(&vertices[1].sys.c, w[1]);
        plant.sys.d = &rotorsim::control::dense::scale(&vertices[0].sys.d, w[0]) + &rotorsim::control::dense::scale(&vertices[1].sys.d, w[1]);
        let controller = interpolate(controllers, &w);
        let closed = lft_lower(&plant.sys, plant.nu, plant.ny, &controller)?;
        let abscissa = closed.poles()?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let norm = if abscissa < 0.0 { Some(hinf_norm(&closed, 1e-6)?.value) } else { None };
        let mut point = serde_json::json!({"theta": theta, "spectral_abscissa": abscissa, "norm": norm});
        if let Some(design) = lmi {
            point["bounded_real_lmi_relative_eigenvalue"] = serde_json::json!(bounded_real_lmi(&closed, &design.lyapunov, design.gamma_controllers)?);
        }
        out.push(point);
    }
    Ok(out)
}

fn write_text(output: Option<&Path>, text: &str) -> Result<(), String> {
    match output {
        Some(path) => std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Entry point: `args` are the words after `design lpv`.
pub fn main(args: &[String]) -> Result<(), String> {
    let mut files = Vec::new();
    let mut options = std::collections::HashMap::new();
    let mut words = args.iter();
    while let Some(word) = words.next() {
        match word.as_str() {
            "-o" | "--output" | "--rotor" | "--preset" | "--omega-max" | "--modes" | "--sample-rate" | "--pd-controller" | "--report" | "--method" | "--decay-rate" | "--check-modes" | "--gamma-factor" | "--damping" | "--check-damping" | "--grid-points" => {
                let value = words.next().ok_or_else(|| format!("design lpv: {word} needs a value\n{USAGE}"))?;
                options.insert(word.as_str(), value.clone());
            }
            s if s.starts_with('-') => return Err(format!("design lpv: unknown option '{s}'\n{USAGE}")),
            s => files.push(PathBuf::from(s)),
        }
    }
    let output = options.get("-o").or(options.get("--output")).map(PathBuf::from);
    match options.get("--rotor") {
        Some(rotor) if files.is_empty() => rig(Path::new(rotor), &options, output.as_deref()),
        Some(_) => Err(format!("design lpv: give vertex plant files or --rotor, not both\n{USAGE}")),
        None if files.len() >= 1 => generic(&files, &options, output.as_deref()),
        None => Err(format!("design lpv: no vertex plant files and no --rotor\n{USAGE}")),
    }
}

fn generic(files: &[PathBuf], options: &std::collections::HashMap<&str, String>, output: Option<&Path>) -> Result<(), String> {
    let vertices = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
            read_plant_json(&text).map_err(|e| format!("{}: {e}", f.display()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let method = method(options, "lmi")?;
    let (scheduled, lmi) = scheduled(method, &vertices, options).map_err(|e| format!("design lpv: {e}"))?;
    let mut report = scheduled.report.clone();
    report["vertices"] = serde_json::json!(files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>());
    report["controllers"] = serde_json::json!(scheduled.controllers.iter().map(json_system).collect::<Vec<_>>());
    if vertices.len() == 2 {
        report["segment"] = serde_json::json!(segment_checks(&vertices, &scheduled.controllers, lmi.as_ref(), 21)?);
    }
    eprintln!("{method}: {} gamma {:.6}", if scheduled.certified { "certified" } else { "frozen-speed (not certified)" }, scheduled.gamma);
    write_text(output, &(serde_json::to_string_pretty(&report).expect("plain numbers") + "\n"))
}

fn rig(rotor: &Path, options: &std::collections::HashMap<&str, String>, output: Option<&Path>) -> Result<(), String> {
    let at = |e: String| format!("{}: {e}", rotor.display());
    let number = |name: &str, default: f64| -> Result<f64, String> {
        match options.get(name) {
            Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0).ok_or_else(|| format!("design lpv: {name} must be a positive number, got '{v}'")),
            None => Ok(default),
        }
    };
    let preset = options.get("--preset").ok_or_else(|| format!("design lpv --rotor: --preset hard|soft is required\n{USAGE}"))?;
    let weights = HinfWeights::preset(preset).map_err(|e| format!("design lpv: --preset: {e}"))?;
    let method = method(options, "central")?;
    let omega_max = number("--omega-max", 628.0)?;
    let sample_rate = number("--sample-rate", 8192.0)?;
    // The eight-signal presets design on 10 modes, the first reading's on 18 (docs/CONTROL.md).
    let first_reading = HinfWeights::is_static_preset(preset);
    let modes = match options.get("--modes") {
        Some(v) => v.parse::<usize>().ok().filter(|&m| m > 0).ok_or_else(|| format!("design lpv: --modes must be a positive integer, got '{v}'"))?,
        None if first_reading => 18,
        None => 10,
    };
    let pd_path = PathBuf::from(options.get("--pd-controller").cloned().unwrap_or_else(|| "configs/rig-pd-controller.toml".into()));
    let (pd_config, _) = controller_law(&pd_path)?;
    let text = std::fs::read_to_string(rotor).map_err(|e| at(e.to_string()))?;
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).map_err(at)?).map_err(at)?;
    // The signals of the preset: all four sensor planes and disturbances at the disks for `hard`
    // and `soft`, the inner sensors for the `*-static` first reading (as `design hinf`).
    let signals = |damping: f64| if first_reading { AmbPlantSpec::thesis_rig(damping) } else { AmbPlantSpec::thesis_rig_hinf(damping) };
    let spec = signals(nonnegative(options, "--damping", 0.0)?);
    let check_spec = signals(nonnegative(options, "--check-damping", 0.0)?);
    // Vertices at 0 and omega_max: the reduced plant at rest with the gyroscopic term fed back
    // (Fig. 3.19), so only A depends on the speed; one state scaling for both.
    let mut vertices = [0.0, omega_max]
        .iter()
        .map(|&w| augmented_plant(&plant_with_modes(&model, &spec, modes, w).map_err(at)?, &weights))
        .collect::<Result<Vec<_>, _>>()?;
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    let check_modes = match options.get("--check-modes") {
        Some(v) => v.parse::<usize>().ok().filter(|&m| m > 0).ok_or_else(|| format!("design lpv: --check-modes must be a positive integer, got '{v}'"))?,
        None => 40,
    };
    let started = std::time::Instant::now();
    let failed = |e: String| {
        format!(
            "design lpv: no LPV controller ({method}) for {} on [0, {omega_max}] rad/s ({modes} modes, preset {preset}, augmented order {}) after {:.0} s: {e}",
            rotor.display(),
            vertices[0].sys.order(),
            started.elapsed().as_secs_f64()
        )
    };
    let design = scheduled(method, &vertices, options).map_err(failed)?.0;
    // The scheduled loop on a speed grid: the augmented closed loop's norm (independent of the
    // certificate), and the bearing loop on the design model and on `check_modes` modes
    // (spillover), continuous and sampled at the controller FMU's rate.
    let mut checks = Vec::new();
    for k in 0..=20 {
        let speed = omega_max * k as f64 / 20.0;
        let controller = interpolate(&design.controllers, &segment_weights(speed, 0.0, omega_max));
        let mut plant = augmented_plant(&plant_with_modes(&model, &spec, modes, speed).map_err(at)?, &weights)?;
        plant.sys = scale_states(&plant.sys, &scaling);
        let closed = lft_lower(&plant.sys, plant.nu, plant.ny, &controller)?;
        let norm = if closed.is_stable()? { Some(hinf_norm(&closed, 1e-6)?.value) } else { None };
        let c = check_loop_with(&model, &spec, modes, speed, &controller, false).map_err(at)?;
        // Margins at the vertices and the centre only (thesis Fig. 3.22-3.23 compares them with
        // the LTI designs'); mu at every speed would take minutes.
        let full = check_loop_with(&model, &check_spec, check_modes, speed, &controller, k % 10 == 0).map_err(at)?;
        let sampled = sampled_spectral_radius(&model, &check_spec, check_modes, speed, &controller, sample_rate).map_err(at)?;
        let finite = |x: f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
        checks.push(serde_json::json!({
            "speed_rad_s": speed,
            "augmented_norm": norm,
            "max_real_part": c.max_real_part,
            "peak_sigma_H_m_per_N": finite(c.peak_h),
            "check_modes_max_real_part": full.max_real_part,
            "check_modes_peak_sigma_H_m_per_N": finite(full.peak_h),
            "sampled_spectral_radius": sampled,
            "check_modes_margins": full.margins.as_ref().map(crate::design::margins_json),
        }));
    }
    // Frozen-speed stability on a fine grid of the check model: the `central` method has no
    // certificate for the speeds between the 21 above.
    let grid_points = match options.get("--grid-points") {
        Some(v) => v.parse::<usize>().ok().filter(|&g| g >= 2).ok_or_else(|| format!("design lpv: --grid-points must be an integer >= 2, got '{v}'"))?,
        None => 315,
    };
    let mut worst = (f64::NEG_INFINITY, 0.0);
    for k in 0..grid_points {
        let speed = omega_max * k as f64 / (grid_points - 1) as f64;
        let controller = interpolate(&design.controllers, &segment_weights(speed, 0.0, omega_max));
        let abscissa = loop_abscissa(&model, &check_spec, check_modes, speed, &controller).map_err(at)?;
        if abscissa > worst.0 {
            worst = (abscissa, speed);
        }
    }
    let mut report = design.report.clone();
    report["check_grid"] = serde_json::json!({"points": grid_points, "worst_max_real_part": worst.0, "at_speed_rad_s": worst.1});
    report["check_modes"] = serde_json::json!(check_modes);
    report["design_modal_damping_ratio"] = serde_json::json!(spec.modal_damping_ratio);
    report["check_modal_damping_ratio"] = serde_json::json!(check_spec.modal_damping_ratio);
    report["rotor"] = serde_json::json!(rotor.display().to_string());
    report["preset"] = serde_json::json!(preset);
    report["omega_max_rad_s"] = serde_json::json!(omega_max);
    report["modes"] = serde_json::json!(modes);
    report["checks"] = serde_json::json!(checks);
    if let Some(path) = options.get("--report") {
        std::fs::write(path, serde_json::to_string_pretty(&report).expect("plain numbers") + "\n").map_err(|e| format!("{path}: {e}"))?;
    }
    let level = if design.certified { "certified gamma" } else { "frozen-speed gamma (vertex norms; no common Lyapunov matrix found)" };
    let mut out = format!(
        "# LPV H-infinity controller of the thesis rig (SPEC 8), preset \"{preset}\", on [0, {omega_max}] rad/s, {modes} modes;\n# {level} {:.6} ({method} method); check model {check_modes} modes, worst max Re {:.3} 1/s over {grid_points} speeds.\n# Generated by rotorfmu design lpv.\nfmu = \"controller\"\nmodel_name = \"Thesis rig LPV H-infinity ({preset}), gamma {:.4}, {} states, {} Hz\"\n\n[model]\nsample_rate = {sample_rate:?}\n\n",
        design.gamma,
        worst.0,
        design.gamma,
        design.controllers[0].order(),
        sample_rate
    );
    for s in &spec.sensors {
        out.push_str(&format!("[[model.sensors]]\nname = \"{}\"\naxis_angle = {:?}\n\n", s.station, s.axis_angle));
    }
    for a in &pd_config.actuators {
        out.push_str(&format!("[[model.actuators]]\nname = \"{}\"\n\n", a.name));
    }
    out.push_str(&format!("[model.lpv]\nspeeds = [0.0, {omega_max:?}]\n\n"));
    for k in &design.controllers {
        out.push_str("[[model.lpv.vertices]]\ndomain = \"continuous\"\n");
        for (name, m) in [("A", &k.a), ("B", &k.b), ("C", &k.c), ("D", &k.d)] {
            out.push_str(&toml_matrix(name, m));
        }
        out.push('\n');
    }
    write_text(output, &out)
}
