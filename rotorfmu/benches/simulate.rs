//! Simulated seconds per wall-clock second of target/ssp/rig_pd.ssp (scripts/build-fmus) through
//! `rotorfmu simulate` and through libcosim (libcosimpy from the repository's .venv) in the same
//! run, and their ratio: the whole run (unpacking, loading, initialization) and the stepping
//! alone. Ours writes the CSV of the 16 connected outputs every step, libcosim records nothing.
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
stepping = time.perf_counter()
assert execution.step(step_count=150)
manipulator.slave_real_values(slave_index=index["rotor"], variable_references=[force], values=[0.0])
assert execution.step(step_count=int(round(duration / 1e-4)) - 150)
end = time.perf_counter()
print(end - start, end - stepping)
"#;

/// Best (smallest) of `runs` (whole run, stepping alone) pairs, each component on its own.
fn best_of<F: FnMut() -> (f64, f64)>(runs: usize, mut f: F) -> (f64, f64) {
    (0..runs).map(|_| f()).fold((f64::INFINITY, f64::INFINITY), |(a, b), (x, y)| (a.min(x), b.min(y)))
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let ssp = root.join("target/ssp/rig_pd.ssp");
    assert!(ssp.exists(), "{} not built: run scripts/build-fmus", ssp.display());
    let duration: f64 = std::env::var("DURATION").ok().and_then(|d| d.parse().ok()).unwrap_or(5.0);
    let out = std::env::temp_dir().join(format!("rotorfmu-bench-simulate-{}.csv", std::process::id()));

    // Whole process; the stepping (initialization on) is what `simulate` reports on stderr.
    let (ours_total, ours_stepping) = best_of(3, || {
        let start = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
            .args(["simulate", ssp.to_str().unwrap(), "--stop", &duration.to_string(), "--out", out.to_str().unwrap()])
            .args(["--change", "0:rotor.nde.Fz=100", "--change", "0.015:rotor.nde.Fz=0"])
            .output()
            .unwrap();
        let total = start.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{stderr}");
        let stepping = stderr.split(" s wall clock").next().and_then(|s| s.rsplit(' ').next()).and_then(|s| s.parse::<f64>().ok()).expect("simulate's summary line");
        (total, stepping)
    });
    let _ = std::fs::remove_file(&out);
    let python = root.join(".venv/bin/python");
    let (theirs_total, theirs_stepping) = best_of(3, || {
        let o = Command::new(&python).args(["-c", LIBCOSIM_RUN, ssp.to_str().unwrap(), &duration.to_string()]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let times: Vec<f64> = String::from_utf8_lossy(&o.stdout).split_whitespace().map(|t| t.parse().unwrap()).collect();
        (times[0], times[1])
    });
    let steps = duration / 1e-4;
    println!("rig_pd.ssp, {duration} s at 0.1 ms, best of 3 runs each; real-time factor of the whole run (set-up included) and of the stepping alone:");
    println!(
        "  rotorfmu simulate (CSV of 16 outputs every step): {:.1}x whole ({ours_total:.3} s), stepping {:.1}x ({:.2} us per step)",
        duration / ours_total,
        duration / ours_stepping,
        ours_stepping / steps * 1e6
    );
    println!(
        "  libcosim 0.0.6 (no recording):                    {:.1}x whole ({theirs_total:.3} s), stepping {:.1}x ({:.2} us per step)",
        duration / theirs_total,
        duration / theirs_stepping,
        theirs_stepping / steps * 1e6
    );
    println!("  ratio rotorfmu / libcosim: {:.1} whole, {:.1} stepping", theirs_total / ours_total, theirs_stepping / ours_stepping);
}
