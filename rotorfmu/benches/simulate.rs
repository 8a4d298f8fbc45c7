//! Simulated seconds per wall-clock second of the standard systems (scripts/build-fmus) through
//! `rotorfmu simulate` and through libcosim (libcosimpy from the repository's .venv) in the same
//! run, and their ratio: the whole run (unpacking, loading, initialization) and the stepping
//! alone. Ours writes a CSV of the connected outputs every step, libcosim records nothing.
//!
//! - `rig_pd.ssp`: the rig with PD control after a 100 N, 15 ms push at the non-driven end
//!   (no contact).
//! - `rig_recovery.ssp`: the rig with its node-15 auxiliary bearing, PD and contact recovery,
//!   thrown into persistent contact by the housing shake of tests/test_ssp_recovery.py (one
//!   period of 0.4 mm at 20 Hz from 0.25 s, on a 1 ms grid): contact active from 0.25 s until the
//!   recovery ends it at about 2.1 s.
//!
//! `cargo bench -p rotorfmu --bench simulate` (DURATION=5 by default, in simulated seconds;
//! SYSTEMS=rig_pd,rig_recovery by default, also rig_hinf_hard, rig_hinf_soft (and _0, _static), rig_lpv; FMPY=1 adds one run
//! of fmpy's simulate_ssp per system; BASELINE=DIR adds an older build, DIR/rotorfmu with its SSPs in
//! DIR/ssp/, in runs alternating with this build's, and the speed-up between the two).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// Runs the SSP for `duration` with input changes `[(time, instance, variable, value)]` given
/// as JSON in argv[3], set by the override manipulator before the step that starts at `time`.
const LIBCOSIM_RUN: &str = r#"
import json, sys, time
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
log_output_level(CosimLogLevel.ERROR)
ssp, duration, changes = sys.argv[1], float(sys.argv[2]), json.loads(sys.argv[3])
start = time.perf_counter()
execution = CosimExecution.from_ssp_file(ssp)
index = {s.name.decode(): s.index for s in execution.slave_infos()}
refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for n, i in index.items()}
manipulator = CosimManipulator.create_override()
execution.add_manipulator(manipulator=manipulator)
at = {}
for t, instance, variable, value in changes:
    at.setdefault(int(round(t / 1e-4)), []).append((instance, variable, value))
stepping = time.perf_counter()
done, steps = 0, int(round(duration / 1e-4))
for k in sorted(at) + [steps]:
    if k > done:
        assert execution.step(step_count=k - done)
        done = k
    for instance, variable, value in at.get(k, []):
        manipulator.slave_real_values(slave_index=index[instance], variable_references=[refs[instance][variable]], values=[value])
end = time.perf_counter()
print(end - start, end - stepping)
"#;

/// fmpy's simulate_ssp on the SSP for `duration`, with the SSD's start values and the scenario's
/// speed (its `Omega` at t = 0, in argv[3]) as its parameter set, and no other input changes
/// (simulate_ssp takes none): whole run and the simulation call alike.
const FMPY_RUN: &str = r#"
import sys, time
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
ssp, duration, omega = sys.argv[1], float(sys.argv[2]), sys.argv[3]
start = time.perf_counter()
ssd = read_ssd(ssp)
parameters = [Parameter(name=f"{c.name}.{p.name}", type=p.type, value=float(p.value))
              for c in ssd.system.elements for b in c.parameterBindings for v in b.parameterValues for p in v.parameters]
if omega != "none":
    parameters.append(Parameter(name="rotor.Omega", type="Real", value=float(omega)))
simulate_ssp(ssp, stop_time=duration, step_size=1e-4, parameter_set=ParameterSet(parameters=parameters))
end = time.perf_counter()
print(end - start)
"#;

/// Best (smallest) of `runs` (whole run, stepping alone) pairs, each component on its own.
fn best_of<F: FnMut() -> (f64, f64)>(runs: usize, mut f: F) -> (f64, f64) {
    (0..runs).map(|_| f()).fold((f64::INFINITY, f64::INFINITY), |(a, b), (x, y)| (a.min(x), b.min(y)))
}

/// Input changes of each system's scenario: (time, instance, variable, value).
fn scenario(system: &str) -> Vec<(f64, &'static str, &'static str, f64)> {
    match system {
        "rig_pd" => vec![(0.0, "rotor", "nde.Fz", 100.0), (0.015, "rotor", "nde.Fz", 0.0)],
        // The LTI H-infinity designs at their design speed (the first reading's are stable only
        // near it, docs/CONTROL.md).
        "rig_hinf_hard" | "rig_hinf_soft" | "rig_hinf_hard_static" | "rig_hinf_soft_static" => vec![(0.0, "rotor", "Omega", 151.0), (0.0, "rotor", "nde.Fz", 100.0), (0.015, "rotor", "nde.Fz", 0.0)],
        // The LPV controller's speed comes from the SSD: 151 rad/s on rotor and controller both
        // (a change of rotor.Omega alone would leave the controller scheduled at 151).
        "rig_lpv" => vec![(0.0, "rotor", "nde.Fz", 100.0), (0.015, "rotor", "nde.Fz", 0.0)],
        "rig_recovery" => {
            let w = 2.0 * std::f64::consts::PI * 20.0;
            (0..=50)
                .flat_map(|k| {
                    let s = k as f64 * 1e-3;
                    let on = k < 50;
                    let t = 0.25 + s;
                    let (rz, vz) = if on { (0.4e-3 * (w * s).sin(), 0.4e-3 * w * (w * s).cos()) } else { (0.0, 0.0) };
                    [(t, "rotor", "base.rz", rz), (t, "rotor", "base.vz", vz)]
                })
                .collect()
        }
        "rig_hinf_hard_0" | "rig_hinf_soft_0" => vec![(0.0, "rotor", "nde.Fz", 100.0), (0.015, "rotor", "nde.Fz", 0.0)],
        other => panic!("no bench scenario for system {other} (rig_pd, rig_hinf_hard, rig_hinf_soft, rig_hinf_hard_0, rig_hinf_soft_0, rig_hinf_hard_static, rig_hinf_soft_static, rig_lpv, rig_recovery)"),
    }
}

fn bench(root: &std::path::Path, system: &str, duration: f64) {
    let ssp = root.join(format!("target/ssp/{system}.ssp"));
    assert!(ssp.exists(), "{} not built: run scripts/build-fmus", ssp.display());
    let changes = scenario(system);
    let out = std::env::temp_dir().join(format!("rotorfmu-bench-simulate-{}.csv", std::process::id()));
    // Whole process; the stepping (initialization on) is what `simulate` reports on stderr.
    let run = |binary: &std::path::Path, ssp: &std::path::Path| -> (f64, f64) {
        let start = Instant::now();
        let mut command = Command::new(binary);
        command.args(["simulate", ssp.to_str().unwrap(), "--stop", &duration.to_string(), "--out", out.to_str().unwrap()]);
        for (t, instance, variable, value) in &changes {
            command.args(["--change", &format!("{t}:{instance}.{variable}={value:?}")]);
        }
        let o = command.output().unwrap();
        let total = start.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{stderr}");
        let stepping = stderr.split(" s wall clock").next().and_then(|s| s.rsplit(' ').next()).and_then(|s| s.parse::<f64>().ok()).expect("simulate's summary line");
        (total, stepping)
    };
    let ours_binary = PathBuf::from(env!("CARGO_BIN_EXE_rotorfmu"));
    // BASELINE=DIR: an older build to compare with in the same run (DIR/rotorfmu and its SSPs
    // in DIR/ssp/), its runs alternating with ours so that both see the same machine load.
    let baseline = std::env::var_os("BASELINE").map(PathBuf::from);
    let runs = if baseline.is_some() { 7 } else { 3 };
    let mut baseline_best = (f64::INFINITY, f64::INFINITY);
    let (ours_total, ours_stepping) = best_of(runs, || {
        if let Some(dir) = &baseline {
            let (t, s) = run(&dir.join("rotorfmu"), &dir.join(format!("ssp/{system}.ssp")));
            baseline_best = (baseline_best.0.min(t), baseline_best.1.min(s));
        }
        run(&ours_binary, &ssp)
    });
    if baseline.is_some() {
        println!(
            "{system}.ssp: baseline (BASELINE) stepping {:.1}x, this build {:.1}x: this build faster by {:.2} (stepping), {:.2} (whole); best of {runs} alternating runs each",
            duration / baseline_best.1,
            duration / ours_stepping,
            baseline_best.1 / ours_stepping,
            baseline_best.0 / ours_total
        );
    }
    let _ = std::fs::remove_file(&out);
    let python = root.join(".venv/bin/python");
    let json = serde_json::to_string(&changes.iter().map(|(t, i, v, x)| serde_json::json!([t, i, v, x])).collect::<Vec<_>>()).unwrap();
    let (theirs_total, theirs_stepping) = best_of(3, || {
        let o = Command::new(&python).args(["-c", LIBCOSIM_RUN, ssp.to_str().unwrap(), &duration.to_string(), &json]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let times: Vec<f64> = String::from_utf8_lossy(&o.stdout).split_whitespace().map(|t| t.parse().unwrap()).collect();
        (times[0], times[1])
    });
    let steps = duration / 1e-4;
    println!("{system}.ssp, {duration} s at 0.1 ms, best of 3 runs each; real-time factor of the whole run (set-up included) and of the stepping alone:");
    println!(
        "  rotorfmu simulate (CSV of the connected outputs every step): {:.1}x whole ({ours_total:.3} s), stepping {:.1}x ({:.2} us per step)",
        duration / ours_total,
        duration / ours_stepping,
        ours_stepping / steps * 1e6
    );
    println!(
        "  libcosim 0.0.6 (no recording):                               {:.1}x whole ({theirs_total:.3} s), stepping {:.1}x ({:.2} us per step)",
        duration / theirs_total,
        duration / theirs_stepping,
        theirs_stepping / steps * 1e6
    );
    println!("  ratio rotorfmu / libcosim: {:.1} whole, {:.1} stepping", theirs_total / ours_total, theirs_stepping / ours_stepping);
    if std::env::var("FMPY").is_ok_and(|v| v == "1") {
        // One run: fmpy is slow, and without the input changes the run differs from the two
        // above only in the pulse (rig_recovery: no shake, so no persistent contact).
        let omega = changes.iter().find(|c| c.0 == 0.0 && c.2 == "Omega").map(|c| c.3.to_string()).unwrap_or("none".into());
        let o = Command::new(&python).args(["-c", FMPY_RUN, ssp.to_str().unwrap(), &duration.to_string(), &omega]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let total: f64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
        println!("  fmpy simulate_ssp (no input changes, one run):           {:.2}x whole ({total:.1} s); rotorfmu faster by {:.0}", duration / total, total / ours_total);
    }
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let duration: f64 = std::env::var("DURATION").ok().and_then(|d| d.parse().ok()).unwrap_or(5.0);
    let systems = std::env::var("SYSTEMS").unwrap_or_else(|_| "rig_pd,rig_recovery".into());
    for system in systems.split(',') {
        bench(&root, system, duration);
    }
}
