//! Contact recovery by synchronous feed-forward (SPEC.md section 10; thesis 5.2.1, 5.2.3,
//! 5.4.3, 5.5.1): a pure state machine, fed one rotating-frame displacement per recovery
//! sample, that decides the synchronous recovery force `F_r` (a constant complex amplitude in
//! the rotating frame). No I/O, no FFI: [`crate::controller::Controller`] runs it inside a
//! sampled controller and turns `F_r` into a current offset; docs/RECOVERY.md describes the
//! configuration and the design.
//!
//! # Procedure (thesis 5.2.3)
//! Measurement windows of `window` samples (512 at 2048 Hz: 0.25 s) separated by `gap` (0.125 s,
//! the evaluation time of the thesis's real-time system). At the end of each window the points
//! with `|w| > s_t` are evaluated:
//! - none: no contact (in `Recovering`: the rotor came off, `Recovered`);
//! - first window with contact: `Detecting` (the rotor may come off by itself; no action);
//! - the next one: `Estimating`. The quadrant test dismisses a window whose points lie in all four
//!   quadrants or in two non-adjacent ones; otherwise the contact point `phi_m` is the median of
//!   the points' phases, `sigma` their standard deviation. With `sigma < sigma_max` the recovery
//!   force phase follows from (5.13) `angle(F_r) = phi_m + angle(H_r) - psi_e + pi`, `psi_e`
//!   configured per contact type (rub if the fraction of points above `s_t` reaches
//!   `rub_fraction`, bounce otherwise) or from the polynomial (5.14); then `Recovering`.
//!   Otherwise the measurement is repeated.
//! - `Recovering`: `|F_r|` grows from zero by `force_step` every `step_interval`, the phase
//!   recomputed with (5.14) at each increment. Stops: a contact-free window (success); the
//!   contact point moved by more than `max_phase_change` from `phi_m`, or `|F_r|` at
//!   `force_limit` with contact persisting (failures). After a failure the force is removed and
//!   a new attempt starts from detection, up to `max_attempts`; then `Failed` (force zero).
//! - `Recovered` holds the final force (the thesis keeps it: it then balances the unbalance).

use serde::Deserialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// The recovery logic's states, as the controller FMU's `recovery.state` output numbers them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecoveryState {
    /// No contact in the last window.
    Idle = 0,
    /// Contact in one window: waiting for the next (transient contact may end by itself).
    Detecting = 1,
    /// Contact persists: estimating the contact point (repeated while the data are rejected).
    Estimating = 2,
    /// Ramping the recovery force.
    Recovering = 3,
    /// Contact-free after a recovery; the final force is held.
    Recovered = 4,
    /// Every attempt failed; no force.
    Failed = 5,
}

impl RecoveryState {
    pub fn from_index(i: i64) -> Option<Self> {
        use RecoveryState::*;
        [Idle, Detecting, Estimating, Recovering, Recovered, Failed].get(usize::try_from(i).ok()?).copied()
    }
}

fn default_rate() -> f64 {
    2048.0
}
fn default_window() -> usize {
    512
}
fn default_gap() -> f64 {
    0.125
}
fn default_sigma_max() -> f64 {
    0.5
}
fn default_rub_fraction() -> f64 {
    0.9
}
fn default_h_r() -> [f64; 2] {
    [1.0, 0.0]
}
fn default_force_step() -> f64 {
    25.0
}
fn default_step_interval() -> f64 {
    0.1
}
fn default_force_limit() -> f64 {
    1000.0
}
fn default_max_phase_change() -> f64 {
    FRAC_PI_2
}
fn default_attempts() -> u32 {
    3
}
fn default_actuator_axis_angle() -> f64 {
    -std::f64::consts::FRAC_PI_4
}

/// The `[model.recovery]` table of a controller description (docs/RECOVERY.md).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecoveryConfig {
    /// Sensor whose station-frame displacement, turned into the rotating frame, is measured.
    pub sensor: String,
    /// Actuator through which `F_r` is applied.
    pub actuator: String,
    /// Force per current of the actuator [N/A]: the offset current is `F_r / k_i`. 1 where the
    /// "current" output drives a force input directly (the disk system).
    pub k_i: f64,
    /// The actuator's bearing-axis angle (the AMB FMU's `axis_angle`) [rad]; default -45 deg.
    #[serde(default = "default_actuator_axis_angle")]
    pub axis_angle: f64,
    /// Recovery sample rate [Hz]; must divide the controller's sample rate.
    #[serde(default = "default_rate")]
    pub sample_rate: f64,
    /// Samples per measurement window.
    #[serde(default = "default_window")]
    pub window: usize,
    /// Time between the end of one window and the start of the next [s].
    #[serde(default = "default_gap")]
    pub gap: f64,
    /// Contact threshold `s_t` on `|w|` [m].
    pub threshold: f64,
    /// Largest accepted standard deviation of the contact phases [rad].
    #[serde(default = "default_sigma_max")]
    pub sigma_max: f64,
    /// Fraction of a window's samples above `s_t` from which the mode counts as rub.
    #[serde(default = "default_rub_fraction")]
    pub rub_fraction: f64,
    /// Influence coefficient `H_r = H_AJ,AJ / H_AJ,MB` (5.10) as `[|H_r|, angle H_r]`.
    #[serde(default = "default_h_r")]
    pub h_r: [f64; 2],
    /// `psi_e` of a bounce-like mode [rad] (5.13).
    pub psi_bounce: Option<f64>,
    /// `psi_e` of a rubbing mode [rad]; absent: `psi_bounce`.
    pub psi_rub: Option<f64>,
    /// `[a, b, c]` of (5.14): `-psi_e + pi = a x^2 + b x + c`, `x = |F_r| / |H_r|` [N].
    pub psi_polynomial: Option<[f64; 3]>,
    /// Known unbalance: the rotating-frame angle of the disturbance `F_d` [rad]; `F_r` is then
    /// directed at `angle(F_d) + angle(H_r) + pi` and the contact point only monitors.
    pub known_disturbance_phase: Option<f64>,
    /// Added to `angle(F_r)` [rad]: a deliberate phase error (thesis Figure 5.10).
    #[serde(default)]
    pub phase_error: f64,
    /// Amplitude increment [N] per `step_interval` [s].
    #[serde(default = "default_force_step")]
    pub force_step: f64,
    #[serde(default = "default_step_interval")]
    pub step_interval: f64,
    /// Largest `|F_r|` [N].
    #[serde(default = "default_force_limit")]
    pub force_limit: f64,
    /// A contact point that moves further than this from `phi_m` ends the attempt [rad].
    #[serde(default = "default_max_phase_change")]
    pub max_phase_change: f64,
    #[serde(default = "default_attempts")]
    pub max_attempts: u32,
}

/// Phase of `x` wrapped into `(-pi, pi]`.
pub fn wrap(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y == -PI { PI } else { y }
}

/// Quadrant test of thesis 5.2.1: `false` (no periodic contact mode) when the points occupy all
/// four quadrants of the clearance circle, or exactly two that are not neighbours.
pub fn quadrant_test(points: &[[f64; 2]]) -> bool {
    let mut used = [false; 4];
    for &[re, im] in points {
        let q = match (re >= 0.0, im >= 0.0) {
            (true, true) => 0,
            (false, true) => 1,
            (false, false) => 2,
            (true, false) => 3,
        };
        used[q] = true;
    }
    let count = used.iter().filter(|&&u| u).count();
    match count {
        4 => false,
        2 => !((used[0] && used[2]) || (used[1] && used[3])),
        _ => true,
    }
}

/// Median phase and standard deviation of the points' phases (thesis 5.2.1). Phases are taken
/// relative to their circular mean (so a cluster across +-pi is not split), wrapped to
/// `(-pi, pi]`; the median and the (population) standard deviation of these, the median turned
/// back into an absolute angle. `None` without points.
pub fn contact_phase(points: &[[f64; 2]]) -> Option<(f64, f64)> {
    contact_phase_with(points, &mut Vec::new())
}

/// [`contact_phase`] with a scratch buffer (no allocation once it holds `points.len()`).
fn contact_phase_with(points: &[[f64; 2]], rel: &mut Vec<f64>) -> Option<(f64, f64)> {
    if points.is_empty() {
        return None;
    }
    let (mut s, mut c) = (0.0, 0.0);
    for &[re, im] in points {
        let r = re.hypot(im);
        c += re / r;
        s += im / r;
    }
    let mean = s.atan2(c);
    rel.clear();
    rel.extend(points.iter().map(|&[re, im]| wrap(im.atan2(re) - mean)));
    rel.sort_unstable_by(f64::total_cmp);
    let n = rel.len();
    let median = if n % 2 == 1 { rel[n / 2] } else { 0.5 * (rel[n / 2 - 1] + rel[n / 2]) };
    let avg = rel.iter().sum::<f64>() / n as f64;
    let sigma = (rel.iter().map(|x| (x - avg).powi(2)).sum::<f64>() / n as f64).sqrt();
    Some((wrap(mean + median), sigma))
}

/// What a window's evaluation found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowResult {
    /// Points above `s_t`.
    pub count: usize,
    pub quadrants_ok: bool,
    /// Median phase and standard deviation (if any points).
    pub phase: Option<(f64, f64)>,
    /// Fraction of the window's samples above `s_t`.
    pub fraction: f64,
}

#[derive(Clone, Debug)]
pub struct Recovery {
    config: RecoveryConfig,
    window_samples: usize,
    /// Samples of the gap (rounded).
    gap_samples: usize,
    /// Samples per amplitude increment (rounded).
    step_samples: usize,
    state: RecoveryState,
    /// Rotating-frame points above `s_t` in the present window, as `[re, im]`.
    points: Vec<[f64; 2]>,
    /// Scratch of the phase statistics (capacity `window`: no allocation while running).
    scratch: Vec<f64>,
    /// Sample index within the present cycle (window, then gap).
    cycle_index: usize,
    /// Samples since the present attempt's ramp started.
    ramp_index: usize,
    /// Contact point of the attempt [rad].
    phi_m: f64,
    /// The last evaluated window's phase and sigma (NaN before).
    last_phase: f64,
    last_sigma: f64,
    /// Rub (true) or bounce mode of the attempt.
    rub: bool,
    amplitude: f64,
    /// `angle(F_r)` in the rotating frame [rad].
    force_phase: f64,
    attempts: u32,
}

impl Recovery {
    /// Checks the table; `controller_rate` is the controller's sample rate [Hz] (the recovery
    /// sample rate must divide it). Errors name the field and value.
    pub fn new(config: &RecoveryConfig, controller_rate: f64) -> Result<Self, String> {
        let c = config;
        let positive = |name: &str, v: f64| -> Result<(), String> {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("recovery.{name} = {v}: must be a finite number > 0")) }
        };
        positive("k_i", c.k_i)?;
        positive("sample_rate", c.sample_rate)?;
        positive("threshold", c.threshold)?;
        positive("sigma_max", c.sigma_max)?;
        positive("force_step", c.force_step)?;
        positive("step_interval", c.step_interval)?;
        positive("force_limit", c.force_limit)?;
        positive("max_phase_change", c.max_phase_change)?;
        positive("h_r[0]", c.h_r[0])?;
        for (name, v) in [("axis_angle", c.axis_angle), ("h_r[1]", c.h_r[1]), ("phase_error", c.phase_error)] {
            if !v.is_finite() {
                return Err(format!("recovery.{name} = {v}: must be finite"));
            }
        }
        if !(c.gap.is_finite() && c.gap >= 0.0) {
            return Err(format!("recovery.gap = {}: must be a finite number >= 0 [s]", c.gap));
        }
        if !(c.rub_fraction.is_finite() && c.rub_fraction > 0.0 && c.rub_fraction <= 1.0) {
            return Err(format!("recovery.rub_fraction = {}: must lie in (0, 1]", c.rub_fraction));
        }
        if c.window < 2 {
            return Err(format!("recovery.window = {}: needs at least 2 samples", c.window));
        }
        if c.max_attempts == 0 {
            return Err("recovery.max_attempts = 0: at least one attempt".into());
        }
        let ratio = controller_rate / c.sample_rate;
        if !((ratio - ratio.round()).abs() < 1e-9 * ratio && ratio.round() >= 1.0) {
            return Err(format!(
                "recovery.sample_rate = {} Hz: must divide the controller's sample_rate = {controller_rate} Hz",
                c.sample_rate
            ));
        }
        let phases = [c.psi_bounce.is_some() || c.psi_rub.is_some(), c.psi_polynomial.is_some(), c.known_disturbance_phase.is_some()];
        if phases.iter().filter(|&&p| p).count() != 1 {
            return Err("recovery: give exactly one of psi_bounce (and psi_rub), psi_polynomial, known_disturbance_phase".into());
        }
        if c.psi_rub.is_some() && c.psi_bounce.is_none() {
            return Err("recovery.psi_rub: give psi_bounce too".into());
        }
        for (name, v) in [("psi_bounce", c.psi_bounce), ("psi_rub", c.psi_rub), ("known_disturbance_phase", c.known_disturbance_phase)] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(format!("recovery.{name} = {v}: must be finite"));
                }
            }
        }
        if let Some(p) = c.psi_polynomial {
            if let Some(v) = p.iter().find(|v| !v.is_finite()) {
                return Err(format!("recovery.psi_polynomial: coefficient {v} must be finite"));
            }
        }
        Ok(Recovery {
            window_samples: c.window,
            gap_samples: (c.gap * c.sample_rate).round() as usize,
            step_samples: ((c.step_interval * c.sample_rate).round() as usize).max(1),
            config: config.clone(),
            state: RecoveryState::Idle,
            points: Vec::with_capacity(c.window),
            scratch: Vec::with_capacity(c.window),
            cycle_index: 0,
            ramp_index: 0,
            phi_m: f64::NAN,
            last_phase: f64::NAN,
            last_sigma: f64::NAN,
            rub: false,
            amplitude: 0.0,
            force_phase: 0.0,
            attempts: 0,
        })
    }

    pub fn config(&self) -> &RecoveryConfig {
        &self.config
    }

    pub fn state(&self) -> RecoveryState {
        self.state
    }

    /// `|F_r|` [N].
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// `angle(F_r)` in the rotating frame [rad] (meaningful while `amplitude > 0`).
    pub fn force_phase(&self) -> f64 {
        self.force_phase
    }

    /// Contact point `phi_m` of the present or last attempt [rad]; NaN before any estimate.
    pub fn contact_phase(&self) -> f64 {
        self.phi_m
    }

    /// Phase and sigma of the last evaluated window with contact points (NaN before).
    pub fn last_window(&self) -> (f64, f64) {
        (self.last_phase, self.last_sigma)
    }

    pub fn attempts(&self) -> u32 {
        self.attempts
    }

    /// The recovery force as a complex rotating-frame amplitude `[re, im]` [N].
    pub fn force(&self) -> [f64; 2] {
        let (s, c) = self.force_phase.sin_cos();
        [self.amplitude * c, self.amplitude * s]
    }

    /// The recovery force phase (5.13)/(5.14) for amplitude `amplitude`.
    fn phase_for(&self, amplitude: f64) -> f64 {
        let c = &self.config;
        let [h_abs, h_arg] = c.h_r;
        let relative = if let Some(fd) = c.known_disturbance_phase {
            return wrap(fd + h_arg + PI + c.phase_error);
        } else if let Some([a, b, c0]) = c.psi_polynomial {
            // (5.14): the fit of -psi_e + pi over x = |H_r|^-1 |F_r|, the estimate of |F_d|.
            let x = amplitude / h_abs;
            a * x * x + b * x + c0
        } else {
            let psi = if self.rub { c.psi_rub.or(c.psi_bounce) } else { c.psi_bounce };
            -psi.expect("checked in new") + PI
        };
        wrap(self.phi_m + h_arg + relative + c.phase_error)
    }

    /// Evaluates the present window's points.
    fn evaluate(&mut self) -> WindowResult {
        WindowResult {
            count: self.points.len(),
            quadrants_ok: quadrant_test(&self.points),
            phase: contact_phase_with(&self.points, &mut self.scratch),
            fraction: self.points.len() as f64 / self.window_samples as f64,
        }
    }

    /// One recovery sample: the rotating-frame displacement `w = [re, im]` [m].
    pub fn sample(&mut self, w: [f64; 2]) {
        use RecoveryState::*;
        if self.state == Recovering {
            self.ramp_index += 1;
            if self.ramp_index.is_multiple_of(self.step_samples) {
                self.amplitude = (self.amplitude + self.config.force_step).min(self.config.force_limit);
                self.force_phase = self.phase_for(self.amplitude);
            }
        }
        if self.state == Failed {
            return;
        }
        if self.cycle_index < self.window_samples {
            if w[0].hypot(w[1]) > self.config.threshold {
                self.points.push(w);
            }
            self.cycle_index += 1;
            if self.cycle_index == self.window_samples {
                self.end_of_window();
            }
        } else {
            self.cycle_index += 1;
        }
        if self.cycle_index >= self.window_samples + self.gap_samples {
            self.cycle_index = 0;
            self.points.clear();
        }
    }

    fn end_of_window(&mut self) {
        use RecoveryState::*;
        let r = self.evaluate();
        if let Some((phase, sigma)) = r.phase {
            (self.last_phase, self.last_sigma) = (phase, sigma);
        }
        let contact = r.count > 0;
        self.state = match (self.state, contact) {
            (Idle | Detecting | Estimating, false) => Idle,
            (Recovered, _) => Recovered,
            (Failed, _) => Failed,
            (Idle, true) => Detecting,
            (Detecting | Estimating, true) => {
                let (phase, sigma) = r.phase.expect("points");
                if r.quadrants_ok && sigma < self.config.sigma_max {
                    self.phi_m = phase;
                    self.rub = r.fraction >= self.config.rub_fraction;
                    self.attempts += 1;
                    self.amplitude = 0.0;
                    self.ramp_index = 0;
                    self.force_phase = self.phase_for(0.0);
                    Recovering
                } else {
                    Estimating
                }
            }
            (Recovering, false) => Recovered,
            (Recovering, true) => {
                let (phase, _) = r.phase.expect("points");
                let moved = wrap(phase - self.phi_m).abs() > self.config.max_phase_change;
                let at_limit = self.amplitude >= self.config.force_limit;
                if moved || at_limit {
                    self.amplitude = 0.0;
                    if self.attempts >= self.config.max_attempts { Failed } else { Detecting }
                } else {
                    Recovering
                }
            }
        };
    }

    /// Number of f64 of a snapshot.
    pub fn state_len(&self) -> usize {
        13 + 2 * self.window_samples
    }

    pub fn save_state(&self, out: &mut [f64]) {
        out[0] = self.state as i64 as f64;
        out[1] = self.cycle_index as f64;
        out[2] = self.ramp_index as f64;
        out[3] = self.phi_m;
        out[4] = self.last_phase;
        out[5] = self.last_sigma;
        out[6] = f64::from(u8::from(self.rub));
        out[7] = self.amplitude;
        out[8] = self.force_phase;
        out[9] = f64::from(self.attempts);
        out[10] = self.points.len() as f64;
        out[11] = 0.0;
        out[12] = 0.0;
        for (k, p) in self.points.iter().enumerate() {
            out[13 + 2 * k] = p[0];
            out[14 + 2 * k] = p[1];
        }
        out[13 + 2 * self.points.len()..self.state_len()].iter_mut().for_each(|x| *x = 0.0);
    }

    pub fn restore_state(&mut self, s: &[f64]) -> Result<(), String> {
        let index = |x: f64, max: f64, what: &str| -> Result<usize, String> {
            if x >= 0.0 && x <= max && x.fract() == 0.0 { Ok(x as usize) } else { Err(format!("recovery state: {what} = {x} out of range")) }
        };
        let state = RecoveryState::from_index(index(s[0], 5.0, "state")? as i64).expect("in range");
        let cycle = index(s[1], (self.window_samples + self.gap_samples) as f64, "cycle index")?;
        let ramp = index(s[2], 9.0e15, "ramp index")?;
        let count = index(s[10], cycle.min(self.window_samples) as f64, "point count")?;
        let attempts = index(s[9], f64::from(self.config.max_attempts), "attempts")?;
        if !(s[7].is_finite() && s[7] >= 0.0 && s[7] <= self.config.force_limit && s[8].is_finite()) {
            return Err("recovery state: force amplitude or phase out of range".into());
        }
        if !s[13..13 + 2 * count].iter().all(|x| x.is_finite()) || s[3].is_infinite() || s[4].is_infinite() || s[5].is_infinite() {
            return Err("recovery state: non-finite values".into());
        }
        self.state = state;
        self.cycle_index = cycle;
        self.ramp_index = ramp;
        self.phi_m = s[3];
        self.last_phase = s[4];
        self.last_sigma = s[5];
        self.rub = s[6] != 0.0;
        self.amplitude = s[7];
        self.force_phase = s[8];
        self.attempts = attempts as u32;
        self.points.clear();
        self.points.extend((0..count).map(|k| [s[13 + 2 * k], s[14 + 2 * k]]));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_into_minus_pi_pi() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
    }

    #[test]
    fn circular_median_across_pi() {
        // Phases pi - 0.1, pi, -pi + 0.1 (= pi + 0.1): the median is pi, the spread 0.0816.
        let pts: Vec<[f64; 2]> = [PI - 0.1, PI, PI + 0.1].iter().map(|a: &f64| [a.cos(), a.sin()]).collect();
        let (m, s) = contact_phase(&pts).unwrap();
        assert!(wrap(m - PI).abs() < 1e-12, "{m}");
        assert!((s - (2.0f64 * 0.01 / 3.0).sqrt()).abs() < 1e-12, "{s}");
    }
}
