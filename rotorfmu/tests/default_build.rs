//! The default build of what the main job (scripts/run-rig: scripts/build-fmus) and the FMUs need
//! links no system BLAS and compiles no network or TLS crate: `cargo tree` of the default
//! features of `rotorfmu` and the four FMU crates (normal and build dependencies, for the host
//! target) names none of the crates the LMI synthesis brings in. They come with rotorfmu's
//! `lmi` feature only, which the same check with the feature shows (so the names checked are the
//! ones cargo prints).

use std::process::Command;

/// Clarabel and its BLAS (openblas-src links the system libopenblas), and the HTTP/TLS stack of
/// openblas-src's build dependency openblas-build.
const DESIGN_TIME_ONLY: [&str; 8] = ["clarabel", "blas-src", "lapack-src", "openblas-src", "openblas-build", "ureq", "rustls", "aws-lc-sys"];

/// The package names of `cargo tree` of the main job's packages with the extra arguments (from
/// Cargo.lock; cargo downloads a package's manifest only if its cache lacks it).
fn tree(extra: &[&str]) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let mut args = vec!["tree", "--locked", "--manifest-path", manifest, "-e", "normal,build", "--prefix", "none", "--format", "{p}"];
    for p in ["rotorfmu", "fmu-amb", "fmu-contact", "fmu-rotor", "fmu-controller"] {
        args.extend(["-p", p]);
    }
    args.extend(extra);
    let out = Command::new(cargo).args(&args).output().expect("cargo tree runs");
    assert!(out.status.success(), "cargo {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut names: Vec<String> = text.lines().filter_map(|l| l.split_whitespace().next()).map(str::to_string).collect();
    names.sort();
    names.dedup();
    names
}

#[test]
fn the_default_build_has_no_blas_and_no_network_crate() {
    let default = tree(&[]);
    assert!(default.iter().any(|n| n == "rotorsim") && default.iter().any(|n| n == "faer"), "{default:?}");
    let present: Vec<&str> = DESIGN_TIME_ONLY.into_iter().filter(|c| default.iter().any(|n| n == c)).collect();
    assert!(present.is_empty(), "the default build of rotorfmu and the FMU crates has {present:?}");
    // With the feature, the solver and its BLAS are there: the check above looks for real names.
    let lmi = tree(&["--features", "rotorfmu/lmi"]);
    for crate_name in ["clarabel", "openblas-src"] {
        assert!(lmi.iter().any(|n| n == crate_name), "{crate_name} not in the lmi build: {lmi:?}");
    }
}
