//! Is there a common quadratic Lyapunov function for the two vertex closed loops of the rig's
//! scheduled LPV controller (configs/rig-lpv-hard.toml, 0 and 628 rad/s)? With one, the loop is
//! stable for any speed variation, however fast (thesis 3.49); without, only for frozen or
//! slowly varying speed. The closed loops as `rotorfmu design lpv` builds the design model.
//! `cargo run --release -p rotorsim-lmi --example rig_lpv_certificate -- [augmented]`
//! (env: CONTROLLER=rig-lpv8-hard.toml for another file of configs/, whose design model follows
//! its sensors: the eight-signal plants on 10 modes for four sensor planes, else the inner
//! sensors on 18 modes; SOLVER=clarabel, COORDS=lyapunov, DECAY_STEPS=k bisection SDPs on the decay rate,
//! LMI_VERBOSE=1, CERTIFICATE=FILE writes P as JSON). About 2.5 min (plain, order 84) and 5 min (augmented, order 88).
//!
//! Found on 2026-12-15 (barrier solver, balanced modal coordinates of the centre loop): a common
//! P for both, checked on the balanced loops (a power-of-2 scaling, so the closed loops exactly):
//! plain loop decay rate 1.703 1/s (largest eigenvalue -3.4e-2 at that rate, rounding bound
//! 1.3e-7), augmented loop 1.624 1/s (-3.3e-2, bound 1.3e-4); the frozen loops' slowest mode,
//! -1.95 1/s, bounds any quadratic decay rate from above. Clarabel: see `cqlf`.
use faer::Mat;
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, closed_loop, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::dense::*;
use rotorsim::control::{lft_lower, StateSpace};
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::{RotorConfig, RotorModel};
use rotorsim_lmi::cqlf::{common_lyapunov_stability, lyapunov_check, negative_real_product_eigenvalues, CommonLyapunovOptions, CqlfSolver};

const SPEEDS: [f64; 2] = [0.0, 628.0];

fn main() {
    let augmented = std::env::args().any(|a| a == "augmented");
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/");
    let model = RotorModel::assemble(&RotorConfig::from_toml(&std::fs::read_to_string(format!("{root}rig.toml")).unwrap()).unwrap()).unwrap();
    let file = std::env::var("CONTROLLER").unwrap_or_else(|_| "rig-lpv-hard.toml".into());
    let table: toml::Table = toml::from_str(&std::fs::read_to_string(format!("{root}{file}")).unwrap()).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    // The design model `design lpv --rotor` used: eight signals on 10 modes, or the first reading.
    let eight = config.sensors.len() == 4;
    let (modes, preset) = if eight { (10, "hard") } else { (18, "hard-static") };
    let controllers: Vec<StateSpace> = SPEEDS
        .iter()
        .map(|&w| {
            let k = Controller::continuous_law_at(&config, w).unwrap();
            StateSpace::new(k.a, k.b, k.c, k.d).unwrap()
        })
        .collect();
    let spec = if eight { AmbPlantSpec::thesis_rig_hinf(0.002) } else { AmbPlantSpec::thesis_rig(0.002) };
    println!("{file}: {} sensor planes, design model {modes} modes", config.sensors.len());
    let loops: Vec<Mat<f64>> = if augmented {
        let weights = HinfWeights::preset(preset).unwrap();
        let mut plants: Vec<_> = SPEEDS.iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, modes, w).unwrap(), &weights).unwrap()).collect();
        let scaling = balancing_scaling(&plants[0].sys.a);
        for p in &mut plants {
            p.sys = scale_states(&p.sys, &scaling);
        }
        plants.iter().zip(&controllers).map(|(p, k)| lft_lower(&p.sys, p.nu, p.ny, k).unwrap().a).collect()
    } else {
        SPEEDS.iter().zip(&controllers).map(|(&w, k)| closed_loop(&plant_with_modes(&model, &spec, modes, w).unwrap(), k).unwrap().a).collect()
    };
    let n = loops[0].nrows();
    println!("{} closed loops, order {n} (controller order {})", if augmented { "augmented" } else { "plain" }, controllers[0].order());
    for (w, a) in SPEEDS.iter().zip(&loops) {
        println!("  {w:5} rad/s: spectral abscissa {:.4} 1/s, |A| {:.3e}", spectral_abscissa(a).unwrap(), sigma_max(a));
    }
    let diff = &loops[1] - &loops[0];
    let sv: Vec<f64> = diff.singular_values().unwrap();
    let rank = sv.iter().filter(|&&s| s > 1e-9 * sv[0]).count();
    println!("  A1 - A0: norm {:.3e}, numerical rank {rank}", sv[0]);
    for k in 0..=20 {
        let l = k as f64 / 20.0;
        let a = &scale(&loops[0], 1.0 - l) + &scale(&loops[1], l);
        if k % 5 == 0 {
            println!("  l = {l:.2}: spectral abscissa {:.4}", spectral_abscissa(&a).unwrap());
        }
    }
    // Coordinates: the loops balanced by one diagonal scaling, then the real modal form of the
    // centre loop (2x2 blocks [s w; -w s] per complex pair, unit-norm columns), where P = I
    // gives the centre loop exactly its own decay rate (the slowest mode's -s): the lightly
    // damped modes are no longer swamped by the 1e5 rad/s poles. COORDS=lyapunov skips this.
    let modal = std::env::var("COORDS").as_deref() != Ok("lyapunov");
    let centre = scale(&(&loops[0] + &loops[1]), 0.5);
    let balancing = rotorsim::control::amb_plant::balancing_scaling(&centre);
    let d = Mat::<f64>::from_fn(n, n, |r, c| if r == c { balancing[r] } else { 0.0 });
    let balanced = &(&inv(&d, "the balancing").unwrap() * &centre) * &d;
    let modal_basis = if modal { real_modal_basis(&balanced) } else { eye(n) };
    let modal_basis_inv = inv(&modal_basis, "the modal basis").unwrap();
    let transform = &d * &modal_basis;
    let transform_inv = inv(&transform, "the modal basis").unwrap();
    println!("modal coordinates {modal}: cond T {:.3e}", sigma_max(&transform) * sigma_max(&transform_inv));
    let original = loops.clone();
    // Powers of 2: the balanced loops are the original ones exactly (no rounding).
    let balanced_loops: Vec<Mat<f64>> = loops.iter().map(|a| Mat::<f64>::from_fn(n, n, |r, c| a[(r, c)] * balancing[c] / balancing[r])).collect();
    let loops: Vec<Mat<f64>> = balanced_loops.iter().map(|a| &(&modal_basis_inv * a) * &modal_basis).collect();
    if modal {
        for (w, a) in SPEEDS.iter().zip(&loops) {
            let c = lyapunov_check(a, &eye(n), 0.0).unwrap();
            println!("  P = I (modal) at {w} rad/s: largest eigenvalue of A'+A {:.4e}", c.largest);
        }
    }
    let negative = negative_real_product_eigenvalues(&loops[0], &loops[1]).unwrap();
    println!("real negative eigenvalues of A0 A1 (each excludes a common P): {} {:?}", negative.len(), negative.iter().take(6).collect::<Vec<_>>());
    // Clarabel's dense PSD-cone KKT blocks are too slow at order 84 (3.5 GB, the first
    // factorisation not done after 6 min); the barrier method is the default here.
    let solver = if std::env::var("SOLVER").as_deref() == Ok("clarabel") { CqlfSolver::Clarabel } else { CqlfSolver::Barrier { stop_at: f64::INFINITY } };
    println!("solver {solver:?}");
    let options = CommonLyapunovOptions { solver, verbose: std::env::var("LMI_VERBOSE").is_ok(), decay_steps: std::env::var("DECAY_STEPS").map(|s| s.parse().unwrap()).unwrap_or(0), ..Default::default() };
    let t0 = std::time::Instant::now();
    match common_lyapunov_stability(&loops, None, &options) {
        Ok(found) => {
            println!("common Lyapunov matrix found: decay rate {:.4} 1/s (time scale {:.3e} rad/s, cond L {:.3e}), {:.1} s", found.decay_rate, found.time_scale, found.candidate_condition, t0.elapsed().as_secs_f64());
            for (alpha, t_opt, s) in &found.solves {
                println!("  SDP at alpha {alpha:.4}: {} , {} iterations, {:.1} s, t = {t_opt:.3e}", s.status, s.iterations, s.seconds);
            }
            for (w, c) in SPEEDS.iter().zip(&found.checks) {
                println!("  check at {w} rad/s: largest eigenvalue {:.4e} 1/s, rounding bound {:.3e}, certified {}", c.largest, c.rounding, c.certified());
            }
            // The modal form is a rounded similarity; so check again on matrices exactly equal
            // to the closed loops: the balanced ones (power-of-2 scaling), P_bal = V^-T P V^-1,
            // and the original ones, P_orig = T^-T P T^-1 (larger rounding bound: cond P_orig).
            let p_bal = sym(&(&(&t(&modal_basis_inv) * &found.p) * &modal_basis_inv));
            let p_orig = sym(&(&(&t(&transform_inv) * &found.p) * &transform_inv));
            // CERTIFICATE=FILE: the matrix in the loops' own coordinates, for the test that checks
            // it against the committed controller (rotorfmu/tests/design_rig.rs). Rust prints the
            // shortest decimal that reads back to the same f64.
            if let Ok(path) = std::env::var("CERTIFICATE") {
                let rows: Vec<String> = (0..n).map(|r| format!("[{}]", (0..n).map(|c| format!("{:e}", p_orig[(r, c)])).collect::<Vec<_>>().join(", "))).collect();
                let text = format!(
                    "{{\n\"what\": \"common quadratic Lyapunov matrix P of the two vertex closed loops of configs/{} (plain loop: the {}-mode rig plant{} with 0.2 % modal damping at 0 and 628 rad/s, closed with the vertex controllers; states: plant, then controller), A_i'P + P A_i < 0; written by CONTROLLER={} cargo run --release -p rotorsim-lmi --example rig_lpv_certificate\",\n\"loop\": \"{}\",\n\"decay_rate_found\": {:e},\n\"P\": [\n{}\n]\n}}\n",
                    file,
                    modes,
                    if eight { " with all eight sensor signals" } else { "" },
                    file,
                    if augmented { "augmented" } else { "plain" },
                    found.decay_rate,
                    rows.join(",\n")
                );
                std::fs::write(&path, text).unwrap();
                println!("wrote {path}");
            }
            for (name, p, set) in [("balanced", &p_bal, &balanced_loops), ("original", &p_orig, &original)] {
                let at_zero: Vec<_> = set.iter().map(|a| lyapunov_check(a, p, 0.0).unwrap()).collect();
                let rate = 0.99 * at_zero.iter().map(|c| -(c.largest + c.rounding) / 2.0).fold(f64::INFINITY, f64::min);
                for ((w, a), c) in SPEEDS.iter().zip(set).zip(&at_zero) {
                    let at_rate = lyapunov_check(a, p, rate.max(0.0)).unwrap();
                    println!(
                        "  {name} coordinates, {w} rad/s: decay 0: largest {:.4e}, rounding {:.3e}, certified {}; decay {:.4}: largest {:.4e}, certified {}",
                        c.largest, c.rounding, c.certified(), rate.max(0.0), at_rate.largest, at_rate.certified()
                    );
                }
            }
        }
        Err(e) => println!("no common Lyapunov matrix: {e} ({:.1} s)", t0.elapsed().as_secs_f64()),
    }
}

/// Real modal basis of `a`: for each complex pair `s + i w` with eigenvector `u + i v` the
/// columns `u, v` (`a [u v] = [u v] [s w; -w s]`), real eigenvectors as they are; each pair
/// scaled to unit Frobenius norm.
fn real_modal_basis(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let evd = a.eigen().unwrap();
    let values = evd.S().column_vector();
    let vectors = evd.U();
    let scale_all = sigma_max(a);
    let mut t = zeros(n, n);
    let mut col = 0;
    for k in 0..n {
        let z = values[k];
        if z.im.abs() <= 1e-12 * scale_all {
            let norm = (0..n).map(|i| vectors[(i, k)].re.powi(2)).sum::<f64>().sqrt();
            for i in 0..n {
                t[(i, col)] = vectors[(i, k)].re / norm;
            }
            col += 1;
        } else if z.im > 0.0 {
            let norm = (0..n).map(|i| vectors[(i, k)].norm_sqr()).sum::<f64>().sqrt();
            for i in 0..n {
                t[(i, col)] = vectors[(i, k)].re / norm;
                t[(i, col + 1)] = vectors[(i, k)].im / norm;
            }
            col += 2;
        }
    }
    assert_eq!(col, n, "eigenvalues not in conjugate pairs");
    t
}
