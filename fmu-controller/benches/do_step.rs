//! Cost of one co-simulation step of the controller FMU through its C ABI against its state
//! order, and against the arithmetic it must do.
//!
//! Controllers: the rig PD (configs/rig-pd-controller.toml, 4 filter states), LTI state-space
//! controllers of orders 4 to 60 (4 inputs, 4 outputs; deterministic pseudo-random, stable) and
//! a two-vertex LPV controller of order 44 scheduled on `Omega`, all sampled at 8192 Hz and
//! stepped at h = 1/8192 s (one sample per step). Per step: `fmi2SetReal` (4 sensor inputs),
//! `fmi2DoStep`, `fmi2GetReal` (4 currents). Baseline in the same run: the bare discrete update
//! `y = C x + D u`, `x = Phi x + Gamma u` with plain loops over the same sizes, the
//! `(n + 4)^2` multiply-adds a state-space step cannot avoid (plain loops: the compiler does not
//! vectorise their sums, so for large orders the FMU's kernels beat them). Reported: nanoseconds
//! per step (best of 7 runs), the ratio FMU / plain loops, and the FMU's multiply-adds per
//! nanosecond (against the machine's peak of several per cycle: how close to the arithmetic
//! limit).
//! Run: `scripts/build-fmus && cargo bench -p fmu-controller` (the FMU binary is
//! `$CONTROLLER_FMU_SO`, default the build of scripts/build-fmus).

#[path = "../../fmi2-export/tests/common/fmu_loader.rs"]
mod fmu_loader;

use fmu_loader::FmuInstance;
use std::fmt::Write;
use std::hint::black_box;
use std::path::PathBuf;

const RUNS: usize = 7;
const H: f64 = 1.0 / 8192.0;

/// Deterministic numbers in [-1, 1) (an LCG), so every run benchmarks the same matrices.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A stable continuous controller of order `n`: `A` diagonally dominant with negative diagonal.
fn random_controller(n: usize, seed: u64) -> [Vec<Vec<f64>>; 4] {
    let mut r = Lcg(seed);
    let mut m = |rows: usize, cols: usize, scale: f64| (0..rows).map(|_| (0..cols).map(|_| scale * r.next()).collect()).collect::<Vec<Vec<f64>>>();
    let mut a = m(n, n, 50.0);
    for (i, row) in a.iter_mut().enumerate() {
        row[i] = -(2000.0 + 100.0 * i as f64);
    }
    [a, m(n, 4, 1e4), m(4, n, 1.0), m(4, 4, 10.0)]
}

fn matrix(name: &str, m: &[Vec<f64>]) -> String {
    let rows: Vec<String> = m.iter().map(|r| format!("[{}]", r.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", "))).collect();
    format!("{name} = [{}]\n", rows.join(", "))
}

fn header() -> String {
    let mut s = String::from("fmu = \"controller\"\nmodel_name = \"bench\"\n\n[model]\nsample_rate = 8192.0\n\n");
    for name in ["s5", "s11"] {
        writeln!(s, "[[model.sensors]]\nname = \"{name}\"\naxis_angle = 0.0\n").unwrap();
    }
    for name in ["amb_de", "amb_nde"] {
        writeln!(s, "[[model.actuators]]\nname = \"{name}\"\n").unwrap();
    }
    s
}

fn lti_description(n: usize) -> String {
    let [a, b, c, d] = random_controller(n, 7 + n as u64);
    let mut s = header();
    s.push_str("[model.state_space]\ndomain = \"continuous\"\n");
    for (name, m) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
        s.push_str(&matrix(name, m));
    }
    s
}

fn lpv_description(n: usize) -> String {
    let mut s = header();
    s.push_str("[model.lpv]\nspeeds = [0.0, 628.0]\n\n");
    for seed in [1, 2] {
        let [a, b, c, d] = random_controller(n, seed);
        s.push_str("[[model.lpv.vertices]]\ndomain = \"continuous\"\n");
        for (name, m) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            s.push_str(&matrix(name, m));
        }
        s.push('\n');
    }
    s
}

fn input(k: usize) -> [f64; 4] {
    let x = (k % 1024) as f64 / 1024.0;
    [1e-5 * x, -1e-5 * x, 2e-5 * (0.5 - x), 1e-5 * (x - 0.5)]
}

fn fmu_ns(path: &PathBuf, description: &str, omega: Option<f64>, steps: usize) -> f64 {
    let fmu = FmuInstance::instantiate(path, Some(description));
    match omega {
        Some(w) => fmu.initialize(&[("Omega", w)]),
        None => fmu.initialize(&[]),
    }
    let inputs = [fmu.vr("s5.rz"), fmu.vr("s5.ry"), fmu.vr("s11.rz"), fmu.vr("s11.ry")];
    let outputs = [fmu.vr("amb_de.i_z"), fmu.vr("amb_de.i_y"), fmu.vr("amb_nde.i_z"), fmu.vr("amb_nde.i_y")];
    let mut k = 0usize;
    let mut out = [0.0; 4];
    fmu_loader::best_ns_per_call(RUNS, steps, || unsafe {
        for _ in 0..steps {
            let u = input(k);
            (fmu.set_real)(fmu.c, inputs.as_ptr(), 4, u.as_ptr());
            let status = (fmu.do_step)(fmu.c, k as f64 * H, H, 1);
            debug_assert_eq!(status, 0);
            (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
            black_box(&out);
            k += 1;
        }
    })
}

/// The bare discrete state-space step of order `n` (row-major, plain loops).
fn bare_ns(n: usize, steps: usize) -> f64 {
    let mut r = Lcg(99);
    let phi: Vec<f64> = (0..n * n).map(|_| 0.01 * r.next()).collect();
    let gamma: Vec<f64> = (0..n * 4).map(|_| r.next()).collect();
    let c: Vec<f64> = (0..4 * n).map(|_| r.next()).collect();
    let d: Vec<f64> = (0..16).map(|_| r.next()).collect();
    let mut x = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut y = [0.0; 4];
    let mut k = 0usize;
    fmu_loader::best_ns_per_call(RUNS, steps, || {
        for _ in 0..steps {
            let u = black_box(input(k));
            for i in 0..4 {
                let mut s = 0.0;
                for j in 0..n {
                    s += c[i * n + j] * x[j];
                }
                for j in 0..4 {
                    s += d[i * 4 + j] * u[j];
                }
                y[i] = s;
            }
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    s += phi[i * n + j] * x[j];
                }
                for j in 0..4 {
                    s += gamma[i * 4 + j] * u[j];
                }
                next[i] = s;
            }
            std::mem::swap(&mut x, &mut next);
            black_box(&y);
            k += 1;
        }
    })
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = std::env::var("CONTROLLER_FMU_SO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target/x86_64-unknown-linux-gnu/release/libfmu_controller.so"));
    let steps = 200_000;
    println!("controller FMU, one step at h = 1/8192 s through the C ABI (best of {RUNS} x {steps} steps)");
    println!("{:<22} {:>6} {:>12} {:>14} {:>8} {:>10}", "controller", "order", "FMU ns/step", "loops ns/step", "ratio", "MAC/ns");
    let macs = |n: usize| ((n + 4) * (n + 4)) as f64;
    let pd = std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap();
    let pd_ns = fmu_ns(&path, &pd, None, steps);
    let pd_bare = bare_ns(4, steps);
    println!("{:<22} {:>6} {:>12.1} {:>14.1} {:>8.2} {:>10.2}", "rig PD", 4, pd_ns, pd_bare, pd_ns / pd_bare, macs(4) / pd_ns);
    for n in [4, 8, 16, 30, 44, 60] {
        let f = fmu_ns(&path, &lti_description(n), None, steps);
        let b = bare_ns(n, steps);
        println!("{:<22} {:>6} {:>12.1} {:>14.1} {:>8.2} {:>10.2}", "LTI state space", n, f, b, f / b, macs(n) / f);
    }
    let n = 44;
    let f = fmu_ns(&path, &lpv_description(n), Some(314.0), steps);
    let b = bare_ns(n, steps);
    // The LPV law runs both neighbouring vertices' products and blends them: 2 (n + 4)^2.
    println!("{:<22} {:>6} {:>12.1} {:>14.1} {:>8.2} {:>10.2}", "LPV, 2 vertices", n, f, b, f / b, 2.0 * macs(n) / f);
}
