//! Housing (base) motion through the C ABI, against the closed form of the disk system of thesis
//! 4.3 (50 kg on k = 1 MN/m, d = 1400 Ns/m), SPEC section 3 (2.50)-(2.53).
//!
//! A housing displacement `u` held constant from t = 0 pulls the disk through the spring with the
//! constant force k u, so its absolute motion is the step response
//! `x = u (1 - e^{-zeta w t} (cos w_d t + zeta w / w_d sin w_d t))`, and the FMU reports
//! `x - u`. A housing velocity `v` held constant acts through the damper: force d v, absolute
//! motion `(d v / k)` times the same bracket, reported velocity `x' - v`. The FMU integrates
//! held inputs exactly, so both match to rounding at any step size.

mod common;

use common::fmu_loader::{library_path, FmuInstance};

const M: f64 = 50.0;
const K: f64 = 1e6;
const D: f64 = 1400.0;

fn disk_system() -> FmuInstance {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let description = std::fs::read_to_string(root.join("configs/disk.toml")).unwrap();
    FmuInstance::instantiate(&library_path("ROTOR_FMU_SO", "libfmu_rotor.so"), Some(&description))
}

/// Unit step response of the spring-damper-mass and its derivative.
fn step_response(t: f64) -> (f64, f64) {
    let w = (K / M).sqrt();
    let zeta = D / (2.0 * (K * M).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * w * t).exp();
    let x = 1.0 - decay * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let v = decay * (w * w / wd) * (wd * t).sin();
    (x, v)
}

fn run(fmu: &FmuInstance, inputs: &[(&str, f64)], h: f64, steps: usize) -> Vec<(f64, f64, f64)> {
    fmu.initialize(&[]);
    let refs: Vec<u32> = inputs.iter().map(|(n, _)| fmu.vr(n)).collect();
    let values: Vec<f64> = inputs.iter().map(|(_, v)| *v).collect();
    let out = [fmu.vr("disk.rz"), fmu.vr("disk.vz"), fmu.vr("aux.rz")];
    let mut got = Vec::new();
    let mut y = [0.0; 3];
    unsafe {
        assert_eq!((fmu.set_real)(fmu.c, refs.as_ptr(), refs.len(), values.as_ptr()), 0);
        // The relative outputs follow a set housing input at once (direct feedthrough).
        assert_eq!((fmu.get_real)(fmu.c, out.as_ptr(), 3, y.as_mut_ptr()), 0);
        got.push((y[0], y[1], y[2]));
        for n in 0..steps {
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
            assert_eq!((fmu.get_real)(fmu.c, out.as_ptr(), 3, y.as_mut_ptr()), 0);
            got.push((y[0], y[1], y[2]));
        }
    }
    got
}

#[test]
fn a_housing_displacement_step_moves_the_disk_as_the_closed_form() {
    let u = 1e-4;
    for h in [1e-4, 2e-3] {
        let fmu = disk_system();
        let got = run(&fmu, &[("base.rz", u)], h, (0.6 / h) as usize);
        for (n, (rz, vz, aux)) in got.iter().enumerate() {
            let (x, v) = step_response(n as f64 * h);
            let (want_rz, want_vz) = (u * x - u, u * v);
            assert!((rz - want_rz).abs() < 1e-9 * u, "h = {h}, step {n}: rz {rz:e}, closed form {want_rz:e}");
            assert!((vz - want_vz).abs() < 1e-9 * u * 141.0, "h = {h}, step {n}: vz {vz:e}, closed form {want_vz:e}");
            assert_eq!(rz, aux, "both stations are node 1");
        }
        // At rest in the housing, relative to it: nothing left.
        assert!(got.last().unwrap().0.abs() < 1e-3 * u);
        assert!((got[0].0 + u).abs() < 1e-15, "at t = 0 the disk is still where it was: rz = -u");
    }
}

#[test]
fn a_housing_velocity_acts_through_the_damper() {
    let v = 1e-2;
    let h = 5e-4;
    let fmu = disk_system();
    let got = run(&fmu, &[("base.vz", v)], h, 400);
    let scale = D * v / K;
    for (n, (rz, vz, _)) in got.iter().enumerate() {
        let (x, xdot) = step_response(n as f64 * h);
        assert!((rz - scale * x).abs() < 1e-9 * scale, "step {n}: rz {rz:e}, closed form {:e}", scale * x);
        assert!((vz - (scale * xdot - v)).abs() < 1e-9 * v, "step {n}: vz {vz:e}, closed form {:e}", scale * xdot - v);
    }
}
