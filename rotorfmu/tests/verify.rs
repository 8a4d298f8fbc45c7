//! `rotorfmu verify` end to end: a good FMU of the project and a hand-written C FMU pass;
//! deliberately broken copies (rewritten archives, C variants compiled here with `cc`) fail
//! with the rule and the place named, and a non-zero exit; the reference comparison accepts a
//! closed-form reference and rejects it scaled by 1.5; a hanging call is killed after --timeout.
//!
//! The project FMU is exported here from the worktree's own binary: AMB_FMU_SO (set by
//! scripts/test), else target/x86_64-unknown-linux-gnu/release/libfmu_amb.so (scripts/build-fmus),
//! else libfmu_amb.so in target/{release,debug} or beside this test executable.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rotorfmu-verify-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn amb_binary() -> PathBuf {
    if let Ok(p) = std::env::var("AMB_FMU_SO") {
        return PathBuf::from(p);
    }
    let root = workspace().join("target");
    let exe_dir = std::env::current_exe().unwrap().parent().unwrap().to_path_buf();
    let candidates = [root.join("x86_64-unknown-linux-gnu/release/libfmu_amb.so"), root.join("release/libfmu_amb.so"), root.join("debug/libfmu_amb.so"), exe_dir.join("libfmu_amb.so")];
    candidates.iter().find(|p| p.exists()).cloned().unwrap_or_else(|| {
        panic!("no libfmu_amb.so: run scripts/build-fmus (or cargo build -p fmu-amb), or set AMB_FMU_SO; looked at {candidates:?}")
    })
}

/// amb.fmu of configs/thesis-amb.toml, exported by this worktree's rotorfmu from its binary.
fn amb_fmu(dir: &Path) -> PathBuf {
    let out = dir.join("amb.fmu");
    let o = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
        .arg("export")
        .arg(workspace().join("configs/thesis-amb.toml"))
        .arg("-o")
        .arg(&out)
        .arg("--binary")
        .arg(amb_binary())
        .output()
        .unwrap();
    assert!(o.status.success(), "export failed: {}", String::from_utf8_lossy(&o.stderr));
    out
}

fn verify(args: &[&Path]) -> (Output, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_rotorfmu")).arg("verify").args(args).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    (o, text)
}

fn read_entries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut e = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).unwrap();
            (e.name().unwrap().to_string(), bytes)
        })
        .collect()
}

fn write_entries(fmu: &Path, entries: &[(String, Vec<u8>)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(fmu).unwrap());
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), zip::write::SimpleFileOptions::default()).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// A copy of `fmu` with modelDescription.xml rewritten by `edit`.
fn with_xml(fmu: &Path, out: &Path, edit: impl Fn(&str) -> String) -> PathBuf {
    let mut entries = read_entries(fmu);
    for (name, bytes) in entries.iter_mut() {
        if name == "modelDescription.xml" {
            let edited = edit(std::str::from_utf8(bytes).unwrap());
            assert_ne!(edited.as_bytes(), &bytes[..], "the edit changed nothing");
            *bytes = edited.into_bytes();
        }
    }
    write_entries(out, &entries);
    out.to_path_buf()
}

fn xml_of(fmu: &Path) -> String {
    String::from_utf8(read_entries(fmu).into_iter().find(|(n, _)| n == "modelDescription.xml").unwrap().1).unwrap()
}

/// 1-based index of the variable `name` in ModelVariables.
fn variable_index(xml: &str, name: &str) -> usize {
    xml.split("<ScalarVariable ").skip(1).position(|v| v.starts_with(&format!("name=\"{name}\""))).unwrap() + 1
}

fn assert_fails_with(o: &Output, text: &str, rule: &str, needles: &[&str]) {
    assert!(!o.status.success(), "verify passed a broken FMU:\n{text}");
    let line = text.lines().find(|l| l.contains(&format!("FAIL {rule}:")) && needles.iter().all(|n| l.contains(n)));
    assert!(line.is_some(), "no 'FAIL {rule}' line naming {needles:?}:\n{text}");
}

/// The hand-written C FMU (tests/data/lag_fmu), compiled with `cc` and the given defines.
fn lag_fmu(dir: &Path, defines: &[&str]) -> PathBuf {
    let data = workspace().join("tests/data/lag_fmu");
    let so = dir.join("lag.so");
    let o = Command::new("cc").args(["-shared", "-fPIC", "-O1"]).args(defines).arg("-o").arg(&so).arg(data.join("lag.c")).arg("-lm").output().expect("cc not found");
    assert!(o.status.success(), "cc failed: {}", String::from_utf8_lossy(&o.stderr));
    let fmu = dir.join("lag.fmu");
    write_entries(&fmu, &[("modelDescription.xml".into(), std::fs::read(data.join("modelDescription.xml")).unwrap()), ("binaries/linux64/lag.so".into(), std::fs::read(&so).unwrap())]);
    fmu
}

/// The second hand-written C FMU (tests/data/drive_fmu: an integrator with a bounded input and
/// an Integer, a Boolean and a String parameter), compiled with `cc` and the given defines.
fn drive_fmu(dir: &Path, defines: &[&str]) -> PathBuf {
    let data = workspace().join("tests/data/drive_fmu");
    let so = dir.join("drive.so");
    let o = Command::new("cc").args(["-shared", "-fPIC", "-O1"]).args(defines).arg("-o").arg(&so).arg(data.join("drive.c")).output().expect("cc not found");
    assert!(o.status.success(), "cc failed: {}", String::from_utf8_lossy(&o.stderr));
    let fmu = dir.join("drive.fmu");
    write_entries(
        &fmu,
        &[
            ("modelDescription.xml".into(), std::fs::read(data.join("modelDescription.xml")).unwrap()),
            ("binaries/linux64/drive.so".into(), std::fs::read(&so).unwrap()),
            // What -DNAIVE_RESOURCE_PATH opens.
            ("resources/drive.txt".into(), b"resource of the drive FMU\n".to_vec()),
        ],
    );
    fmu
}

#[test]
fn start_values_are_read_back_and_a_wrong_one_is_named_with_both_values() {
    let dir = scratch("start");
    // Good: every parameter (Real, Integer, Boolean, String with an entity) and the input
    // read back their start, in Initialization Mode and after it.
    let fmu = drive_fmu(&dir, &[]);
    let json = dir.join("r.json");
    let (o, text) = verify(&[&fmu, Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("PASS run.start-values\n"), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["info"]["probe.start-values"]["checked_in_initialization"], 5, "{report}");
    assert_eq!(report["info"]["probe.start-values"]["checked_after_initialization"], 5, "{report}");
    // start="1" in the XML, fmi2GetReal returns 0 right after instantiation.
    let fmu = drive_fmu(&dir, &["-DZERO_START"]);
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "run.start-values", &["variable 'gain'", "in Initialization Mode", "declared start=\"1\" (1.0), the FMU returns 0.0"]);
    assert_fails_with(&o, &text, "run.start-values", &["variable 'gain'", "after fmi2ExitInitializationMode", "declared start=\"1\" (1.0), the FMU returns 0.0"]);
    // Integer, Boolean and String exactly.
    let fmu = drive_fmu(&dir, &["-DWRONG_OTHER_STARTS"]);
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "run.start-values", &["variable 'order'", "declared start=\"3\" (3), the FMU returns 4"]);
    assert_fails_with(&o, &text, "run.start-values", &["variable 'enabled'", "declared start=\"true\" (true (1)), the FMU returns false (0)"]);
    assert_fails_with(&o, &text, "run.start-values", &["variable 'label'", "the FMU returns \"other\""]);
    assert!(!text.contains("FAIL run.start-values: variable 'gain'"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_state_probes_drive_the_inputs_and_constant_outputs_are_inconclusive() {
    let dir = scratch("vacuous");
    // The input u (start 0, min -1, max 1) is driven, so the integrator moves and a
    // fmi2SetFMUstate that restores nothing is caught (with u held at 0 both runs stay at 0).
    let fmu = drive_fmu(&dir, &["-DIGNORE_SET_STATE"]);
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "state.get-set", &["output 'x'", "after restoring the state of t = "]);
    assert_fails_with(&o, &text, "state.serialize", &["output 'x'", "after restoring the state of t = "]);
    // Outputs that never change whatever the input: the round trips prove nothing.
    let fmu = drive_fmu(&dir, &["-DCONSTANT_OUTPUT"]);
    let (o, text) = verify(&[&fmu]);
    for rule in ["state.get-set", "state.serialize"] {
        assert_fails_with(&o, &text, rule, &["outputs from t = 0.5", "over 50 steps", "inconclusive: none of the 1 outputs changed over the compared steps, with 1 inputs driven"]);
    }
    assert!(text.contains("PASS run.sequence\n"), "{text}");
    // Still constant over a longer experiment: the window runs on to the stop time (1000 steps,
    // saved at step 100) before it gives up.
    let (o, text) = verify(&[&fmu, Path::new("--stop-time"), Path::new("10")]);
    assert_fails_with(&o, &text, "state.get-set", &["outputs from t = 1", "over 900 steps", "inconclusive: none of the 1 outputs changed"]);
    // An FMU that acts only after t = 5 (as disk_recovery acts at the end of its first 0.25 s
    // window): the compared window runs on until x moves, so the broken fmi2SetFMUstate is
    // caught (the re-run starts from the x the first run reached after t = 5) instead of the
    // probe being inconclusive, and the good one passes.
    let fmu = drive_fmu(&dir, &["-DLATE_OUTPUT", "-DIGNORE_SET_STATE"]);
    let (o, text) = verify(&[&fmu, Path::new("--stop-time"), Path::new("10")]);
    assert_fails_with(&o, &text, "state.get-set", &["output 'x' at t = 1.01", "after restoring the state of t = 1.0", "instead of 0.0"]);
    assert!(!text.contains("inconclusive"), "{text}");
    let fmu = drive_fmu(&dir, &["-DLATE_OUTPUT"]);
    let json = dir.join("late.json");
    let (o, text) = verify(&[&fmu, Path::new("--stop-time"), Path::new("10"), Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // Saved at t = 1 (step 100), x first moves in step 500 (ending at t = 5.01), then 100 more.
    assert_eq!(report["info"]["probe.fmu-state"]["steps_compared"], 500, "{report}");
    // With the default stop time 1 it never moves: inconclusive, not a pass.
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "state.get-set", &["inconclusive: none of the 1 outputs changed"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_project_fmu_passes_and_the_reports_say_so() {
    let dir = scratch("good");
    let fmu = amb_fmu(&dir);
    let (junit, json) = (dir.join("r.xml"), dir.join("r.json"));
    let (o, text) = verify(&[&fmu, Path::new("--junit"), &junit, Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("PASS: "), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["passed"], true);
    // The standard run went all the way to the DefaultExperiment stop time in its steps.
    let xml = xml_of(&fmu);
    let attr = |name: &str| -> f64 {
        let start = xml.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        xml[start..start + xml[start..].find('"').unwrap()].parse().unwrap()
    };
    let sim = &report["info"]["probe.simulate"];
    assert_eq!(sim["final_time"].as_f64().unwrap(), attr("stopTime"));
    assert_eq!(sim["steps"].as_u64().unwrap(), (attr("stopTime") / attr("stepSize")).round() as u64);
    // Every rule is a JUnit test case; none failed; the state probes ran (amb declares both).
    let junit = std::fs::read_to_string(&junit).unwrap();
    let rules = report["rules"].as_array().unwrap();
    assert_eq!(junit.matches("<testcase ").count(), rules.len());
    assert!(junit.contains("failures=\"0\""));
    for r in rules.iter().filter(|r| r["id"].as_str().unwrap().starts_with("state.")) {
        assert_eq!(r["status"], "pass", "{r}");
    }
    assert!(report["info"]["glibc_newest"].as_str().unwrap().starts_with("GLIBC_2."));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_wrong_guid_fails_instantiate() {
    let dir = scratch("guid");
    let good = amb_fmu(&dir);
    let xml = xml_of(&good);
    let guid_start = xml.find("guid=\"{").unwrap() + 7;
    let old: String = xml[guid_start..guid_start + 8].to_string();
    let broken = with_xml(&good, &dir.join("bad.fmu"), |x| x.replacen(&format!("guid=\"{{{old}"), "guid=\"{deadbeef", 1));
    let (o, text) = verify(&[&broken]);
    assert_fails_with(&o, &text, "run.sequence", &["fmi2Instantiate", "returned NULL for the declared GUID {deadbeef"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_output_missing_from_model_structure_is_named() {
    let dir = scratch("outputs");
    let good = amb_fmu(&dir);
    let index = variable_index(&xml_of(&good), "Fz");
    let broken = with_xml(&good, &dir.join("bad.fmu"), |x| {
        let outputs = x.find("<Outputs>").unwrap();
        let line = format!("<Unknown index=\"{index}\" dependencies=\"\"/>");
        let at = outputs + x[outputs..].find(&line).unwrap();
        format!("{}{}", &x[..at], &x[at + line.len()..])
    });
    let (o, text) = verify(&[&broken]);
    assert_fails_with(&o, &text, "structure.outputs", &[&format!("ModelStructure/Outputs: output variable 'Fz' (index {index}) is not listed")]);
    // fmpy would refuse the same archive; the dynamic checks still ran and passed.
    assert!(text.contains("PASS run.sequence"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_illegal_causality_variability_pair_is_named() {
    let dir = scratch("causality");
    let good = amb_fmu(&dir);
    let broken = with_xml(&good, &dir.join("bad.fmu"), |x| {
        let at = x.find("name=\"s0\"").unwrap();
        let tail = x[at..].replacen("variability=\"fixed\"", "variability=\"continuous\"", 1);
        format!("{}{tail}", &x[..at])
    });
    let (o, text) = verify(&[&broken]);
    assert_fails_with(&o, &text, "xml.causality-variability", &["variable 's0'", "causality=\"parameter\" with variability=\"continuous\" is not allowed"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_hand_written_c_fmu_passes() {
    let dir = scratch("lag");
    let fmu = lag_fmu(&dir, &[]);
    let json = dir.join("r.json");
    let (o, text) = verify(&[&fmu, Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["info"]["probe.simulate"]["steps"], 100);
    assert_eq!(report["info"]["probe.simulate"]["outputs"], 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_symbol_is_named() {
    let dir = scratch("symbol");
    let fmu = lag_fmu(&dir, &["-DOMIT_CANCEL_STEP"]);
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "binary.symbols", &["binaries/linux64/lag.so", "1 of the 34 fmi2 functions are not exported: fmi2CancelStep"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_crash_on_misuse_is_a_finding_and_the_other_probes_still_run() {
    let dir = scratch("crash");
    let fmu = lag_fmu(&dir, &["-DCRASH_ON_EARLY_STEP"]);
    let (o, text) = verify(&[&fmu]);
    assert_fails_with(&o, &text, "misuse.step-before-init", &["crashed: killed by signal 11 (SIGSEGV)", "fmi2DoStep before initialisation"]);
    for rule in ["run.sequence", "misuse.wrong-guid", "state.serialize", "run.repeat-instantiate"] {
        assert!(text.contains(&format!("PASS {rule}\n")), "{rule} did not pass after the crash:\n{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn not_an_fmu_is_a_finding_not_a_panic() {
    let dir = scratch("garbage");
    let garbage = dir.join("garbage.fmu");
    std::fs::write(&garbage, b"this is not a zip archive").unwrap();
    let (o, text) = verify(&[&garbage]);
    assert_fails_with(&o, &text, "archive.zip", &["not a ZIP archive"]);
    assert_eq!(o.status.code(), Some(1), "{text}");
    // A zip without a binary and with broken XML.
    let broken = dir.join("broken.fmu");
    write_entries(&broken, &[("modelDescription.xml".into(), b"<fmiModelDescription fmiVersion=\"2.0\"><ModelVariables><ScalarVariable".to_vec())]);
    let (o, text) = verify(&[&broken]);
    assert_fails_with(&o, &text, "xml.well-formed", &["not well-formed XML"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Malformed archives of every kind end in findings, never in a crash of verify itself: 40
/// copies of amb.fmu with 1 to 20 random bytes of modelDescription.xml overwritten (a fixed-seed
/// generator, so the run is reproducible), and truncations of the archive. Each must exit with
/// 0 (a flip inside a description text can leave the file valid) or 1, with a report, never
/// with a panic (101) or a signal.
#[test]
fn corrupted_descriptions_and_archives_are_findings_not_crashes() {
    let dir = scratch("corrupt");
    let good = amb_fmu(&dir);
    let entries = read_entries(&good);
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let mut failed = 0;
    for case in 0..40 {
        let mut copy = entries.clone();
        let xml = copy.iter_mut().find(|(n, _)| n == "modelDescription.xml").unwrap();
        for _ in 0..1 + case % 20 {
            let at = next() % xml.1.len();
            xml.1[at] = (next() % 256) as u8;
        }
        let path = dir.join(format!("flip{case}.fmu"));
        write_entries(&path, &copy);
        let (o, text) = verify(&[&path]);
        assert!(matches!(o.status.code(), Some(0) | Some(1)), "case {case}: exit {:?}\n{text}", o.status);
        assert!(!text.contains("panicked"), "case {case}: {text}");
        failed += (o.status.code() == Some(1)) as usize;
    }
    // Most random edits break the XML or a rule.
    assert!(failed >= 30, "only {failed} of 40 corrupted copies failed");
    let bytes = std::fs::read(&good).unwrap();
    for keep in [0, 10, 100, bytes.len() / 2, bytes.len() - 1] {
        let path = dir.join(format!("truncated{keep}.fmu"));
        std::fs::write(&path, &bytes[..keep]).unwrap();
        let (o, text) = verify(&[&path]);
        assert_eq!(o.status.code(), Some(1), "truncated to {keep} bytes: {text}");
        assert!(!text.contains("panicked"), "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Closed form of the lag of lag.c: tau y' = k u - y, u held over each step.
fn lag_reference(dir: &Path, scale: f64) -> PathBuf {
    let (k, tau, y0, h) = (2.0, 0.1, 0.5, 0.01);
    // u = 1 up to t = 0.5, then -1: a time event (the repeated time) in the input CSV.
    std::fs::write(dir.join("lag_in.csv"), "time,u\n0,1\n0.5,1\n0.5,-1\n1,-1\n").unwrap();
    std::fs::write(dir.join("lag_ref.opt"), "StartTime, 0.0\nStopTime, 1.0\nStepSize, 0.01\nRelTol, 1e-6\n").unwrap();
    let mut csv = String::from("\"time\",\"y\"\n");
    let mut y: f64 = y0;
    for n in 0..=100 {
        let t = n as f64 * h;
        csv.push_str(&format!("{t},{}\n", scale * y));
        let u = if t < 0.5 - 1e-12 { 1.0 } else { -1.0 };
        y = k * u + (y - k * u) * (-h / tau).exp();
    }
    std::fs::write(dir.join("lag_ref.csv"), csv).unwrap();
    dir.to_path_buf()
}

#[test]
fn the_reference_comparison_accepts_the_closed_form_and_rejects_it_scaled() {
    let dir = scratch("reference");
    let fmu = lag_fmu(&dir, &[]);
    let good = lag_reference(&dir.join("good").tap_mkdir(), 1.0);
    let json = dir.join("r.json");
    let (o, text) = verify(&[&fmu, Path::new("--ref"), &good, Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let r = &report["info"]["reference"];
    assert_eq!(r["worst_signal"], "y");
    assert_eq!(r["outlier_fraction"], 0.0);
    // The FMU is exact for held inputs: only rounding separates it from the closed form.
    assert!(r["max_deviation"].as_f64().unwrap() < 1e-12, "{r}");
    let scaled = lag_reference(&dir.join("scaled").tap_mkdir(), 1.5);
    let (o, text) = verify(&[&fmu, Path::new("--ref"), &scaled]);
    assert_fails_with(&o, &text, "reference.band", &["lag_ref.csv: signal 'y'", "outside the band (more than 10 %)"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

trait TapMkdir {
    fn tap_mkdir(self) -> Self;
}

impl TapMkdir for PathBuf {
    fn tap_mkdir(self) -> Self {
        std::fs::create_dir_all(&self).unwrap();
        self
    }
}

#[test]
fn the_bearing_matches_its_committed_regression_reference() {
    // tests/regression/amb: written by scripts/make_reference.py with fmpy's simulate_fmu.
    let dir = scratch("regression");
    let fmu = amb_fmu(&dir);
    let json = dir.join("r.json");
    let (o, text) = verify(&[&fmu, Path::new("--ref"), &workspace().join("tests/regression/amb"), Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let r = &report["info"]["reference"];
    assert_eq!(r["signals"], 2, "{r}");
    // Same inputs and communication points as fmpy: its numbers to rounding (exactly, for the
    // binary the data was made with; a debug build may differ in the last bits of ~500 N).
    assert!(r["max_deviation"].as_f64().unwrap() < 1e-6, "{r}");
    // The same data with the forces scaled by 1.5 is far outside the band.
    let scaled = dir.join("scaled").tap_mkdir();
    for f in ["amb_in.csv", "amb_ref.opt"] {
        std::fs::copy(workspace().join("tests/regression/amb").join(f), scaled.join(f)).unwrap();
    }
    let text_ref = std::fs::read_to_string(workspace().join("tests/regression/amb/amb_ref.csv")).unwrap();
    let mut lines = text_ref.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        out.push_str(&format!("{},{},{}\n", f[0], 1.5 * f[1], 1.5 * f[2]));
    }
    std::fs::write(scaled.join("amb_ref.csv"), out).unwrap();
    let (o, text) = verify(&[&fmu, Path::new("--ref"), &scaled]);
    assert_fails_with(&o, &text, "reference.band", &["amb_ref.csv: signal 'Fz'", "outside the band"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_hanging_call_is_killed_after_the_timeout() {
    let dir = scratch("hang");
    let fmu = lag_fmu(&dir, &["-DHANG_ON_NEGATIVE_STEP"]);
    let started = std::time::Instant::now();
    let (o, text) = verify(&[&fmu, Path::new("--timeout"), Path::new("2")]);
    assert_fails_with(&o, &text, "misuse.non-positive-step", &["did not finish within 2 s (killed)"]);
    assert!(started.elapsed().as_secs_f64() < 30.0, "{text}");
    assert!(text.contains("PASS misuse.invalid-value-reference\n"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn usage_errors_exit_with_2() {
    let (o, text) = verify(&[]);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(text.contains("rotorfmu verify <model.fmu>"), "{text}");
    let (o, text) = verify(&[Path::new("x.fmu"), Path::new("--colour")]);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(text.contains("unknown option '--colour'"), "{text}");
}

/// The rows of a table of tests/data/schema_corpus (written by its make_corpus.py).
fn schema_corpus(table: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(workspace().join("tests/data/schema_corpus").join(table)).unwrap();
    text.lines().filter(|l| !l.starts_with('#')).map(|l| l.split('\t').map(String::from).collect()).collect()
}

#[test]
fn every_malformed_description_of_the_schema_corpus_is_named_and_the_valid_ones_pass() {
    let dir = scratch("schema");
    let corpus = workspace().join("tests/data/schema_corpus");
    let so = std::fs::read(drive_fmu(&dir, &[]).with_file_name("drive.so")).unwrap();
    let package = |xml: &str| {
        let fmu = dir.join(xml.replace(".xml", ".fmu"));
        write_entries(&fmu, &[("modelDescription.xml".into(), std::fs::read(corpus.join(xml)).unwrap()), ("binaries/linux64/drive.so".into(), so.clone())]);
        fmu
    };
    let malformed = schema_corpus("cases.tsv");
    assert!(malformed.len() >= 40, "{} cases", malformed.len());
    for row in &malformed {
        let (o, text) = verify(&[&package(&row[0])]);
        // (what is broken, then the fragment of the finding)
        assert_fails_with(&o, &text, "xml.schema", &[&row[2]]);
        assert!(o.status.code() == Some(1), "{}: {text}", row[1]);
    }
    for row in &schema_corpus("valid.tsv") {
        let (o, text) = verify(&[&package(&row[0])]);
        assert!(o.status.success() && text.contains("PASS xml.schema\n"), "{}: {text}", row[1]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn what_breaks_in_other_masters_is_caught_and_the_good_fmus_pass() {
    let dir = scratch("masters");
    // The good drive FMU passes the six rules (its String parameter is set and read back, its
    // one log category accepted), and so does the lag FMU (no String variables: skipped).
    let fmu = drive_fmu(&dir, &[]);
    let json = dir.join("good.json");
    let (o, text) = verify(&[&fmu, Path::new("--json"), &json]);
    assert!(o.status.success(), "{text}");
    for rule in ["run.threads", "run.reload", "run.reset", "run.resource-uri", "run.strings", "misuse.unknown-log-category"] {
        assert!(text.contains(&format!("PASS {rule}\n")), "{rule}: {text}");
    }
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["info"]["probe.reload"]["unloaded"], true, "a C binary is unmapped by dlclose: {report}");
    assert_eq!(report["info"]["probe.strings"]["set"], 1, "{report}");
    let (o, text) = verify(&[&lag_fmu(&dir, &[])]);
    assert!(o.status.success() && text.contains("PASS run.reset\n") && text.contains("SKIP run.strings (no String variables are declared)"), "{text}");
    // Each broken variant: the rule and what it names.
    let cases: &[(&[&str], &str, &[&str])] = &[
        (&["-DRESET_KEEPS_STATE"], "run.reset", &["output 'x' at t = 0 (after initialisation)", "after fmi2Terminate and fmi2Reset the same run gives"]),
        (&["-DACCEPT_ANY_CATEGORY"], "misuse.unknown-log-category", &["fmi2SetDebugLogging(fmi2True, [\"verify-no-such-category-7f3a\"]) returned fmi2OK", "LogCategories declares [\"logStatusError\"]"]),
        (&["-DSTRING_BY_POINTER"], "run.strings", &["variable 'label' (valueReference 0, String)", "in Initialization Mode: set to \"verify: label = ", "the FMU must copy the string"]),
        (&["-DNAIVE_RESOURCE_PATH"], "run.resource-uri", &["returned NULL for fmuResourceLocation \"file:///", "resource%20location%20with%20spaces/resources/\""]),
        (&["-DNAIVE_RESOURCE_PATH"], "run.resource-uri", &["returned NULL for fmuResourceLocation \"file:/tmp/"]),
        (&["-DSHARED_SCRATCH"], "run.threads", &["output 'x' at t = ", "stepped in its own thread while the other stepped in another, gives", "one instance alone gives"]),
        (&["-DLEFTOVER_THREAD", "-pthread"], "run.reload", &["crashed: killed by signal 11 (SIGSEGV) during the binary unloaded (dlclose), waiting 25 ms"]),
    ];
    for (defines, rule, needles) in cases {
        let (o, text) = verify(&[&drive_fmu(&dir, defines)]);
        assert_fails_with(&o, &text, rule, needles);
        // The breakage is that rule's alone: the standard run still passes.
        assert!(text.contains("PASS run.sequence\n"), "{defines:?}: {text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
