//! `rotorfmu contact-modes` (docs/CONTACT_MODES.md): output against closed forms and the thesis,
//! CSV and plot files, and the errors for bad arguments.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rotorfmu")).current_dir(root()).args(args).output().unwrap()
}

fn rows(stdout: &str) -> Vec<Vec<String>> {
    stdout.lines().filter(|l| !l.starts_with('#') && !l.starts_with("omega_c")).map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn disk_at_300_rad_s_prints_the_limit_roots_and_modes() {
    let dir = std::env::temp_dir().join(format!("contact-modes-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, png) = (dir.join("pi.csv"), dir.join("plot.png"));
    let out = run(&["contact-modes", "configs/disk-contact.toml", "--omega", "300", "--station", "aux", "--eps", "0.266e-3", "--csv", csv.to_str().unwrap(), "--plot", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    // Closed form s_c |K - Omega^2 M + j Omega D| = 0.8e-3 |1e6 - 4.5e6 + j 4.2e5| = 2820.088 N.
    assert!(stdout.contains("|s_c K_w| = 2820.08"), "{stdout}");
    let table = rows(&stdout);
    // Roots from T_c/T_Omega = 3 on (the thesis's Figure 4.1 range): 1.6128, 1.9565, 0.5392,
    // 0.0234 in the thesis; here within 1 % (the library test states each difference).
    let ratios: Vec<f64> = table.iter().map(|r| r[1].parse().unwrap()).collect();
    for thesis in [1.9565, 1.6128, 0.5392, 0.0234] {
        assert!(ratios.iter().any(|r| (r - thesis).abs() < 0.01 * thesis), "{thesis}: {ratios:?}");
    }
    // Modes B and E of Table 4.1 at the 556 rad/s root: psi -2.87 / -0.24 rad, alpha 7846 / 18881.
    let at_556: Vec<&Vec<String>> = table.iter().filter(|r| (r[0].parse::<f64>().unwrap() - 556.0).abs() < 5.0).collect();
    assert_eq!(at_556.len(), 2);
    let mode = |stable: &str| at_556.iter().find(|r| r[9] == stable).map(|r| (r[6].parse::<f64>().unwrap(), r[7].parse::<f64>().unwrap())).unwrap();
    let (psi_b, alpha_b) = mode("false");
    let (psi_e, alpha_e) = mode("true");
    // Bounds as in rotorsim/tests/contact_modes.rs: 0.02 rad, 1 %.
    assert!((psi_b + 2.87).abs() < 0.02 && (alpha_b / 7846.0 - 1.0).abs() < 0.01, "{psi_b} {alpha_b}");
    assert!((psi_e + 0.24).abs() < 0.02 && (alpha_e / 18881.0 - 1.0).abs() < 0.01, "{psi_e} {alpha_e}");
    // CSV: the Pi grid (2000 points by default) whose sign changes are the printed roots.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "omega_c,tc_over_tomega,pi,f_dmin,slope,intercept");
    let grid: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(grid.len(), 2000);
    let changes = grid.windows(2).filter(|w| w[0][2].signum() != w[1][2].signum()).count();
    assert_eq!(changes, table.iter().map(|r| &r[0]).collect::<std::collections::BTreeSet<_>>().len());
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rig_with_modal_reduction_runs_at_node_15() {
    // The PD-equivalent bearings of thesis 4.5 (configs/rig-pd.toml; rig-contact.toml has the
    // magnets' negative stiffness only, its controller is a separate FMU).
    let out = run(&["contact-modes", "configs/rig-pd.toml", "--omega", "226", "--station", "nde", "--disk", "disk4", "--clearance", "0.825e-3", "--modes", "4", "--force", "200"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("s_c = 0.000825 m, mu = 0.15") && stdout.contains("4 modes per plane"), "{stdout}");
    // The library's values (rotorsim/tests/contact_modes.rs): limit 565.8 N with 4 modes, first
    // super-synchronous root 405 rad/s with F_dmin 38.4 N (thesis: 47 N).
    assert!(stdout.contains("|s_c K_w| = 565.7"), "{stdout}");
    let first = rows(&stdout).into_iter().find(|r| r[0].parse::<f64>().unwrap() > 226.0).unwrap();
    assert!((first[0].parse::<f64>().unwrap() - 405.07).abs() < 0.1 && (first[2].parse::<f64>().unwrap() - 38.42).abs() < 0.01, "{first:?}");
}

#[test]
fn bad_arguments_are_named() {
    let cases: [(&[&str], &str); 7] = [
        (&["contact-modes", "configs/disk-contact.toml", "--omega", "180", "--station", "nope"], "--station nope: no such station"),
        (&["contact-modes", "configs/disk-contact.toml", "--omega", "0", "--station", "aux"], "--omega 0: must be > 0"),
        (&["contact-modes", "configs/disk-contact.toml", "--omega", "-5", "--station", "aux"], "--omega -5: must be > 0"),
        (&["contact-modes", "configs/missing.toml", "--omega", "180", "--station", "aux"], "configs/missing.toml"),
        (&["contact-modes", "configs/disk-contact.toml", "--station", "aux"], "--omega W"),
        (&["contact-modes", "configs/disk.toml", "--omega", "180", "--station", "aux"], "--clearance S_C: required"),
        (&["contact-modes", "configs/rig-pd.toml", "--omega", "180", "--station", "nde", "--clearance", "1e-3"], "--disk D"),
    ];
    for (args, message) in cases {
        let out = run(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains(message), "{args:?}: {stderr}");
    }
}
