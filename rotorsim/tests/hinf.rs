//! H-infinity synthesis against python-control `hinfsyn` (SLICOT SB10AD), fixtures written by
//! `scripts/hinf_reference.py` into `tests/data/hinf/`.
//!
//! Reference gamma: SB10AD's optimum bracketed to 1e-9 relative by the script (bisection with
//! SB10AD's fixed-gamma mode), not hinfsyn's own returned gamma, which stops at SB10AD's internal
//! tolerance. The issue asks for agreement to 1e-3 relative; the bisection here runs to 1e-7, so
//! the two optima must agree far better unless one of the feasibility tests is wrong.
//!
//! Closed-loop check: the norm of F_l(P, K), computed by the Hamiltonian norm routine (no Riccati
//! equation), must equal the reported gamma within the gamma iteration's tolerance (bisection 1e-7
//! plus the final margin 1e-5 of `HinfOptions`): not below the largest rejected gamma (that gamma
//! would then have been accepted), and not above gamma by more than that tolerance. In exact
//! arithmetic the central controller keeps the norm at or below gamma; on four of the five
//! problems its closed loop reaches gamma itself, and rounding in the near-optimal controller
//! formulas was measured to push it up to 5e-8 (relative) above gamma, which is why the upper side
//! is checked against the tolerance rather than against gamma exactly.

use rotorsim::control::{hinf_controller_at, hinf_norm, hinf_synthesis, read_plant_json, HinfOptions};
use std::path::PathBuf;

const BISECTION_TOLERANCE: f64 = 1e-7;
const NORM_TOLERANCE: f64 = 1e-9;

fn fixture(name: &str) -> (String, serde_json::Value) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/hinf").join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    (text, value)
}

fn check(name: &str) {
    let (text, meta) = fixture(name);
    let plant = read_plant_json(&text).unwrap();
    let options = HinfOptions { relative_tolerance: BISECTION_TOLERANCE, ..HinfOptions::default() };
    let design = hinf_synthesis(&plant, options).unwrap();
    let lo_ref = meta["gamma_opt_infeasible"].as_f64().unwrap();
    let hi_ref = meta["gamma_opt_feasible"].as_f64().unwrap();
    let gamma_ref = 0.5 * (lo_ref + hi_ref);
    let rel = (design.gamma - gamma_ref).abs() / gamma_ref;
    let width = (design.gamma - design.gamma_infeasible) / design.gamma;
    assert!(width <= BISECTION_TOLERANCE + options.final_gamma_margin + 1e-12, "{name}: gamma bracket {width:.2e} wider than the iteration tolerance");
    assert!(rel < 1e-3, "{name}: gamma {} vs SB10AD optimum {gamma_ref} (relative {rel:.2e})", design.gamma);
    assert!(design.closed_loop.is_stable().unwrap(), "{name}: closed loop unstable");
    let norm = hinf_norm(&design.closed_loop, NORM_TOLERANCE).unwrap();
    let norm_rel = (design.gamma - norm.value) / design.gamma;
    let iteration_tolerance = BISECTION_TOLERANCE + options.final_gamma_margin;
    assert!(norm.value <= design.gamma * (1.0 + iteration_tolerance), "{name}: closed-loop norm {} exceeds gamma {}", norm.value, design.gamma);
    assert!(norm.upper_bound >= design.gamma_infeasible, "{name}: closed-loop norm <= {} is below the infeasible gamma {}", norm.upper_bound, design.gamma_infeasible);
    eprintln!(
        "{name}: gamma {:.9} (infeasible below {:.9}), SB10AD optimum {gamma_ref:.9} (relative difference {rel:.1e}), \
         closed-loop norm {:.9} at {:.4e} rad/s (gamma - norm = {norm_rel:.1e} gamma), controller order {}",
        design.gamma, design.gamma_infeasible, norm.value, norm.peak_frequency, design.controller.order()
    );
}

/// Textbook mixed sensitivity (Skogestad-Postlethwaite Example 2.11), D11 != 0.
#[test]
fn siso_textbook_mixed_sensitivity_matches_sb10ad() {
    check("siso_textbook");
}

/// One AMB axis, negative stiffness -2.386e6 N/m, k_i = 563.2 N/A, 50 kg (SI units unscaled).
#[test]
fn amb_one_axis_mixed_sensitivity_matches_sb10ad() {
    check("amb_one_axis");
}

/// Biproper unstable plant: D22 != 0 exercises the loop shift.
#[test]
fn biproper_plant_with_d22_matches_sb10ad() {
    check("siso_biproper_d22");
}

/// 2x2 ill-conditioned distillation column.
#[test]
fn mimo_distillation_matches_sb10ad() {
    check("mimo_distillation");
}

/// 2x2 rigid rotor on two AMBs with two unstable modes.
#[test]
fn mimo_rigid_rotor_matches_sb10ad() {
    check("mimo_rigid_rotor");
}

/// 2x2 rigid rotor plus four lightly damped bending modes: 16 states with the weights.
#[test]
fn mimo_flexible_rotor_matches_sb10ad() {
    check("mimo_flexible_rotor");
}

/// One-state plant `x' = a x + w + b2 u`, `z = x + d12 u`, `y = x + d21 w` (first-principles cases
/// where an assumption of the two-Riccati theory fails).
fn one_state_plant(a: f64, b2: f64, d12: f64, d21: f64) -> String {
    format!(r#"{{"A": [[{a}]], "B": [[1.0, {b2}]], "C": [[1.0], [1.0]], "D": [[0.0, {d12}], [{d21}, 0.0]], "nw": 1, "nu": 1, "nz": 1, "ny": 1}}"#)
}

fn synthesis_error(json: &str) -> String {
    hinf_synthesis(&read_plant_json(json).unwrap(), HinfOptions::default()).unwrap_err()
}

#[test]
fn d12_without_full_column_rank_is_refused() {
    let err = synthesis_error(&one_state_plant(-1.0, 1.0, 0.0, 1.0));
    assert!(err.contains("D12 does not have full column rank"), "{err}");
}

#[test]
fn d21_without_full_row_rank_is_refused() {
    let err = synthesis_error(&one_state_plant(-1.0, 1.0, 1.0, 0.0));
    assert!(err.contains("D21 does not have full row rank"), "{err}");
}

/// Unstable x' = x + w with no control input reaching it.
#[test]
fn unstabilisable_plant_is_refused() {
    let err = synthesis_error(&one_state_plant(1.0, 0.0, 1.0, 1.0));
    assert!(err.contains("(A, B2) is not stabilisable"), "{err}");
}

/// P12 = 1/(s + 1) - 1 = -s/(s + 1): a zero at s = 0.
#[test]
fn p12_zero_on_the_imaginary_axis_is_refused() {
    let err = synthesis_error(&one_state_plant(-1.0, 1.0, -1.0, 1.0));
    assert!(err.contains("P12") && err.contains("imaginary axis"), "{err}");
}

/// P21 = 1/(s + 1) - 1: a zero at s = 0.
#[test]
fn p21_zero_on_the_imaginary_axis_is_refused() {
    let err = synthesis_error(&one_state_plant(-1.0, 1.0, 1.0, -1.0));
    assert!(err.contains("P21") && err.contains("imaginary axis"), "{err}");
}

#[test]
fn malformed_plant_json_names_the_matrix() {
    let bad = r#"{"A": [[-1.0]], "B": [[1.0]], "C": [[1.0], [1.0]], "D": [[0.0, 1.0], [1.0, 0.0]], "nw": 1, "nu": 1, "nz": 1, "ny": 1}"#;
    let err = read_plant_json(bad).unwrap_err();
    assert!(err.starts_with("B:"), "{err}");
    let err = read_plant_json(r#"{"A": [[-1.0]]}"#).unwrap_err();
    assert!(err.contains("missing field"), "{err}");
}

/// A well-posed unstable one-state problem (P12 = (2s - 1)/(s - 1), zeros off the axis): a
/// controller exists at twice the optimal gamma and achieves it; at half the optimum there is none.
#[test]
fn fixed_gamma_design_succeeds_above_and_fails_below_the_optimum() {
    let plant = read_plant_json(&one_state_plant(1.0, 1.0, 2.0, 2.0)).unwrap();
    let design = hinf_synthesis(&plant, HinfOptions::default()).unwrap();
    let k = hinf_controller_at(&plant, 2.0 * design.gamma).unwrap();
    let cl = rotorsim::control::lft_lower(&plant.sys, 1, 1, &k).unwrap();
    assert!(hinf_norm(&cl, 1e-9).unwrap().value < 2.0 * design.gamma);
    assert!(hinf_controller_at(&plant, 0.5 * design.gamma).is_err());
}
