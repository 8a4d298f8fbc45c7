//! Auxiliary (retainer) bearing contact: the force between the journal and a rigid bearing
//! ring with a radial clearance (thesis section 2.2.4, SPEC.md section 6).
//!
//! # Geometry and sign convention
//! Displacements `r = (r_z, r_y)` and velocities `v = (v_z, v_y)` are those of the journal
//! centre relative to the housing (z vertical, up). The bearing centre sits at `r^AJ` (an
//! eccentric or offset ring), fixed to the housing, so its velocity is zero. With
//! `d = r - r^AJ`, `delta_r = |d|` and the contact angle (2.18) `theta_c = atan2(d_y, d_z)`, the
//! outward normal is `n = (cos theta_c, sin theta_c)` and the tangent `t = (-sin theta_c,
//! cos theta_c)` (pointing from z towards y, the sense of positive `Omega`, the forward whirl
//! sense of `w = q_z + j q_y`). Contact when `delta_r > s_c`; penetration `u = delta_r - s_c`,
//! penetration rate `u' = v . n`.
//!
//! Slip velocity (2.19): the journal surface point at the contact moves along `t` with
//! `v_rel = R_s Omega + v . t = R_s Omega - v_z sin theta_c + v_y cos theta_c`.
//!
//! The thesis's (2.20), (2.21) give the force **from the rotor on the bearing**,
//! `F_bearing = F_cr n + F_ct t` with `F_ct = mu F_cr sgn(v_rel)`: the journal presses outwards
//! and drags the ring along its slip. The rotor gets the reaction, converted once, here:
//! `F_rotor = -(F_cr n + F_ct t)`, i.e.
//! `F_z = -F_cr cos theta_c + F_ct sin theta_c`, `F_y = -F_cr sin theta_c - F_ct cos theta_c`.
//!
//! # Radial force laws
//! - [`RadialLaw::KeoghCole`]: the implicit line-contact relation (2.17) of Keogh and Cole,
//!   `u = (2 F (1 - nu^2) / (pi E l)) [ln(2 pi E s_c l / (F (1 - nu^2))) - 1]`, solved for `F` by
//!   a safeguarded Newton iteration ([`KeoghCole::force`], [`keogh_cole_exponent`]). The OCR of (2.17) is garbled; this
//!   is the form it shows, and it follows from Johnson's (*Contact Mechanics*, 1985, eq. 5.36)
//!   approach of two elastic cylinders of one material, `u = (F (1-nu^2)/(pi E l)) (2 ln(4 R_1/b)
//!   + 2 ln(4 R_2/b) - 2)`, with the Hertz half-width `b^2 = 8 F R_eff (1-nu^2)/(pi E l)` and the
//!   conforming radii `R_1 = R_s`, `R_2 = R_s + s_c`, `R_eff = R_1 R_2 / s_c`: then
//!   `16 R_1 R_2 / b^2 = 2 pi E s_c l / (F (1-nu^2))` and the journal radius drops out.
//! - [`RadialLaw::Linear`]: penalty `F = k u`.
//! - [`RadialLaw::HuntCrossley`]: penalty `F = k u^n` (n = 3/2 for Hertzian point contact).
//!
//! # Damping
//! Every law takes a hysteretic (Hunt-Crossley) factor and a viscous term:
//! `F_cr = max(0, F_el(u) (1 + alpha_c u') + d_c u')`. The clamp keeps the ring from pulling the
//! journal (no adhesion). `alpha_c` is designed from a coefficient of restitution `beta` at an
//! impact speed `v_impact` by [`hysteretic_damping_for_restitution`]; `d_c` (for the linear law)
//! from `beta`, `k` and the impacting mass by [`viscous_damping_for_restitution`].
//!
//! # Friction regularisation
//! `sgn(v_rel)` of (2.20) is replaced by `tanh(v_rel / v_eps)`: a discontinuous force cannot be
//! integrated or exchanged between FMUs. Below `|v_rel| ~ v_eps` friction acts as a viscous
//! damper `mu F_cr / v_eps` along `t`; above `3 v_eps` it is within 1 % of Coulomb. The slip in
//! contact is dominated by `R_s Omega` (0.025 m * 150 rad/s ~ 4 m/s at the thesis speeds), so
//! `v_eps = 0.01 m/s` changes nothing there, while the tangential damping it creates near rest
//! (`mu F_cr / v_eps` = 15 kN s/m at 1 kN) stays well below the radial contact stiffness in
//! its demand on the step size (see docs/CONTACT.md).

use std::f64::consts::PI;
use std::fmt;

/// Radial force law of the contact (the elastic part `F_el(u)` of the radial force).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RadialLaw {
    /// Keogh and Cole line contact (2.17): bearing Young's modulus `E` [Pa], Poisson's ratio
    /// `nu`, contact length `l_AJ` [m].
    KeoghCole { e_modulus: f64, poisson: f64, length: f64 },
    /// Linear penalty `F = k u`, stiffness [N/m].
    Linear { stiffness: f64 },
    /// Hunt-Crossley penalty `F = k u^n`, `k` [N/m^n], exponent `n >= 1`.
    HuntCrossley { stiffness: f64, exponent: f64 },
}

/// Parameters of one auxiliary bearing, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParameters {
    /// Radial clearance `s_c` [m]: bearing radius minus journal radius.
    pub clearance: f64,
    /// Bearing centre `(r_z^AJ, r_y^AJ)` relative to the housing datum [m].
    pub centre: [f64; 2],
    /// Journal radius `R_s` [m] of (2.19).
    pub journal_radius: f64,
    /// Coulomb friction coefficient `mu` of (2.20).
    pub mu: f64,
    /// Friction regularisation speed `v_eps` [m/s]: `sgn(v) -> tanh(v / v_eps)`.
    pub v_eps: f64,
    pub law: RadialLaw,
    /// Hysteretic damping `alpha_c` [s/m]: `F_el (1 + alpha_c u')`.
    pub alpha_c: f64,
    /// Viscous damping `d_c` [N s/m]: `+ d_c u'`.
    pub d_c: f64,
}

/// Steel (the thesis's shaft steel, E = 206.4 GPa, Table 2.1) for journal and ring alike:
/// (2.17) takes one E and nu for both bodies. The thesis gives no bearing material.
pub const STEEL_E: f64 = 206.4e9;
pub const STEEL_NU: f64 = 0.3;
/// Contact (ring) length `l_AJ`: not in the thesis; 20 mm, a typical narrow retainer ring.
pub const DEFAULT_CONTACT_LENGTH: f64 = 0.02;
/// Journal radius: the rig's 50 mm shaft (thesis 2.1).
pub const DEFAULT_JOURNAL_RADIUS: f64 = 0.025;
/// Restitution of the thesis's contact analysis (chapter 4, beta = 0.98).
pub const THESIS_RESTITUTION: f64 = 0.98;
/// Impact speed at which `alpha_c` realises `beta`: orbits near the clearance at the thesis
/// speeds move at `Omega s_c ~ 0.1-0.25 m/s`, of which the normal component at impact is a part.
pub const DEFAULT_IMPACT_SPEED: f64 = 0.1;
/// Friction regularisation speed (module docs).
pub const DEFAULT_V_EPS: f64 = 0.01;

impl ContactParameters {
    /// Common defaults: Keogh-Cole law on steel, `beta = 0.98` at 0.1 m/s, `mu = 0.15`.
    fn with_clearance(clearance: f64) -> Self {
        ContactParameters {
            clearance,
            centre: [0.0, 0.0],
            journal_radius: DEFAULT_JOURNAL_RADIUS,
            mu: 0.15,
            v_eps: DEFAULT_V_EPS,
            law: RadialLaw::KeoghCole { e_modulus: STEEL_E, poisson: STEEL_NU, length: DEFAULT_CONTACT_LENGTH },
            alpha_c: hysteretic_damping_for_restitution(THESIS_RESTITUTION, DEFAULT_IMPACT_SPEED),
            d_c: 0.0,
        }
    }

    /// The rig's non-driven-end auxiliary bearing at node 15: `s_c = 0.825 mm`, `mu = 0.15`,
    /// `beta = 0.98` (thesis 4.5).
    pub fn rig_nde() -> Self {
        Self::with_clearance(0.825e-3)
    }

    /// The disk system of thesis 4.3: `s_c = 0.8 mm`, `mu = 0.15`, `beta = 0.98`.
    pub fn disk() -> Self {
        Self::with_clearance(0.8e-3)
    }

    /// Checks every parameter; the error names the field and its value.
    pub fn validate(&self) -> Result<(), ContactError> {
        let bad = |field: &str, value: f64, need: &str| Err(ContactError::Parameter(format!("{field} = {value}: {need}")));
        let positive = |field: &str, value: f64| if value.is_finite() && value > 0.0 { Ok(()) } else { bad(field, value, "must be finite and > 0") };
        let non_negative =
            |field: &str, value: f64| if value.is_finite() && value >= 0.0 { Ok(()) } else { bad(field, value, "must be finite and >= 0") };
        positive("clearance", self.clearance)?;
        positive("R_s", self.journal_radius)?;
        positive("v_eps", self.v_eps)?;
        non_negative("mu", self.mu)?;
        non_negative("alpha_c", self.alpha_c)?;
        non_negative("d_c", self.d_c)?;
        for (field, value) in [("rz_AJ", self.centre[0]), ("ry_AJ", self.centre[1])] {
            if !value.is_finite() {
                return bad(field, value, "must be finite");
            }
        }
        match self.law {
            RadialLaw::KeoghCole { e_modulus, poisson, length } => {
                positive("E", e_modulus)?;
                positive("l_AJ", length)?;
                if !(poisson.is_finite() && (-1.0..0.5).contains(&poisson)) {
                    return bad("nu", poisson, "must lie in [-1, 0.5)");
                }
            }
            RadialLaw::Linear { stiffness } => positive("k_c", stiffness)?,
            RadialLaw::HuntCrossley { stiffness, exponent } => {
                positive("k_c", stiffness)?;
                if !(exponent.is_finite() && exponent >= 1.0) {
                    return bad("n_c", exponent, "must be finite and >= 1");
                }
            }
        }
        Ok(())
    }
}

/// Why a contact computation was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactError {
    Parameter(String),
    /// Non-finite inputs.
    Input(String),
}

impl fmt::Display for ContactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContactError::Parameter(m) => write!(f, "invalid contact parameters: {m}"),
            ContactError::Input(m) => write!(f, "invalid contact input: {m}"),
        }
    }
}

impl std::error::Error for ContactError {}

/// The contact state at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Force on the rotor `(F_z, F_y)` [N] (the negated (2.21)).
    pub on_rotor: [f64; 2],
    /// Radial force `F_cr >= 0` [N], elastic part with damping.
    pub radial: f64,
    /// Friction force on the bearing along `t`, `F_ct` of (2.20) [N].
    pub friction: f64,
    /// `delta_r > s_c`.
    pub in_contact: bool,
    /// Penetration `u = delta_r - s_c` [m] (negative: free gap).
    pub penetration: f64,
    /// Contact angle `theta_c` (2.18) [rad].
    pub angle: f64,
    /// Slip velocity `v_rel` (2.19) [m/s].
    pub slip_velocity: f64,
}

/// The position-dependent part of a contact evaluation ([`Contact::geometry`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactGeometry {
    /// `u = delta_r - s_c` [m].
    pub penetration: f64,
    /// `theta_c` (2.18) [rad] and its sine and cosine.
    pub angle: f64,
    pub sin: f64,
    pub cos: f64,
    /// `F_el(u)` [N] and `dF_el/du` [N/m] (zero out of contact).
    pub elastic: f64,
    pub stiffness: f64,
}

/// Keogh-Cole constants: compliance scale `c = 2 (1 - nu^2) / (pi E l)` [m/N] and the force
/// scale `A = 2 pi E s_c l / (1 - nu^2) = 4 s_c / c` [N], so that (2.17) reads
/// `u = c F (ln(A / F) - 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeoghCole {
    pub compliance: f64,
    pub force_scale: f64,
}

impl KeoghCole {
    pub fn new(e_modulus: f64, poisson: f64, length: f64, clearance: f64) -> Self {
        let compliance = 2.0 * (1.0 - poisson * poisson) / (PI * e_modulus * length);
        KeoghCole { compliance, force_scale: 4.0 * clearance / compliance }
    }

    /// Largest penetration (2.17) can describe, `4 s_c / e^2 = c A / e^2` (~0.54 s_c), where
    /// `du/dF = c (ln(A/F) - 2)` vanishes, at the force `A / e^2`.
    pub fn penetration_limit(&self) -> f64 {
        self.compliance * self.force_scale * (-2.0f64).exp()
    }

    /// Penetration of (2.17) at force `F` (the explicit direction, for references and tests).
    pub fn penetration(&self, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        self.compliance * force * ((self.force_scale / force).ln() - 1.0)
    }

    /// Radial force for penetration `u`: the Newton solution [`keogh_cole_exponent`] on the valid range; beyond
    /// [`penetration_limit`](Self::penetration_limit), where (2.17) has no solution (and the
    /// bodies would long have yielded), continued linearly with the secant stiffness `1/c` of the
    /// limit point so the force stays continuous and monotone.
    pub fn force(&self, penetration: f64) -> f64 {
        let limit = self.penetration_limit();
        if penetration <= 0.0 {
            0.0
        } else if penetration < limit {
            self.force_scale * (-keogh_cole_exponent(penetration / (self.compliance * self.force_scale))).exp()
        } else {
            self.force_scale * (-2.0f64).exp() + (penetration - limit) / self.compliance
        }
    }

    /// Contact stiffness `dF/du = 1 / (c (ln(A/F) - 2))` at penetration `u` (zero at onset).
    pub fn stiffness(&self, penetration: f64) -> f64 {
        self.force_and_stiffness(penetration).1
    }

    /// [`force`](Self::force) and [`stiffness`](Self::stiffness) from one Newton solution: with
    /// `F = A e^-L`, `ln(A/F) = L`.
    pub fn force_and_stiffness(&self, penetration: f64) -> (f64, f64) {
        let limit = self.penetration_limit();
        if penetration <= 0.0 {
            (0.0, 0.0)
        } else if penetration < limit {
            let exponent = keogh_cole_exponent(penetration / (self.compliance * self.force_scale));
            (self.force_scale * (-exponent).exp(), 1.0 / (self.compliance * (exponent - 2.0)))
        } else {
            (self.force(penetration), 1.0 / self.compliance)
        }
    }
}

/// Solves (2.17) in the scaled form `t = x (ln(1/x) - 1)`, `t = u / (c A) = u / (4 s_c)` in
/// `(0, e^-2)`, `x = F / A = e^-L`, for the exponent `L > 2`:
/// `g(L) = ln(L - 1) - L - ln t = 0`.
///
/// `g` is strictly decreasing and concave on `(2, inf)`, `g(2) >= 0` and `g(2 - 2 ln t) < 0`
/// (because `ln y <= y/2`), so the root is bracketed. Newton from the right of the root
/// converges monotonically (concave, decreasing); a Newton iterate that leaves the current
/// bracket is replaced by bisection, so the iteration never diverges, also near `L = 2` where
/// `g'` vanishes. Working in `L` keeps full relative precision in `F = A e^-L` for any small `t`.
pub fn keogh_cole_exponent(t: f64) -> f64 {
    debug_assert!(t > 0.0 && t < (-2.0f64).exp());
    let log_t = t.ln();
    let (mut lo, mut hi) = (2.0, 2.0 - 2.0 * log_t);
    // Asymptotic start L0 = T + ln(T - 1), T = ln(1/t) (the W_-1 expansion): there
    // g(L0) = ln(1 + ln(T - 1)/(T - 1)) >= 0, just left of the root; the first Newton step lands
    // on the right, from where the iteration converges monotonically.
    let mut l = (-log_t + (-log_t - 1.0).max(1.0).ln()).clamp(lo, hi);
    for _ in 0..200 {
        let g = (l - 1.0).ln() - l - log_t;
        if g > 0.0 {
            lo = l;
        } else {
            hi = l;
        }
        if g == 0.0 {
            return l;
        }
        let slope = 1.0 / (l - 1.0) - 1.0;
        let newton = l - g / slope;
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - l).abs() <= 2.0 * f64::EPSILON * l || hi - lo <= 2.0 * f64::EPSILON * hi {
            return next;
        }
        l = next;
    }
    l
}

/// `alpha_c` [s/m] giving exactly the restitution `beta` at impact speed `v_impact`, for any
/// elastic law `F_el(u)`. With `m u'' = -F_el(u) (1 + alpha u')` the energy equation separates:
/// `m u' du' / (1 + alpha u') = -dV`, `V(u) = int F_el du`. Over one impact `V` returns to zero,
/// so `int_{-beta v0}^{v0} x / (1 + alpha x) dx = 0`, i.e. with `a = alpha v0`:
/// `ln((1 + a) / (1 - beta a)) = (1 + beta) a`, whatever `F_el` is (the law only sets the
/// contact duration). Solved by bisection on `a in (0, 1/beta)`. To first order
/// `a = 3 (1 - beta) / 2`, Hunt and Crossley's (1975) `e = 1 - (2/3) alpha v0`; at `beta = 0.98`
/// the first-order value would miss `beta` by 4e-4. `1 + alpha u'` stays positive (the clamp
/// never acts) because the rebound speed `beta v0 < 1/alpha`.
pub fn hysteretic_damping_for_restitution(beta: f64, v_impact: f64) -> f64 {
    let excess = |a: f64| (a.ln_1p() - (-beta * a).ln_1p()) - (1.0 + beta) * a;
    // excess < 0 on (0, root), > 0 on (root, 1/beta), where it grows to +inf.
    let (mut lo, mut hi) = (0.0, (1.0 - 1e-12) / beta);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi) / v_impact
}

/// Exact restitution of a linear spring-dashpot contact `F = max(0, k u + d u')` with damping
/// ratio `zeta = d / (2 sqrt(k m)) < 1`. The journal leaves when the force (not the penetration)
/// returns to zero, at `omega_d t = theta_s = pi - atan2(2 zeta s, 1 - 2 zeta^2)`, `s =
/// sqrt(1 - zeta^2)`, so `e = exp(-zeta theta_s / s) |cos theta_s - zeta/s sin theta_s|`
/// (Schwager and Poeschel, Granular Matter 2007), not the textbook `exp(-zeta pi / s)`.
pub fn linear_dashpot_restitution(zeta: f64) -> f64 {
    let s = (1.0 - zeta * zeta).sqrt();
    let theta = PI - (2.0 * zeta * s).atan2(1.0 - 2.0 * zeta * zeta);
    (-zeta * theta / s).exp() * (theta.cos() - zeta / s * theta.sin()).abs()
}

/// Viscous `d_c` [N s/m] for which a mass `m` hitting a linear penalty `k` rebounds with
/// restitution `beta` (independent of the impact speed): inverts
/// [`linear_dashpot_restitution`], decreasing in `zeta`, by bisection on `zeta in (0, 1)`.
pub fn viscous_damping_for_restitution(beta: f64, stiffness: f64, mass: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-12);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if linear_dashpot_restitution(mid) > beta {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    2.0 * 0.5 * (lo + hi) * (stiffness * mass).sqrt()
}

/// One auxiliary bearing: validated parameters and the precomputed law constants.
#[derive(Clone, Debug)]
pub struct Contact {
    params: ContactParameters,
    keogh_cole: Option<KeoghCole>,
}

impl Contact {
    pub fn new(params: ContactParameters) -> Result<Self, ContactError> {
        params.validate()?;
        let keogh_cole = match params.law {
            RadialLaw::KeoghCole { e_modulus, poisson, length } => Some(KeoghCole::new(e_modulus, poisson, length, params.clearance)),
            _ => None,
        };
        Ok(Contact { params, keogh_cole })
    }

    pub fn parameters(&self) -> &ContactParameters {
        &self.params
    }

    /// Elastic radial force `F_el(u)` (zero for `u <= 0`).
    pub fn elastic_force(&self, penetration: f64) -> f64 {
        if penetration <= 0.0 {
            return 0.0;
        }
        match self.params.law {
            RadialLaw::KeoghCole { .. } => self.keogh_cole.expect("set in new").force(penetration),
            RadialLaw::Linear { stiffness } => stiffness * penetration,
            RadialLaw::HuntCrossley { stiffness, exponent } => stiffness * penetration.powf(exponent),
        }
    }

    /// `(F_el(u), dF_el/du)` together (one Newton solution for Keogh-Cole).
    pub fn elastic_force_and_stiffness(&self, penetration: f64) -> (f64, f64) {
        if penetration <= 0.0 {
            return (0.0, 0.0);
        }
        match self.params.law {
            RadialLaw::KeoghCole { .. } => self.keogh_cole.expect("set in new").force_and_stiffness(penetration),
            _ => (self.elastic_force(penetration), self.stiffness(penetration)),
        }
    }

    /// Elastic contact stiffness `dF_el/du` at penetration `u`.
    pub fn stiffness(&self, penetration: f64) -> f64 {
        if penetration <= 0.0 {
            return 0.0;
        }
        match self.params.law {
            RadialLaw::KeoghCole { .. } => self.keogh_cole.expect("set in new").stiffness(penetration),
            RadialLaw::Linear { stiffness } => stiffness,
            RadialLaw::HuntCrossley { stiffness, exponent } => stiffness * exponent * penetration.powf(exponent - 1.0),
        }
    }

    /// Radial force with damping, `max(0, F_el (1 + alpha_c u') + d_c u')`, zero out of contact.
    pub fn radial_force(&self, penetration: f64, penetration_rate: f64) -> f64 {
        if penetration <= 0.0 {
            return 0.0;
        }
        self.damped(self.elastic_force(penetration), penetration_rate)
    }

    /// `max(0, F_el (1 + alpha_c u') + d_c u')` for a given elastic force; the clamp forbids
    /// adhesion.
    fn damped(&self, elastic: f64, penetration_rate: f64) -> f64 {
        let p = &self.params;
        (elastic * (1.0 + p.alpha_c * penetration_rate) + p.d_c * penetration_rate).max(0.0)
    }

    /// The contact force for the journal at `r` moving with `v` (relative to the housing) and
    /// spinning at `omega`: (2.18)-(2.21), negated to the force on the rotor (module docs).
    pub fn force(&self, r: [f64; 2], v: [f64; 2], omega: f64) -> Result<ContactForce, ContactError> {
        if !(r.iter().chain(&v).all(|x| x.is_finite()) && omega.is_finite()) {
            return Err(ContactError::Input(format!("non-finite input: r = {r:?}, v = {v:?}, Omega = {omega}")));
        }
        Ok(self.force_at(&self.geometry(r), v, omega))
    }

    /// What the force depends on through the position `r` only: (2.18), the penetration and the
    /// elastic force and stiffness there (an implicit kick evaluates the force at one position
    /// for several velocities). `r` must be finite.
    pub fn geometry(&self, r: [f64; 2]) -> ContactGeometry {
        let p = &self.params;
        let d = [r[0] - p.centre[0], r[1] - p.centre[1]];
        let angle = d[1].atan2(d[0]); // (2.18)
        let (sin, cos) = angle.sin_cos();
        let penetration = d[0].hypot(d[1]) - p.clearance;
        let (elastic, stiffness) = self.elastic_force_and_stiffness(penetration);
        ContactGeometry { penetration, angle, sin, cos, elastic, stiffness }
    }

    /// The force at `geometry` for the velocity `v` (finite) and spin `omega`.
    pub fn force_at(&self, geometry: &ContactGeometry, v: [f64; 2], omega: f64) -> ContactForce {
        let p = &self.params;
        let ContactGeometry { penetration, angle, sin, cos, elastic, .. } = *geometry;
        let slip_velocity = p.journal_radius * omega - v[0] * sin + v[1] * cos; // (2.19)
        let mut out = ContactForce { penetration, angle, slip_velocity, ..ContactForce::default() };
        if penetration <= 0.0 {
            return out;
        }
        let radial = self.damped(elastic, v[0] * cos + v[1] * sin);
        let friction = p.mu * radial * (slip_velocity / p.v_eps).tanh(); // (2.20), regularised
        out.in_contact = true;
        out.radial = radial;
        out.friction = friction;
        // (2.21) is the force on the bearing; the rotor gets minus it.
        out.on_rotor = [-(radial * cos - friction * sin), -(friction * cos + radial * sin)];
        out
    }
}
