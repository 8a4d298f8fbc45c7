//! Controllers as they run (SPEC.md sections 5, 7, 8): decentralised PD, LTI state space and
//! LPV (vertex controllers scheduled on the speed), continuous or sampled. The design tools
//! write these descriptions; the controller FMU maps its ports onto [`Controller`].
//!
//! # Signals
//! Inputs are the rotor's sensor displacements per sensor station, `<sensor>.rz`, `<sensor>.ry`
//! (station frame, relative to the housing). Each sensor's pair is rotated into its measurement
//! axes by `axis_angle` (the rig's sensors sit at +-45 deg to the vertical), with the AMB's
//! convention `r_1 = cos(a) r_z + sin(a) r_y`, `r_2 = -sin(a) r_z + cos(a) r_y`. The controller
//! input vector `u` is these axis signals, sensor by sensor. Its output vector `y` is the
//! control current of each actuator axis, actuator by actuator: `<actuator>.i_z` (axis 1) and
//! `<actuator>.i_y` (axis 2), as the AMB FMU takes them; each is limited to `+-i_max`.
//!
//! # Laws
//! - `[[model.pd]]`: per actuator, both axes from one sensor (non-collocated on the rig: AMB
//!   node 4, sensor node 5). Restoring law of SPEC 5, `i = -(k_p r + k_d r_f' + k_i int r)` with
//!   the realisable derivative `r_f' = s / (tau s + 1) r`; the integrator runs while the
//!   `integrator_on` input is true and stops while the current is at its limit and the
//!   integration would push it further (clamping anti-windup).
//! - `[model.state_space]`: `x' = A x + B u`, `y = C x + D u` (continuous), or the same as a
//!   difference equation at the sample rate (`domain = "discrete"`).
//! - `[model.lpv]`: vertex controllers at speeds `Omega_1 < ... < Omega_m` (continuous, same
//!   order), scheduled on the `Omega` input by the convex combination of the two neighbouring
//!   vertices (3.41), clamped outside. They need a sample rate; each vertex is discretised by
//!   zero-order hold and the discrete matrices are combined (the difference from combining the
//!   continuous ones and discretising is of order `Ts^2`).
//!
//! # Sampling
//! With `sample_rate`, the controller samples at `t_k = t_0 + k / sample_rate`. A step from `t`
//! to `t + h` runs every sample with `t < t_k <= t + h` (to 1e-9 of a period), reading the input
//! held over the step, and outputs the current of the last one; so the sample rate need not
//! divide the communication step. At each sample `y_k = C x_k + D u`, then
//! `x_{k+1} = Phi x_k + Gamma u` (zero-order hold of a continuous law, or the given discrete
//! matrices). The first sample is at `t_0`, taken at initialisation. Without `sample_rate` the
//! law is integrated exactly over each step with the input held; a continuous law with `D != 0`
//! then has direct feedthrough.
//!
//! # Contact recovery (optional `[model.recovery]`, docs/RECOVERY.md)
//! A synchronous feed-forward current added to the feedback current of one actuator before the
//! limit: the state machine of [`crate::recovery`] runs on every `sample_rate / 2048`-th
//! controller sample, fed `w = (r_z + j r_y) e^{-j phi}` of its sensor (station frame) with the
//! rotor angle `phi` of the held input; the force `F_r` it decides is turned into the station
//! frame with `phi` advanced to the middle of the sample's hold (speed estimated from the `phi`
//! of successive steps), rotated into the actuator's axes and divided by `k_i`.

use crate::linalg::expm;
use crate::recovery::{Recovery, RecoveryConfig};
use faer::Mat;
use serde::Deserialize;

fn default_axis_angle() -> f64 {
    -std::f64::consts::FRAC_PI_4
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    pub name: String,
    /// Rotation of the measurement axes from the station's (z, y) [rad]; default -45 deg.
    #[serde(default = "default_axis_angle")]
    pub axis_angle: f64,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ActuatorConfig {
    pub name: String,
    /// Output limit per axis [A; N for a force actuator]; absent: none.
    pub i_max: Option<f64>,
    /// What the actuator's outputs are: coil currents of a magnetic bearing (default), or forces
    /// on the rotor directly (a test rig without bearings, such as the disk system of thesis 4.3).
    #[serde(default)]
    pub output: ActuatorOutput,
}

/// The quantity an actuator's two outputs carry.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ActuatorOutput {
    /// `<name>.i_z`, `<name>.i_y` [A]: the control currents of the bearing's two axes.
    #[default]
    Current,
    /// `<name>.Fz`, `<name>.Fy` [N]: forces on the rotor (station frame rotated by nothing: the
    /// actuator's axes are z and y).
    Force,
}

impl ActuatorOutput {
    /// Output variable suffixes and unit.
    pub fn names(self) -> ([&'static str; 2], &'static str) {
        match self {
            ActuatorOutput::Current => (["i_z", "i_y"], "A"),
            ActuatorOutput::Force => (["Fz", "Fy"], "N"),
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PdConfig {
    pub actuator: String,
    pub sensor: String,
    /// [A/m]
    pub k_p: f64,
    /// [A s/m]
    pub k_d: f64,
    /// Time constant of the realisable derivative [s].
    pub tau: f64,
    /// Integral gain [A/(m s)]; 0: no integrator.
    #[serde(default)]
    pub k_i: f64,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    #[default]
    Continuous,
    Discrete,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StateSpaceConfig {
    #[serde(default)]
    pub domain: Domain,
    #[serde(rename = "A", default)]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B", default)]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C", default)]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LpvConfig {
    /// Scheduling speeds of the vertices [rad/s], ascending.
    pub speeds: Vec<f64>,
    /// Continuous vertex controllers, one per speed, all of the same order.
    pub vertices: Vec<StateSpaceConfig>,
}

/// The `[model]` table of a controller description.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// [Hz]; absent: continuous.
    pub sample_rate: Option<f64>,
    #[serde(default)]
    pub sensors: Vec<SensorConfig>,
    #[serde(default)]
    pub actuators: Vec<ActuatorConfig>,
    #[serde(default)]
    pub pd: Vec<PdConfig>,
    pub state_space: Option<StateSpaceConfig>,
    pub lpv: Option<LpvConfig>,
    /// Contact recovery by synchronous feed-forward (docs/RECOVERY.md).
    pub recovery: Option<RecoveryConfig>,
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && !name.starts_with(|c: char| c.is_ascii_digit())
}

/// Dense row-major matrix from TOML rows, checked to be `rows x cols` and finite.
fn matrix(field: &str, m: &[Vec<f64>], rows: usize, cols: usize) -> Result<Mat<f64>, String> {
    if m.len() != rows {
        return Err(format!("{field}: {} rows, expected {rows}", m.len()));
    }
    for (r, row) in m.iter().enumerate() {
        if row.len() != cols {
            return Err(format!("{field}[{r}]: {} columns, expected {cols}", row.len()));
        }
        if let Some((c, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("{field}[{r}][{c}] = {v}: must be finite"));
        }
    }
    Ok(Mat::from_fn(rows, cols, |r, c| m[r][c]))
}

/// A linear law `(A, B, C, D)`, continuous, with its size checked against the signal counts.
#[derive(Clone, Debug)]
pub struct Lti {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
}

impl Lti {
    fn from_config(field: &str, s: &StateSpaceConfig, inputs: usize, outputs: usize) -> Result<Self, String> {
        let order = s.a.len();
        Ok(Lti {
            a: matrix(&format!("{field}.A"), &s.a, order, order)?,
            b: matrix(&format!("{field}.B"), &s.b, order, inputs)?,
            c: matrix(&format!("{field}.C"), &s.c, outputs, order)?,
            d: matrix(&format!("{field}.D"), &s.d, outputs, inputs)?,
        })
    }

    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Zero-order-hold discretisation over `h`: `Phi = e^{A h}`, `Gamma = int_0^h e^{A s} ds B`,
    /// from one exponential of `[[A, B], [0, 0]] h`.
    pub fn zoh(&self, h: f64) -> (Mat<f64>, Mat<f64>) {
        let (n, m) = (self.order(), self.b.ncols());
        let block = Mat::<f64>::from_fn(n + m, n + m, |r, c| {
            if r >= n {
                0.0
            } else if c < n {
                self.a[(r, c)] * h
            } else {
                self.b[(r, c - n)] * h
            }
        });
        let e = expm(&block);
        (Mat::from_fn(n, n, |r, c| e[(r, c)]), Mat::from_fn(n, m, |r, c| e[(r, n + c)]))
    }
}

/// The sampled PD law: each axis's derivative filter `tau x' = r - x` by backward Euler at the
/// sample period `h`, `x_k = (tau x_{k-1} + h r_k) / (tau + h)`, so the derivative term
/// `(r_k - x_k) / tau = (r_k - x_{k-1}) / (tau + h)`. With the state `s_k = x_{k-1}`:
/// `Phi = tau / (tau + h)`, `Gamma = h / (tau + h)`, `C = k_d / (tau + h)`,
/// `D = -(k_p + k_d / (tau + h))`. On a ramp `r_k = v k h` the derivative term is exactly
/// `k_d v`, for any `tau`: the bearing damping `d_MB = k_i k_d` of `design pd` (2.16) is what
/// the sampled loop gets. (A zero-order hold of the filter, `Phi = e^{-h/tau}`, multiplies the
/// low-frequency derivative gain by `(h/tau) / (1 - e^{-h/tau})`: 1.95 for the rig's
/// `tau = 80 us` at 8192 Hz, nearly twice the designed damping.)
///
/// In matrix form on the PD law of `Controller::pd_law` (one filter state per axis, `A` diagonal
/// with `-1/tau`, `B = T^-1 E`, `T = diag(tau)`): `Phi = diag(tau / (tau + h))`,
/// `Gamma = diag(tau h / (tau + h)) B`, `C~ = C diag(tau / (tau + h))`, `D~ = D + (C - C~) T B`.
pub fn pd_backward_euler(lti: &Lti, h: f64) -> Lti {
    let n = lti.order();
    let tau: Vec<f64> = (0..n).map(|x| -1.0 / lti.a[(x, x)]).collect();
    let keep: Vec<f64> = tau.iter().map(|t| t / (t + h)).collect();
    let phi = Mat::from_fn(n, n, |r, c| if r == c { keep[r] } else { 0.0 });
    let gamma = Mat::from_fn(n, lti.b.ncols(), |r, c| lti.b[(r, c)] * tau[r] * h / (tau[r] + h));
    let c_new = Mat::from_fn(lti.c.nrows(), n, |r, c| lti.c[(r, c)] * keep[c]);
    let d = Mat::from_fn(lti.d.nrows(), lti.d.ncols(), |r, col| lti.d[(r, col)] + (0..n).map(|x| (lti.c[(r, x)] - c_new[(r, x)]) * tau[x] * lti.b[(x, col)]).sum::<f64>());
    Lti { a: phi, b: gamma, c: c_new, d }
}

/// Step matrices `[Phi | Gamma]` and `[C | D]`, row-major, for the hot loop.
#[derive(Clone, Debug)]
struct StepLaw {
    /// `order x (order + inputs)`.
    update: Vec<f64>,
    /// `outputs x (order + inputs)`.
    output: Vec<f64>,
}

impl StepLaw {
    fn new(phi: &Mat<f64>, gamma: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Self {
        let (n, m) = (phi.nrows(), gamma.ncols());
        let mut update = Vec::with_capacity(n * (n + m));
        for r in 0..n {
            update.extend((0..n).map(|k| phi[(r, k)]).chain((0..m).map(|k| gamma[(r, k)])));
        }
        let mut output = Vec::with_capacity(c.nrows() * (n + m));
        for r in 0..c.nrows() {
            output.extend((0..n).map(|k| c[(r, k)]).chain((0..m).map(|k| d[(r, k)])));
        }
        StepLaw { update, output }
    }
}

#[derive(Clone, Debug)]
enum Law {
    /// PD axes and LTI controllers: one step law; `continuous` keeps the law to rediscretise
    /// when the communication step changes.
    Linear { law: StepLaw, continuous: Option<(Lti, f64)> },
    /// Discretised vertices and their speeds, and the convex combination (3.41) at the speed
    /// `blended_at` (NaN: none yet), formed once per speed: a held speed costs one LTI step per
    /// step, not two. The combination of the step laws is that of their outputs and updates,
    /// and exactly a vertex at a vertex's speed (weights 0 and 1).
    Scheduled { vertices: Vec<StepLaw>, speeds: Vec<f64>, blended: StepLaw, blended_at: f64 },
}

impl Law {
    /// The step law to run at `omega`.
    fn at(&mut self, omega: f64) -> &StepLaw {
        match self {
            Law::Linear { law, .. } => law,
            Law::Scheduled { vertices, speeds, blended, blended_at } => {
                // A NaN speed never compares equal, so it is never cached.
                if *blended_at != omega {
                    let (i, w) = schedule(speeds, omega);
                    let (low, high) = (&vertices[i], &vertices[(i + 1).min(vertices.len() - 1)]);
                    let mix = |dst: &mut [f64], a: &[f64], b: &[f64]| {
                        for (d, (x, y)) in dst.iter_mut().zip(a.iter().zip(b)) {
                            *d = if w == 0.0 { *x } else { (1.0 - w) * x + w * y };
                        }
                    };
                    mix(&mut blended.update, &low.update, &high.update);
                    mix(&mut blended.output, &low.output, &high.output);
                    *blended_at = omega;
                }
                blended
            }
        }
    }
}

/// Integrator of one actuator axis (PD with `k_i > 0`).
#[derive(Clone, Debug)]
struct Integrator {
    input: usize,
    output: usize,
    k_i: f64,
}

/// The recovery logic inside the controller: its sensor and actuator, and the rotor angle.
#[derive(Clone, Debug)]
struct RecoveryRunner {
    machine: Recovery,
    sensor: usize,
    actuator: usize,
    /// Controller samples per recovery sample.
    decimation: u64,
    /// Station-frame displacement of the sensor and rotor angle of the held input.
    displacement: [f64; 2],
    phi: f64,
    /// Time and angle of the previous step's input, for the speed estimate (NaN: none yet).
    previous: [f64; 2],
    omega: f64,
    /// Time of the present step's input.
    input_time: f64,
    /// Controller samples taken since initialisation.
    samples: u64,
    /// The offset currents of the actuator's two axes [A].
    offset: [f64; 2],
}

impl RecoveryRunner {
    /// Snapshot length: the state machine, then 10 scalars.
    fn state_len(&self) -> usize {
        self.machine.state_len() + 10
    }

    fn save(&self, out: &mut [f64]) {
        let m = self.machine.state_len();
        self.machine.save_state(&mut out[..m]);
        let [z, y] = self.displacement;
        let [t0, phi0] = self.previous;
        out[m..m + 10].copy_from_slice(&[z, y, self.phi, t0, phi0, self.omega, self.input_time, self.samples as f64, self.offset[0], self.offset[1]]);
    }

    fn restore(&mut self, saved: &[f64]) -> Result<(), String> {
        let m = self.machine.state_len();
        let s = &saved[m..m + 10];
        // previous (3, 4) and input_time (6) are NaN before the first step.
        if [0, 1, 2, 5, 7, 8, 9].iter().any(|&k| !s[k].is_finite()) || [3, 4, 6].iter().any(|&k| s[k].is_infinite()) {
            return Err("recovery state: non-finite values".into());
        }
        if !(s[7] >= 0.0 && s[7].fract() == 0.0 && s[7] < 9.0e15) {
            return Err(format!("recovery state: sample count {} is not an integer >= 0", s[7]));
        }
        self.machine.restore_state(&saved[..m])?;
        self.displacement = [s[0], s[1]];
        self.phi = s[2];
        self.previous = [s[3], s[4]];
        self.omega = s[5];
        self.input_time = s[6];
        self.samples = s[7] as u64;
        self.offset = [s[8], s[9]];
        Ok(())
    }
}

#[derive(Clone, Debug)]
pub struct Controller {
    pub sensors: Vec<SensorConfig>,
    pub actuators: Vec<ActuatorConfig>,
    period: Option<f64>,
    law: Law,
    integrators: Vec<Integrator>,
    /// Linear state, then one integrator state per integrator.
    state: Vec<f64>,
    /// `[x; u]` scratch of the current evaluation.
    work: Vec<f64>,
    next_state: Vec<f64>,
    /// Present output currents (held between samples).
    output: Vec<f64>,
    /// Axis signals of the held input.
    input: Vec<f64>,
    /// Index of the next sample.
    next_sample: u64,
    start_time: f64,
    pub uses_speed: bool,
    pub has_integrator: bool,
    /// Outputs depend on the present input (continuous law with `D != 0`).
    pub feedthrough: bool,
    /// `direct[r][k]`: output `r` reads sensor `k` through `D`: at every instant when
    /// `feedthrough`, at the first sample (initialisation) when sampled.
    pub direct: Vec<Vec<bool>>,
    recovery: Option<RecoveryRunner>,
}

/// The interpolation weight of the upper of the two neighbouring vertices, and the lower's index.
pub fn schedule(speeds: &[f64], omega: f64) -> (usize, f64) {
    let last = speeds.len() - 1;
    if last == 0 || omega <= speeds[0] {
        return (0, 0.0);
    }
    if omega >= speeds[last] {
        return (last - 1, 1.0);
    }
    let i = speeds.windows(2).position(|w| omega < w[1]).unwrap_or(last - 1);
    (i, (omega - speeds[i]) / (speeds[i + 1] - speeds[i]))
}

fn row_dot(matrix: &[f64], row: usize, width: usize, v: &[f64]) -> f64 {
    crate::linalg::dot(&matrix[row * width..(row + 1) * width], v)
}

impl Controller {
    /// Checks the description and builds the controller; errors name the field and the value.
    pub fn new(config: &ControllerConfig) -> Result<Self, String> {
        if let Some(rate) = config.sample_rate {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(format!("sample_rate = {rate}: must be a finite number > 0 [Hz]"));
            }
        }
        if config.sensors.is_empty() {
            return Err("sensors: none given; each [[model.sensors]] names a sensor station".into());
        }
        if config.actuators.is_empty() {
            return Err("actuators: none given; each [[model.actuators]] names an actuator station".into());
        }
        for (i, s) in config.sensors.iter().enumerate() {
            if !valid_name(&s.name) {
                return Err(format!("sensors[{i}].name = \"{}\": use letters, digits and '_', not starting with a digit", s.name));
            }
            if config.sensors[..i].iter().any(|o| o.name == s.name) {
                return Err(format!("sensors[{i}].name = \"{}\": defined twice", s.name));
            }
            if !s.axis_angle.is_finite() {
                return Err(format!("sensors[{i}].axis_angle = {}: must be finite", s.axis_angle));
            }
        }
        for (i, a) in config.actuators.iter().enumerate() {
            if !valid_name(&a.name) {
                return Err(format!("actuators[{i}].name = \"{}\": use letters, digits and '_', not starting with a digit", a.name));
            }
            if config.actuators[..i].iter().any(|o| o.name == a.name) {
                return Err(format!("actuators[{i}].name = \"{}\": defined twice", a.name));
            }
            if let Some(limit) = a.i_max {
                if !(limit.is_finite() && limit > 0.0) {
                    return Err(format!("actuators[{i}].i_max = {limit}: must be a finite number > 0 [A]"));
                }
            }
        }
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        let laws = [!config.pd.is_empty(), config.state_space.is_some(), config.lpv.is_some()];
        if laws.iter().filter(|&&l| l).count() != 1 {
            return Err("give exactly one control law: [[model.pd]], [model.state_space] or [model.lpv]".into());
        }
        let period = config.sample_rate.map(|r| 1.0 / r);
        let mut integrators = Vec::new();
        let mut feedthrough = false;
        let law = if !config.pd.is_empty() {
            let (lti, found) = Self::pd_law(config, &mut integrators)?;
            feedthrough = period.is_none() && found;
            match period {
                Some(ts) => {
                    let sampled = pd_backward_euler(&lti, ts);
                    Law::Linear { law: StepLaw::new(&sampled.a, &sampled.b, &sampled.c, &sampled.d), continuous: None }
                }
                None => Self::linear(lti, period),
            }
        } else if let Some(s) = &config.state_space {
            let lti = Lti::from_config("state_space", s, inputs, outputs)?;
            match (s.domain, period) {
                (Domain::Discrete, None) => return Err("state_space.domain = \"discrete\": needs sample_rate".into()),
                (Domain::Discrete, Some(_)) => Law::Linear { law: StepLaw::new(&lti.a, &lti.b, &lti.c, &lti.d), continuous: None },
                (Domain::Continuous, _) => {
                    feedthrough = period.is_none() && (0..outputs).any(|r| (0..inputs).any(|c| lti.d[(r, c)] != 0.0));
                    Self::linear(lti, period)
                }
            }
        } else {
            let lpv = config.lpv.as_ref().expect("one law");
            let period = period.ok_or("lpv: a scheduled controller needs sample_rate")?;
            if lpv.speeds.is_empty() || lpv.speeds.len() != lpv.vertices.len() {
                return Err(format!("lpv: {} speeds for {} vertices: give one speed per vertex", lpv.speeds.len(), lpv.vertices.len()));
            }
            for (i, w) in lpv.speeds.iter().enumerate() {
                if !w.is_finite() || (i > 0 && *w <= lpv.speeds[i - 1]) {
                    return Err(format!("lpv.speeds[{i}] = {w}: speeds must be finite and ascending"));
                }
            }
            let order = lpv.vertices[0].a.len();
            let mut vertices = Vec::new();
            for (i, v) in lpv.vertices.iter().enumerate() {
                let field = format!("lpv.vertices[{i}]");
                if v.domain != Domain::Continuous {
                    return Err(format!("{field}.domain: vertices are continuous controllers"));
                }
                if v.a.len() != order {
                    return Err(format!("{field}.A: order {}, but vertex 0 has order {order}", v.a.len()));
                }
                let lti = Lti::from_config(&field, v, inputs, outputs)?;
                let (phi, gamma) = lti.zoh(period);
                vertices.push(StepLaw::new(&phi, &gamma, &lti.c, &lti.d));
            }
            let blended = vertices[0].clone();
            Law::Scheduled { vertices, speeds: lpv.speeds.clone(), blended, blended_at: f64::NAN }
        };
        let order = match (&config.state_space, &config.lpv) {
            (Some(s), _) => s.a.len(),
            (_, Some(l)) => l.vertices[0].a.len(),
            _ => outputs, // PD: one derivative-filter state per actuator axis
        };
        let has_integrator = !integrators.is_empty();
        // Which sensors each output reads through D (of any vertex).
        let d_rows: Vec<&[f64]> = match &law {
            Law::Linear { law, .. } => vec![&law.output[..]],
            Law::Scheduled { vertices, .. } => vertices.iter().map(|v| &v.output[..]).collect(),
        };
        let direct = (0..outputs)
            .map(|r| {
                (0..config.sensors.len())
                    .map(|k| d_rows.iter().any(|o| (0..2).any(|a| o[r * (order + inputs) + order + 2 * k + a] != 0.0)))
                    .collect()
            })
            .collect();
        let recovery = match &config.recovery {
            None => None,
            Some(r) => {
                let rate = config.sample_rate.ok_or("recovery: the recovery logic needs a sampled controller (sample_rate)")?;
                let machine = Recovery::new(r, rate)?;
                let sensor = config
                    .sensors
                    .iter()
                    .position(|s| s.name == r.sensor)
                    .ok_or_else(|| format!("recovery.sensor = \"{}\": no such sensor", r.sensor))?;
                let actuator = config
                    .actuators
                    .iter()
                    .position(|a| a.name == r.actuator)
                    .ok_or_else(|| format!("recovery.actuator = \"{}\": no such actuator", r.actuator))?;
                if config.actuators[actuator].output == ActuatorOutput::Force && r.k_i != 1.0 {
                    return Err(format!(
                        "recovery.k_i = {}: actuator \"{}\" outputs forces [N], so the force F_r is its output: give k_i = 1",
                        r.k_i, r.actuator
                    ));
                }
                Some(RecoveryRunner {
                    machine,
                    sensor,
                    actuator,
                    decimation: (rate / r.sample_rate).round() as u64,
                    displacement: [0.0; 2],
                    phi: 0.0,
                    previous: [f64::NAN; 2],
                    omega: 0.0,
                    input_time: f64::NAN,
                    samples: 0,
                    offset: [0.0; 2],
                })
            }
        };
        Ok(Controller {
            recovery,
            direct,
            sensors: config.sensors.clone(),
            actuators: config.actuators.clone(),
            period,
            uses_speed: matches!(law, Law::Scheduled { .. }),
            law,
            state: vec![0.0; order + integrators.len()],
            integrators,
            work: vec![0.0; order + inputs],
            next_state: vec![0.0; order],
            output: vec![0.0; outputs],
            input: vec![0.0; inputs],
            next_sample: 1,
            start_time: 0.0,
            has_integrator,
            feedthrough,
        })
    }

    /// The continuous linear law of a PD or continuous `[model.state_space]` description, as
    /// the controller runs it (PD: the same derivative-filter realisation), for closed-loop
    /// analysis with a plant (sensor axis signals in, actuator axis currents out). Integrators
    /// and LPV laws are refused: they are not one LTI law.
    pub fn continuous_law(config: &ControllerConfig) -> Result<Lti, String> {
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        if !config.pd.is_empty() {
            let mut integrators = Vec::new();
            let (lti, _) = Self::pd_law(config, &mut integrators)?;
            if !integrators.is_empty() {
                return Err("pd: a law with integrators (k_i != 0) is not one LTI law".into());
            }
            return Ok(lti);
        }
        match &config.state_space {
            Some(s) if s.domain == Domain::Continuous => Lti::from_config("state_space", s, inputs, outputs),
            Some(_) => Err("state_space.domain = \"discrete\": not a continuous law".into()),
            None => Err("no PD or state-space law (an LPV law is scheduled, not one LTI law)".into()),
        }
    }

    /// The linear law the controller runs at its sample rate, as `(Phi, Gamma, C, D)` in an
    /// [`Lti`] (`x+ = Phi x + Gamma y`, `i = C x + D y`): PD axes by [`pd_backward_euler`],
    /// continuous state-space laws by zero-order hold, discrete ones as given. For sampled
    /// closed-loop analysis of exactly what the FMU computes. Needs `sample_rate`; integrators
    /// and LPV laws are refused, as in [`Controller::continuous_law`].
    pub fn sampled_law(config: &ControllerConfig) -> Result<Lti, String> {
        let rate = config.sample_rate.ok_or("sampled_law: the description has no sample_rate")?;
        let ts = 1.0 / rate;
        if !config.pd.is_empty() {
            return Ok(pd_backward_euler(&Self::continuous_law(config)?, ts));
        }
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        match &config.state_space {
            Some(s) if s.domain == Domain::Discrete => Lti::from_config("state_space", s, inputs, outputs),
            Some(_) => {
                let lti = Self::continuous_law(config)?;
                let (phi, gamma) = lti.zoh(ts);
                Ok(Lti { a: phi, b: gamma, c: lti.c, d: lti.d })
            }
            None => Err("no PD or state-space law (an LPV law is scheduled, not one LTI law)".into()),
        }
    }

    /// The continuous law at the speed `omega`: for `[model.lpv]` the convex combination (3.41)
    /// of the two neighbouring vertex laws, as [`schedule`] weighs them; other laws as
    /// [`Controller::continuous_law`]. For closed-loop analysis at a frozen speed.
    pub fn continuous_law_at(config: &ControllerConfig, omega: f64) -> Result<Lti, String> {
        let Some(lpv) = &config.lpv else { return Self::continuous_law(config) };
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        let laws = lpv.vertices.iter().enumerate().map(|(i, v)| Lti::from_config(&format!("lpv.vertices[{i}]"), v, inputs, outputs)).collect::<Result<Vec<_>, _>>()?;
        Ok(Self::blend(&lpv.speeds, omega, &laws))
    }

    /// The sampled law the controller FMU runs at the speed `omega`: for `[model.lpv]` the
    /// convex combination of the zero-order-hold discretised vertices (the FMU interpolates the
    /// sampled vertices, not the continuous ones); other laws as [`Controller::sampled_law`].
    pub fn sampled_law_at(config: &ControllerConfig, omega: f64) -> Result<Lti, String> {
        let Some(lpv) = &config.lpv else { return Self::sampled_law(config) };
        let rate = config.sample_rate.ok_or("sampled_law_at: the description has no sample_rate")?;
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        let mut laws = Vec::new();
        for (i, v) in lpv.vertices.iter().enumerate() {
            let lti = Lti::from_config(&format!("lpv.vertices[{i}]"), v, inputs, outputs)?;
            let (phi, gamma) = lti.zoh(1.0 / rate);
            laws.push(Lti { a: phi, b: gamma, c: lti.c, d: lti.d });
        }
        Ok(Self::blend(&lpv.speeds, omega, &laws))
    }

    fn blend(speeds: &[f64], omega: f64, laws: &[Lti]) -> Lti {
        let (i, w) = schedule(speeds, omega);
        let j = (i + 1).min(laws.len() - 1);
        let mix = |x: &Mat<f64>, y: &Mat<f64>| Mat::<f64>::from_fn(x.nrows(), x.ncols(), |r, c| (1.0 - w) * x[(r, c)] + w * y[(r, c)]);
        let (p, q) = (&laws[i], &laws[j]);
        Lti { a: mix(&p.a, &q.a), b: mix(&p.b, &q.b), c: mix(&p.c, &q.c), d: mix(&p.d, &q.d) }
    }

    fn linear(lti: Lti, period: Option<f64>) -> Law {
        match period {
            Some(ts) => {
                let (phi, gamma) = lti.zoh(ts);
                Law::Linear { law: StepLaw::new(&phi, &gamma, &lti.c, &lti.d), continuous: None }
            }
            // Continuous: discretised for the communication step when it is known.
            None => Law::Linear { law: StepLaw::new(&lti.a, &lti.b, &lti.c, &lti.d), continuous: Some((lti, f64::NAN)) },
        }
    }

    /// The PD axes as one LTI (one derivative-filter state per actuator axis) and their
    /// integrators. Per axis, with sensor signal `r` and filter state `x` (`tau x' = r - x`):
    /// `i = -(k_p r + k_d (r - x) / tau) - k_i int r`.
    fn pd_law(config: &ControllerConfig, integrators: &mut Vec<Integrator>) -> Result<(Lti, bool), String> {
        let (inputs, outputs) = (2 * config.sensors.len(), 2 * config.actuators.len());
        let order = outputs;
        let mut lti = Lti { a: Mat::zeros(order, order), b: Mat::zeros(order, inputs), c: Mat::zeros(outputs, order), d: Mat::zeros(outputs, inputs) };
        let mut covered = vec![false; config.actuators.len()];
        for (i, p) in config.pd.iter().enumerate() {
            let field = |f: &str| format!("pd[{i}].{f}");
            let actuator = config
                .actuators
                .iter()
                .position(|a| a.name == p.actuator)
                .ok_or_else(|| format!("{} = \"{}\": no such actuator", field("actuator"), p.actuator))?;
            let sensor = config
                .sensors
                .iter()
                .position(|s| s.name == p.sensor)
                .ok_or_else(|| format!("{} = \"{}\": no such sensor", field("sensor"), p.sensor))?;
            if covered[actuator] {
                return Err(format!("{} = \"{}\": this actuator already has a PD law", field("actuator"), p.actuator));
            }
            covered[actuator] = true;
            for (name, v) in [("k_p", p.k_p), ("k_d", p.k_d), ("k_i", p.k_i)] {
                if !v.is_finite() {
                    return Err(format!("{} = {v}: must be finite", field(name)));
                }
            }
            if !(p.tau.is_finite() && p.tau > 0.0) {
                return Err(format!("{} = {}: the derivative's time constant must be a finite number > 0 [s]", field("tau"), p.tau));
            }
            for axis in 0..2 {
                let (x, r, y) = (2 * actuator + axis, 2 * sensor + axis, 2 * actuator + axis);
                lti.a[(x, x)] = -1.0 / p.tau;
                lti.b[(x, r)] = 1.0 / p.tau;
                lti.c[(y, x)] = p.k_d / p.tau;
                lti.d[(y, r)] = -(p.k_p + p.k_d / p.tau);
                if p.k_i != 0.0 {
                    integrators.push(Integrator { input: r, output: y, k_i: p.k_i });
                }
            }
        }
        if let Some(a) = covered.iter().position(|c| !c) {
            return Err(format!("pd: actuator \"{}\" has no PD law", config.actuators[a].name));
        }
        let has_d = (0..outputs).any(|r| (0..inputs).any(|c| lti.d[(r, c)] != 0.0));
        Ok((lti, has_d))
    }

    /// Rotates the station-frame sensor displacements `[rz, ry]` per sensor into the axis signals.
    pub fn set_input(&mut self, displacements: &[[f64; 2]]) {
        if let Some(r) = &mut self.recovery {
            r.displacement = displacements[r.sensor];
        }
        for (k, (s, [z, y])) in self.sensors.iter().zip(displacements).enumerate() {
            let (sin, cos) = s.axis_angle.sin_cos();
            self.input[2 * k] = cos * z + sin * y;
            self.input[2 * k + 1] = -sin * z + cos * y;
        }
    }

    /// Whether `[model.recovery]` is configured (the FMU then has a `phi` input).
    pub fn has_recovery(&self) -> bool {
        self.recovery.is_some()
    }

    /// The recovery logic, when configured.
    pub fn recovery(&self) -> Option<&Recovery> {
        self.recovery.as_ref().map(|r| &r.machine)
    }

    /// The rotor angle of the present input [rad] (used by the recovery logic only).
    pub fn set_phi(&mut self, phi: f64) {
        if let Some(r) = &mut self.recovery {
            r.phi = phi;
        }
    }

    /// Resets the state to zero, takes the first sample (discrete) or evaluates the output
    /// (continuous), with the present input. The first step's start time becomes `t_0`.
    pub fn initialize(&mut self, omega: f64, integrate: bool) {
        self.state.iter_mut().for_each(|x| *x = 0.0);
        self.start_time = f64::NAN;
        self.next_sample = 1;
        if let Some(r) = &mut self.recovery {
            r.machine = Recovery::new(r.machine.config(), 1.0 / self.period.expect("recovery needs sampling")).expect("checked in new");
            (r.previous, r.omega, r.input_time, r.samples, r.offset) = ([f64::NAN; 2], 0.0, f64::NAN, 0, [0.0; 2]);
        }
        if self.period.is_some() {
            self.sample(omega, integrate);
        } else {
            self.evaluate_output(omega);
        }
    }

    pub fn output(&self) -> &[f64] {
        &self.output
    }

    /// Continuous law with feedthrough: the output for the present state and input.
    pub fn refresh_output(&mut self, omega: f64) {
        if self.period.is_none() {
            self.evaluate_output(omega);
        }
    }

    fn order(&self) -> usize {
        self.next_state.len()
    }

    /// `y = C x + D u - k_i z`, limited; and the limit flags used by the anti-windup.
    fn evaluate_output(&mut self, omega: f64) {
        let n = self.order();
        self.work[..n].copy_from_slice(&self.state[..n]);
        self.work[n..].copy_from_slice(&self.input);
        let width = self.work.len();
        let law = self.law.at(omega);
        for r in 0..self.output.len() {
            self.output[r] = row_dot(&law.output, r, width, &self.work);
        }
        for (k, g) in self.integrators.iter().enumerate() {
            self.output[g.output] -= g.k_i * self.state[n + k];
        }
        if let Some(rec) = &self.recovery {
            self.output[2 * rec.actuator] += rec.offset[0];
            self.output[2 * rec.actuator + 1] += rec.offset[1];
        }
        for (r, y) in self.output.iter_mut().enumerate() {
            if let Some(limit) = self.actuators[r / 2].i_max {
                *y = y.clamp(-limit, limit);
            }
        }
    }

    /// One sample: output from the present state, then the state update over one period.
    fn sample(&mut self, omega: f64, integrate: bool) {
        if self.recovery.is_some() {
            self.recovery_sample();
        }
        self.evaluate_output(omega);
        let period = self.period.expect("sampled");
        self.advance(omega, period, integrate);
    }

    /// The recovery logic at the present sample `t_k` (index `next_sample - 1` after the
    /// first): every `decimation`-th sample feeds the state machine; then the offset current.
    fn recovery_sample(&mut self) {
        let period = self.period.expect("recovery needs sampling");
        let index = if self.start_time.is_nan() { 0 } else { self.next_sample };
        let sample_time = if self.start_time.is_nan() { f64::NAN } else { self.start_time + index as f64 * period };
        let r = self.recovery.as_mut().expect("checked");
        if r.samples.is_multiple_of(r.decimation) {
            // Rotating frame (SPEC 2): w = (q_z + j q_y) e^{-j phi}.
            let (s, c) = r.phi.sin_cos();
            let [z, y] = r.displacement;
            r.machine.sample([c * z + s * y, -s * z + c * y]);
        }
        r.samples += 1;
        let [fr, fi] = r.machine.force();
        // The output is held over [t_k, t_k + period]: phi advanced from the input's time to
        // the middle of the hold.
        let lead = if r.input_time.is_nan() || sample_time.is_nan() { 0.0 } else { r.omega * (sample_time - r.input_time + 0.5 * period) };
        let (s, c) = (r.phi + lead).sin_cos();
        let (fz, fy) = (c * fr - s * fi, s * fr + c * fi);
        let (sa, ca) = r.machine.config().axis_angle.sin_cos();
        let k_i = r.machine.config().k_i;
        r.offset = [(ca * fz + sa * fy) / k_i, (-sa * fz + ca * fy) / k_i];
    }

    /// `x <- Phi x + Gamma u` (the step law's update), and the integrators over `h`.
    fn advance(&mut self, omega: f64, h: f64, integrate: bool) {
        let n = self.order();
        let width = self.work.len();
        let law = self.law.at(omega);
        for r in 0..n {
            self.next_state[r] = row_dot(&law.update, r, width, &self.work);
        }
        self.state[..n].copy_from_slice(&self.next_state);
        crate::linalg::flush_tiny(&mut self.state[..n]);
        if integrate {
            for (k, g) in self.integrators.iter().enumerate() {
                let r = self.input[g.input];
                // Clamping anti-windup: hold the integral while the current is at its limit and
                // integrating would drive it further (the current is -k_i times the integral).
                let limit = self.actuators[g.output / 2].i_max.unwrap_or(f64::INFINITY);
                let pushing = -g.k_i * r * self.output[g.output].signum() > 0.0;
                if !(self.output[g.output].abs() >= limit && pushing) {
                    self.state[n + k] += r * h;
                }
            }
        }
    }

    /// Advances from `time` to `time + h` with the input held. `integrate`: the integrator
    /// enable input. Allocates only when a continuous law meets a new step size.
    pub fn step(&mut self, time: f64, h: f64, omega: f64, integrate: bool) {
        if self.start_time.is_nan() {
            self.start_time = time;
        }
        if let Some(r) = &mut self.recovery {
            // Speed from the rotor angle of successive steps (phi is the integral of Omega).
            let [t0, phi0] = r.previous;
            if !t0.is_nan() && time > t0 {
                r.omega = (r.phi - phi0) / (time - t0);
            }
            r.previous = [time, r.phi];
            r.input_time = time;
        }
        match self.period {
            Some(period) => {
                let end = time + h + 1e-9 * period;
                while self.start_time + self.next_sample as f64 * period <= end {
                    self.sample(omega, integrate);
                    self.next_sample += 1;
                }
            }
            None => {
                if let Law::Linear { law, continuous: Some((lti, cached_h)) } = &mut self.law {
                    if !crate::linalg::same_step_size(*cached_h, h) {
                        let (phi, gamma) = lti.zoh(h);
                        *law = StepLaw::new(&phi, &gamma, &lti.c, &lti.d);
                        *cached_h = h;
                    }
                }
                let n = self.order();
                self.work[..n].copy_from_slice(&self.state[..n]);
                self.work[n..].copy_from_slice(&self.input);
                self.advance(omega, h, integrate);
                self.evaluate_output(omega);
            }
        }
    }

    /// The state for FMU snapshots: linear and integrator states, held outputs, next sample,
    /// start time (NaN before the first step).
    pub fn state_len(&self) -> usize {
        self.state.len() + self.output.len() + self.recovery.as_ref().map_or(0, RecoveryRunner::state_len) + 2
    }

    /// Layout: linear and integrator states, outputs, the recovery block (when configured),
    /// then the sample clock (next sample index, start time) as the last two entries.
    pub fn save_state(&self, out: &mut [f64]) {
        let (s, o) = (self.state.len(), self.output.len());
        out[..s].copy_from_slice(&self.state);
        out[s..s + o].copy_from_slice(&self.output);
        let mut end = s + o;
        if let Some(r) = &self.recovery {
            r.save(&mut out[end..end + r.state_len()]);
            end += r.state_len();
        }
        out[end] = self.next_sample as f64;
        out[end + 1] = self.start_time;
    }

    pub fn restore_state(&mut self, saved: &[f64]) -> Result<(), String> {
        let (s, o) = (self.state.len(), self.output.len());
        let end = self.state_len() - 2;
        if !saved[..s + o].iter().all(|x| x.is_finite()) || !saved[end].is_finite() || saved[end + 1].is_infinite() {
            return Err("non-finite controller state".into());
        }
        let next = saved[end];
        if !(next >= 1.0 && next.fract() == 0.0 && next < 9.0e15) {
            return Err(format!("controller state: next sample index {next} is not a positive integer"));
        }
        if let Some(r) = &mut self.recovery {
            // Checked on a copy: a refused state leaves the controller as it was.
            let mut copy = r.clone();
            copy.restore(&saved[s + o..end])?;
            *r = copy;
        }
        self.start_time = saved[end + 1];
        self.state.copy_from_slice(&saved[..s]);
        self.output.copy_from_slice(&saved[s..s + o]);
        self.next_sample = next as u64;
        Ok(())
    }
}
