//! The rotor-AMB plant of `control::amb_plant` against an independent combination by hand: the
//! reduced rotor's harmonic response (a direct complex solve, `ReducedRotor::harmonic_response`)
//! closed with the linearised AMB law (2.10) and low-pass (2.13) written out per frequency.

use rotorsim::amb::AmbParameters;
use rotorsim::control::amb_plant::{amb_plant, augmented_plant, axis_rotation, AmbPlantSpec, HinfWeights, PlantActuator, PlantSensor, Weight};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction};
use rotorsim::rotor::{c64, RotorModel};

mod common;
use common::rig;

fn rig_spec(low_pass: bool) -> AmbPlantSpec {
    let amb = AmbParameters::thesis();
    // Sensor axes deliberately differ from the bearing axes so a mix-up of the two rotations shows.
    AmbPlantSpec {
        actuators: ["amb_de", "amb_nde"].iter().map(|s| PlantActuator { station: s.to_string(), amb: amb.clone() }).collect(),
        sensors: [("s5", -0.6), ("s11", 0.3), ("nde", -std::f64::consts::FRAC_PI_4)]
            .iter()
            .map(|(s, a)| PlantSensor { station: s.to_string(), axis_angle: *a })
            .collect(),
        low_pass,
        modal_damping_ratio: 0.0,
        disturbance_stations: Vec::new(),
    }
}

type C = c64;

/// Complex dense solve by Gaussian elimination with partial pivoting (tiny systems).
fn solve(mut a: Vec<Vec<C>>, mut b: Vec<Vec<C>>) -> Vec<Vec<C>> {
    let n = a.len();
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].norm().partial_cmp(&a[j][k].norm()).unwrap()).unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n {
                let v = a[k][j];
                a[i][j] -= f * v;
            }
            for j in 0..b[0].len() {
                let v = b[k][j];
                b[i][j] -= f * v;
            }
        }
    }
    for k in (0..n).rev() {
        for j in 0..b[0].len() {
            let mut s = b[k][j];
            for i in k + 1..n {
                s -= a[k][i] * b[i][j];
            }
            b[k][j] = s / a[k][k];
        }
    }
    b
}

/// `[y; r_b]` per unit input `[d; i]` at `w`, by hand: receptances `G_xy` between station DOFs from
/// the reduced rotor; AMB j: station force `R_j' L (k_i i_j + k_s R_j r_j) + d_j`, `L = wc/(jw + wc)`.
fn by_hand(model: &RotorModel, rotor: &ReducedRotor, spec: &AmbPlantSpec, omega: f64, w: f64) -> Vec<Vec<C>> {
    let act: Vec<[usize; 2]> = spec.actuators.iter().map(|a| { let s = model.station(&a.station).unwrap(); [s.rz, s.ry] }).collect();
    let sen: Vec<[usize; 2]> = spec.sensors.iter().map(|a| { let s = model.station(&a.station).unwrap(); [s.rz, s.ry] }).collect();
    let na = act.len();
    let dofs = model.dof_count();
    // Receptance from the 2 na actuator force DOFs to any DOF.
    let receptance = |to: usize, from: usize| {
        let mut f = vec![C::new(0.0, 0.0); dofs];
        f[from] = C::new(1.0, 0.0);
        rotor.harmonic_response(omega, w, &f, to)
    };
    let force_dofs: Vec<usize> = act.iter().flatten().copied().collect();
    let amb = &spec.actuators[0].amb;
    let low = if spec.low_pass { C::new(amb.omega_cut, 0.0) / C::new(amb.omega_cut, w) } else { C::new(1.0, 0.0) };
    let (k_i, k_s) = (amb.k_i(), amb.k_s());
    let rot = |a: f64| axis_rotation(a);
    // Unknown: actuator displacements r (2 na, station frame). Station forces
    // f = L k_s r + T i + d, T = blockdiag(L k_i R_j'). r = G_aa f.
    let g_aa: Vec<Vec<C>> = force_dofs.iter().map(|&to| force_dofs.iter().map(|&from| receptance(to, from)).collect()).collect();
    let mut t = vec![vec![C::new(0.0, 0.0); 2 * na]; 2 * na];
    for (j, a) in spec.actuators.iter().enumerate() {
        let r = rot(a.amb.axis_angle);
        for p in 0..2 {
            for q in 0..2 {
                t[2 * j + p][2 * j + q] = low * k_i * r[q][p];
            }
        }
    }
    // Inputs u = [d; i]: f_ext(u) = [I, T] u. (I - G_aa L k_s) r = G_aa f_ext.
    let n_in = 4 * na;
    let f_ext: Vec<Vec<C>> = (0..2 * na).map(|r| (0..n_in).map(|c| if c < 2 * na { C::new(if r == c { 1.0 } else { 0.0 }, 0.0) } else { t[r][c - 2 * na] }).collect()).collect();
    let lhs: Vec<Vec<C>> = (0..2 * na).map(|r| (0..2 * na).map(|c| C::new(if r == c { 1.0 } else { 0.0 }, 0.0) - g_aa[r][c] * low * k_s).collect()).collect();
    let rhs: Vec<Vec<C>> = (0..2 * na).map(|r| (0..n_in).map(|c| (0..2 * na).map(|k| g_aa[r][k] * f_ext[k][c]).sum()).collect()).collect();
    let r_act = solve(lhs, rhs);
    // Total station force per input, then sensor displacements through the receptances.
    let force: Vec<Vec<C>> = (0..2 * na).map(|r| (0..n_in).map(|c| low * k_s * r_act[r][c] + f_ext[r][c]).collect()).collect();
    let mut out = Vec::new();
    for (s, sensor) in spec.sensors.iter().enumerate() {
        let r = rot(sensor.axis_angle);
        let g: Vec<Vec<C>> = sen[s].iter().map(|&to| force_dofs.iter().map(|&from| receptance(to, from)).collect()).collect();
        let disp: Vec<Vec<C>> = (0..2).map(|p| (0..n_in).map(|c| (0..2 * na).map(|k| g[p][k] * force[k][c]).sum()).collect()).collect();
        for p in 0..2 {
            out.push((0..n_in).map(|c| disp[0][c] * r[p][0] + disp[1][c] * r[p][1]).collect());
        }
    }
    for (j, a) in spec.actuators.iter().enumerate() {
        let r = rot(a.amb.axis_angle);
        for p in 0..2 {
            out.push((0..n_in).map(|c| r_act[2 * j][c] * r[p][0] + r_act[2 * j + 1][c] * r[p][1]).collect());
        }
    }
    out
}

/// Agreement to 1e-8 of the largest entry: both sides solve small, well-conditioned complex
/// systems away from poles (the test frequencies avoid the rotor's modes), so only rounding
/// separates them.
#[test]
fn plant_frequency_response_equals_rotor_receptances_closed_with_the_amb_law_by_hand() {
    let model = rig();
    let rotor = ReducedRotor::new(&model, Reduction::Modes(12)).unwrap();
    for low_pass in [false, true] {
        let spec = rig_spec(low_pass);
        for omega in [0.0, 314.0] {
            let plant = amb_plant(&rotor, &model, &spec, omega).unwrap();
            for w in [3.0, 95.0, 700.0, 4000.0] {
                let g = plant.sys.frequency_response(w).unwrap();
                let h = by_hand(&model, &rotor, &spec, omega, w);
                let scale = h.iter().flatten().map(|x| x.norm()).fold(0.0, f64::max);
                assert!(scale > 0.0);
                for (r, row) in h.iter().enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        let err = (g[(r, c)] - v).norm();
                        assert!(err <= 1e-8 * scale, "low_pass {low_pass}, Omega {omega}, w {w}: entry ({r},{c}) {:?} vs by hand {:?}", g[(r, c)], v);
                    }
                }
            }
        }
    }
}

/// Weight template (3.25): DC gain `w`, high-frequency gain `b w`, and `|W|` at the corner
/// `a` is `w sqrt(2) / sqrt(1 + 1/b^2)` (closed form of the template).
#[test]
fn first_order_weight_has_the_template_gains() {
    let weight = Weight { gain: 6e-5, corner: 2.0 * std::f64::consts::PI * 1000.0, ratio: 100.0 };
    let sys = weight.diagonal(1);
    let at = |w: f64| sys.frequency_response(w).unwrap()[(0, 0)].norm();
    assert!((at(1e-3) / 6e-5 - 1.0).abs() < 1e-9);
    assert!((at(1e9) / 6e-3 - 1.0).abs() < 1e-4);
    let a = weight.corner;
    let expected = 6e-5 * 2f64.sqrt() / (1.0 + 1e-4f64).sqrt();
    assert!((at(a) / expected - 1.0).abs() < 1e-12);
    assert!((weight.magnitude(a) / expected - 1.0).abs() < 1e-12);
}

/// The augmented plant's channels are the plant seen through the weights: at one frequency,
/// `y_meas / i = G_yi`, `y_meas / w_n = W_n`, `z_y / w_d = W_yi G_yd W_d` (W_yi from the
/// template's closed form).
#[test]
fn augmented_plant_channels_are_the_weighted_plant() {
    let model = rig();
    let rotor = ReducedRotor::new(&model, Reduction::Modes(8)).unwrap();
    let spec = rig_spec(true);
    let plant = amb_plant(&rotor, &model, &spec, 151.0).unwrap();
    let mut weights = HinfWeights::preset("hard-static").unwrap();
    // A dynamic W_yi too, so both weight paths (static and first order) are exercised.
    weights.displacement = Weight { gain: 1000.0, corner: 2.0 * std::f64::consts::PI * 600.0, ratio: 10.0 };
    let aug = augmented_plant(&plant, &weights).unwrap();
    let (na, ns) = (2, 3);
    let w = 250.0;
    let p = aug.sys.frequency_response(w).unwrap();
    let g = plant.sys.frequency_response(w).unwrap();
    let wd = weights.disturbance.gain;
    let template = |w8: &Weight, w: f64| c64::new(w8.gain, 0.0) * c64::new(1.0, w / w8.corner) / c64::new(1.0, w / (w8.corner * w8.ratio));
    let wy = template(&weights.displacement, w);
    let scale = (0..2 * ns).flat_map(|r| (0..4 * na).map(move |c| (r, c))).map(|(r, c)| g[(r, c)].norm()).fold(0.0, f64::max);
    for r in 0..2 * ns {
        for c in 0..2 * na {
            // measurement rows are the last 2 ns outputs; control inputs the last 2 na inputs
            let y_i = p[(2 * ns + 2 * na + r, 2 * na + 2 * ns + c)];
            assert!((y_i - g[(r, 2 * na + c)]).norm() <= 1e-10 * scale);
            let z_d = p[(r, c)];
            assert!((z_d - g[(r, c)] * wy * wd).norm() <= 1e-10 * scale * wy.norm() * wd);
        }
        for c in 0..2 * ns {
            let y_n = p[(2 * ns + 2 * na + r, 2 * na + c)];
            let expected = if r == c { weights.noise.gain } else { 0.0 };
            assert!((y_n - c64::new(expected, 0.0)).norm() <= 1e-12);
        }
    }
}

/// The disturbance channel at a disk (`AmbPlantSpec::disturbance_stations`, the eight-signal
/// designs): `z_y / w_x = W_yi G_y,disk W_d`, with `G_y,disk` combined by hand from the reduced
/// rotor's receptances and the bearings' negative stiffness through their low-pass (no control
/// current); the measurement sees the same force unweighted by `W_yi`: `G_y,disk W_d`. Tolerance
/// 1e-8 of the largest entry: two routes through the same modal basis (measured 2e-15).
#[test]
fn augmented_plant_disk_disturbance_channel_is_the_weighted_receptance() {
    let model = rig();
    let rotor = ReducedRotor::new(&model, Reduction::Modes(8)).unwrap();
    let mut spec = rig_spec(true);
    spec.disturbance_stations = vec!["disk4".into()];
    let (omega, w) = (151.0, 250.0);
    let plant = amb_plant(&rotor, &model, &spec, omega).unwrap();
    let mut weights = HinfWeights::preset("hard").unwrap();
    weights.effort_signal = rotorsim::control::amb_plant::EffortSignal::Current;
    let aug = augmented_plant(&plant, &weights).unwrap();
    let (na, ns) = (spec.actuators.len(), spec.sensors.len());
    assert_eq!(aug.nw, 2 * na + 2 * ns + 2);
    let p = aug.sys.frequency_response(w).unwrap();
    // By hand: f at disk4 (unit, z then y); AMB station forces f_a = L k_s r_a, r_a = G_ad f + G_aa f_a.
    let dofs = model.dof_count();
    let receptance = |to: usize, from: usize| {
        let mut f = vec![C::new(0.0, 0.0); dofs];
        f[from] = C::new(1.0, 0.0);
        rotor.harmonic_response(omega, w, &f, to)
    };
    let st = |name: &str| { let s = model.station(name).unwrap(); [s.rz, s.ry] };
    let amb_dofs: Vec<usize> = spec.actuators.iter().flat_map(|a| st(&a.station)).collect();
    let disk = st("disk4");
    let amb = &spec.actuators[0].amb;
    let low_ks = C::new(amb.omega_cut, 0.0) / C::new(amb.omega_cut, w) * amb.k_s();
    let lhs: Vec<Vec<C>> = (0..2 * na).map(|r| (0..2 * na).map(|c| C::new(if r == c { 1.0 } else { 0.0 }, 0.0) - receptance(amb_dofs[r], amb_dofs[c]) * low_ks).collect()).collect();
    let rhs: Vec<Vec<C>> = (0..2 * na).map(|r| (0..2).map(|c| receptance(amb_dofs[r], disk[c])).collect()).collect();
    let r_amb = solve(lhs, rhs);
    let template = |w8: &Weight, w: f64| C::new(w8.gain, 0.0) * C::new(1.0, w / w8.corner) / C::new(1.0, w / (w8.corner * w8.ratio));
    let (wy, wd) = (template(&weights.displacement, w), weights.disturbance.gain);
    let column = 2 * na + 2 * ns; // w_x after w_d and w_n
    let mut scale = 0.0f64;
    let mut expected = vec![[C::new(0.0, 0.0); 2]; 2 * ns];
    for (s, sensor) in spec.sensors.iter().enumerate() {
        let rot = axis_rotation(sensor.axis_angle);
        let to = st(&sensor.station);
        for c in 0..2 {
            let mut disp = [C::new(0.0, 0.0); 2];
            for (q, &dof) in to.iter().enumerate() {
                disp[q] = receptance(dof, disk[c]) + (0..2 * na).map(|k| receptance(dof, amb_dofs[k]) * low_ks * r_amb[k][c]).sum::<C>();
            }
            for axis in 0..2 {
                let y = disp[0] * rot[axis][0] + disp[1] * rot[axis][1];
                expected[2 * s + axis][c] = y;
                scale = scale.max(y.norm());
            }
        }
    }
    for r in 0..2 * ns {
        for c in 0..2 {
            let z = p[(r, column + c)];
            assert!((z - expected[r][c] * wy * wd).norm() <= 1e-8 * scale * wy.norm() * wd, "z_y row {r}, disk axis {c}");
            let y = p[(2 * ns + 2 * na + r, column + c)];
            assert!((y - expected[r][c] * wd).norm() <= 1e-8 * scale * wd, "measurement row {r}, disk axis {c}");
        }
    }
}

/// The inner-loop plant (thesis Fig. 3.7): closing an outer controller `K_o` around it is the
/// same closed loop as `K_pd + K_o` around the original plant. With `K_o = K - K_pd` for the
/// Riccati design `K` of the original problem, the two closed loops' transfer functions agree to
/// rounding at several frequencies, so the inner-loop plant is a change of controller variable
/// and has the same optimal gamma.
#[test]
fn inner_loop_plant_is_a_change_of_controller_variable() {
    use rotorsim::control::amb_design::plant_with_modes;
    use rotorsim::control::amb_plant::{parallel, with_inner_loop};
    use rotorsim::control::{hinf_synthesis, lft_lower, StateSpace};
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let mut p = augmented_plant(&plant_with_modes(&model, &spec, 4, 151.0).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    // Physical units span 1e-4 m to 1e3 N: balanced first, as the design does.
    p.sys = rotorsim::control::amb_plant::scale_states(&p.sys, &rotorsim::control::amb_plant::balancing_scaling(&p.sys.a));
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd-controller.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: rotorsim::controller::ControllerConfig = table["model"].clone().try_into().unwrap();
    let law = rotorsim::controller::Controller::continuous_law(&config).unwrap();
    let pd = StateSpace::new(law.a, law.b, law.c, law.d).unwrap();
    let inner = with_inner_loop(&p, &pd).unwrap();
    assert_eq!((inner.sys.order(), inner.nw, inner.nu, inner.nz, inner.ny), (p.sys.order() + pd.order(), p.nw, p.nu, p.nz, p.ny));
    let k = hinf_synthesis(&p, Default::default()).unwrap().controller;
    let minus_pd = StateSpace::new(pd.a.clone(), pd.b.clone(), -&pd.c, -&pd.d).unwrap();
    let outer = parallel(&k, &minus_pd).unwrap();
    let via_inner = lft_lower(&inner.sys, inner.nu, inner.ny, &outer).unwrap();
    let via_direct = lft_lower(&p.sys, p.nu, p.ny, &k).unwrap();
    for w in [1.0, 150.0, 1e3, 1e4, 1e5] {
        let (a, b) = (via_inner.frequency_response(w).unwrap(), via_direct.frequency_response(w).unwrap());
        let size = (0..a.nrows()).flat_map(|r| (0..a.ncols()).map(move |c| (r, c))).map(|(r, c)| b[(r, c)].norm()).fold(0.0, f64::max);
        for r in 0..a.nrows() {
            for c in 0..a.ncols() {
                assert!((a[(r, c)] - b[(r, c)]).norm() <= 1e-8 * size, "at {w} rad/s, entry ({r}, {c}): {} vs {}", a[(r, c)], b[(r, c)]);
            }
        }
    }
}
