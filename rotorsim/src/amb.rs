//! Radial active magnetic bearing: one differential electromagnet pair per bearing axis
//! (thesis section 2.2, SPEC.md section 4).
//!
//! # Sign convention
//! The thesis's `F_MB` (2.5), (2.8) is the *reaction* force at the bearing: a positive `F_MB`
//! pushes the rotor in the negative direction. This module converts once, here, and returns the
//! force **on the rotor** in the positive coordinate direction. With the gap on the positive side
//! `s0 - r` and on the negative side `s0 + r`, the magnet on the positive side pulls the rotor
//! towards `+r` with `k_M i_+^2 / (s0 - r)^2`, the opposite magnet towards `-r` (2.4):
//!
//! `F = k_M [ i_+^2 / (s0 - r)^2 - i_-^2 / (s0 + r)^2 ]`, `i_+ = i0 + i_g + i_s`,
//! `i_- = i0 - i_g - i_s` (2.7).
//!
//! A positive control current therefore pulls the rotor towards `+r`, and a displacement `r > 0`
//! increases the force towards `+r` (negative stiffness, `dF/dr = +k_s > 0`).
//!
//! # Signal chain per bearing axis
//! control current `i_s` -> coil currents limited to `[0, i_max]` (amplifier) -> force law
//! (2.8) or its linearisation (2.10) -> core saturation `F_sat tanh(F / F_sat)` (2.14) ->
//! first-order low-pass `omega_cut / (s + omega_cut)` (2.13), integrated exactly. The low-pass
//! output is the bearing force, so the force depends on the filter state only.
//!
//! # Bearing axes
//! Project frame: x the rotor axis, z vertical (up), y horizontal. The pole pairs (and the
//! thesis's sensors) sit at +-45 deg to the vertical. The bearing axes (1, 2) are rotated by
//! `axis_angle` about x from the station's (z, y) axes:
//! `r_1 = cos(a) r_z + sin(a) r_y`, `r_2 = -sin(a) r_z + cos(a) r_y`. The control current of axis
//! 1 is called `i_z`, of axis 2 `i_y` (they are the z and y currents when `axis_angle = 0`). The
//! gravity-compensation current `i_g` is applied to both axes, as on the thesis rig: with
//! `axis_angle = -45 deg` axis 1 points up and to -y, axis 2 up and to +y, both lean 45 deg
//! from the vertical, and `i_g` on both lifts the rotor (resultant `sqrt(2) F_g` along +z).

use crate::filter::low_pass_step;
use std::f64::consts::PI;
use std::fmt;

/// Permeability of free space used by the thesis, `mu0 = 4 pi 1e-7` V s / (A m).
pub const MU0: f64 = 4.0e-7 * PI;

/// Which force law the bearing uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceLaw {
    /// Nonlinear differential force (2.8) with amplifier current limits.
    Nonlinear,
    /// Linearised about the centre (2.10): `F = F_g + k_i i_s + k_s r`, no current limits.
    Linearised,
}

/// Parameters of one radial bearing, SI units throughout.
#[derive(Clone, Debug, PartialEq)]
pub struct AmbParameters {
    /// Half angle between the two poles of one magnet, `alpha_M` [rad].
    pub alpha_m: f64,
    /// Pole cross-section `A_Fe` [m^2].
    pub a_fe: f64,
    /// Turns per magnet `n_c`.
    pub n_c: f64,
    /// Nominal air gap `s0` [m].
    pub s0: f64,
    /// Bias current `i0` [A].
    pub i0: f64,
    /// Gravity-compensation current `i_g` [A], applied to both bearing axes.
    pub i_g: f64,
    /// Amplifier current limit `i_max` [A]; coil currents are limited to `[0, i_max]`.
    pub i_max: f64,
    /// Core saturation force `F_sat` [N] of (2.14).
    pub f_sat: f64,
    /// Low-pass cut-off `omega_cut` [rad/s] of (2.13).
    pub omega_cut: f64,
    /// Rotation of the bearing axes from the station's (z, y) axes about x [rad].
    pub axis_angle: f64,
    pub force_law: ForceLaw,
    /// Apply the core saturation (2.14).
    pub saturate: bool,
}

impl AmbParameters {
    /// The thesis bearing, Table 2.2 (8 poles). The cut-off is the identified
    /// `omega_cut = 3000 rad/s` the thesis uses in simulation (section 3.4), not the nominal
    /// 500 Hz of the table. Axes at -45 deg: both lean 45 deg from the vertical (z up).
    pub fn thesis() -> Self {
        AmbParameters {
            alpha_m: 22.5_f64.to_radians(),
            a_fe: 13.99e-4,
            n_c: 316.0,
            s0: 1.2e-3,
            i0: 5.0,
            i_g: 0.65,
            i_max: 10.0,
            f_sat: 2000.0,
            omega_cut: 3000.0,
            axis_angle: -PI / 4.0,
            force_law: ForceLaw::Nonlinear,
            saturate: true,
        }
    }

    /// Checks the physical consistency that single-parameter ranges cannot express.
    pub fn validate(&self) -> Result<(), AmbError> {
        let positive = [
            ("a_fe", self.a_fe),
            ("n_c", self.n_c),
            ("s0", self.s0),
            ("i0", self.i0),
            ("i_max", self.i_max),
            ("f_sat", self.f_sat),
            ("omega_cut", self.omega_cut),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(AmbError::Parameter(format!("{name} = {value} must be finite and > 0")));
            }
        }
        if !(self.alpha_m.is_finite() && (0.0..PI / 2.0).contains(&self.alpha_m)) {
            return Err(AmbError::Parameter(format!(
                "alpha_M = {} rad must lie in [0, pi/2)",
                self.alpha_m
            )));
        }
        if !self.i_g.is_finite() || !self.axis_angle.is_finite() {
            return Err(AmbError::Parameter("i_g and axis_angle must be finite".into()));
        }
        // Both coils must carry current at the operating point, or the bearing is not in its
        // differential (linearisable) regime: 0 < i0 -+ i_g < i_max.
        if self.i_g.abs() >= self.i0 || self.i0 + self.i_g.abs() > self.i_max {
            return Err(AmbError::Parameter(format!(
                "operating point outside the amplifier range: need |i_g| < i0 and i0 + |i_g| <= i_max \
                 (i0 = {}, i_g = {}, i_max = {})",
                self.i0, self.i_g, self.i_max
            )));
        }
        Ok(())
    }

    /// Magnetic bearing constant `k_M = mu0 A_Fe n_c^2 cos(alpha_M) / 4` (2.6) [N m^2 / A^2].
    pub fn k_m(&self) -> f64 {
        MU0 * self.a_fe * self.n_c * self.n_c * self.alpha_m.cos() / 4.0
    }

    /// Current gain `k_i = 4 k_M i0 / s0^2` (2.11) [N/A].
    pub fn k_i(&self) -> f64 {
        4.0 * self.k_m() * self.i0 / (self.s0 * self.s0)
    }

    /// Negative-stiffness magnitude `k_s = 4 k_M (i0^2 + i_g^2) / s0^3` (2.11) [N/m];
    /// the force grows by `+k_s r` towards the displacement.
    pub fn k_s(&self) -> f64 {
        4.0 * self.k_m() * (self.i0 * self.i0 + self.i_g * self.i_g) / self.s0.powi(3)
    }

    /// Constant gravity-compensation force `F_g = 4 k_M i0 i_g / s0^2` (2.12) [N], per axis.
    pub fn f_g(&self) -> f64 {
        4.0 * self.k_m() * self.i0 * self.i_g / (self.s0 * self.s0)
    }

    /// Coil currents `(i_+, i_-)` of (2.7), limited to `[0, i_max]` by the amplifier.
    pub fn coil_currents(&self, i_s: f64) -> (f64, f64) {
        let i_plus = (self.i0 + self.i_g + i_s).clamp(0.0, self.i_max);
        let i_minus = (self.i0 - self.i_g - i_s).clamp(0.0, self.i_max);
        (i_plus, i_minus)
    }

    /// Nonlinear force on the rotor (2.8), with the amplifier limits, for control current
    /// `i_s` and displacement `r` along one bearing axis. Requires `|r| < s0`.
    pub fn nonlinear_force(&self, i_s: f64, r: f64) -> f64 {
        let (i_plus, i_minus) = self.coil_currents(i_s);
        let gap_plus = self.s0 - r;
        let gap_minus = self.s0 + r;
        self.k_m() * (i_plus * i_plus / (gap_plus * gap_plus) - i_minus * i_minus / (gap_minus * gap_minus))
    }

    /// Linearised force on the rotor (2.10): `F_g + k_i i_s + k_s r`.
    pub fn linearised_force(&self, i_s: f64, r: f64) -> f64 {
        self.f_g() + self.k_i() * i_s + self.k_s() * r
    }

    /// Static (unfiltered) force on the rotor along one bearing axis: the selected force law
    /// followed by the optional saturation (2.14).
    pub fn static_force(&self, i_s: f64, r: f64) -> Result<f64, AmbError> {
        if !(i_s.is_finite() && r.is_finite()) {
            return Err(AmbError::Input(format!("non-finite input: i_s = {i_s}, r = {r}")));
        }
        let force = match self.force_law {
            ForceLaw::Nonlinear => {
                if r.abs() >= self.s0 {
                    return Err(AmbError::Input(format!(
                        "rotor displacement {r} m along a bearing axis reaches the air gap s0 = {} m",
                        self.s0
                    )));
                }
                self.nonlinear_force(i_s, r)
            }
            ForceLaw::Linearised => self.linearised_force(i_s, r),
        };
        Ok(if self.saturate { saturation(force, self.f_sat) } else { force })
    }

    /// Rotates a station-frame (z, y) vector into the bearing axes (1, 2).
    pub fn to_bearing_axes(&self, [z, y]: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.axis_angle.sin_cos();
        [c * z + s * y, -s * z + c * y]
    }

    /// Rotates a bearing-axes (1, 2) vector back into the station frame (z, y).
    pub fn to_station_axes(&self, [a1, a2]: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.axis_angle.sin_cos();
        [c * a1 - s * a2, s * a1 + c * a2]
    }
}

/// Smooth core saturation (2.14): `F_sat tanh(F / F_sat)`.
#[inline]
pub fn saturation(force: f64, f_sat: f64) -> f64 {
    f_sat * (force / f_sat).tanh()
}

/// Why a bearing computation was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum AmbError {
    /// Inconsistent or out-of-range parameters.
    Parameter(String),
    /// Inputs outside the model's validity (rotor at the pole, non-finite values).
    Input(String),
}

impl fmt::Display for AmbError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AmbError::Parameter(m) => write!(f, "invalid bearing parameters: {m}"),
            AmbError::Input(m) => write!(f, "invalid bearing input: {m}"),
        }
    }
}

impl std::error::Error for AmbError {}

/// A bearing with its low-pass state: the filtered force along each bearing axis.
#[derive(Clone, Debug)]
pub struct Amb {
    params: AmbParameters,
    /// Low-pass states, force on the rotor along bearing axes 1 and 2 [N].
    filtered_force: [f64; 2],
}

impl Amb {
    /// Validates the parameters; the filter starts at zero force.
    pub fn new(params: AmbParameters) -> Result<Self, AmbError> {
        params.validate()?;
        Ok(Amb { params, filtered_force: [0.0; 2] })
    }

    pub fn params(&self) -> &AmbParameters {
        &self.params
    }

    /// Static force along the bearing axes for station-frame currents and displacements.
    fn target_force(&self, currents: [f64; 2], displacement: [f64; 2]) -> Result<[f64; 2], AmbError> {
        let r = self.params.to_bearing_axes(displacement);
        Ok([
            self.params.static_force(currents[0], r[0])?,
            self.params.static_force(currents[1], r[1])?,
        ])
    }

    /// Puts the filter in steady state for the given inputs (no start-up transient).
    pub fn settle(&mut self, currents: [f64; 2], displacement: [f64; 2]) -> Result<(), AmbError> {
        self.filtered_force = self.target_force(currents, displacement)?;
        Ok(())
    }

    /// Advances the filter by `h` with the inputs held constant over the step, exactly.
    /// On error the state is unchanged.
    pub fn step(&mut self, currents: [f64; 2], displacement: [f64; 2], h: f64) -> Result<(), AmbError> {
        let target = self.target_force(currents, displacement)?;
        let w = self.params.omega_cut;
        self.filtered_force = [
            low_pass_step(self.filtered_force[0], target[0], w, h),
            low_pass_step(self.filtered_force[1], target[1], w, h),
        ];
        crate::linalg::flush_tiny(&mut self.filtered_force);
        Ok(())
    }

    /// Force on the rotor in the station frame, `[F_z, F_y]` [N].
    pub fn force_on_rotor(&self) -> [f64; 2] {
        self.params.to_station_axes(self.filtered_force)
    }

    /// Low-pass states (bearing axes), for saving and restoring.
    pub fn state(&self) -> [f64; 2] {
        self.filtered_force
    }

    pub fn set_state(&mut self, state: [f64; 2]) -> Result<(), AmbError> {
        if !state.iter().all(|x| x.is_finite()) {
            return Err(AmbError::Input(format!("non-finite bearing state {state:?}")));
        }
        self.filtered_force = state;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear_unsaturated() -> AmbParameters {
        AmbParameters { force_law: ForceLaw::Linearised, saturate: false, axis_angle: 0.0, ..AmbParameters::thesis() }
    }

    /// Reference: the thesis's own numbers (SPEC section 4), computed from the geometry of
    /// Table 2.2. Tolerances are the rounding of the quoted values (3 significant digits).
    #[test]
    fn thesis_bearing_constants_from_geometry() {
        let p = AmbParameters::thesis();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(p.k_m(), 4.05e-5) < 2e-3, "k_M = {}", p.k_m());
        assert!(rel(p.k_i(), 563.0) < 1e-3, "k_i = {}", p.k_i());
        assert!(rel(p.k_s(), 2.39e6) < 2e-3, "k_s = {}", p.k_s());
        assert!(rel(p.f_g(), 366.0) < 2e-3, "F_g = {}", p.f_g());
    }

    /// Reference: central finite differences of the nonlinear force (2.8) at the operating
    /// point. The FD truncation error is O(h^2 F''') ~ 1e-9 relative at h = 1e-4 i0 / 1e-4 s0,
    /// far below the 1e-6 asked for.
    #[test]
    fn linearised_gains_equal_finite_differences_of_the_nonlinear_force() {
        let p = AmbParameters::thesis();
        let di = 1e-4 * p.i0;
        let dr = 1e-4 * p.s0;
        let k_i_fd = (p.nonlinear_force(di, 0.0) - p.nonlinear_force(-di, 0.0)) / (2.0 * di);
        let k_s_fd = (p.nonlinear_force(0.0, dr) - p.nonlinear_force(0.0, -dr)) / (2.0 * dr);
        assert!(((k_i_fd - p.k_i()) / p.k_i()).abs() < 1e-6, "{k_i_fd} vs {}", p.k_i());
        assert!(((k_s_fd - p.k_s()) / p.k_s()).abs() < 1e-6, "{k_s_fd} vs {}", p.k_s());
        assert!(((p.nonlinear_force(0.0, 0.0) - p.f_g()) / p.f_g()).abs() < 1e-12);
        // And the linearised law reproduces the same tangent exactly.
        let lin = linear_unsaturated();
        assert_eq!(lin.linearised_force(0.0, 0.0), p.f_g());
    }

    /// Sign convention (SPEC 4): positive current pulls the rotor towards +r, a displacement
    /// towards +r increases the force towards +r (negative stiffness).
    #[test]
    fn force_signs_follow_the_on_rotor_convention() {
        let p = AmbParameters { i_g: 0.0, ..AmbParameters::thesis() };
        assert_eq!(p.nonlinear_force(0.0, 0.0), 0.0);
        assert!(p.nonlinear_force(1.0, 0.0) > 0.0);
        assert!(p.nonlinear_force(-1.0, 0.0) < 0.0);
        assert!(p.nonlinear_force(0.0, 1e-4) > 0.0);
        assert!(p.nonlinear_force(0.0, -1e-4) < 0.0);
    }

    /// Amplifier limits: beyond i_s = i_max - i0 - i_g the positive coil is at i_max and the
    /// negative coil is at 0, so the force stops growing. Exactly at the edge both limits are
    /// reached together (i0 = 5 A, i_max = 10 A, i_g = 0 gives the edge at i_s = 5 A).
    #[test]
    fn coil_currents_are_limited_to_the_amplifier_range() {
        let p = AmbParameters { i_g: 0.0, saturate: false, ..AmbParameters::thesis() };
        let edge = p.i_max - p.i0;
        assert_eq!(p.coil_currents(edge), (p.i_max, 0.0));
        assert_eq!(p.coil_currents(edge + 3.0), (p.i_max, 0.0));
        assert_eq!(p.coil_currents(-edge - 3.0), (0.0, p.i_max));
        let at_edge = p.nonlinear_force(edge, 0.0);
        assert_eq!(p.nonlinear_force(edge + 1.0, 0.0), at_edge);
        assert_eq!(p.nonlinear_force(1e3, 0.0), at_edge);
        // Maximum force of one magnet: k_M i_max^2 / s0^2.
        let f_max = p.k_m() * p.i_max * p.i_max / (p.s0 * p.s0);
        assert!((at_edge - f_max).abs() < 1e-9 * f_max);
        // Just inside the edge the force is still increasing.
        assert!(p.nonlinear_force(edge - 1e-3, 0.0) < at_edge);
    }

    /// Saturation (2.14): identity to first order for |F| << F_sat, odd, strictly below F_sat,
    /// and tanh(1) F_sat at F = F_sat.
    #[test]
    fn saturation_is_a_smooth_odd_limiter() {
        let f_sat = 2000.0;
        assert!((saturation(1.0, f_sat) - 1.0).abs() < 1e-7);
        assert_eq!(saturation(-500.0, f_sat), -saturation(500.0, f_sat));
        assert!((saturation(f_sat, f_sat) - f_sat * 1.0_f64.tanh()).abs() < 1e-9);
        assert!(saturation(1e9, f_sat) <= f_sat);
        assert!(saturation(1e4, f_sat) < f_sat && saturation(1e4, f_sat) > 0.999 * f_sat);
        let p = AmbParameters::thesis();
        // The thesis bearing can exceed F_sat at full current: the limiter must bite.
        let raw = p.nonlinear_force(10.0, 0.0);
        assert!(raw > f_sat);
        assert!(p.static_force(10.0, 0.0).unwrap() < f_sat);
    }

    #[test]
    fn rotor_at_the_pole_is_refused() {
        let p = AmbParameters::thesis();
        assert!(p.static_force(0.0, p.s0).is_err());
        assert!(p.static_force(0.0, -p.s0).is_err());
        assert!(p.static_force(0.0, 0.999 * p.s0).is_ok());
        assert!(p.static_force(f64::NAN, 0.0).is_err());
        // The linearised law has no gap singularity.
        assert!(linear_unsaturated().static_force(0.0, 2.0 * p.s0).is_ok());
    }

    #[test]
    fn invalid_parameters_are_rejected_with_the_reason() {
        let bad = AmbParameters { i_g: 6.0, ..AmbParameters::thesis() };
        let err = Amb::new(bad).unwrap_err().to_string();
        assert!(err.contains("i_g"), "{err}");
        let bad = AmbParameters { s0: 0.0, ..AmbParameters::thesis() };
        assert!(Amb::new(bad).unwrap_err().to_string().contains("s0"));
    }

    /// Axis rotation: a force along bearing axis 1 at 45 deg appears equally on z and y;
    /// the two rotations are inverse; magnitudes are preserved.
    #[test]
    fn axis_rotation_is_orthonormal() {
        let p = AmbParameters { axis_angle: PI / 4.0, ..AmbParameters::thesis() };
        let v = p.to_station_axes([1.0, 0.0]);
        assert!((v[0] - v[1]).abs() < 1e-15 && (v[0] - 0.5_f64.sqrt()).abs() < 1e-15);
        let w = p.to_bearing_axes(p.to_station_axes([0.3, -0.7]));
        assert!((w[0] - 0.3).abs() < 1e-15 && (w[1] + 0.7).abs() < 1e-15);
    }

    /// Thesis rig orientation: with the axes at -45 deg, gravity compensation on both axes adds
    /// up to sqrt(2) F_g straight up (+z) and nothing sideways.
    #[test]
    fn gravity_compensation_lifts_the_rotor_vertically() {
        let mut amb = Amb::new(AmbParameters { saturate: false, ..AmbParameters::thesis() }).unwrap();
        amb.settle([0.0, 0.0], [0.0, 0.0]).unwrap();
        let [fz, fy] = amb.force_on_rotor();
        let f_g = amb.params().f_g();
        assert!((fz - 2.0_f64.sqrt() * f_g).abs() < 1e-9 * f_g, "{fz}");
        assert!(fy.abs() < 1e-9 * f_g, "{fy}");
        // 518 N per bearing against ~490 N of rotor weight per bearing (100 kg on two).
        assert!((fz - 518.0).abs() < 1.0);
    }

    /// Step response of the filtered force: from rest, a current step on the linearised,
    /// unsaturated bearing gives F_g + k_i i (1 - exp(-omega_cut t)) at every step end.
    #[test]
    fn filtered_force_follows_the_first_order_step_response() {
        let p = linear_unsaturated();
        let (k_i, f_g, w) = (p.k_i(), p.f_g(), p.omega_cut);
        let mut amb = Amb::new(p).unwrap();
        amb.settle([0.0, 0.0], [0.0, 0.0]).unwrap();
        let h = 1e-4;
        for n in 1..=50 {
            amb.step([1.0, 0.0], [0.0, 0.0], h).unwrap();
            let t = n as f64 * h;
            let exact = f_g + k_i * (-(-w * t).exp_m1());
            let f = amb.force_on_rotor();
            assert!((f[0] - exact).abs() < 1e-12 * k_i, "{} vs {exact}", f[0]);
            assert!((f[1] - f_g).abs() < 1e-12 * k_i);
        }
    }

    #[test]
    fn failed_step_keeps_the_state() {
        let mut amb = Amb::new(AmbParameters::thesis()).unwrap();
        amb.step([1.0, 1.0], [0.0, 0.0], 1e-3).unwrap();
        let before = amb.state();
        assert!(amb.step([0.0, 0.0], [2e-3, 0.0], 1e-3).is_err());
        assert_eq!(amb.state(), before);
    }
}
