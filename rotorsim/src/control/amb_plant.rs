//! The linear plant of a rotor in active magnetic bearings and the augmented plant of thesis
//! Fig. 3.8 (no inner PD loop) for H-infinity design (SPEC.md section 7, docs/CONTROL.md).
//!
//! # Plant (signal convention of `rotorsim::controller`)
//! Rotor: the reduced modal model `eta'' + (C~ + Omega G~) eta' + K~ eta = Phi^T f` at a fixed
//! speed (thesis 2.57, [`ReducedRotor::state_matrix`]). At each actuator station the linearised
//! AMB (2.10), in the bearing axes `r_b = R(a) [r_z; r_y]`,
//! `R(a) = [[cos a, sin a], [-sin a, cos a]]`: bearing force `F_b = k_i i + k_s r_b` on the rotor
//! (SPEC 4 sign: positive current and displacement both push towards `+r`), optionally through
//! the low-pass `omega_cut / (s + omega_cut)` (2.13); the station force is `R(a)' F_b` plus the
//! disturbance force `d` (station frame z, y). Outputs: the sensor axis signals
//! `y = R(a_s) [r_z; r_y]` at each sensor station, and the actuator displacements in bearing axes
//! `r_b` (for reading the actuator effort as a force).
//!
//! Inputs `[d; i]`: 2 disturbance forces per actuator station (z, y), then 2 control currents
//! per actuator (bearing axes 1, 2: the controller's `<actuator>.i_z`, `.i_y`). Outputs
//! `[y; r_b]`: 2 per sensor, then 2 per actuator. So a controller description with the same
//! sensors and actuators, in the same order, closes the loop as `i = K y`.

use super::dense::*;
use super::hinf::AugmentedPlant;
use super::statespace::{lft_lower, StateSpace};
use crate::amb::AmbParameters;
use crate::rotor::model::RotorModel;
use crate::rotor::reduced::ReducedRotor;
use faer::Mat;

/// An AMB acting at a rotor station.
#[derive(Clone, Debug)]
pub struct PlantActuator {
    pub station: String,
    /// `k_i`, `k_s`, `omega_cut` and `axis_angle` are used (linearised at the centre).
    pub amb: AmbParameters,
}

/// A displacement sensor at a rotor station, measuring along axes rotated by `axis_angle`.
#[derive(Clone, Debug)]
pub struct PlantSensor {
    pub station: String,
    pub axis_angle: f64,
}

#[derive(Clone, Debug)]
pub struct AmbPlantSpec {
    pub actuators: Vec<PlantActuator>,
    pub sensors: Vec<PlantSensor>,
    /// Apply the force low-pass (2.13) of each bearing.
    pub low_pass: bool,
    /// Modal damping ratio added to every elastic mode (`2 zeta omega_k` on the diagonal of the
    /// mass-normalised modal damping; rigid-body modes get none). 0 keeps the rotor as described.
    pub modal_damping_ratio: f64,
    /// Stations where the augmented plant's disturbance forces act besides the actuator stations
    /// (thesis 3.3.1: `W_d P_d`, "nodal disturbance forces"; the disks, where the unbalance
    /// acts). They enter the design only (`augmented_plant`); the loop's `H` stays the response to
    /// forces at the actuator stations.
    pub disturbance_stations: Vec<String>,
}

impl AmbPlantSpec {
    /// The thesis rig's signals (SPEC 3), as configs/rig-pd-controller.toml: the thesis bearing
    /// at `amb_de` (node 4) and `amb_nde` (node 12) with its low-pass, sensors `s5`, `s11`
    /// (nodes 5, 11) along the bearing axes (-45 deg).
    pub fn thesis_rig(modal_damping_ratio: f64) -> Self {
        let amb = AmbParameters::thesis();
        let angle = amb.axis_angle;
        AmbPlantSpec {
            actuators: ["amb_de", "amb_nde"].iter().map(|s| PlantActuator { station: s.to_string(), amb: amb.clone() }).collect(),
            sensors: ["s5", "s11"].iter().map(|s| PlantSensor { station: s.to_string(), axis_angle: angle }).collect(),
            low_pass: true,
            modal_damping_ratio,
            disturbance_stations: Vec::new(),
        }
    }

    /// The H-infinity designs' signals (thesis 3.3.1, footnote: "K considers all eight sensor
    /// outputs while PD uses the four displacement signals at the magnetic bearings only"): the
    /// four sensor planes, driven end (`coupling`, node 1), `s5`, `s11` and the non-driven end
    /// (`nde`, node 15), along the bearing axes; the disturbance forces of `W_d P_d` at the two
    /// AMB stations and at the four disks, where the unbalance acts ("minimises the maximum rotor
    /// displacements due to unbalance forces", 3.3.3).
    pub fn thesis_rig_hinf(modal_damping_ratio: f64) -> Self {
        let mut spec = Self::thesis_rig(modal_damping_ratio);
        let angle = spec.sensors[0].axis_angle;
        spec.sensors = RIG_HINF_SENSORS.iter().map(|s| PlantSensor { station: s.to_string(), axis_angle: angle }).collect();
        spec.disturbance_stations = RIG_HINF_DISTURBANCES.iter().map(|s| s.to_string()).collect();
        spec
    }
}

/// The sensor stations of [`AmbPlantSpec::thesis_rig_hinf`], in the controller's input order.
pub const RIG_HINF_SENSORS: [&str; 4] = ["coupling", "s5", "s11", "nde"];
/// The disturbance stations of [`AmbPlantSpec::thesis_rig_hinf`] besides the AMBs.
pub const RIG_HINF_DISTURBANCES: [&str; 4] = ["disk1", "disk2", "disk3", "disk4"];

/// The linear rotor-AMB plant; see the module documentation for the channel order.
#[derive(Clone, Debug)]
pub struct AmbPlant {
    pub sys: StateSpace,
    pub actuators: usize,
    pub sensors: usize,
    /// `k_i` of each actuator (for the effort read as a force).
    pub k_i: Vec<f64>,
    /// `k_s` of each actuator.
    pub k_s: Vec<f64>,
    /// Input columns of the forces at `AmbPlantSpec::disturbance_stations` (z, y each), for the
    /// augmented plant.
    pub extra_disturbance: Mat<f64>,
}

/// `R(a)`: station (z, y) to axes (1, 2), the convention of `AmbParameters::to_bearing_axes`.
pub fn axis_rotation(angle: f64) -> [[f64; 2]; 2] {
    let (s, c) = angle.sin_cos();
    [[c, s], [-s, c]]
}

/// Rows `[rz; ry]` of the modal basis at a station (2 x modes).
fn station_rows(rotor: &ReducedRotor, model: &RotorModel, station: &str) -> Result<Mat<f64>, String> {
    let st = model.station(station).ok_or_else(|| format!("station \"{station}\" is not in the rotor description"))?;
    let (rz, ry) = (st.rz, st.ry);
    Ok(Mat::<f64>::from_fn(2, rotor.modes, |r, k| rotor.basis[(if r == 0 { rz } else { ry }, k)]))
}

fn rot_mat(angle: f64) -> Mat<f64> {
    let r = axis_rotation(angle);
    Mat::<f64>::from_fn(2, 2, |i, j| r[i][j])
}

/// The plant at speed `omega` [rad/s].
pub fn amb_plant(rotor: &ReducedRotor, model: &RotorModel, spec: &AmbPlantSpec, omega: f64) -> Result<AmbPlant, String> {
    let n = rotor.modes;
    let na = spec.actuators.len();
    let ns = spec.sensors.len();
    if na == 0 || ns == 0 {
        return Err("the plant needs at least one actuator and one sensor".into());
    }
    let nf = if spec.low_pass { 2 * na } else { 0 };
    let order = 2 * n + nf;
    let mut a = zeros(order, order);
    a.as_mut().submatrix_mut(0, 0, 2 * n, 2 * n).copy_from(rotor.state_matrix(omega).as_ref());
    for (k, w) in rotor.frequencies.iter().enumerate() {
        // Rigid-body modes (w ~ 0) get no damping: 2 zeta w is then ~0 anyway.
        a[(n + k, n + k)] -= 2.0 * spec.modal_damping_ratio * w;
    }
    let mut b = zeros(order, 4 * na);
    let mut c = zeros(2 * ns + 2 * na, order);
    for (j, act) in spec.actuators.iter().enumerate() {
        let phi = station_rows(rotor, model, &act.station)?;
        let rot = rot_mat(act.amb.axis_angle);
        let (k_i, k_s) = (act.amb.k_i(), act.amb.k_s());
        let phi_t = t(&phi);
        // Disturbance force in the station frame enters directly: Phi' d.
        b.as_mut().submatrix_mut(n, 2 * j, n, 2).copy_from(phi_t.as_ref());
        let r_b = &rot * &phi; // bearing-axis displacement per modal coordinate
        c.as_mut().submatrix_mut(2 * ns + 2 * j, 0, 2, n).copy_from(r_b.as_ref());
        if spec.low_pass {
            // f' = omega_cut (k_i i + k_s r_b - f); station force R' f.
            let wc = act.amb.omega_cut;
            let f0 = 2 * n + 2 * j;
            a.as_mut().submatrix_mut(n, f0, n, 2).copy_from((&phi_t * &t(&rot)).as_ref());
            a.as_mut().submatrix_mut(f0, 0, 2, n).copy_from(scale(&r_b, wc * k_s).as_ref());
            for ax in 0..2 {
                a[(f0 + ax, f0 + ax)] = -wc;
                b[(f0 + ax, 2 * na + 2 * j + ax)] = wc * k_i;
            }
        } else {
            // Station force R' (k_i i + k_s R r) = k_i R' i + k_s r (R orthogonal).
            let stiff = scale(&(&phi_t * &phi), k_s);
            let mut block = a.as_mut().submatrix_mut(n, 0, n, n);
            for r in 0..n {
                for k in 0..n {
                    block[(r, k)] += stiff[(r, k)];
                }
            }
            b.as_mut().submatrix_mut(n, 2 * na + 2 * j, n, 2).copy_from(scale(&(&phi_t * &t(&rot)), k_i).as_ref());
        }
    }
    for (s, sensor) in spec.sensors.iter().enumerate() {
        let phi = station_rows(rotor, model, &sensor.station)?;
        let y = &rot_mat(sensor.axis_angle) * &phi;
        c.as_mut().submatrix_mut(2 * s, 0, 2, n).copy_from(y.as_ref());
    }
    let d = zeros(2 * ns + 2 * na, 4 * na);
    let mut extra_disturbance = zeros(order, 2 * spec.disturbance_stations.len());
    for (j, station) in spec.disturbance_stations.iter().enumerate() {
        let phi_t = t(&station_rows(rotor, model, station)?);
        extra_disturbance.as_mut().submatrix_mut(n, 2 * j, n, 2).copy_from(phi_t.as_ref());
    }
    Ok(AmbPlant {
        extra_disturbance,
        sys: StateSpace::new(a, b, c, d)?,
        actuators: na,
        sensors: ns,
        k_i: spec.actuators.iter().map(|a| a.amb.k_i()).collect(),
        k_s: spec.actuators.iter().map(|a| a.amb.k_s()).collect(),
    })
}

/// `k` (inputs: 2 signals per sensor of `sensors`) as a controller of `spec`'s sensors: the
/// columns of the sensors it does not use are zero. Every sensor of `k` must be in `spec`.
pub fn widen_to_sensors(k: &StateSpace, sensors: &[String], spec: &AmbPlantSpec) -> Result<StateSpace, String> {
    let mut b = Mat::<f64>::zeros(k.order(), 2 * spec.sensors.len());
    let mut d = Mat::<f64>::zeros(k.outputs(), 2 * spec.sensors.len());
    for (i, name) in sensors.iter().enumerate() {
        let j = spec.sensors.iter().position(|s| &s.station == name).ok_or_else(|| format!("sensor \"{name}\" is not one of the design's sensors"))?;
        for axis in 0..2 {
            for r in 0..k.order() {
                b[(r, 2 * j + axis)] = k.b[(r, 2 * i + axis)];
            }
            for r in 0..k.outputs() {
                d[(r, 2 * j + axis)] = k.d[(r, 2 * i + axis)];
            }
        }
    }
    Ok(StateSpace { b, d, ..k.clone() })
}

/// First-order weight of template (3.25), per channel: `W(s) = w (s/a + 1) / (s/(a b) + 1)`;
/// DC gain `w`, high-frequency gain `b w`. `b = 1` (or `a = inf`) is the static gain `w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weight {
    pub gain: f64,
    /// Corner `a` [rad/s] of the zero.
    pub corner: f64,
    /// `b`: ratio of the high- to the low-frequency gain.
    pub ratio: f64,
}

impl Weight {
    pub fn constant(gain: f64) -> Self {
        Weight { gain, corner: f64::INFINITY, ratio: 1.0 }
    }

    pub fn is_static(&self) -> bool {
        self.ratio == 1.0 || !self.corner.is_finite()
    }

    /// `channels` copies on the diagonal. `W(s) = w b (s + a)/(s + a b)
    /// = w b + w a b (1 - b) / (s + a b)`.
    pub fn diagonal(&self, channels: usize) -> StateSpace {
        if self.is_static() {
            return StateSpace::gain(scale(&eye(channels), self.gain));
        }
        let (w, a, b) = (self.gain, self.corner, self.ratio);
        StateSpace {
            a: scale(&eye(channels), -a * b),
            b: eye(channels),
            c: scale(&eye(channels), w * a * b * (1.0 - b)),
            d: scale(&eye(channels), w * b),
            sample_time: None,
        }
    }

    /// `|W(j omega)|`.
    pub fn magnitude(&self, omega: f64) -> f64 {
        if self.is_static() {
            return self.gain.abs();
        }
        let (a, b) = (self.corner, self.ratio);
        self.gain.abs() * (1.0 + (omega / a).powi(2)).sqrt() / (1.0 + (omega / (a * b)).powi(2)).sqrt()
    }
}

/// What the actuator-effort weight penalises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EffortSignal {
    /// The control currents `i` [A].
    Current,
    /// The static bearing forces `k_i i + k_s r_b` [N] (before the low-pass).
    Force,
}

/// The weights of the augmented plant of Fig. 3.8, each diagonal over its channels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HinfWeights {
    /// `W_d`: disturbance forces [N] at the actuator stations.
    pub disturbance: Weight,
    /// `W_n`: sensor noise [m].
    pub noise: Weight,
    /// `W_yi`: sensor displacements.
    pub displacement: Weight,
    /// `W_a`: actuator effort.
    pub effort: Weight,
    pub effort_signal: EffortSignal,
}

impl HinfWeights {
    /// The presets of docs/CONTROL.md, "Weights".
    /// - `hard` (3.33) and `soft` (3.34): the reading the rig's designs use. `W_d`, `W_n` static
    ///   as printed; `W_yi` and `W_a` "diagonal first order transfer functions" of template
    ///   (3.25). `W_yi = 1000 (s/(2 pi 100) + 1) / (s/(2 pi 1000) + 1)`: the OCR's `2 pi 1000`
    ///   read as its pole, rising ten times so that `W_yi W_n` (0.3 at low frequency, Fig. 2.16's
    ///   30 % model error) grows to 3 where the unmodelled bending modes lie (3.30). `W_a` with its
    ///   zero at the OCR's corner (hard `2 pi 1000`, soft `2 pi 250`), ten times higher above a
    ///   decade: the effort penalty that makes the controller roll off.
    /// - `hard-static` and `soft-static`: the first reading (static `W_yi = 1000`, `W_a`'s pole two
    ///   decades above its zero), kept for the designs and tests built on it (the LPV designs).
    pub fn preset(name: &str) -> Result<Self, String> {
        let two_pi = 2.0 * std::f64::consts::PI;
        let noise = Weight::constant(3e-4);
        let rising = Weight { gain: 1000.0, corner: two_pi * PRESET_DISPLACEMENT_ZERO_HZ, ratio: PRESET_DISPLACEMENT_RATIO };
        let effort = |gain: f64, corner_hz: f64, ratio: f64| Weight { gain, corner: two_pi * corner_hz, ratio };
        let weights = |disturbance: f64, displacement: Weight, effort: Weight| HinfWeights {
            disturbance: Weight::constant(disturbance),
            noise,
            displacement,
            effort,
            effort_signal: EffortSignal::Force,
        };
        match name {
            "hard" => Ok(weights(120.0, rising, effort(6e-5, 1000.0, PRESET_EFFORT_RATIO))),
            "soft" => Ok(weights(80.0, rising, effort(1.8e-4, 250.0, PRESET_EFFORT_RATIO))),
            "hard-static" => Ok(weights(120.0, Weight::constant(1000.0), effort(6e-5, 1000.0, STATIC_PRESET_EFFORT_RATIO))),
            "soft-static" => Ok(weights(80.0, Weight::constant(1000.0), effort(1.8e-4, 250.0, STATIC_PRESET_EFFORT_RATIO))),
            other => Err(format!("unknown weight preset \"{other}\" (hard, soft, hard-static, soft-static)")),
        }
    }

    /// Whether the preset is one of the static-`W_yi` first reading (designed with the inner
    /// sensors only, as before the eight-signal reading).
    pub fn is_static_preset(name: &str) -> bool {
        name.ends_with("-static")
    }
}

/// Zero of the presets' rising `W_yi` [Hz] (its pole is ten times higher, the OCR's 1000 Hz).
pub const PRESET_DISPLACEMENT_ZERO_HZ: f64 = 100.0;
/// High- to low-frequency gain ratio of the presets' `W_yi`.
pub const PRESET_DISPLACEMENT_RATIO: f64 = 10.0;
/// High- to low-frequency gain ratio `b` of the presets' `W_a` (docs/CONTROL.md: the OCR lost
/// the second corner; it sets how hard the effort is penalised above the operating range).
pub const PRESET_EFFORT_RATIO: f64 = 10.0;
/// `b` of `W_a` in the `*-static` presets.
pub const STATIC_PRESET_EFFORT_RATIO: f64 = 100.0;

/// Block-diagonal (parallel, unconnected) composition.
pub fn append(systems: &[&StateSpace]) -> StateSpace {
    let n: usize = systems.iter().map(|s| s.order()).sum();
    let m: usize = systems.iter().map(|s| s.inputs()).sum();
    let p: usize = systems.iter().map(|s| s.outputs()).sum();
    let (mut a, mut b, mut c, mut d) = (zeros(n, n), zeros(n, m), zeros(p, n), zeros(p, m));
    let (mut x0, mut u0, mut y0) = (0, 0, 0);
    for s in systems {
        let (ni, mi, pi) = (s.order(), s.inputs(), s.outputs());
        a.as_mut().submatrix_mut(x0, x0, ni, ni).copy_from(s.a.as_ref());
        b.as_mut().submatrix_mut(x0, u0, ni, mi).copy_from(s.b.as_ref());
        c.as_mut().submatrix_mut(y0, x0, pi, ni).copy_from(s.c.as_ref());
        d.as_mut().submatrix_mut(y0, u0, pi, mi).copy_from(s.d.as_ref());
        x0 += ni;
        u0 += mi;
        y0 += pi;
    }
    StateSpace { a, b, c, d, sample_time: None }
}

/// Static interconnection of `s`: its inputs are `u_s = M y_s + N e` from its own outputs and the
/// external inputs `e`; the external outputs are `q = P y_s + Q e`. With `L = (I - D M)^-1`:
/// `y_s = L (C x + D N e)`.
pub fn interconnect(s: &StateSpace, m: &Mat<f64>, n: &Mat<f64>, p: &Mat<f64>, q: &Mat<f64>) -> Result<StateSpace, String> {
    let l = inv(&(&eye(s.outputs()) - &s.d * m), "I - D M (algebraic loop of the interconnection)")?;
    let y_x = &l * &s.c;
    let y_e = &l * &(&s.d * n);
    let u_x = m * &y_x;
    let u_e = m * &y_e + n;
    StateSpace::new(&s.a + &s.b * &u_x, &s.b * &u_e, p * &y_x, p * &y_e + q)
}

/// The augmented plant of thesis Fig. 3.8. Inputs `[w_d (2 per actuator); w_n (2 per sensor);
/// i (2 per actuator)]`, outputs `[z_y = W_yi y (2 per sensor); z_a = W_a effort (2 per
/// actuator); y + W_n w_n (2 per sensor)]`; disturbance `d = W_d w_d`.
pub fn augmented_plant(plant: &AmbPlant, weights: &HinfWeights) -> Result<AugmentedPlant, String> {
    let (na, ns) = (plant.actuators, plant.sensors);
    let (nd, ny) = (2 * na, 2 * ns);
    let wd = weights.disturbance.diagonal(nd);
    let wn = weights.noise.diagonal(ny);
    let wy = weights.displacement.diagonal(ny);
    let wa = weights.effort.diagonal(nd);
    let s = append(&[&plant.sys, &wd, &wn, &wy, &wa]);
    // Offsets of the composed system's inputs [d, i, wd_in, wn_in, wy_in, wa_in] and outputs
    // [y, r_b, wd_out, wn_out, wy_out, wa_out]; external e = [w_d, w_n, i], q = [z_y, z_a, y_meas].
    let (in_d, in_i, in_wd, in_wn, in_wy, in_wa) = (0, nd, 2 * nd, 3 * nd, 3 * nd + ny, 3 * nd + 2 * ny);
    let (out_y, out_rb, out_wd, out_wn, out_wy, out_wa) = (0, ny, ny + nd, ny + 2 * nd, 2 * ny + 2 * nd, 3 * ny + 2 * nd);
    let (e_wd, e_wn, e_i) = (0, nd, nd + ny);
    let (q_zy, q_za, q_y) = (0, ny, ny + nd);
    let (ms, ps) = (s.inputs(), s.outputs());
    let (ne, nq) = (nd + ny + nd, ny + nd + ny);
    let (mut m, mut nn, mut p, q) = (zeros(ms, ps), zeros(ms, ne), zeros(nq, ps), zeros(nq, ne));
    for k in 0..nd {
        m[(in_d + k, out_wd + k)] = 1.0; // d = W_d w_d
        nn[(in_i + k, e_i + k)] = 1.0; // the plant's current is the control input
        nn[(in_wd + k, e_wd + k)] = 1.0;
        p[(q_za + k, out_wa + k)] = 1.0;
        let actuator = k / 2;
        match weights.effort_signal {
            EffortSignal::Current => nn[(in_wa + k, e_i + k)] = 1.0,
            EffortSignal::Force => {
                nn[(in_wa + k, e_i + k)] = plant.k_i[actuator];
                m[(in_wa + k, out_rb + k)] = plant.k_s[actuator];
            }
        }
    }
    for k in 0..ny {
        nn[(in_wn + k, e_wn + k)] = 1.0;
        m[(in_wy + k, out_y + k)] = 1.0; // W_yi acts on the true displacement
        p[(q_zy + k, out_wy + k)] = 1.0;
        p[(q_y + k, out_y + k)] = 1.0; // measurement = displacement + weighted noise
        p[(q_y + k, out_wn + k)] = 1.0;
    }
    let mut sys = interconnect(&s, &m, &nn, &p, &q)?;
    let nx = plant.extra_disturbance.ncols();
    if nx > 0 {
        // Forces at the extra disturbance stations, weighted by the same static W_d, inserted
        // after w_n (before the controls): inputs [w_d; w_n; w_x; i].
        if !weights.disturbance.is_static() {
            return Err("disturbance stations besides the actuators need a static W_d".into());
        }
        let (order, width) = (sys.order(), sys.inputs());
        let mut b = zeros(order, width + nx);
        let mut d = zeros(sys.outputs(), width + nx);
        let w_cols = nd + ny;
        b.as_mut().submatrix_mut(0, 0, order, w_cols).copy_from(sys.b.as_ref().submatrix(0, 0, order, w_cols));
        d.as_mut().submatrix_mut(0, 0, sys.outputs(), w_cols).copy_from(sys.d.as_ref().submatrix(0, 0, sys.outputs(), w_cols));
        // The plant's states come first in the composed system (append puts plant.sys first).
        let plant_order = plant.sys.order();
        b.as_mut().submatrix_mut(0, w_cols, plant_order, nx).copy_from(scale(&plant.extra_disturbance, weights.disturbance.gain).as_ref());
        b.as_mut().submatrix_mut(0, w_cols + nx, order, nd).copy_from(sys.b.as_ref().submatrix(0, w_cols, order, nd));
        d.as_mut().submatrix_mut(0, w_cols + nx, sys.outputs(), nd).copy_from(sys.d.as_ref().submatrix(0, w_cols, sys.outputs(), nd));
        sys = StateSpace { b, d, ..sys };
    }
    AugmentedPlant::new(sys, nd + ny + nx, nd, ny + nd, ny)
}

/// The plant with its sensor outputs also as measurement: inputs `[d; i]`, outputs `[y; r_b; y]`,
/// for `lft_lower` with a controller `i = K y`.
fn plant_for_loop(plant: &AmbPlant) -> StateSpace {
    let ny = 2 * plant.sensors;
    let c = blocks(&[&[&plant.sys.c], &[&sub(&plant.sys.c, 0, ny, 0, plant.sys.order())]]);
    let d = zeros(c.nrows(), plant.sys.inputs());
    StateSpace { a: plant.sys.a.clone(), b: plant.sys.b.clone(), c, d, sample_time: plant.sys.sample_time }
}

/// The closed loop of the plant with `i = K y`, from the disturbance forces `d` (station frame)
/// to `[y; r_b]`. Its first `2 * sensors` outputs are `H` of SPEC 7 (forces -> sensor
/// displacements); its poles are the closed-loop poles.
pub fn closed_loop(plant: &AmbPlant, controller: &StateSpace) -> Result<StateSpace, String> {
    let ny = 2 * plant.sensors;
    let nu = 2 * plant.actuators;
    let full = plant_for_loop(plant);
    lft_lower(&full, nu, ny, controller)
}

/// `H(s)` of the closed loop: disturbance forces to sensor displacements.
pub fn disturbance_to_sensors(closed: &StateSpace, sensors: usize) -> StateSpace {
    let ny = 2 * sensors;
    StateSpace { a: closed.a.clone(), b: closed.b.clone(), c: sub(&closed.c, 0, ny, 0, closed.order()), d: sub(&closed.d, 0, ny, 0, closed.inputs()), sample_time: None }
}

/// The same system in diagonally scaled state coordinates `x = T x~` (`T` powers of 2, so the
/// scaling is exact), chosen by Osborne's iteration (as LAPACK's dgebal) so that each state's
/// row and column of `A` have similar norms. Physical units make the rotor plant badly scaled
/// (modal displacements ~1e-4, velocities ~1, filter forces ~1e3, `A` entries up to
/// `omega_cut k_s ~ 1e10`); the rank tests of the synthesis are relative to `|A|`, and they
/// misjudged detectable modes before this. Input-output behaviour is unchanged.
pub fn balance_states(sys: &StateSpace) -> StateSpace {
    scale_states(sys, &balancing_scaling(&sys.a))
}

/// The diagonal `T` (powers of 2) of Osborne's iteration on `a` ([`balance_states`]). Systems
/// that must stay in common coordinates (the vertices of a polytopic plant) share one `T`.
pub fn balancing_scaling(a: &Mat<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut a = a.clone();
    let mut tvec = vec![1.0f64; n];
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let col: f64 = (0..n).filter(|&r| r != i).map(|r| a[(r, i)].abs()).sum();
            let row: f64 = (0..n).filter(|&c| c != i).map(|c| a[(i, c)].abs()).sum();
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut c, mut r) = (col, row);
            while c < r / 2.0 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= r * 2.0 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if (c + r) < 0.95 * (col + row) {
                converged = false;
                tvec[i] *= f;
                for k in 0..n {
                    a[(k, i)] *= f; // column i of A T
                    a[(i, k)] /= f; // row i of T^-1 A
                }
            }
        }
        if converged {
            break;
        }
    }
    tvec
}

/// `sys` in the state coordinates `x = T x~`, `T = diag(t)`.
pub fn scale_states(sys: &StateSpace, t: &[f64]) -> StateSpace {
    let n = sys.order();
    let a = Mat::<f64>::from_fn(n, n, |r, c| sys.a[(r, c)] * t[c] / t[r]);
    let b = Mat::<f64>::from_fn(n, sys.inputs(), |r, c| sys.b[(r, c)] / t[r]);
    let c = Mat::<f64>::from_fn(sys.outputs(), n, |r, k| sys.c[(r, k)] * t[k]);
    StateSpace { a, b, c, d: sys.d.clone(), sample_time: sys.sample_time }
}

/// The augmented plant with an inner feedback loop `u_total = K_inner y + u` closed inside it
/// (thesis Fig. 3.7, an inner PD loop): states `[x; x_inner]`, the same channels, and the new
/// control input `u` the outer controller adds to the inner one. Any controller `K` of the
/// original problem is `K_inner + K_outer` of this one, so the optimal gamma is the same; what
/// changes is the plant the synthesis sees (stable, when the inner loop stabilises it). `B2`,
/// `C2`, `D12`, `D21` stay independent of the inner loop's plant, so a polytope stays a polytope
/// with only `A` (and `B1`, `C1`, `D11`) varying. Needs `D22 = 0`.
pub fn with_inner_loop(p: &AugmentedPlant, inner: &StateSpace) -> Result<AugmentedPlant, String> {
    let (n, nw, nu, nz, ny) = (p.sys.order(), p.nw, p.nu, p.nz, p.ny);
    if inner.inputs() != ny || inner.outputs() != nu {
        return Err(format!("inner loop has {} inputs and {} outputs, the plant {ny} measurements and {nu} controls", inner.inputs(), inner.outputs()));
    }
    let s = &p.sys;
    let (b1, b2) = (sub(&s.b, 0, n, 0, nw), sub(&s.b, 0, n, nw, nu));
    let (c1, c2) = (sub(&s.c, 0, nz, 0, n), sub(&s.c, nz, ny, 0, n));
    let (d11, d12) = (sub(&s.d, 0, nz, 0, nw), sub(&s.d, 0, nz, nw, nu));
    let (d21, d22) = (sub(&s.d, nz, ny, 0, nw), sub(&s.d, nz, ny, nw, nu));
    if sigma_max(&d22) != 0.0 {
        return Err("with_inner_loop needs D22 = 0".into());
    }
    let (ak, bk, ck, dk) = (&inner.a, &inner.b, &inner.c, &inner.d);
    let nk = inner.order();
    // u_total = Ck xi + Dk (C2 x + D21 w) + u.
    let a = blocks(&[&[&(&s.a + &b2 * dk * &c2), &(&b2 * ck)], &[&(bk * &c2), ak]]);
    let b = blocks(&[&[&(&b1 + &b2 * dk * &d21), &b2], &[&(bk * &d21), &zeros(nk, nu)]]);
    let c = blocks(&[&[&(&c1 + &d12 * dk * &c2), &(&d12 * ck)], &[&c2, &zeros(ny, nk)]]);
    let d = blocks(&[&[&(&d11 + &d12 * dk * &d21), &d12], &[&d21, &zeros(ny, nu)]]);
    AugmentedPlant::new(StateSpace::new(a, b, c, d)?, nw, nu, nz, ny)
}

/// `K_a + K_b` (parallel: same input, outputs added), states `[x_a; x_b]`.
pub fn parallel(ka: &StateSpace, kb: &StateSpace) -> Result<StateSpace, String> {
    if ka.inputs() != kb.inputs() || ka.outputs() != kb.outputs() {
        return Err("parallel: the two systems have different numbers of inputs or outputs".into());
    }
    let (na, nb) = (ka.order(), kb.order());
    StateSpace::new(
        blocks(&[&[&ka.a, &zeros(na, nb)], &[&zeros(nb, na), &kb.a]]),
        blocks(&[&[&ka.b], &[&kb.b]]),
        blocks(&[&[&ka.c, &kb.c]]),
        &ka.d + &kb.d,
    )
}
