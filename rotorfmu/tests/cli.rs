//! The exporter end to end: a valid description gives a complete FMU archive; a bad one is
//! refused with the file, the field and the value named, and writes nothing.

use std::path::PathBuf;
use std::process::Command;

fn binary() -> PathBuf {
    std::env::var("AMB_FMU_SO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| fmu_beside_test_executable())
}

fn export(description: &str, name: &str) -> (std::process::Output, PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("rotorfmu-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("desc.toml");
    std::fs::write(&file, description).unwrap();
    let out = dir.join("out.fmu");
    let output = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
        .args(["export", file.to_str().unwrap(), "-o", out.to_str().unwrap(), "--binary"])
        .arg(binary())
        .output()
        .unwrap();
    (output, file, out)
}

#[test]
fn exports_a_complete_archive() {
    let (output, _, fmu) = export("fmu = \"amb\"\nmodel_name = \"NDE bearing\"\n[parameters]\ni0 = 4.5\n", "ok");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut names: Vec<String> = (0..zip.len()).map(|i| zip.by_index(i).unwrap().name().unwrap().to_string()).collect();
    names.sort();
    assert_eq!(names, ["binaries/linux64/amb.so", "documentation/index.html", "modelDescription.xml", "resources/description.toml"]);
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml).unwrap();
    assert!(xml.contains("modelName=\"NDE bearing\""));
    assert!(xml.contains("name=\"i0\"") && xml.contains("start=\"4.5\""));
    let mut html = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("documentation/index.html").unwrap(), &mut html).unwrap();
    assert!(html.contains("<code>k_s</code>"));
    std::fs::remove_dir_all(fmu.parent().unwrap()).unwrap();
}

#[test]
fn bad_descriptions_name_file_field_and_value_and_write_nothing() {
    let cases = [
        ("fmu = \"amb\"\n[parameters]\ns0 = -0.001\n", "parameters.s0", "-0.001"),
        ("fmu = \"amb\"\n[parameters]\ni_max = \"ten\"\n", "parameters.i_max", "ten"),
        ("fmu = \"amb\"\n[parameters]\nbias = 5.0\n", "parameters.bias", "bias"),
        ("fmu = \"amb\"\n[parameters]\ni_g = 5.5\n", "i_g", "5.5"),
        ("fmu = \"amb\"\ncolour = \"red\"\n", "colour", "colour"),
        ("fmu = 3\n", "fmu", "3"),
    ];
    for (i, (text, field, value)) in cases.iter().enumerate() {
        let (output, file, fmu) = export(text, &format!("bad{i}"));
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "accepted: {text}");
        assert!(stderr.contains(file.to_str().unwrap()), "file not named: {stderr}");
        assert!(stderr.contains(field), "field {field} not named: {stderr}");
        assert!(stderr.contains(value), "value {value} not named: {stderr}");
        assert!(!fmu.exists(), "an FMU was written for a bad description");
        std::fs::remove_dir_all(file.parent().unwrap()).unwrap();
    }
}

/// `cargo test --workspace` builds the cdylib into the same `deps/` folder as this test
/// executable (it does not refresh `target/debug/libfmu_amb.so`); `cargo test -p rotorfmu`
/// does not build it, so scripts/build-fmus' binary is the fallback.
fn fmu_beside_test_executable() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().unwrap().join("libfmu_amb.so");
    let built = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/x86_64-unknown-linux-gnu/release/libfmu_amb.so");
    if !path.exists() && built.exists() {
        return built;
    }
    assert!(path.exists(), "{} not built: run `cargo test --workspace` or scripts/build-fmus, or set AMB_FMU_SO", path.display());
    path
}

fn rotorfmu(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rotorfmu")).args(args).output().unwrap()
}

#[test]
fn rotor_analysis_commands_run_and_refuse_bad_input_clearly() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = root.join("configs/ross-check.toml");
    let config = config.to_str().unwrap();
    let out = rotorfmu(&["campbell", config, "--speeds", "0:600:3", "--modes", "4"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("omega_rad_s,mode,freq_hz,damping_ratio,whirl\n"));
    assert_eq!(csv.lines().count(), 1 + 3 * 4);
    let out = rotorfmu(&["frf", config, "--from", "disk", "--to", "nde", "--freqs", "10:20:3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 4);

    let dir = std::env::temp_dir().join(format!("rotorfmu-rotor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root.join("configs/ross-check.toml")).unwrap();
    let cases = [
        (text.replace("node = 7\nmass = 32.6", "node = 70\nmass = 32.6"), "disks[0].node", "70"),
        (text.replace("length = 1.5", "length = -1.5"), "shaft[0].length", "-1.5"),
        (text.replace("nu = 0.3 ", "nu = 0.7 "), "materials[0].nu", "0.7"),
        (text.replace("k = 1.0e7 ", "k = -1.0e7 "), "bearings[0].k", "-10000000"),
        (text.replace("outer_diameter = 0.05", "outer_diameter = 0.05\ncolour = 1"), "colour", "colour"),
    ];
    for (i, (bad, field, value)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{i}.toml"));
        std::fs::write(&file, bad).unwrap();
        let out = rotorfmu(&["modes", file.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "accepted case {i}");
        assert!(stderr.contains(file.to_str().unwrap()) && stderr.contains(field) && stderr.contains(value), "case {i}: {stderr}");
    }
    let out = rotorfmu(&["campbell", config, "--speeds", "600:0:3"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--speeds 600:0:3"));
    let out = rotorfmu(&["frf", config, "--from", "nowhere", "--to", "nde"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("nowhere") && stderr.contains("disk, nde"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--plot` writes SVG or PNG by the file's extension (the PNG at twice the SVG's size), and any
/// other extension is refused and nothing is written.
#[test]
fn plots_are_written_as_svg_or_png() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = root.join("configs/ross-check.toml");
    let dir = std::env::temp_dir().join(format!("rotorfmu-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["campbell.svg", "campbell.png"] {
        let path = dir.join(name);
        let out = rotorfmu(&["campbell", config.to_str().unwrap(), "--speeds", "0:600:4", "--csv", dir.join("c.csv").to_str().unwrap(), "--plot", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(&path).unwrap();
        if name.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            let (width, height) = (u32::from_be_bytes(bytes[16..20].try_into().unwrap()), u32::from_be_bytes(bytes[20..24].try_into().unwrap()));
            assert_eq!((width, height), (1040, 840), "twice the 520 x 420 SVG");
        } else {
            let svg = String::from_utf8(bytes).unwrap();
            assert!(svg.contains("<svg") && svg.contains("Campbell diagram"));
        }
    }
    let bad = dir.join("campbell.jpg");
    let out = rotorfmu(&["campbell", config.to_str().unwrap(), "--speeds", "0:600:4", "--plot", bad.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("must end in .svg or .png"));
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `design pd` with its defaults gives the gains of configs/rig-pd-controller.toml (whose header
/// derives them by hand for k_MB = 1 MN/m, d_MB = 3500 N s/m), and refuses bad values.
#[test]
fn design_pd_reproduces_the_rig_pd_gains() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::env::temp_dir().join(format!("rotorfmu-pd-{}.toml", std::process::id()));
    let run = rotorfmu(&["design", "pd", "-o", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let gains = |text: &str| -> Vec<f64> {
        text.lines().filter(|l| l.starts_with("k_p =") || l.starts_with("k_d =")).map(|l| l.split('=').nth(1).unwrap().split('#').next().unwrap().trim().parse().unwrap()).collect()
    };
    let designed = gains(&std::fs::read_to_string(&out).unwrap());
    let committed = gains(&std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap());
    assert_eq!(designed.len(), 4);
    for (d, c) in designed.iter().zip(&committed) {
        assert!((d / c - 1.0).abs() < 1e-6, "designed {d}, committed {c}");
    }
    std::fs::remove_file(&out).unwrap();
    let bad = rotorfmu(&["design", "pd", "--d-mb", "nan"]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("--d-mb nan"));
}

/// `design lpv` on two vertices (the textbook plant with two poles moved, as in
/// rotorsim-lmi/tests/lmi_synthesis.rs): the report's scheduled loop is stable at every one of
/// the 21 segment points, with its norm (Hamiltonian bisection, independent of the LMIs) at most
/// the certified gamma and the common Lyapunov matrix certifying each point; bad input fails
/// with a message naming the file or the matrix. Needs the `lmi` feature (scripts/test turns it
/// on); the default build's answer is the next test.
#[test]
#[cfg(feature = "lmi")]
fn design_lpv_certifies_the_scheduled_loop_and_refuses_bad_vertices() {
    let dir = std::env::temp_dir().join(format!("rotorfmu-lpv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/../rotorsim/tests/data/hinf/siso_textbook.json");
    let plant: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(fixture).unwrap()).unwrap();
    let vertex = |theta: f64, name: &str| {
        let mut p = plant.clone();
        let a00 = p["A"][0][0].as_f64().unwrap() - 2.0 * theta;
        let a11 = p["A"][1][1].as_f64().unwrap() + 20.0 * theta;
        p["A"][0][0] = serde_json::json!(a00);
        p["A"][1][1] = serde_json::json!(a11);
        let path = dir.join(name);
        std::fs::write(&path, p.to_string()).unwrap();
        path
    };
    let (v0, v1) = (vertex(0.0, "v0.json"), vertex(1.0, "v1.json"));
    let report_path = dir.join("report.json");
    let out = rotorfmu(&["design", "lpv", v0.to_str().unwrap(), v1.to_str().unwrap(), "-o", report_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report_path).unwrap()).unwrap();
    let certified = report["gamma_certified"].as_f64().unwrap();
    let lower = report["riccati_lower_bound"].as_f64().unwrap();
    assert!(report["gamma"].as_f64().unwrap() >= lower * (1.0 - 1e-6), "LMI gamma below the vertex Riccati optimum");
    let segment = report["segment"].as_array().unwrap();
    assert_eq!(segment.len(), 21);
    for point in segment {
        assert!(point["spectral_abscissa"].as_f64().unwrap() < 0.0, "unstable at {point}");
        assert!(point["norm"].as_f64().unwrap() <= certified * (1.0 + 1e-6), "norm above the certified gamma at {point}");
        assert!(point["bounded_real_lmi_relative_eigenvalue"].as_f64().unwrap() < 1e-10, "Lyapunov certificate fails at {point}");
    }
    assert_eq!(report["controllers"].as_array().unwrap().len(), 2);
    // A vertex whose control input matrix differs: not a polytope this synthesis accepts.
    let mut bad = plant.clone();
    let b = bad["B"][0][1].as_f64().unwrap();
    bad["B"][0][1] = serde_json::json!(b + 1.0);
    let bad_path = dir.join("bad.json");
    std::fs::write(&bad_path, bad.to_string()).unwrap();
    let out = rotorfmu(&["design", "lpv", v0.to_str().unwrap(), bad_path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("B2 differs"), "{stderr}");
    let out = rotorfmu(&["design", "lpv", dir.join("missing.json").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("missing.json"), "{stderr}");
    let rig = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml");
    let out = rotorfmu(&["design", "lpv", "--rotor", rig, "--preset", "medium"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("medium"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Without the `lmi` feature (the default build, the one scripts/build-fmus makes): `--method lmi`,
/// and the vertex-file form whose default it is, fail at once saying to rebuild with the
/// feature, not as an unknown option (`--rotor` goes through the same check of `--method`); the
/// other methods are tested in either build.
#[test]
#[cfg(not(feature = "lmi"))]
fn design_lpv_lmi_without_the_lmi_feature_says_to_rebuild_with_it() {
    let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/../rotorsim/tests/data/hinf/siso_textbook.json");
    for args in [vec!["design", "lpv", fixture, fixture], vec!["design", "lpv", fixture, fixture, "--method", "lmi"]] {
        let out = rotorfmu(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr.contains("--features lmi") && !stderr.contains("unknown option"), "{args:?}: {stderr}");
    }
}

/// `design lpv --rotor` (Riccati method, 4 modes, checked on the design model): the report's
/// certified gamma is not below either vertex's LTI optimum, the scheduled loop's norm at each of
/// 21 speeds (the augmented plant built at that speed, Hamiltonian bisection) is at most gamma,
/// its poles are left of the decay rate, and the written description is a two-vertex
/// `[model.lpv]` controller.
#[test]
fn design_lpv_for_the_rig_writes_a_certified_scheduled_controller() {
    let dir = std::env::temp_dir().join(format!("rotorfmu-rig-lpv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml");
    let (report_path, controller_path) = (dir.join("report.json"), dir.join("rig-lpv.toml"));
    let pd = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd-controller.toml");
    let out = rotorfmu(&["design", "lpv", "--rotor", rig, "--preset", "hard-static", "--method", "riccati", "--modes", "4", "--check-modes", "4", "--grid-points", "3", "--pd-controller", pd, "--report", report_path.to_str().unwrap(), "-o", controller_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report_path).unwrap()).unwrap();
    assert_eq!(report["method"], "riccati");
    let gamma = report["gamma_certified"].as_f64().unwrap();
    for optimum in report["vertex_lti_optima"].as_array().unwrap() {
        assert!(gamma >= optimum.as_f64().unwrap(), "certified {gamma} below a vertex optimum {optimum}");
    }
    let decay = report["decay_rate_per_s"].as_f64().unwrap();
    let checks = report["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 21);
    for c in checks {
        assert!(c["augmented_norm"].as_f64().unwrap() <= gamma * (1.0 + 1e-6), "{c}");
        assert!(c["max_real_part"].as_f64().unwrap() < -decay, "{c}");
    }
    let text = std::fs::read_to_string(&controller_path).unwrap();
    assert!(text.contains("[model.lpv]") && text.matches("[[model.lpv.vertices]]").count() == 2, "{text}");
    let out = rotorfmu(&["design", "lpv", "--rotor", rig, "--preset", "hard-static", "--method", "simplex"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("simplex"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `design lpv --rotor` with the default method (`central`, 18 modes): a two-vertex controller
/// whose report says it is not certified and why, with every check stable on the design and
/// the check model (18 modes here, for time; the committed 40-mode run is
/// docs/rig-lpv-hard.json) and the sampled loop; and option errors that name the option.
#[test]
fn design_lpv_central_for_the_rig_reports_frozen_speed_checks() {
    let dir = std::env::temp_dir().join(format!("rotorfmu-rig-lpv-central-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml");
    let pd = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd-controller.toml");
    let (report_path, controller_path) = (dir.join("report.json"), dir.join("rig-lpv.toml"));
    let out = rotorfmu(&["design", "lpv", "--rotor", rig, "--preset", "hard-static", "--damping", "0.002", "--check-damping", "0.002", "--check-modes", "18", "--grid-points", "11", "--pd-controller", pd, "--report", report_path.to_str().unwrap(), "-o", controller_path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report_path).unwrap()).unwrap();
    assert_eq!(report["method"], "central");
    assert_eq!(report["modes"], 18);
    assert_eq!(report["certificate"]["certified"], false, "{}", report["certificate"]);
    assert!(report["certificate"]["why"].as_str().unwrap().contains("Lyapunov"));
    assert!(report["gamma_certified"].is_null());
    let gamma = report["gamma"].as_f64().unwrap();
    let decay = report["decay_rate_per_s"].as_f64().unwrap();
    assert_eq!(decay, 2.0);
    let checks = report["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 21);
    for c in checks {
        // gamma is the larger vertex norm; in between the frozen norm is lower (measured 0.554
        // at the centre against 0.5825).
        assert!(c["augmented_norm"].as_f64().unwrap() <= gamma * (1.0 + 1e-6), "{c}");
        // The decay rate is designed at the centre only; measured -1.95 at the ends.
        assert!(c["max_real_part"].as_f64().unwrap() < -0.9 * decay, "{c}");
        assert!(c["check_modes_max_real_part"].as_f64().unwrap() < -0.9 * decay, "{c}");
        assert!(c["sampled_spectral_radius"].as_f64().unwrap() < 1.0, "{c}");
    }
    assert_eq!(report["check_grid"]["points"], 11);
    assert!(report["check_grid"]["worst_max_real_part"].as_f64().unwrap() < -0.9 * decay);
    let text = std::fs::read_to_string(&controller_path).unwrap();
    assert!(text.contains("frozen-speed gamma") && text.matches("[[model.lpv.vertices]]").count() == 2, "{text}");
    for (option, value) in [("--gamma-factor", "1.0"), ("--decay-rate", "-1"), ("--grid-points", "1"), ("--damping", "x")] {
        let out = rotorfmu(&["design", "lpv", "--rotor", rig, "--preset", "hard-static", "--pd-controller", pd, option, value]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains(option) && stderr.contains(value), "{option} {value}: {stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `design hinf --rotor ... --report`: every stable check carries the exact multi-loop disk
/// margins (structured singular value) at input and output, bracketed by bounds that met, and
/// consistent with the report's other margins: above the unstructured bound, below the worst
/// single channel's margin, the destabilising perturbation of the reported size.
#[test]
fn design_hinf_report_has_exact_multiloop_disk_margins() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let dir = std::env::temp_dir().join(format!("rotorfmu-cli-mu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (out, report) = (dir.join("k.toml"), dir.join("k.json"));
    let run = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
        .current_dir(root)
        .args(["design", "hinf", "--rotor", "configs/rig.toml", "--preset", "hard-static", "--speed", "151", "--modes", "18"])
        .args(["--damping", "0.002", "--check-damping", "0.002", "--check-modes", "18"])
        .arg("--report")
        .arg(&report)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stderr).contains("multiloop (mu) in ["));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let mut checked = 0;
    for check in r["hinf_checks"].as_array().unwrap().iter().chain(r["pd_checks"].as_array().unwrap()) {
        let m = &check["margins"];
        if m.is_null() {
            continue;
        }
        for side in ["input", "output"] {
            let mu = &m[format!("disk_margin_{side}_multiloop")];
            let lower = mu["alpha_lower_bound"]["alpha"].as_f64().unwrap();
            let upper = mu["alpha_upper_bound"]["alpha"].as_f64().unwrap();
            let unstructured = m[format!("disk_margin_{side}_multiloop_lower_bound")]["alpha"].as_f64().unwrap();
            let worst_channel = m[format!("disk_margin_{side}_loop_at_a_time")].as_array().unwrap().iter().map(|d| d["alpha"].as_f64().unwrap()).fold(f64::INFINITY, f64::min);
            // Hamiltonian bisection (1e-4) against the refined grid: 1e-4 slack.
            assert!(lower >= unstructured * (1.0 - 1e-4), "{side}: {lower} below the unstructured {unstructured}");
            assert!(upper <= worst_channel * (1.0 + 1e-4), "{side}: {upper} above the worst channel {worst_channel}");
            // The bounds met on the rig (docs/CONTROL.md): 1e-6.
            assert!(mu["relative_gap"].as_f64().unwrap() < 1e-6);
            let delta = mu["destabilising_perturbation"].as_array().unwrap();
            assert_eq!(delta.len(), 4);
            for d in delta {
                let (re, im) = (d[0].as_f64().unwrap(), d[1].as_f64().unwrap());
                assert!((re.hypot(im) / upper - 1.0).abs() < 1e-9);
            }
            checked += 1;
        }
    }
    // PD is stable at all four check speeds, the H-infinity design at least at 151 rad/s.
    assert!(checked >= 10, "only {checked} margins checked");
    std::fs::remove_dir_all(&dir).ok();
}
