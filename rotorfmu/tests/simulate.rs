//! `rotorfmu simulate`: the rig's SSP (target/ssp/rig_pd.ssp, written by scripts/build-fmus) run
//! through the FMUs' C ABI with a force pulse scheduled by `--change`, and the clean errors of a
//! bad archive, a bad `--set` and an FMU that refuses a step.

use std::path::PathBuf;
use std::process::{Command, Output};

const PULSE_ARGS: [&str; 4] = ["--change", "0:rotor.nde.Fz=100", "--change", "0.015:rotor.nde.Fz=0"];

fn rig_pd_ssp() -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/ssp/rig_pd.ssp");
    assert!(path.exists(), "{} not built: run scripts/build-fmus", path.display());
    path
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rotorfmu-simulate-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn simulate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotorfmu")).arg("simulate").args(args).output().unwrap()
}

/// Runs rig_pd.ssp for 0.05 s with `extra` arguments; returns the CSV text.
fn run_rig(out: &std::path::Path, extra: &[&str]) -> String {
    let ssp = rig_pd_ssp();
    let mut args = vec![ssp.to_str().unwrap(), "--stop", "0.05", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = simulate(&args);
    assert!(o.status.success(), "simulate failed: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn table(csv: &str) -> Table {
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap_or_else(|_| panic!("not a number: {f}"))).collect()).collect();
    Table { header, rows }
}

impl Table {
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

#[test]
fn a_force_pulse_moves_the_rig_and_the_run_is_deterministic() {
    let dir = scratch("pulse");
    let csv = run_rig(&dir.join("pulse.csv"), &PULSE_ARGS);
    let t = table(&csv);

    // Default columns: every connected output, in the order of the SSD's connections.
    let expected: Vec<String> = ["time"]
        .into_iter()
        .chain([
            "rotor.amb_de.rz", "amb_de.Fz", "rotor.s5.rz", "pd.amb_de.i_z", "rotor.amb_de.ry", "amb_de.Fy", "rotor.s5.ry", "pd.amb_de.i_y",
            "rotor.amb_nde.rz", "amb_nde.Fz", "rotor.s11.rz", "pd.amb_nde.i_z", "rotor.amb_nde.ry", "amb_nde.Fy", "rotor.s11.ry", "pd.amb_nde.i_y",
        ])
        .map(str::to_string)
        .collect();
    assert_eq!(t.header, expected);
    // Row 0 after initialization, then one row per 0.1 ms step (the SSD's step) to 0.05 s.
    assert_eq!(t.rows.len(), 501);
    assert!(t.rows.iter().all(|r| r.len() == expected.len() && r.iter().all(|x| x.is_finite())));
    let time = t.column("time");
    assert_eq!(time[0], 0.0);
    assert_eq!(time[500], 0.05);
    assert!((time[1] - 1e-4).abs() < 1e-18);

    // The pulse moved the rotor at the bearing beside it (by tenths of a millimetre, inside the
    // bearing's 1.2 mm air gap) and the bearing pushed back.
    let rz = t.column("rotor.amb_nde.rz");
    let peak = rz.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak > 1e-4 && peak < 1.2e-3, "peak amb_nde.rz {peak} m");
    let force = t.column("amb_nde.Fz");
    assert!(force.iter().any(|f| *f < -10.0), "the bearing did not push back");
    assert_eq!(rz[0], 0.0);

    // Without the pulse nothing moves: the rig starts and stays at its equilibrium.
    let still = table(&run_rig(&dir.join("still.csv"), &[]));
    assert!(still.column("rotor.amb_nde.rz").iter().all(|x| *x == 0.0));

    // The same run twice gives the same file, to the byte.
    let again = run_rig(&dir.join("again.csv"), &PULSE_ARGS);
    assert!(again == csv, "two runs of the same scenario differ");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_change_applies_from_the_step_that_starts_at_its_time() {
    let dir = scratch("change");
    let t = table(&run_rig(&dir.join("change.csv"), &[&PULSE_ARGS[..], &["--record", "rotor.nde.Fz,pd.amb_nde.i_z"]].concat()));
    assert_eq!(t.header, ["time", "rotor.nde.Fz", "pd.amb_nde.i_z"]);
    let force = t.column("rotor.nde.Fz");
    // Row k holds the input the step ending at k * 0.1 ms used: 100 N over steps 1..=150
    // (0 to 15 ms), 0 before (row 0, after initialization) and after.
    assert_eq!(force[0], 0.0);
    assert!(force[1..=150].iter().all(|f| *f == 100.0));
    assert!(force[151..].iter().all(|f| *f == 0.0));
    assert!(t.column("pd.amb_nde.i_z").iter().any(|i| i.abs() > 0.01), "the controller did not answer");
    std::fs::remove_dir_all(dir).unwrap();
}

fn assert_clean_failure(o: &Output, expected: &[&str]) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "succeeded: {stderr}");
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for e in expected {
        assert!(stderr.contains(e), "expected \"{e}\" in: {stderr}");
    }
}

#[test]
fn bad_archives_and_bad_assignments_are_refused_with_a_message() {
    let dir = scratch("errors");
    let out = dir.join("out.csv");
    let out = out.to_str().unwrap();

    let not_zip = dir.join("not.ssp");
    std::fs::write(&not_zip, "not an archive").unwrap();
    assert_clean_failure(&simulate(&[not_zip.to_str().unwrap(), "--out", out]), &["not.ssp", "not a ZIP archive"]);

    // A ZIP without SystemStructure.ssd.
    let empty = dir.join("empty.ssp");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&empty).unwrap());
    zip.start_file("readme.txt", zip::write::SimpleFileOptions::default()).unwrap();
    zip.finish().unwrap();
    assert_clean_failure(&simulate(&[empty.to_str().unwrap(), "--out", out]), &["SystemStructure.ssd"]);

    let ssp = rig_pd_ssp();
    let ssp = ssp.to_str().unwrap();
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--set", "rotor.no_such_input=1"]), &["--set rotor.no_such_input=1", "has no variable 'no_such_input'"]);
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--set", "shaft.Omega=1"]), &["no component 'shaft'", "rotor, amb_de, amb_nde, pd"]);
    // A connected input: the connection would overwrite the value at once.
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--set", "amb_de.rz=1e-4"]), &["driven by a connection"]);
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--set", "rotor.nde.Fz=abc"]), &["\"abc\" is not a Real value"]);
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--record", "rotor.nope"]), &["has no variable 'nope'"]);
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--change", "1:rotor.nde.Fz=1"]), &["--change 1:rotor.nde.Fz=1", "would never apply"]);
    // An output cannot be set: the FMU computes it.
    assert_clean_failure(&simulate(&[ssp, "--stop", "0.01", "--out", out, "--change", "0:rotor.nde.rz=1"]), &["causality output"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_fmu_refusing_a_step_stops_the_run_naming_instance_time_and_function() {
    let dir = scratch("fmu-fails");
    let out = dir.join("out.csv");
    // 1 MN at disk3 throws the rotor out of the non-driven-end bearing's 1.2 mm air gap within a
    // few steps (not at nde: the auxiliary bearing there holds node 15 within 0.825 mm): the
    // bearing's model refuses a step with the rotor outside its gap (fmi2Discard, which a
    // fixed-step master cannot honour).
    let o = simulate(&[rig_pd_ssp().to_str().unwrap(), "--stop", "0.01", "--out", out.to_str().unwrap(), "--change", "0:rotor.disk3.Fz=1e6"]);
    assert_clean_failure(&o, &["instance 'amb_nde'", "fmi2DoStep at t = ", "returned fmi2Discard"]);
    // The FMU's own reason came through the logger callback.
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("rotorfmu: [amb_nde] fmi2Discard"), "{stderr}");
    std::fs::remove_dir_all(dir).unwrap();
}
