//! The runtime controllers (rotorsim::controller) against independent difference equations, the
//! sampling rule, LPV scheduling, anti-windup, bad descriptions, and the sign of the PD law in
//! closed loop with the magnetic bearing (SPEC 5: test the sign by simulation).

use rotorsim::amb::{Amb, AmbParameters, ForceLaw};
use rotorsim::controller::{schedule, Controller, ControllerConfig};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{RotorConfig, RotorModel};

fn controller(text: &str) -> Controller {
    let table: toml::Table = toml::from_str(text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    Controller::new(&config).unwrap()
}

fn error(text: &str) -> String {
    let table: toml::Table = toml::from_str(text).unwrap();
    match table["model"].clone().try_into::<ControllerConfig>() {
        Ok(config) => Controller::new(&config).unwrap_err(),
        Err(e) => e.to_string(),
    }
}

const PD: &str = r#"
[model]
sample_rate = 8192.0
[[model.sensors]]
name = "s5"
axis_angle = 0.3
[[model.actuators]]
name = "amb_de"
[[model.pd]]
actuator = "amb_de"
sensor = "s5"
k_p = 6000.0
k_d = 6.0
tau = 8.0e-5
"#;

/// Pseudo-random displacements (a small LCG, reproducible).
fn inputs(n: usize) -> Vec<[f64; 2]> {
    let mut seed: u64 = 12345;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-4
    };
    (0..n).map(|_| [next(), next()]).collect()
}

/// The sampled PD equals its difference equation written out by hand: per axis, the filter
/// `tau x' = r - x` by backward Euler, `x_k = (tau x_{k-1} + Ts r_k) / (tau + Ts)`, and
/// `i_k = -k_p r_k - k_d (r_k - x_k) / tau`. 1e-12 of the largest current: rounding only.
#[test]
fn sampled_pd_is_its_difference_equation() {
    let mut c = controller(PD);
    let ts = 1.0 / 8192.0;
    let (k_p, k_d, tau, angle): (f64, f64, f64, f64) = (6000.0, 6.0, 8e-5, 0.3);
    let u = inputs(2000);
    c.set_input(&[u[0]]);
    c.initialize(0.0, true);
    let mut x = [0.0; 2];
    let axes = |[z, y]: [f64; 2]| [angle.cos() * z + angle.sin() * y, -angle.sin() * z + angle.cos() * y];
    // Sample 0 at initialisation.
    let r = axes(u[0]);
    let mut expected: Vec<[f64; 2]> = vec![[0.0; 2]];
    for a in 0..2 {
        x[a] = (tau * x[a] + ts * r[a]) / (tau + ts);
        expected[0][a] = -k_p * r[a] - k_d * (r[a] - x[a]) / tau;
    }
    let mut got = vec![[c.output()[0], c.output()[1]]];
    for (k, d) in u.iter().enumerate().skip(1) {
        c.set_input(&[*d]);
        c.step((k - 1) as f64 * ts, ts, 0.0, true);
        got.push([c.output()[0], c.output()[1]]);
        let r = axes(*d);
        let mut y = [0.0; 2];
        for a in 0..2 {
            x[a] = (tau * x[a] + ts * r[a]) / (tau + ts);
            y[a] = -k_p * r[a] - k_d * (r[a] - x[a]) / tau;
        }
        expected.push(y);
    }
    let scale = expected.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
        for a in 0..2 {
            assert!((g[a] - e[a]).abs() <= 1e-12 * scale, "sample {k}, axis {a}: {} against {}", g[a], e[a]);
        }
    }
}

/// A communication step of 3.3 sample periods: the controller still samples at k Ts (with the
/// input held over each communication step) and reports the last sample. Reference: the same
/// controller stepped one period at a time, with the input changed only at communication points.
#[test]
fn samples_at_its_own_instants_when_the_rate_does_not_divide_the_step() {
    let ts = 1.0 / 8192.0;
    let h = 3.3 * ts;
    let u = inputs(300);
    let mut coarse = controller(PD);
    let mut fine = controller(PD);
    for c in [&mut coarse, &mut fine] {
        c.set_input(&[u[0]]);
        c.initialize(0.0, true);
    }
    let mut fine_time = 0.0;
    let mut fine_samples = 0usize;
    for (j, d) in u.iter().enumerate() {
        let (t0, t1) = (j as f64 * h, (j + 1) as f64 * h);
        coarse.set_input(&[*d]);
        coarse.step(t0, h, 0.0, true);
        // Samples k Ts in (t0, t1] with this input.
        fine.set_input(&[*d]);
        while ((fine_samples + 1) as f64 * ts) <= t1 + 1e-9 * ts {
            fine.step(fine_time, ts, 0.0, true);
            fine_time += ts;
            fine_samples += 1;
        }
        assert_eq!(coarse.output(), fine.output(), "communication point {j} (t = {t1})");
    }
    assert_eq!(fine_samples, (300.0 * 3.3f64).floor() as usize);
}

fn lpv(speeds: [f64; 2]) -> String {
    format!(
        r#"
[model]
sample_rate = 4096.0
[[model.sensors]]
name = "s"
axis_angle = 0.0
[[model.actuators]]
name = "a"
[model.lpv]
speeds = [{}, {}]
[[model.lpv.vertices]]
A = [[-100.0, 20.0], [0.0, -300.0]]
B = [[1.0, 0.0], [0.0, 2.0]]
C = [[5.0, 1.0], [0.0, 3.0]]
D = [[0.1, 0.0], [0.0, 0.2]]
[[model.lpv.vertices]]
A = [[-150.0, -40.0], [10.0, -200.0]]
B = [[2.0, 1.0], [0.0, 1.0]]
C = [[1.0, 0.0], [2.0, 1.0]]
D = [[0.0, 0.3], [0.0, 0.0]]
"#,
        speeds[0], speeds[1]
    )
}

fn vertex(index: usize) -> String {
    let text = lpv([0.0, 600.0]);
    let start = text.find("[[model.lpv.vertices]]").unwrap();
    let blocks: Vec<&str> = text[start..].split("[[model.lpv.vertices]]").filter(|b| !b.trim().is_empty()).collect();
    format!("{}[model.state_space]{}", &text[..text.find("[model.lpv]").unwrap()], blocks[index])
}

fn run(c: &mut Controller, omega: f64) -> Vec<f64> {
    let u = inputs(200);
    c.set_input(&[u[0]]);
    c.initialize(omega, true);
    let mut out = c.output().to_vec();
    for (k, d) in u.iter().enumerate().skip(1) {
        c.set_input(&[*d]);
        c.step((k - 1) as f64 / 4096.0, 1.0 / 4096.0, omega, true);
        out.extend_from_slice(c.output());
    }
    out
}

/// At a vertex speed the LPV controller is that vertex (same discretisation, bit for bit); in
/// between, its state update and output are the convex combination (3.41) of the neighbours'.
#[test]
fn lpv_equals_the_vertex_controllers_at_the_vertices() {
    for (index, omega) in [(0, 0.0), (1, 600.0)] {
        let scheduled = run(&mut controller(&lpv([0.0, 600.0])), omega);
        let fixed = run(&mut controller(&vertex(index)), omega);
        assert_eq!(scheduled, fixed, "vertex {index}");
    }
    // Clamped outside the range.
    assert_eq!(run(&mut controller(&lpv([0.0, 600.0])), 900.0), run(&mut controller(&vertex(1)), 0.0));
    assert_eq!(schedule(&[0.0, 600.0], 150.0), (0, 0.25));
    assert_eq!(schedule(&[0.0, 200.0, 600.0], 400.0), (1, 0.5));
}

/// Between the vertices, with the speed changing every 25 samples (so the controller's blend of
/// the vertex laws is formed anew), the LPV controller runs the difference equation of the
/// convex combination (3.41) of the zero-order-hold vertices, `Controller::sampled_law_at`,
/// iterated here by hand. Tolerance: 1e-12 of the largest output, the rounding of a 4-term dot
/// product summed in another order over 200 samples of a stable loop.
#[test]
fn lpv_between_the_vertices_runs_the_combination_of_the_sampled_vertices() {
    let text = lpv([0.0, 600.0]);
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    let mut c = Controller::new(&config).unwrap();
    let u = inputs(200);
    let speed = |k: usize| [150.0, 450.0, 450.0, 37.5, 600.0, 0.0, 299.0, 150.0][(k / 25) % 8];
    c.set_input(&[u[0]]);
    c.initialize(speed(0), true);
    let mut x = [0.0f64; 2];
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for (k, d) in u.iter().enumerate() {
        let law = Controller::sampled_law_at(&config, speed(k)).unwrap();
        let input = [d[0], d[1]];
        if k > 0 {
            c.set_input(&[*d]);
            c.step((k - 1) as f64 / 4096.0, 1.0 / 4096.0, speed(k), true);
        }
        // y_k = C x_k + D u_k, then x_{k+1} = Phi x_k + Gamma u_k (the update runs after the
        // output, with this sample's input, as Controller::step does).
        let y: Vec<f64> = (0..2).map(|r| (0..2).map(|j| law.c[(r, j)] * x[j] + law.d[(r, j)] * input[j]).sum()).collect();
        for r in 0..2 {
            worst = worst.max((c.output()[r] - y[r]).abs());
            largest = largest.max(y[r].abs());
        }
        let next: Vec<f64> = (0..2).map(|r| (0..2).map(|j| law.a[(r, j)] * x[j] + law.b[(r, j)] * input[j]).sum()).collect();
        x = [next[0], next[1]];
    }
    assert!(largest > 0.0);
    assert!(worst <= 1e-12 * largest, "largest difference {worst:e} of outputs up to {largest:e}");
}

/// PD with an integrator and a current limit, constant error: the integral grows as k_i e t
/// while the current is free, and stops once the current sits at the limit (clamping), so the
/// current leaves the limit as soon as the error reverses.
#[test]
fn integrator_winds_up_only_below_the_current_limit() {
    let text = PD.replace("tau = 8.0e-5", "tau = 8.0e-5\nk_i = 2.0e5").replace("name = \"amb_de\"\n", "name = \"amb_de\"\ni_max = 2.0\n");
    let mut c = controller(&text.replace("axis_angle = 0.3", "axis_angle = 0.0"));
    let e = 1e-5; // k_p e = 0.06 A; the integral adds k_i e = 2 A/s
    c.set_input(&[[e, 0.0]]);
    c.initialize(0.0, true);
    let ts = 1.0 / 8192.0;
    let mut t = 0.0;
    let p = -(6000.0 * e);
    while t < 0.5 {
        c.step(t, ts, 0.0, true);
        t += ts;
    }
    // Free: i = -k_p e - k_i e t (filter settled), to the Euler sum of the integral.
    let expected = p - 2.0e5 * e * (0.5 + ts);
    assert!((c.output()[0] - expected).abs() < 1e-3, "{} against {expected}", c.output()[0]);
    while t < 2.0 {
        c.step(t, ts, 0.0, true);
        t += ts;
    }
    assert_eq!(c.output()[0], -2.0, "at the limit");
    // Error reversed: the current leaves the limit at once (the integral did not keep growing).
    c.set_input(&[[-e, 0.0]]);
    for _ in 0..4 {
        c.step(t, ts, 0.0, true);
        t += ts;
    }
    assert!(c.output()[0] > -2.0 + 0.1, "{}", c.output()[0]);
    // Disabled: the integral holds (once the derivative filter has settled after the reversal).
    for _ in 0..100 {
        c.step(t, ts, 0.0, false);
        t += ts;
    }
    let before = c.output()[0];
    for _ in 0..100 {
        c.step(t, ts, 0.0, false);
        t += ts;
    }
    assert!((c.output()[0] - before).abs() < 1e-9, "{} then {}", before, c.output()[0]);
}

#[test]
fn bad_descriptions_are_refused_naming_the_field() {
    let cases = [
        (PD.replace("sample_rate = 8192.0", "sample_rate = -1.0"), "sample_rate = -1"),
        (PD.replace("tau = 8.0e-5", "tau = 0.0"), "pd[0].tau = 0"),
        (PD.replace("sensor = \"s5\"", "sensor = \"s6\""), "pd[0].sensor = \"s6\": no such sensor"),
        (PD.replace("actuator = \"amb_de\"", "actuator = \"amb\""), "pd[0].actuator = \"amb\": no such actuator"),
        (PD.replace("k_p = 6000.0", "k_p = nan"), "pd[0].k_p = NaN"),
        (PD.replace("name = \"s5\"", "name = \"5s\"").replace("sensor = \"s5\"", "sensor = \"5s\""), "sensors[0].name = \"5s\""),
        (PD.replace("k_d = 6.0", "k_d = 6.0\ngain = 1.0"), "unknown field `gain`"),
        (vertex(0).replace("B = [[1.0, 0.0], [0.0, 2.0]]", "B = [[1.0], [0.0]]"), "state_space.B[0]: 1 columns, expected 2"),
        (vertex(0).replace("sample_rate = 4096.0\n", "").replace("D = [[0.1", "domain = \"discrete\"\nD = [[0.1"), "needs sample_rate"),
        (lpv([600.0, 0.0]), "lpv.speeds[1] = 0: speeds must be finite and ascending"),
        (lpv([0.0, 600.0]).replace("sample_rate = 4096.0\n", ""), "lpv: a scheduled controller needs sample_rate"),
        (format!("{PD}\n[model.state_space]\nA = []\nB = []\nC = [[], []]\nD = [[0.0, 0.0], [0.0, 0.0]]\n"), "exactly one control law"),
    ];
    for (text, expected) in cases {
        let err = error(&text);
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
}

/// The sign of the PD law (SPEC 5), in closed loop: a 50 kg point mass held only by the
/// linearised thesis bearing (no gravity current) under the rig PD gains for k_MB = 1 MN/m. A
/// 100 N force along z must settle at 100 N / k_MB = 0.1 mm, and the free response must decay.
/// With the wrong sign the loop diverges within milliseconds.
#[test]
fn pd_in_closed_loop_with_the_bearing_gives_the_designed_stiffness() {
    let params = AmbParameters { force_law: ForceLaw::Linearised, saturate: false, i_g: 0.0, ..AmbParameters::thesis() };
    let (k_i, k_s) = (params.k_i(), params.k_s());
    let (k_mb, d_mb) = (1.0e6, 1400.0);
    let text = PD
        .replace("axis_angle = 0.3", &format!("axis_angle = {}", params.axis_angle))
        .replace("k_p = 6000.0", &format!("k_p = {}", (k_mb + k_s) / k_i))
        .replace("k_d = 6.0", &format!("k_d = {}", d_mb / k_i))
        .replace("tau = 8.0e-5", "tau = 2.0e-5");
    let mut c = controller(&text);
    let mut amb = Amb::new(params).unwrap();
    let mass = "[model]\n[[model.disks]]\nname = \"disk\"\nnode = 1\nmass = 50.0\nId = 0.0\nIp = 0.0\n[[model.stations]]\nname = \"disk\"\nnode = 1\nrole = \"disk\"\n";
    let model = RotorModel::assemble(&RotorConfig::from_toml(mass).unwrap()).unwrap();
    let dof = model.station("disk").unwrap();
    let mut rotor = RotorStepper::new(ReducedRotor::new(&model, Reduction::Modes(2)).unwrap());
    let h = 1.0 / 8192.0;
    c.set_input(&[[0.0, 0.0]]);
    c.initialize(0.0, true);
    let mut force = vec![0.0; 2];
    let mut peak: f64 = 0.0;
    let mut late_peak: f64 = 0.0;
    for k in 0..(2.0 / h) as usize {
        let (rz, _) = rotor.dof_motion(dof.rz);
        let (ry, _) = rotor.dof_motion(dof.ry);
        let currents = [c.output()[0], c.output()[1]];
        amb.step(currents, [rz, ry], h).unwrap();
        let [fz, fy] = amb.force_on_rotor();
        force.iter_mut().for_each(|f| *f = 0.0);
        rotor.add_force(dof.rz, fz + 100.0, &mut force);
        rotor.add_force(dof.ry, fy, &mut force);
        rotor.step(0.0, 0.0, h, &force, &[]);
        c.set_input(&[[rz, ry]]);
        c.step(k as f64 * h, h, 0.0, true);
        peak = peak.max(rz.abs());
        if k as f64 * h > 1.5 {
            late_peak = late_peak.max((rz - 1e-4).abs());
        }
    }
    let (rz, _) = rotor.dof_motion(dof.rz);
    let (ry, _) = rotor.dof_motion(dof.ry);
    assert!((rz - 1e-4).abs() < 1e-4 * 1e-3, "static deflection {rz:e} m, designed 1e-4 m");
    assert!(ry.abs() < 1e-9, "no motion across the force: {ry:e}");
    assert!(peak < 2.5e-4 && late_peak < 1e-7, "peak {peak:e}, late oscillation {late_peak:e}");
}

/// The thesis rig (configs/rig.toml, 20 modes) on the thesis bearings, linearised, under the PD
/// controller of configs/rig-pd-controller.toml at 8192 Hz: an impulse at the non-driven end
/// must die out (the PD-equivalent model configs/rig-pd.toml has all modes damped).
#[test]
fn rig_pd_closed_loop_is_stable() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap();
    let mut c = controller(&text);
    let rotor_text = std::fs::read_to_string(root.join("configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&rotor_text).unwrap()).unwrap();
    let mut rotor = RotorStepper::new(ReducedRotor::new(&model, Reduction::Modes(20)).unwrap());
    let params = AmbParameters { force_law: ForceLaw::Linearised, saturate: false, i_g: 0.0, ..AmbParameters::thesis() };
    let mut ambs = [Amb::new(params.clone()).unwrap(), Amb::new(params).unwrap()];
    let station = |n: &str| model.station(n).unwrap().clone();
    let (de, nde, s5, s11, tip) = (station("amb_de"), station("amb_nde"), station("s5"), station("s11"), station("nde"));
    let h = 1.0 / 8192.0;
    c.set_input(&[[0.0; 2], [0.0; 2]]);
    c.initialize(0.0, true);
    let mut force = vec![0.0; 20];
    let mut history = Vec::new();
    let unbalance = vec![(0.0, 0.0); model.unbalances.len()];
    for k in 0..(1.5 / h) as usize {
        let motion = |r: &RotorStepper, s: &rotorsim::rotor::model::StationDofs| [r.dof_motion(s.rz).0, r.dof_motion(s.ry).0];
        let currents = [[c.output()[0], c.output()[1]], [c.output()[2], c.output()[3]]];
        for (amb, (s, i)) in ambs.iter_mut().zip([(&de, currents[0]), (&nde, currents[1])]) {
            amb.step(i, motion(&rotor, s), h).unwrap();
        }
        force.iter_mut().for_each(|f| *f = 0.0);
        for (amb, s) in ambs.iter().zip([&de, &nde]) {
            let [fz, fy] = amb.force_on_rotor();
            rotor.add_force(s.rz, fz, &mut force);
            rotor.add_force(s.ry, fy, &mut force);
        }
        if (k as f64) * h < 0.015 {
            rotor.add_force(tip.rz, 4.0, &mut force);
        }
        rotor.step(0.0, 0.0, h, &force, &unbalance);
        c.set_input(&[motion(&rotor, &s5), motion(&rotor, &s11)]);
        c.step(k as f64 * h, h, 0.0, true);
        history.push((motion(&rotor, &tip)[0], motion(&rotor, &de)[0], motion(&rotor, &nde)[0]));
    }
    for (k, (tip, de, nde)) in history.iter().enumerate().step_by(820) {
        println!("{:.3} s: nde {tip:+.3e} amb_de {de:+.3e} amb_nde {nde:+.3e}", k as f64 * h);
    }
    let peak = history.iter().fold(0.0f64, |m, x| m.max(x.0.abs()));
    let last = history.last().unwrap().0.abs();
    assert!(last < 1e-3 * peak, "residual {last:e} of peak {peak:e}");
}

/// What `design pd` promises (2.15)-(2.16): the sampled PD, as the FMU runs it at 8192 Hz, acts
/// on a slow sinusoid as the stiffness `k_p` and damping `k_d` per ampere. Fitted by least squares
/// on `i = -(k_p' r + k_d' r')` over whole periods of a 5 Hz sine. The derivative's lag, the
/// filter's `tau` and backward Euler's half sample, adds `k_d w^2 (tau + Ts/2) = 0.83 A/m` to the
/// in-phase part (`(1 - z^-1) / (Ts + tau (1 - z^-1))` expanded at `z = e^{jwTs}`), so
/// `k_p' = k_p + k_d w^2 (tau + Ts/2)` to 1e-6 relative; `k_d' = k_d` to 1e-4 (the next terms are
/// of order `(w Ts)^2` and `(w tau)^2`, 1e-6 to 1e-5).
#[test]
fn sampled_pd_has_the_designed_stiffness_and_damping() {
    let mut c = controller(PD);
    let ts = 1.0 / 8192.0;
    let (k_p, k_d, angle) = (6000.0, 6.0, 0.3f64);
    let (w, amp) = (2.0 * std::f64::consts::PI * 5.0, 1e-5);
    // Sensor displacement along the first bearing axis only: r = amp sin(w t) on axis 0.
    let at = |t: f64| [angle.cos() * amp * (w * t).sin(), angle.sin() * amp * (w * t).sin()];
    c.set_input(&[at(0.0)]);
    c.initialize(0.0, true);
    let samples = 8192; // five periods
    let (mut sxx, mut sxv, mut svv, mut sxi, mut svi) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 1..=samples {
        let t = k as f64 * ts;
        c.set_input(&[at(t)]);
        c.step((k - 1) as f64 * ts, ts, 0.0, true);
        if k > 1638 {
            // after the filter's start-up (tau = 80 us; a whole number of periods follows)
            let (r, v, i) = (amp * (w * t).sin(), amp * w * (w * t).cos(), c.output()[0]);
            sxx += r * r;
            sxv += r * v;
            svv += v * v;
            sxi += r * i;
            svi += v * i;
        }
    }
    let det = sxx * svv - sxv * sxv;
    let fitted_kp = -(sxi * svv - svi * sxv) / det;
    let fitted_kd = -(svi * sxx - sxi * sxv) / det;
    let lagged_kp = k_p + k_d * w * w * (8e-5 + ts / 2.0);
    println!("fitted k_p {fitted_kp:.4} (designed {k_p}, with the derivative's lag {lagged_kp:.4}), k_d {fitted_kd:.6} (designed {k_d})");
    assert!((fitted_kp / lagged_kp - 1.0).abs() < 1e-6);
    assert!((fitted_kd / k_d - 1.0).abs() < 1e-4);
}

/// A force actuator (`output = "force"`, the disk system of thesis 4.3) takes the recovery force
/// as its output, so a recovery `k_i` other than 1 is refused, naming the field; an unknown
/// output kind is refused by the parser.
#[test]
fn force_actuators_refuse_a_recovery_k_i_other_than_one() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/disk-recovery-controller.toml")).unwrap();
    let parse = |t: &str| -> Result<Controller, String> {
        let table: toml::Table = toml::from_str(t).map_err(|e| e.to_string())?;
        let config: ControllerConfig = table["model"].clone().try_into().map_err(|e: toml::de::Error| e.to_string())?;
        Controller::new(&config)
    };
    assert!(parse(&text).is_ok());
    let e = parse(&text.replace("k_i = 1.0 ", "k_i = 563.15 ")).unwrap_err();
    assert!(e.contains("recovery.k_i = 563.15") && e.contains("outputs forces"), "{e}");
    let e = parse(&text.replace("output = \"force\"", "output = \"torque\"")).unwrap_err();
    assert!(e.contains("torque"), "{e}");
}
