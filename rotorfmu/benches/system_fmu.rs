//! The system as one FMU against the native runner, per step, in the same run:
//! `rotorfmu simulate target/ssp/rig_pd.ssp` (four FMUs through their C ABI) against
//! `rotorfmu simulate` of a one-component SSP holding `target/fmu/rig_pd_system.fmu` (the same
//! four models stepped in process). Both record the same one column, both get a held 50 N at the
//! non-driven end; runs alternate, best of RUNS (default 5) each, DURATION (default 5) simulated s.
//!
//! `cargo bench -p rotorfmu --bench system_fmu` (after scripts/build-fmus).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The stepping wall time `rotorfmu simulate` reports.
fn run(ssp: &Path, record: &str, set: &str, duration: f64) -> f64 {
    let out = std::env::temp_dir().join("rotorfmu-bench-system.csv");
    let mut command = Command::new(root().join("target/release/rotorfmu"));
    command.arg("simulate").arg(ssp).args(["--stop", &duration.to_string(), "--record", record, "--out"]).arg(&out);
    if !set.is_empty() {
        command.args(["--set", set]);
    }
    let output = command.output().expect("target/release/rotorfmu");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stderr = String::from_utf8_lossy(&output.stderr);
    let line = stderr.lines().find(|l| l.contains(" s wall clock")).expect("simulate's summary line");
    line.split(" s wall clock").next().and_then(|s| s.rsplit(' ').next()).and_then(|s| s.parse().ok()).expect("a wall time")
}

fn main() {
    let duration: f64 = std::env::var("DURATION").ok().and_then(|s| s.parse().ok()).unwrap_or(5.0);
    let runs: usize = std::env::var("RUNS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let root = root();
    let system_fmu = root.join("target/fmu/rig_pd_system.fmu");
    assert!(system_fmu.is_file(), "{}: run scripts/build-fmus", system_fmu.display());
    let dir = std::env::temp_dir().join("rotorfmu-bench-system");
    std::fs::create_dir_all(&dir).unwrap();
    let description = dir.join("one.toml");
    std::fs::write(
        &description,
        format!(
            "name = \"rig_pd_as_one_fmu\"\nconnections = []\n[experiment]\nstart = 0.0\nstop = {duration}\nstep = 1e-4\n\
             [[components]]\nname = \"system\"\nfmu = \"{}\"\nstart = {{ \"rotor.nde.Fz\" = 50.0 }}\n",
            system_fmu.display()
        ),
    )
    .unwrap();
    let one = dir.join("one.ssp");
    let status = Command::new(root.join("target/release/rotorfmu")).arg("system").arg(&description).arg("-o").arg(&one).output().unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let four = root.join("target/ssp/rig_pd.ssp");
    let (mut native, mut system) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..runs {
        native = native.min(run(&four, "rotor.amb_nde.rz", "rotor.nde.Fz=50", duration));
        system = system.min(run(&one, "system.rotor.amb_nde.rz", "", duration));
    }
    let steps = duration / 1e-4;
    println!("rig_pd, {duration} s simulated, best of {runs}:");
    println!("  rotorfmu simulate, four FMUs:      {:6.3} us/step ({:5.1}x real time)", native / steps * 1e6, duration / native);
    println!("  rotorfmu simulate, one system FMU: {:6.3} us/step ({:5.1}x real time)", system / steps * 1e6, duration / system);
    println!("  system FMU / native runner: {:.2}", system / native);
}
