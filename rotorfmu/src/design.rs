//! `rotorfmu design ...`: controller design commands on the library's synthesis.

use rotorsim::control::{hinf_norm, hinf_synthesis, read_plant_json, HinfOptions, StateSpace};
use std::path::Path;

fn rows(m: &faer::Mat<f64>) -> serde_json::Value {
    serde_json::Value::Array((0..m.nrows()).map(|r| serde_json::json!((0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<f64>>())).collect())
}

fn system(s: &StateSpace) -> serde_json::Value {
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
