//! Simulated seconds per wall-clock second of target/ssp/rig_pd.ssp (scripts/build-fmus) through
//! `rotorfmu simulate` and through libcosim (libcosimpy from the repository's .venv) in the same
//! run, and their ratio. Both include unpacking, loading and initialization; ours writes the CSV
//! of the 16 connected outputs every step, libcosim records nothing.
//!
//! `cargo bench -p rotorfmu --bench simulate` (DURATION=5 by default, in simulated seconds).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

const LIBCOSIM_RUN: &str = r#"
import sys, time
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
log_output_level(CosimLogLevel.ERROR)
ssp, duration = sys.argv[1], float(sys.argv[2])
start = time.perf_counter()
execution = CosimExecution.from_ssp_file(ssp)
index = {s.name.decode(): s.index for s in execution.slave_infos()}
force = {v.name.decode(): v.reference for v in execution.slave_variables(index["rotor"])}["nde.Fz"]
manipulator = CosimManipulator.create_override()
execution.add_manipulator(manipulator=manipulator)
manipulator.slave_real_values(slave_index=index["rotor"], variable_references=[force], values=[100.0])
assert execution.step(step_count=150)
manipulator.slave_real_values(slave_index=index["rotor"], variable_references=[force], values=[0.0])
assert execution.step(step_count=int(round(duration / 1e-4)) - 150)
print(time.perf_counter() - start)
"#;

fn best_of<F: FnMut() -> f64>(runs: usize, mut f: F) -> f64 {
    (0..runs).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let ssp = root.join("target/ssp/rig_pd.ssp");
    assert!(ssp.exists(), "{} not built: run scripts/build-fmus", ssp.display());
    let duration: f64 = std::env::var("DURATION").ok().and_then(|d| d.parse().ok()).unwrap_or(5.0);
    let out = std::env::temp_dir().join(format!("rotorfmu-bench-simulate-{}.csv", std::process::id()));

    let ours = |duration: f64| {
        best_of(3, || {
            let start = Instant::now();
            let o = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
                .args(["simulate", ssp.to_str().unwrap(), "--stop", &duration.to_string(), "--out", out.to_str().unwrap()])
                .args(["--change", "0:rotor.nde.Fz=100", "--change", "0.015:rotor.nde.Fz=0"])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            start.elapsed().as_secs_f64()
        })
    };
    let python = root.join(".venv/bin/python");
    let theirs = |duration: f64| {
        best_of(3, || {
            let o = Command::new(&python).args(["-c", LIBCOSIM_RUN, ssp.to_str().unwrap(), &duration.to_string()]).output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            String::from_utf8_lossy(&o.stdout).trim().parse::<f64>().unwrap()
        })
    };
    // Each at the duration and at twice it: the difference is the cost of the stepping alone,
    // without unpacking, loading and the rotor FMU's set-up (its modal reduction).
    let (ours_1, ours_2) = (ours(duration), ours(2.0 * duration));
    let (theirs_1, theirs_2) = (theirs(duration), theirs(2.0 * duration));
    let _ = std::fs::remove_file(&out);
    println!("rig_pd.ssp at 0.1 ms, best of 3 runs each; real-time factor with set-up over {duration} s, and of the stepping alone ({duration} s more):");
    let rate = |t1: f64, t2: f64| (duration / t1, duration / (t2 - t1));
    let (ours_total, ours_stepping) = rate(ours_1, ours_2);
    let (theirs_total, theirs_stepping) = rate(theirs_1, theirs_2);
    println!("  rotorfmu simulate (CSV of 16 outputs every step): {ours_total:.1}x with set-up ({ours_1:.3} s), stepping {ours_stepping:.1}x ({:.2} us per step)", (ours_2 - ours_1) / duration * 1e2);
    println!("  libcosim 0.0.6 (no recording):                    {theirs_total:.1}x with set-up ({theirs_1:.3} s), stepping {theirs_stepping:.1}x ({:.2} us per step)", (theirs_2 - theirs_1) / duration * 1e2);
    println!("  ratio rotorfmu / libcosim: {:.1} with set-up, {:.1} stepping", ours_total / theirs_total, ours_stepping / theirs_stepping);
}
