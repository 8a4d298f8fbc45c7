//! Modal reduction and exact time stepping of the rotor (thesis 2.3.7, eq. 2.57; SPEC 3).
//!
//! # Reduction
//! Because `Omega` varies, the basis is that of `Omega = 0`: the first `N` mass-normalised
//! undamped modes `Phi` of the symmetric stiffness. The speed-dependent terms are kept as
//! matrices in the reduced coordinates (the structure of thesis Fig. 3.19):
//! `eta'' + (C~ + Omega G~) eta' + (K~ + c(Omega) K~_c) eta = Phi^T f`, with `C~ = Phi^T C Phi`,
//! `G~ = Phi^T G Phi`, `K~ = Phi^T K Phi` (including any non-symmetric part), `K~_c` the
//! internal-damping circulatory matrix and `c(Omega) = eta_v Omega`.
//!
//! # Time stepping
//! State `x = [eta; eta']`, `x' = A(Omega) x + [0; p(t)]`. Over one step of length `h` the
//! speed and the external forces are held (zero-order hold, the co-simulation convention); the
//! unbalance force of a disk rotates with the rotor, `Re((Omega^2 - j Omega') U e^{j phi(t)})`
//! with `phi(t) = phi_k + Omega s`. Both are integrated exactly:
//! `x_{k+1} = E x_k + Gamma [0; p] + Re((Hc + j Hs) [0; e^{j phi_k} (Omega^2 - j Omega') U])`,
//! `E = e^{A h}`, `Gamma = int_0^h e^{A (h-s)} ds`, `Hc, Hs = int_0^h e^{A (h-s)} (cos, sin)(Omega s) ds`,
//! all read off one exponential of the block matrix
//! `[[A, B, B, 0], [0, 0, 0, 0], [0, 0, 0, -Omega I], [0, 0, Omega I, 0]] h`, `B = [0; I]`
//! (constant, cos and sin blocks; the sin block's column gives `-Hs`). No inverse of `A`, so
//! free rotors and exact resonance are fine.
//!
//! Cache policy: the step matrices are computed for a `(Omega, h)` pair and reused while both
//! stay bit-identical (fixed speed, fixed step: no work and no allocation per step); a new speed
//! or step size recomputes them (an exponential of size `8 N`, about a millisecond for N = 20).
//! A run-up therefore pays that on every step, and allocates while doing it (the FMU's
//! no-allocation contract holds at fixed speed and step only); cheaper schemes for varying speed
//! are future work.

use super::modal::ModalSolver;
use super::model::{RotorModel, PSI_Y, PSI_Z, RY, RZ};
use crate::linalg::{dot, expm};
use faer::{c64, Mat};

/// How many modes the reduced model keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reduction {
    /// The lowest `n` elastic and rigid-body modes.
    Modes(usize),
    /// All modes with an undamped frequency below this value [Hz].
    CutoffHz(f64),
    /// Every mode (no truncation).
    Full,
}

/// The reduced rotor: modal matrices and the rows of the basis the stations read.
#[derive(Clone, Debug)]
pub struct ReducedRotor {
    pub modes: usize,
    /// Undamped frequencies of the retained modes [rad/s].
    pub frequencies: Vec<f64>,
    pub stiffness: Mat<f64>,
    pub damping: Mat<f64>,
    pub gyroscopic: Mat<f64>,
    pub circulatory: Mat<f64>,
    pub eta_v: f64,
    /// `Phi` restricted to the retained modes (all active DOFs x modes).
    pub basis: Mat<f64>,
    /// Modal unbalance phasor of each disk per unit `m eps` and unit `Omega^2`, at phase 0:
    /// `U = Phi^T [1; -j]` at the disk's translations (and offset times that on the tilts).
    pub unbalance_shapes: Vec<Vec<c64>>,
}

impl Reduction {
    /// The reduction a description asks for (`[model.reduction]`; none: every mode).
    pub fn from_config(config: &super::config::RotorConfig) -> Self {
        match &config.reduction {
            Some(r) => match (r.modes, r.cutoff_hz) {
                (Some(n), _) => Reduction::Modes(n),
                (None, Some(f)) => Reduction::CutoffHz(f),
                (None, None) => Reduction::Full,
            },
            None => Reduction::Full,
        }
    }
}

impl ReducedRotor {
    pub fn new(model: &RotorModel, reduction: Reduction) -> Result<Self, String> {
        let solver = ModalSolver::new(model)?;
        let w = solver.undamped_frequencies();
        let total = w.len();
        let modes = match reduction {
            Reduction::Modes(n) => n.min(total),
            Reduction::CutoffHz(f) => w.iter().filter(|&&wi| wi / (2.0 * std::f64::consts::PI) <= f).count(),
            Reduction::Full => total,
        };
        if modes == 0 {
            return Err("the reduction keeps no mode".into());
        }
        let full = solver.basis();
        let n = model.dof_count();
        let basis = Mat::<f64>::from_fn(n, modes, |r, c| full[(r, c)]);
        let project = |m: &Mat<f64>| basis.transpose() * m * &basis;
        let unbalance_shapes = model
            .unbalances
            .iter()
            .map(|u| {
                // Force phasor per unit m eps Omega^2 at phase 0: F_z = 1, F_y = -j (2.41).
                let mut f = vec![c64::new(0.0, 0.0); n];
                for (w, psi, value) in [(RZ, PSI_Z, c64::new(1.0, 0.0)), (RY, PSI_Y, c64::new(0.0, -1.0))] {
                    if let Some(i) = model.dof(u.node, w) {
                        f[i] += value;
                    }
                    if let Some(i) = model.dof(u.node, psi) {
                        f[i] += value * u.offset;
                    }
                }
                (0..modes).map(|k| (0..n).map(|i| f[i] * basis[(i, k)]).sum()).collect()
            })
            .collect();
        Ok(ReducedRotor {
            modes,
            frequencies: w[..modes].to_vec(),
            stiffness: project(&model.stiffness),
            damping: project(&model.damping),
            gyroscopic: project(&model.gyroscopic),
            circulatory: project(&model.circulatory),
            eta_v: model.eta_v,
            basis,
            unbalance_shapes,
        })
    }

    fn circulatory_factor(&self, omega: f64) -> f64 {
        self.eta_v * omega
    }

    /// `A(Omega) = [[0, I], [-(K~ + c K~_c), -(C~ + Omega G~)]]`.
    pub fn state_matrix(&self, omega: f64) -> Mat<f64> {
        let n = self.modes;
        let c = self.circulatory_factor(omega);
        Mat::<f64>::from_fn(2 * n, 2 * n, |r, k| match (r < n, k < n) {
            (true, true) => 0.0,
            (true, false) => if r == k - n { 1.0 } else { 0.0 },
            (false, true) => -(self.stiffness[(r - n, k)] + c * self.circulatory[(r - n, k)]),
            (false, false) => -(self.damping[(r - n, k - n)] + omega * self.gyroscopic[(r - n, k - n)]),
        })
    }

    /// Steady-state response at active DOF `dof` to the harmonic force `Re(F e^{j w t})` on the
    /// active DOFs, through the reduced model (for comparison with the full model).
    pub fn harmonic_response(&self, omega: f64, w: f64, force: &[c64], dof: usize) -> c64 {
        let n = self.modes;
        let p: Vec<c64> = (0..n).map(|k| (0..force.len()).map(|i| force[i] * self.basis[(i, k)]).sum()).collect();
        let c = self.circulatory_factor(omega);
        // (K~ + c K~c - w^2 I + j w (C~ + Omega G~)) eta = p, real 2n form.
        let a = |r: usize, k: usize| self.stiffness[(r, k)] + c * self.circulatory[(r, k)] - if r == k { w * w } else { 0.0 };
        let b = |r: usize, k: usize| w * (self.damping[(r, k)] + omega * self.gyroscopic[(r, k)]);
        let system = Mat::<f64>::from_fn(2 * n, 2 * n, |r, k| match (r < n, k < n) {
            (true, true) => a(r, k),
            (true, false) => -b(r, k - n),
            (false, true) => b(r - n, k),
            (false, false) => a(r - n, k - n),
        });
        let mut rhs = Mat::<f64>::from_fn(2 * n, 1, |r, _| if r < n { p[r].re } else { p[r - n].im });
        use faer::linalg::solvers::Solve;
        system.partial_piv_lu().solve_in_place(rhs.as_mut());
        (0..n).map(|k| c64::new(rhs[(k, 0)], rhs[(k + n, 0)]) * self.basis[(dof, k)]).sum()
    }
}

/// Step matrices for one `(Omega, h)`, stored for the hot loop as one row-major block
/// `[E | Gamma | Hc | -Hs]` (2N rows, 5N columns) acting on `[x; p; Re q; Im q]`, where `Gamma`,
/// `Hc`, `Hs` are restricted to the columns of the velocity rows (the forces enter there).
struct StepMatrices {
    omega: f64,
    h: f64,
    rows: Vec<f64>,
}


/// Exact ZOH time stepping of a [`ReducedRotor`], for the FMU and for library simulations.
pub struct RotorStepper {
    pub rotor: ReducedRotor,
    /// `[eta; eta']`.
    state: Vec<f64>,
    /// Scratch: `[x; p; Re q; Im q]` of the current step.
    input: Vec<f64>,
    /// Rotor angle `phi = int Omega dt` [rad].
    pub angle: f64,
    cache: Option<StepMatrices>,
}

impl RotorStepper {
    pub fn new(rotor: ReducedRotor) -> Self {
        let n = 2 * rotor.modes;
        let modes = rotor.modes;
        RotorStepper { rotor, state: vec![0.0; n], input: vec![0.0; 5 * modes], angle: 0.0, cache: None }
    }

    pub fn state(&self) -> &[f64] {
        &self.state
    }

    pub fn set_state(&mut self, state: &[f64]) {
        self.state.copy_from_slice(state);
    }

    fn ensure_matrices(&mut self, omega: f64, h: f64) {
        // Masters that count time in integers (libcosim: nanoseconds) pass step sizes that differ
        // in the last bits from step to step; reusing the matrices within 1e-12 relative changes
        // the result by that much, while a fresh exponential costs a thousand steps.
        let fresh = matches!(&self.cache, Some(m) if m.omega.to_bits() == omega.to_bits() && (m.h - h).abs() <= 1e-12 * m.h);
        if !fresh {
            let n = self.rotor.modes;
            let a = self.rotor.state_matrix(omega);
            let s = 2 * n; // state size
            // Blocks: x (s), constant forcing (n, into the velocity rows), cos (n), sin (n).
            let size = s + 3 * n;
            let aug = Mat::<f64>::from_fn(size, size, |r, c| {
                let v = if r < s {
                    if c < s {
                        a[(r, c)]
                    } else if r >= n && c < s + 2 * n {
                        // The constant and the cos blocks force the eta'' rows (identity).
                        let col = (c - s) % n;
                        if col == r - n { 1.0 } else { 0.0 }
                    } else {
                        0.0
                    }
                } else if r >= s + n && r < s + 2 * n && c >= s + 2 * n {
                    // cos' = -Omega sin
                    if c - (s + 2 * n) == r - (s + n) { -omega } else { 0.0 }
                } else if r >= s + 2 * n && c >= s + n && c < s + 2 * n {
                    // sin' = Omega cos
                    if c - (s + n) == r - (s + 2 * n) { omega } else { 0.0 }
                } else {
                    0.0
                };
                v * h
            });
            // Balance before the exponential: with displacements scaled by the modal frequency
            // (`xi = W eta`), the undamped block becomes a rotation of norm w_max instead of
            // w_max^2, and the exponential keeps the energy to rounding (a diagonal similarity,
            // undone below: E = D^-1 exp(D M D^-1) D).
            let scale: Vec<f64> = (0..size)
                .map(|i| if i < n { self.rotor.stiffness[(i, i)].abs().sqrt().max(1.0) } else { 1.0 })
                .collect();
            let balanced = Mat::<f64>::from_fn(size, size, |r, c| aug[(r, c)] * scale[r] / scale[c]);
            let xb = expm(&balanced);
            let x = Mat::<f64>::from_fn(size, size, |r, c| xb[(r, c)] * scale[c] / scale[r]);
            // Columns 0..s: E; s..s+n: Gamma; s+n..s+2n: Hc; s+2n..s+3n: -Hs (the sin block).
            let width = s + 3 * n;
            let mut rows = vec![0.0; s * width];
            for r in 0..s {
                for c in 0..width {
                    rows[r * width + c] = x[(r, c)];
                }
            }
            self.cache = Some(StepMatrices { omega, h, rows });
        }
    }

    /// Advances by `h` at speed `omega` (held), angular acceleration `omega_dot` (for the
    /// unbalance force only), modal force `modal_force` (held, length N) and the unbalance of
    /// each disk `(m eps, phase)`. No allocation unless `(omega, h)` changed.
    pub fn step(&mut self, omega: f64, omega_dot: f64, h: f64, modal_force: &[f64], unbalance: &[(f64, f64)]) {
        let n = self.rotor.modes;
        let s = 2 * n;
        self.ensure_matrices(omega, h);
        // Input vector [x; p; Re q; Im q] with the unbalance
        // q_k = (Omega^2 - j Omega') e^{j phi} sum_d me_d e^{j beta_d} U_dk; then
        // x+ = E x + Gamma p + Hc Re q - Hs Im q = Re(...(Hc + j Hs) q) as derived above.
        let rotating = c64::new(omega * omega, -omega_dot) * c64::new(self.angle.cos(), self.angle.sin());
        self.input[..s].copy_from_slice(&self.state);
        self.input[s..s + n].copy_from_slice(modal_force);
        for k in 0..n {
            let mut q = c64::new(0.0, 0.0);
            for (d, &(me, phase)) in unbalance.iter().enumerate() {
                if me != 0.0 {
                    q += self.rotor.unbalance_shapes[d][k] * c64::new(me * phase.cos(), me * phase.sin());
                }
            }
            let q = q * rotating;
            self.input[s + n + k] = q.re;
            self.input[s + 2 * n + k] = q.im;
        }
        let m = self.cache.as_ref().expect("ensured above");
        let width = s + 3 * n;
        for (r, next) in self.state.iter_mut().enumerate() {
            let row = &m.rows[r * width..(r + 1) * width];
            *next = dot(row, &self.input);
        }
        self.angle += omega * h;
    }

    /// Displacement and velocity at active DOF `dof`.
    pub fn dof_motion(&self, dof: usize) -> (f64, f64) {
        let n = self.rotor.modes;
        let b = &self.rotor.basis;
        let (mut x, mut v) = (0.0, 0.0);
        for k in 0..n {
            x += b[(dof, k)] * self.state[k];
            v += b[(dof, k)] * self.state[n + k];
        }
        (x, v)
    }

    /// Modal force of a force at active DOF `dof`, accumulated into `out`.
    pub fn add_force(&self, dof: usize, force: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o += self.rotor.basis[(dof, k)] * force;
        }
    }
}
