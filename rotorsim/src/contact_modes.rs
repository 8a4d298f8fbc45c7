//! Periodic rotor-stator contact modes (thesis chapter 4, SPEC.md section 9).
//!
//! # Derivation (our notation; the thesis's OCR is garbled, so each step is re-derived)
//! **Complex stationary frame.** For an isotropic rotor the z- and y-plane blocks of the real
//! model are equal and the cross blocks skew (`X_yy = X_zz`, `X_yz = -X_zy`); with
//! `q = q_z + j q_y` (per node `r_z + j r_y` and `psi_z + j psi_y`, the model's DOFs) the real
//! rows `z + j y` give `M q'' + B q' + K q = f_z + j f_y` with `X = X_zz - j X_zy`
//! (`B = C + Omega G`, `K = K_s + eta_v Omega K_c`). The thesis's (4.2) redefinition of
//! `q_y` (negative rotations about z) is this same sign choice; its (4.21) (no backward
//! component for isotropic systems) holds identically here.
//!
//! **Rotating frame (4.5), (4.11)-(4.12).** `q = w e^{j(Omega t + psi)}` gives
//! `q' = (w' + j Omega w) e^{..}`, `q'' = (w'' + 2j Omega w' - Omega^2 w) e^{..}`, hence
//! `M_w = M`, `B_w = B + 2j Omega M`, `K_w = K + j Omega B - Omega^2 M`. The unbalance force
//! `F_d e^{j Omega t}` (`F_d = m eps Omega^2 e^{j eps_phase}`, `f_z + j f_y`, see
//! [`crate::rotor::RotorModel::unbalance_phasor`]) becomes the static `R_d F_d e^{-j psi}`.
//!
//! **Impacts (4.13)-(4.14).** `psi` is chosen so that every impact happens at the real point
//! `w_c(k T_c) = s_c`. The normal there is the real axis; the impulse on the rotor is `-p`
//! (inwards) plus the Coulomb friction `-j mu p` against the surface speed `R_s Omega > 0`
//! (SPEC 6, (2.19)-(2.21)): `F_c = -(1 + j mu) p sum_k delta(t - k T_c)` (rotating frame).
//!
//! **Periodic solution (4.15)-(4.18).** With `sum_k delta(t - kT) = (1/T) sum_i e^{j i w_c t}`
//! the harmonic `i` of the response is `p Y_i`, `Y_i = -(1 + j mu)/T_c (K_w + j i w_c B_w -
//! i^2 w_c^2 M_w)^{-1} R_c`. The sums over `i` are evaluated in closed form: with the
//! first-order form `x' = A x + b u`, `b = [0; M^{-1} R_c]`, and `A = V Lambda V^{-1}`,
//! `sum_i (j i w_c - A)^{-1} b = V diag(-(T/2) coth(lambda T/2)) V^{-1} b` (symmetric sum; from
//! `pi cot(pi z) = sum_i 1/(z - i)`). Its velocity part is the Fourier series at `t = 0`, which
//! converges to the mean `(w'(0-) + w'(0+))/2` of the jump (4.29). [`ContactModeAnalysis::
//! fourier_sums`] gives the truncated sums for comparison (tests check both agree).
//!
//! **Contact condition (4.19)-(4.24).** `P_c w(0) = s_c` with the static part
//! `K_w^{-1} R_d F_d e^{-j psi}`: `F_d e^{-j psi} = s_c K~_w (1 - alpha S(w_c))`, where
//! `K~_w = (P_c K_w^{-1} R_d)^{-1}` (rotating-frame complex stiffness), `S = P_c sum_i Y_i /
//! (unit p)` and `alpha = p / s_c` (bounce amplitude factor, N s/m). Left: a circle of radius
//! `|F_d|`; right: a ray from `s_c K~_w` (`alpha >= 0`). An intersection gives `alpha` and
//! `psi = arg F_d - arg(point)`. `|s_c K~_w|` is the largest force with a contact-free orbit.
//!
//! **Energy (4.25)-(4.38).** `V_xi = 1/2 Re(v)^T M Re(v)`, `v = w' + j Omega w` (stationary
//! velocity in rotating axes; the real axis is the contact normal). The impulse changes
//! `v` by `-(1 + j mu) p M^{-1} R_c`, so `Re v(0+-) = a -+ p g/2`, `g = M^{-1} R_c`, `a` the
//! mean. Restitution (4.28) `V_xi(0+) = beta V_xi(0-)` gives
//! `(1-beta) a^T M a - (1+beta) p a_c + (1-beta) p^2 g^T M g / 4 = 0`. With `a = s_c (r0 + alpha
//! r1)` (`r0` from the static part, `r1` per unit `alpha`) this is `A alpha^2 + B alpha + C = 0`,
//! i.e. `Pi(w_c, alpha) = A + B/alpha + C/alpha^2` (4.37). The thesis neglects the `alpha`
//! dependent part (its `Xi`); for the disk system `r0 = Re(j Omega) = 0` exactly, so `B = C =
//! 0`. [`ContactModeAnalysis::energy`] is `A = (1-beta)(r1^T M r1 + g^T M g/4) - (1+beta) r1_c`
//! (4.38), whose roots are the possible contact frequencies.
//!
//! **Minimum force and phase (4.41)-(4.46).** `F_dmin` is the distance of the ray from the
//! origin (4.44); the circle-ray intersections give `psi` (4.45)-(4.46). **Stability (4.40):**
//! a mode is stable when a larger disturbance needs a larger impulse (`d alpha / d|F_d| > 0`),
//! i.e. when `|z(alpha)|` grows along the ray at the intersection; of two intersections the
//! one with the larger `alpha` is stable.

use crate::rotor::model::{PSI_Y, PSI_Z, RY, RZ};
use crate::rotor::RotorModel;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

const J: c64 = c64 { re: 0.0, im: 1.0 };

/// The complex stationary-frame matrices of an isotropic rotor: `M q'' + B q' + K q = f`.
#[derive(Clone, Debug)]
pub struct ComplexRotor {
    pub mass: Mat<c64>,
    pub damping: Mat<c64>,
    pub stiffness: Mat<c64>,
    /// Real-model index of the z-plane DOF (`r_z` or `psi_z`) of each complex DOF.
    pub z_dofs: Vec<usize>,
    /// Real-model index of its y-plane partner (`r_y` or `psi_y`).
    pub y_dofs: Vec<usize>,
}

impl ComplexRotor {
    /// Builds `X = X_zz - j X_zy` (module doc); refuses an anisotropic model, naming the
    /// matrix and the entry.
    pub fn new(model: &RotorModel, omega: f64) -> Result<Self, String> {
        let n = model.dof_count();
        let mut z_dofs = Vec::new();
        let mut y_dofs = Vec::new();
        for i in 0..n {
            let full = model.active[i];
            let (node, offset) = (full / 4 + 1, full % 4);
            let partner = match offset {
                RZ => RY,
                PSI_Z => PSI_Y,
                _ => continue,
            };
            let y = model.dof(node, partner).ok_or_else(|| format!("node {node}: a z-plane DOF without its y-plane partner (anisotropic model)"))?;
            z_dofs.push(i);
            y_dofs.push(y);
        }
        if 2 * z_dofs.len() != n {
            return Err("the model has y-plane DOFs without z-plane partners (anisotropic model)".into());
        }
        let stiffness = model.stiffness_at(omega);
        let damping = Mat::<f64>::from_fn(n, n, |r, c| model.damping[(r, c)] + omega * model.gyroscopic[(r, c)]);
        let m = z_dofs.len();
        let complexify = |x: &Mat<f64>, name: &str| -> Result<Mat<c64>, String> {
            let scale = (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).map(|(r, c)| x[(r, c)].abs()).fold(0.0, f64::max);
            let tol = 1e-9 * scale.max(f64::MIN_POSITIVE);
            for a in 0..m {
                for b in 0..m {
                    let (za, zb, ya, yb) = (z_dofs[a], z_dofs[b], y_dofs[a], y_dofs[b]);
                    if (x[(za, zb)] - x[(ya, yb)]).abs() > tol || (x[(za, yb)] + x[(ya, zb)]).abs() > tol {
                        return Err(format!(
                            "{name} matrix is not isotropic at DOFs ({za}, {zb}): the contact-mode analysis needs X_yy = X_zz and X_yz = -X_zy"
                        ));
                    }
                }
            }
            Ok(Mat::<c64>::from_fn(m, m, |a, b| c64::new(x[(z_dofs[a], z_dofs[b])], -x[(z_dofs[a], y_dofs[b])])))
        };
        Ok(ComplexRotor { mass: complexify(&model.mass, "mass")?, damping: complexify(&damping, "damping")?, stiffness: complexify(&stiffness, "stiffness")?, z_dofs, y_dofs })
    }

    /// Complex DOF of the real z-plane DOF `real_z`.
    pub fn complex_dof(&self, real_z: usize) -> Option<usize> {
        self.z_dofs.iter().position(|&z| z == real_z)
    }

    pub fn dof_count(&self) -> usize {
        self.mass.nrows()
    }
}

/// Rotating-frame matrices (4.12) at speed `omega`.
#[derive(Clone, Debug)]
pub struct RotatingFrame {
    pub omega: f64,
    pub mass: Mat<c64>,
    pub damping: Mat<c64>,
    pub stiffness: Mat<c64>,
}

impl RotatingFrame {
    /// `M_w = M`, `B_w = B + 2j Omega M`, `K_w = K + j Omega B - Omega^2 M` (4.12a).
    pub fn new(rotor: &ComplexRotor, omega: f64) -> Self {
        let n = rotor.dof_count();
        let (m, b, k) = (&rotor.mass, &rotor.damping, &rotor.stiffness);
        RotatingFrame {
            omega,
            mass: m.clone(),
            damping: Mat::<c64>::from_fn(n, n, |r, c| b[(r, c)] + J * (2.0 * omega) * m[(r, c)]),
            stiffness: Mat::<c64>::from_fn(n, n, |r, c| k[(r, c)] + J * omega * b[(r, c)] - m[(r, c)] * (omega * omega)),
        }
    }
}

/// Contact parameters of the analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactModeParameters {
    /// Radial clearance `s_c` [m].
    pub clearance: f64,
    /// Sliding friction coefficient `mu`.
    pub mu: f64,
    /// Fraction `beta` of the normal kinetic energy kept by an impact (4.28).
    pub beta: f64,
}

impl ContactModeParameters {
    /// The disk system of thesis 4.3: `s_c = 0.8 mm`, `mu = 0.15`, `beta = 0.98`.
    pub fn thesis_disk() -> Self {
        ContactModeParameters { clearance: 0.8e-3, mu: 0.15, beta: 0.98 }
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.clearance.is_finite() && self.clearance > 0.0) {
            return Err(format!("clearance = {}: must be > 0 [m]", self.clearance));
        }
        if !(self.mu.is_finite() && self.mu >= 0.0) {
            return Err(format!("mu = {}: must be >= 0", self.mu));
        }
        if !(self.beta.is_finite() && self.beta > 0.0 && self.beta <= 1.0) {
            return Err(format!("beta = {}: must lie in (0, 1]", self.beta));
        }
        Ok(())
    }
}

/// Sums over all harmonics per unit impulse `p`: `sum_i Y_i` (displacement, at `t = 0`) and
/// `sum_i j i w_c Y_i` (the mean velocity at the impact), per complex DOF.
#[derive(Clone, Debug)]
pub struct PeriodicSums {
    pub displacement: Vec<c64>,
    pub velocity: Vec<c64>,
}

/// One periodic contact mode: an intersection of circle and ray in (4.24).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactMode {
    pub omega_c: f64,
    /// Disturbance force amplitude `|F_d|` [N].
    pub force: f64,
    /// Bounce amplitude factor `alpha = p / s_c` [N s/m].
    pub alpha: f64,
    /// Impulse per contact `p` [N s].
    pub impulse: f64,
    /// Phase `psi` of the rotating frame (contact point) relative to the force [rad], in (-pi, pi].
    pub psi: f64,
    /// Condition (4.40): `d alpha / d|F_d| > 0`.
    pub stable: bool,
}

/// The line of (4.24) at one contact frequency: `z(alpha) = s_c K~_w (1 - alpha S)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLine {
    pub omega_c: f64,
    /// `s_c K~_w`, the start of the ray [N].
    pub origin: c64,
    /// `dz / d alpha = -s_c K~_w S` [N per N s/m].
    pub direction: c64,
    /// Slope `k` (4.42) and intercept `c` (4.43) of the line `y = k x + c`.
    pub slope: f64,
    pub intercept: f64,
    /// Distance of the ray (`alpha >= 0`) from the origin (4.44) [N].
    pub f_dmin: f64,
}

impl ContactLine {
    pub fn at(&self, alpha: f64) -> c64 {
        self.origin + self.direction * alpha
    }
}

/// Initial state of a periodic contact mode just after an impact (`t = 0+`).
#[derive(Clone, Debug)]
pub struct ModeState {
    /// Rotating-frame displacement and velocity per complex DOF.
    pub w: Vec<c64>,
    pub w_dot: Vec<c64>,
    /// Stationary frame at `t = 0` (rotor angle 0): `q = w e^{j psi}`, `q' = (w' + j Omega w) e^{j psi}`.
    pub q: Vec<c64>,
    pub q_dot: Vec<c64>,
}

/// The contact-mode analysis of one rotor at one speed, with contact at one DOF and the
/// disturbance at another.
pub struct ContactModeAnalysis {
    pub omega: f64,
    pub params: ContactModeParameters,
    pub frame: RotatingFrame,
    /// Row `P_c` picking the contact displacement from the coordinates (real).
    pub contact: Vec<f64>,
    /// Column `R_d` distributing the disturbance force onto the coordinates (real).
    pub disturbance: Vec<f64>,
    /// `K~_w = (P_c K_w^{-1} R_d)^{-1}` [N/m].
    pub complex_stiffness: c64,
    /// `K_w^{-1} R_d K~_w`: the static displacement per unit contact displacement.
    static_shape: Vec<c64>,
    eigenvalues: Vec<c64>,
    eigenvectors: Mat<c64>,
    /// `V^{-1} b`, `b = [0; M^{-1} R_c]`.
    modal_input: Vec<c64>,
    /// `g = M^{-1} R_c` (real: `M` is real) and `g^T M g = g_c`.
    impulse_shape: Vec<f64>,
}

fn coth(z: c64) -> c64 {
    // Evaluated with the decaying exponential on either side, so no overflow.
    if z.re < 0.0 {
        return -coth(-z);
    }
    let e = (-2.0 * z).exp();
    (c64::new(1.0, 0.0) + e) / (c64::new(1.0, 0.0) - e)
}

fn solve(a: &Mat<c64>, rhs: &[c64]) -> Vec<c64> {
    let mut x = Mat::<c64>::from_fn(rhs.len(), 1, |r, _| rhs[r]);
    a.partial_piv_lu().solve_in_place(x.as_mut());
    (0..rhs.len()).map(|r| x[(r, 0)]).collect()
}

impl ContactModeAnalysis {
    /// Sets up the analysis in the rotating frame at `omega` [rad/s] (> 0: the friction
    /// direction of (4.14) assumes the surface moves forward).
    pub fn new(rotor: &ComplexRotor, omega: f64, contact: usize, disturbance: usize, params: ContactModeParameters) -> Result<Self, String> {
        let n = rotor.dof_count();
        if contact >= n || disturbance >= n {
            return Err(format!("DOF index out of range (contact {contact}, disturbance {disturbance}, {n} complex DOFs)"));
        }
        let unit = |i: usize| (0..n).map(|r| if r == i { 1.0 } else { 0.0 }).collect::<Vec<f64>>();
        Self::with_frame(RotatingFrame::new(rotor, omega), unit(contact), unit(disturbance), params)
    }

    /// The analysis in any coordinates (e.g. modal, [`ModalReduction`]): rotating-frame
    /// matrices, the contact row `P_c` and the disturbance column `R_d`.
    pub fn with_frame(frame: RotatingFrame, contact: Vec<f64>, disturbance: Vec<f64>, params: ContactModeParameters) -> Result<Self, String> {
        let omega = frame.omega;
        if !(omega.is_finite() && omega > 0.0) {
            return Err(format!("omega = {omega}: must be > 0 [rad/s]"));
        }
        params.validate()?;
        let n = frame.mass.nrows();
        let rd: Vec<c64> = disturbance.iter().map(|&x| c64::new(x, 0.0)).collect();
        let response = solve(&frame.stiffness, &rd);
        let receptance: c64 = (0..n).map(|r| response[r] * contact[r]).sum();
        if !(receptance.norm() > 0.0 && receptance.norm().is_finite()) {
            return Err("the contact DOF does not respond statically to the disturbance (P_c K_w^-1 R_d = 0)".into());
        }
        let complex_stiffness = c64::new(1.0, 0.0) / receptance;
        let static_shape: Vec<c64> = response.iter().map(|&x| x * complex_stiffness).collect();
        // M is real (checked by ComplexRotor's isotropy of a real symmetric mass).
        let mass_real = Mat::<f64>::from_fn(n, n, |r, c| frame.mass[(r, c)].re);
        let mut g = Mat::<f64>::from_fn(n, 1, |r, _| contact[r]);
        mass_real.partial_piv_lu().solve_in_place(g.as_mut());
        let impulse_shape: Vec<f64> = (0..n).map(|r| g[(r, 0)]).collect();
        // First-order form x = [w; w'], x' = A x: A = [[0, I], [-M^-1 K_w, -M^-1 B_w]].
        let lu = frame.mass.partial_piv_lu();
        let mk = lu.solve(&frame.stiffness);
        let mb = lu.solve(&frame.damping);
        let a = Mat::<c64>::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
            (true, true) => c64::new(0.0, 0.0),
            (true, false) => c64::new(if r == c - n { 1.0 } else { 0.0 }, 0.0),
            (false, true) => -mk[(r - n, c)],
            (false, false) => -mb[(r - n, c - n)],
        });
        let evd = a.eigen().map_err(|e| format!("eigenvalue solver failed at Omega = {omega}: {e:?}"))?;
        let eigenvalues: Vec<c64> = evd.S().column_vector().iter().copied().collect();
        let eigenvectors = evd.U().to_owned();
        let b: Vec<c64> = (0..2 * n).map(|r| c64::new(if r >= n { impulse_shape[r - n] } else { 0.0 }, 0.0)).collect();
        let modal_input = solve(&eigenvectors, &b);
        Ok(ContactModeAnalysis { omega, params, frame, contact, disturbance, complex_stiffness, static_shape, eigenvalues, eigenvectors, modal_input, impulse_shape })
    }

    /// The analysis of a rotor model at named stations (contact at `contact_station`, the
    /// disturbance at `disturbance_station`); the error names an unknown station.
    pub fn for_model(model: &RotorModel, omega: f64, contact_station: &str, disturbance_station: &str, params: ContactModeParameters) -> Result<Self, String> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(format!("omega = {omega}: must be > 0 [rad/s]"));
        }
        let rotor = ComplexRotor::new(model, omega)?;
        let names = || model.stations.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
        let dof_of = |name: &str| -> Result<usize, String> {
            let station = model.station(name).ok_or_else(|| format!("station '{name}': not in the model (stations: {})", names()))?;
            rotor.complex_dof(station.rz).ok_or_else(|| format!("station '{name}': no translational DOF"))
        };
        Self::new(&rotor, omega, dof_of(contact_station)?, dof_of(disturbance_station)?, params)
    }

    /// As [`Self::for_model`], on the `modes` lowest modes of [`ModalReduction`] (`None`: the
    /// full model).
    pub fn for_model_reduced(model: &RotorModel, omega: f64, contact_station: &str, disturbance_station: &str, params: ContactModeParameters, modes: Option<usize>) -> Result<Self, String> {
        let full = Self::for_model(model, omega, contact_station, disturbance_station, params)?;
        let Some(modes) = modes else { return Ok(full) };
        let rotor = ComplexRotor::new(model, omega)?;
        let reduction = ModalReduction::new(&rotor, modes)?;
        Self::with_frame(reduction.frame(&full.frame), reduction.row(&full.contact), reduction.row(&full.disturbance), params)
    }

    pub fn dof_count(&self) -> usize {
        self.frame.mass.nrows()
    }

    /// `P_c x`: the contact displacement of the coordinates `x`.
    pub fn at_contact(&self, x: &[c64]) -> c64 {
        x.iter().zip(&self.contact).map(|(&a, &b)| a * b).sum()
    }

    fn at_contact_real(&self, x: &[f64]) -> f64 {
        x.iter().zip(&self.contact).map(|(&a, &b)| a * b).sum()
    }

    /// `|s_c K~_w|`: the largest disturbance with a contact-free orbit inside the clearance.
    pub fn contact_free_limit(&self) -> f64 {
        self.params.clearance * self.complex_stiffness.norm()
    }

    /// Sums over all harmonics (module doc), exact (closed form).
    pub fn sums(&self, omega_c: f64) -> PeriodicSums {
        let n = self.dof_count();
        let period = 2.0 * PI / omega_c;
        let friction = c64::new(1.0, self.params.mu);
        // sum_i Y_i = -(1 + j mu)/T sum_i (j i w_c - A)^-1 b = (1 + j mu)/2 V coth(Lambda T/2) V^-1 b.
        let weights: Vec<c64> = self.eigenvalues.iter().zip(&self.modal_input).map(|(&l, &m)| coth(l * (0.5 * period)) * m * friction * 0.5).collect();
        let state: Vec<c64> = (0..2 * n).map(|r| (0..2 * n).map(|k| self.eigenvectors[(r, k)] * weights[k]).sum()).collect();
        PeriodicSums { displacement: state[..n].to_vec(), velocity: state[n..].to_vec() }
    }

    /// The same sums truncated to harmonics `-harmonics..=harmonics` (4.15)-(4.18), solved
    /// harmonic by harmonic: the independent check of [`Self::sums`].
    pub fn fourier_sums(&self, omega_c: f64, harmonics: usize) -> PeriodicSums {
        let n = self.dof_count();
        let f = &self.frame;
        let scale = -c64::new(1.0, self.params.mu) * (omega_c / (2.0 * PI));
        let rc: Vec<c64> = self.contact.iter().map(|&x| c64::new(x, 0.0)).collect();
        let mut displacement = vec![c64::new(0.0, 0.0); n];
        let mut velocity = vec![c64::new(0.0, 0.0); n];
        for i in -(harmonics as i64)..=(harmonics as i64) {
            let s = J * (i as f64 * omega_c);
            let dynamic = Mat::<c64>::from_fn(n, n, |r, c| f.stiffness[(r, c)] + s * f.damping[(r, c)] + s * s * f.mass[(r, c)]);
            let y = solve(&dynamic, &rc);
            for r in 0..n {
                displacement[r] += y[r] * scale;
                velocity[r] += y[r] * scale * s;
            }
        }
        PeriodicSums { displacement, velocity }
    }

    /// `r1` of the module doc (the real velocity at the impact per unit `alpha`, over `s_c`)
    /// and `r0` (from the static part).
    fn mean_velocity_terms(&self, sums: &PeriodicSums) -> (Vec<f64>, Vec<f64>) {
        let s_contact = self.at_contact(&sums.displacement);
        let jw = J * self.omega;
        let r0 = self.static_shape.iter().map(|&s| (jw * s).re).collect();
        let r1 = (0..self.dof_count()).map(|r| (sums.velocity[r] + jw * (sums.displacement[r] - self.static_shape[r] * s_contact)).re).collect();
        (r0, r1)
    }

    fn quadratic_form(&self, x: &[f64], y: &[f64]) -> f64 {
        let n = self.dof_count();
        (0..n).map(|r| (0..n).map(|c| x[r] * self.frame.mass[(r, c)].re * y[c]).sum::<f64>()).sum()
    }

    /// Coefficients `(A, B, C)` of `Pi(w_c, alpha) = A + B/alpha + C/alpha^2` (4.37).
    pub fn energy_terms(&self, omega_c: f64) -> (f64, f64, f64) {
        let sums = self.sums(omega_c);
        self.energy_terms_from(&sums)
    }

    fn energy_terms_from(&self, sums: &PeriodicSums) -> (f64, f64, f64) {
        let beta = self.params.beta;
        let (r0, r1) = self.mean_velocity_terms(sums);
        let g = &self.impulse_shape;
        let a = (1.0 - beta) * (self.quadratic_form(&r1, &r1) + 0.25 * self.quadratic_form(g, g)) - (1.0 + beta) * self.at_contact_real(&r1);
        let b = (1.0 - beta) * 2.0 * self.quadratic_form(&r0, &r1) - (1.0 + beta) * self.at_contact_real(&r0);
        let c = (1.0 - beta) * self.quadratic_form(&r0, &r0);
        (a, b, c)
    }

    /// The energy function `Pi(w_c)` (4.38): the `alpha`-independent part of
    /// `(V_xi(0+) - beta V_xi(0-)) 2 / (s_c alpha)^2` (units 1/kg), whose roots are the possible
    /// contact frequencies.
    pub fn energy(&self, omega_c: f64) -> f64 {
        self.energy_terms(omega_c).0
    }

    /// Roots of `Pi` in `[omega_c_min, omega_c_max]`: sign changes on a logarithmic grid of
    /// `points`, refined by bisection to a relative 1e-12.
    pub fn energy_roots(&self, omega_c_min: f64, omega_c_max: f64, points: usize) -> Vec<f64> {
        if !(omega_c_min > 0.0 && omega_c_max > omega_c_min && omega_c_max.is_finite()) {
            return Vec::new();
        }
        let points = points.max(2);
        let grid: Vec<f64> = (0..points).map(|k| omega_c_min * (omega_c_max / omega_c_min).powf(k as f64 / (points - 1) as f64)).collect();
        let mut roots = Vec::new();
        let mut previous = (grid[0], self.energy(grid[0]));
        for &x in &grid[1..] {
            let value = self.energy(x);
            if previous.1 == 0.0 {
                roots.push(previous.0);
            } else if previous.1.signum() != value.signum() && value != 0.0 {
                let (mut lo, mut hi, mut f_lo) = (previous.0, x, previous.1);
                while hi - lo > 1e-12 * hi {
                    let mid = 0.5 * (lo + hi);
                    let f_mid = self.energy(mid);
                    if f_mid.signum() == f_lo.signum() {
                        lo = mid;
                        f_lo = f_mid;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(0.5 * (lo + hi));
            }
            previous = (x, value);
        }
        roots
    }

    /// The ray of (4.24) at contact frequency `omega_c` with `k`, `c` (4.42)-(4.43) and
    /// `F_dmin` (4.44).
    pub fn line(&self, omega_c: f64) -> ContactLine {
        let sums = self.sums(omega_c);
        self.line_from(omega_c, &sums)
    }

    fn line_from(&self, omega_c: f64, sums: &PeriodicSums) -> ContactLine {
        let origin = self.complex_stiffness * self.params.clearance;
        let direction = -origin * self.at_contact(&sums.displacement);
        let slope = direction.im / direction.re;
        let intercept = -slope * origin.re + origin.im;
        // Foot of the perpendicular from the origin; the ray starts at alpha = 0.
        let foot = (-(origin * direction.conj()).re / direction.norm_sqr()).max(0.0);
        ContactLine { omega_c, origin, direction, slope, intercept, f_dmin: (origin + direction * foot).norm() }
    }

    /// The contact modes at `omega_c` for a disturbance of amplitude `force` [N] (real, phase
    /// 0): intersections of the circle with the ray, `alpha >= 0`, up to two.
    pub fn modes(&self, omega_c: f64, force: f64) -> Vec<ContactMode> {
        let line = self.line(omega_c);
        let (z0, d) = (line.origin, line.direction);
        // |z0 + alpha d|^2 = F^2.
        let qa = d.norm_sqr();
        let qb = 2.0 * (z0 * d.conj()).re;
        let qc = z0.norm_sqr() - force * force;
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 || qa == 0.0 {
            return Vec::new();
        }
        let mut alphas = vec![(-qb - disc.sqrt()) / (2.0 * qa), (-qb + disc.sqrt()) / (2.0 * qa)];
        alphas.retain(|&a| a >= 0.0);
        alphas.dedup();
        alphas
            .into_iter()
            .map(|alpha| {
                let z = line.at(alpha);
                let growing = (z.conj() * d).re > 0.0;
                ContactMode { omega_c, force, alpha, impulse: alpha * self.params.clearance, psi: -z.arg(), stable: growing }
            })
            .collect()
    }

    /// The state just after an impact of `mode` (rotating and stationary frame, module doc).
    pub fn mode_state(&self, mode: &ContactMode) -> ModeState {
        let sums = self.sums(mode.omega_c);
        let n = self.dof_count();
        let p = mode.impulse;
        let s_c = self.params.clearance;
        let s_contact = self.at_contact(&sums.displacement);
        let friction = c64::new(1.0, self.params.mu);
        let w: Vec<c64> = (0..n).map(|r| self.static_shape[r] * (s_c - p * s_contact) + sums.displacement[r] * p).collect();
        // Mean of the jump plus half of it: w'(0+) = mean - (1 + j mu) p g / 2.
        let w_dot: Vec<c64> = (0..n).map(|r| sums.velocity[r] * p - friction * (0.5 * p * self.impulse_shape[r])).collect();
        let rotation = c64::cis(mode.psi);
        let q = w.iter().map(|&x| x * rotation).collect();
        let q_dot = (0..n).map(|r| (w_dot[r] + J * self.omega * w[r]) * rotation).collect();
        ModeState { w, w_dot, q, q_dot }
    }
}

/// Modal reduction onto the lowest undamped, non-rotating modes of one plane (`M`, the
/// symmetric part of `Re K`), mass normalised: `x = Phi eta`, `Phi^T M Phi = I`. The reduced
/// frame is `Phi^T X Phi` for each rotating-frame matrix; `P_c -> P_c Phi`, `R_d -> Phi^T R_d`.
/// Why: an instantaneous impact on the consistent-mass FE model excites every element mode,
/// and the impulse term `g^T M g = P_c M^-1 P_c^T` of (4.38) grows with the mesh (docs/CONTACT_MODES.md).
pub struct ModalReduction {
    /// `n x modes`, columns the mode shapes.
    pub basis: Mat<f64>,
    /// Undamped natural frequencies [rad/s] (signed square root of `omega^2`).
    pub frequencies: Vec<f64>,
}

impl ModalReduction {
    pub fn new(rotor: &ComplexRotor, modes: usize) -> Result<Self, String> {
        let n = rotor.dof_count();
        if modes == 0 || modes > n {
            return Err(format!("modes = {modes}: must lie in 1..={n}"));
        }
        let m = Mat::<f64>::from_fn(n, n, |r, c| rotor.mass[(r, c)].re);
        let k = Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (rotor.stiffness[(r, c)].re + rotor.stiffness[(c, r)].re));
        let llt = m.llt(faer::Side::Lower).map_err(|_| "the mass matrix is not positive definite".to_string())?;
        let l_inv = llt.L().to_owned().partial_piv_lu().solve(&Mat::<f64>::identity(n, n));
        let c = &l_inv * &k * l_inv.transpose();
        let c = Mat::<f64>::from_fn(n, n, |r, col| 0.5 * (c[(r, col)] + c[(col, r)]));
        let evd = c.self_adjoint_eigen(faer::Side::Lower).map_err(|e| format!("symmetric eigensolver failed: {e:?}"))?;
        let values: Vec<f64> = evd.S().column_vector().iter().copied().collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| values[a].abs().total_cmp(&values[b].abs()));
        let shapes = l_inv.transpose() * evd.U();
        let basis = Mat::<f64>::from_fn(n, modes, |r, col| shapes[(r, order[col])]);
        let frequencies = order[..modes].iter().map(|&i| values[i].signum() * values[i].abs().sqrt()).collect();
        Ok(ModalReduction { basis, frequencies })
    }

    pub fn frame(&self, full: &RotatingFrame) -> RotatingFrame {
        let phi = Mat::<c64>::from_fn(self.basis.nrows(), self.basis.ncols(), |r, c| c64::new(self.basis[(r, c)], 0.0));
        let project = |x: &Mat<c64>| phi.transpose() * x * &phi;
        RotatingFrame { omega: full.omega, mass: project(&full.mass), damping: project(&full.damping), stiffness: project(&full.stiffness) }
    }

    /// `Phi^T v` (equivalently `v^T Phi` for a row).
    pub fn row(&self, v: &[f64]) -> Vec<f64> {
        (0..self.basis.ncols()).map(|c| (0..v.len()).map(|r| v[r] * self.basis[(r, c)]).sum()).collect()
    }
}

/// The contact-free limit of the disk system in closed form: `s_c |K - Omega^2 M + j Omega D|`
/// [N], and the unbalance eccentricity that reaches it, `limit / (M Omega^2)` [m].
pub fn disk_contact_free_limit(mass: f64, damping: f64, stiffness: f64, omega: f64, clearance: f64) -> (f64, f64) {
    let force = clearance * c64::new(stiffness - omega * omega * mass, omega * damping).norm();
    (force, force / (mass * omega * omega))
}
