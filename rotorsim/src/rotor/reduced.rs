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
//! Cache policy, for speed `Omega` and step `h`:
//! - At a fixed speed (this step's `Omega` equals the previous step's) the step matrices of that
//!   exact `(Omega, h)` are computed once (an exponential of size `5 N`, about a millisecond for
//!   N = 20) and reused while both stay the same (`h` within `linalg::SAME_STEP_SIZE`): no work and no
//!   allocation per step.
//! - While the speed changes from step to step (run-up, run-down), the step matrices are
//!   interpolated in `Omega` from a table over `[-omega_max, omega_max]` built once per step size
//!   ([`RotorStepper::set_speed_table`]; quadratic Lagrange interpolation through three grid
//!   speeds, spacing chosen so the interpolated matrices are within [`SPEED_TABLE_TOLERANCE`] of
//!   the exact ones, checked at build). Interpolating costs three products instead of one and
//!   allocates nothing. A speed outside the table, or a ramp with the table switched off, falls
//!   back to the exact matrices per step (slow, and it allocates).
//! - A new step size rebuilds what it needs: the fixed-speed matrices at once, the table at the
//!   next changing-speed step.

use super::modal::ModalSolver;
use super::model::{RotorModel, PSI_Y, PSI_Z, RY, RZ};
use crate::linalg::{expm, PanelMatrix};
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

/// Adds the modal unbalance forces `factor sum_d me_d e^{j beta_d} U_d` (real and imaginary
/// parts) for `unbalance = [(me_d, beta_d)]`; whether any is nonzero.
fn add_unbalance_forces(shapes: &[Vec<c64>], unbalance: &[(f64, f64)], factor: c64, re: &mut [f64], im: &mut [f64]) -> bool {
    let mut any = false;
    for (shape, &(me, phase)) in shapes.iter().zip(unbalance) {
        if me != 0.0 && factor != c64::new(0.0, 0.0) {
            any = true;
            let q = c64::new(me * phase.cos(), me * phase.sin()) * factor;
            for ((r, i), &u) in re.iter_mut().zip(im.iter_mut()).zip(shape) {
                let force = u * q;
                *r += force.re;
                *i += force.im;
            }
        }
    }
    any
}

/// Step matrices for one `(Omega, h)`, stored for the hot loop as one block
/// `[E | Gamma | Hc | -Hs]` (2N rows, 5N columns, in the panel layout of the products) acting on
/// `[x; p; Re q; Im q]`, where `Gamma`, `Hc`, `Hs` are restricted to the columns of the velocity
/// rows (the forces enter there).
struct StepMatrices {
    omega: f64,
    h: f64,
    rows: PanelMatrix,
    last_used: u64,
    held: HeldForcing,
}

/// The forcing part of one step for held inputs, `Gamma p` and the unbalance response split as
/// `cos(phi) a + sin(phi) b` by the rotor angle `phi` at the step's start: sub-steps of one
/// communication step (contact sub-stepping) share the inputs, so each then costs `E x` plus
/// three vector terms instead of the whole `[E | Gamma | Hc | -Hs]` product (2N x 2N against
/// 2N x 5N multiply-adds).
#[derive(Default)]
struct HeldForcing {
    /// The inputs the vectors are for (compared bit for bit); `valid` false: none yet.
    valid: bool,
    omega_dot: f64,
    modal_force: Vec<f64>,
    unbalance: Vec<(f64, f64)>,
    constant: Vec<f64>,
    cos_part: Vec<f64>,
    sin_part: Vec<f64>,
    rotating: bool,
}

impl HeldForcing {
    fn matches(&self, omega_dot: f64, modal_force: &[f64], unbalance: &[(f64, f64)]) -> bool {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        self.valid
            && same(self.omega_dot, omega_dot)
            && self.modal_force.len() == modal_force.len()
            && self.modal_force.iter().zip(modal_force).all(|(a, b)| same(*a, *b))
            && self.unbalance.len() == unbalance.len()
            && self.unbalance.iter().zip(unbalance).all(|(a, b)| same(a.0, b.0) && same(a.1, b.1))
    }
}

impl StepMatrices {
    fn matches(&self, omega: f64, h: f64) -> bool {
        self.omega.to_bits() == omega.to_bits() && crate::linalg::same_step_size(self.h, h)
    }
}

/// How many `(Omega, h)` the exact-matrix cache holds: the communication step, the free-flight
/// chunk, the contact sub-step and its half, with room for one refinement level of each.
pub const CACHED_STEP_SIZES: usize = 8;

/// Largest relative difference (max-norm over the block `[E | Gamma | Hc | -Hs]`, relative to
/// its largest entry) between interpolated and exact step matrices that the speed table allows.
/// 1e-9 keeps the table's error far below that of holding the speed over a step during a ramp
/// (relative `Omega' h^2 |G~| / 2`, ~1e-6 for 100 rad/s^2 at 8192 Hz).
pub const SPEED_TABLE_TOLERANCE: f64 = 1e-9;

/// Step matrices on an equally spaced speed grid, for one step size.
struct SpeedTable {
    h: f64,
    first_speed: f64,
    spacing: f64,
    /// Step matrices per grid speed, as in [`StepMatrices::rows`].
    entries: Vec<PanelMatrix>,
}

impl SpeedTable {
    /// The three grid points around `omega` and their quadratic Lagrange weights, or `None`
    /// outside the table.
    fn stencil(&self, omega: f64) -> Option<(usize, [f64; 3])> {
        let position = (omega - self.first_speed) / self.spacing;
        let last = (self.entries.len() - 1) as f64;
        if !(position >= 0.0 && position <= last) {
            return None;
        }
        let centre = position.round().clamp(1.0, last - 1.0);
        let t = position - centre;
        Some((centre as usize - 1, [t * (t - 1.0) / 2.0, 1.0 - t * t, t * (t + 1.0) / 2.0]))
    }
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
    /// Exact step matrices of the recently used `(Omega, h)`, at most [`CACHED_STEP_SIZES`]:
    /// the contact sub-stepping uses a few sizes of the ladder `h / 2^k` besides `h` itself.
    cache: Vec<StepMatrices>,
    /// Use counter of the cache entries (least recently used is replaced).
    cache_clock: u64,
    /// Half-width of the speed table [rad/s]; 0 switches it off.
    table_max_speed: f64,
    table: Option<SpeedTable>,
    /// Speed of the previous step (NaN before the first): tells a fixed speed from a ramp.
    previous_omega: f64,
    /// Exact step-matrix computations so far (for tests and diagnostics).
    pub exact_computations: usize,
}

impl RotorStepper {
    pub fn new(rotor: ReducedRotor) -> Self {
        let n = 2 * rotor.modes;
        let modes = rotor.modes;
        RotorStepper {
            rotor,
            state: vec![0.0; n],
            input: vec![0.0; 5 * modes],
            angle: 0.0,
            cache: Vec::with_capacity(CACHED_STEP_SIZES),
            cache_clock: 0,
            table_max_speed: 0.0,
            table: None,
            previous_omega: f64::NAN,
            exact_computations: 0,
        }
    }

    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// `[eta; eta']` for in-place changes (the contact kick on `eta'`).
    pub fn state_mut(&mut self) -> &mut [f64] {
        &mut self.state
    }

    pub fn set_state(&mut self, state: &[f64]) {
        self.state.copy_from_slice(state);
    }

    /// Tabulates the step matrices over `[-max_speed, max_speed]` for speeds that change from
    /// step to step (module documentation); 0 switches the table off. The table itself is built
    /// at the first changing-speed step, for that step size.
    pub fn set_speed_table(&mut self, max_speed: f64) {
        assert!(max_speed.is_finite() && max_speed >= 0.0, "speed table range {max_speed}");
        if max_speed != self.table_max_speed {
            self.table_max_speed = max_speed;
            self.table = None;
        }
    }

    /// Forgets the previous step's speed (after a state restore or a reset).
    pub fn set_previous_speed(&mut self, omega: f64) {
        self.previous_omega = omega;
    }

    /// Exact `[E | Gamma | Hc | -Hs]` at `(omega, h)` (2N x 5N).
    fn step_matrices(&mut self, omega: f64, h: f64) -> PanelMatrix {
        self.exact_computations += 1;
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
        PanelMatrix::from_fn(s, s + 3 * n, |r, c| x[(r, c)])
    }

    /// Index of the cached exact matrices for `(omega, h)`, computing them on a miss.
    fn ensure_matrices(&mut self, omega: f64, h: f64) -> usize {
        self.cache_clock += 1;
        // Step sizes that differ in the last bits (integer-time masters) reuse the matrices.
        if let Some(i) = self.cache.iter().position(|m| m.matches(omega, h)) {
            self.cache[i].last_used = self.cache_clock;
            return i;
        }
        let rows = self.step_matrices(omega, h);
        let entry = StepMatrices { omega, h, rows, last_used: self.cache_clock, held: HeldForcing::default() };
        if self.cache.len() < CACHED_STEP_SIZES {
            self.cache.push(entry);
            self.cache.len() - 1
        } else {
            let oldest = (0..self.cache.len()).min_by_key(|&i| self.cache[i].last_used).expect("full cache");
            self.cache[oldest] = entry;
            oldest
        }
    }

    /// Builds the speed table for step `h`: grid spacing from the size of the speed-dependent
    /// part of `A`, halved until the interpolation error at the worst point of a probe cell
    /// (a cell midpoint near the top of the range) is within [`SPEED_TABLE_TOLERANCE`].
    fn build_speed_table(&mut self, h: f64) {
        let max_speed = self.table_max_speed;
        // Quadratic interpolation error ~ 0.064 (spacing * h * a)^3 relative, a = |dA/dOmega|.
        // Measured in the balanced coordinates the exponential uses (displacements scaled by
        // the modal frequency): there the circulatory part of dA/dOmega is eta_v w, not eta_v w^2.
        let a0 = self.rotor.state_matrix(0.0);
        let a1 = self.rotor.state_matrix(1.0);
        let n = self.rotor.modes;
        let scale: Vec<f64> = (0..2 * n).map(|i| if i < n { self.rotor.stiffness[(i, i)].abs().sqrt().max(1.0) } else { 1.0 }).collect();
        let rate = (0..a0.nrows())
            .map(|r| (0..a0.ncols()).map(|c| (a1[(r, c)] - a0[(r, c)]).abs() * scale[r] / scale[c]).sum::<f64>())
            .fold(1.0, f64::max);
        let mut spacing = (SPEED_TABLE_TOLERANCE / 0.064).cbrt() / (h * rate);
        loop {
            let cells = ((2.0 * max_speed / spacing).ceil() as usize).max(2);
            let spacing_here = 2.0 * max_speed / cells as f64;
            let speeds: Vec<f64> = (0..=cells).map(|i| -max_speed + i as f64 * spacing_here).collect();
            let entries: Vec<PanelMatrix> = speeds.iter().map(|&w| self.step_matrices(w, h)).collect();
            let table = SpeedTable { h, first_speed: -max_speed, spacing: spacing_here, entries };
            // Probe between the last two grid speeds, where |Omega| and the error are largest;
            // within a stencil the error peaks half-way between grid speeds.
            let probe = max_speed - 0.5 * spacing_here;
            let exact = self.step_matrices(probe, h);
            let (first, w) = table.stencil(probe).expect("inside the table");
            let [exact, a, b, c] = [&exact, &table.entries[first], &table.entries[first + 1], &table.entries[first + 2]].map(|m| m.storage());
            let scale = exact.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let error = (0..exact.len())
                .map(|i| (w[0] * a[i] + w[1] * b[i] + w[2] * c[i] - exact[i]).abs())
                .fold(0.0, f64::max)
                / scale;
            if error <= SPEED_TABLE_TOLERANCE || cells > 100_000 {
                self.table = Some(table);
                return;
            }
            spacing = spacing_here / 2.0;
        }
    }

    /// Advances by `h` at speed `omega` (held), angular acceleration `omega_dot` (for the
    /// unbalance force only), modal force `modal_force` (held, length N) and the unbalance of
    /// each disk `(m eps, phase)`. No allocation unless `(omega, h)` changed.
    pub fn step(&mut self, omega: f64, omega_dot: f64, h: f64, modal_force: &[f64], unbalance: &[(f64, f64)]) {
        self.advance(omega, omega_dot, h, modal_force, unbalance, true);
    }

    /// [`step`](Self::step) with the exact cached matrices only, never the speed table: for the
    /// sub-steps of a communication step (a table is built for one step size; a sub-step size
    /// would rebuild it).
    pub fn sub_step(&mut self, omega: f64, omega_dot: f64, h: f64, modal_force: &[f64], unbalance: &[(f64, f64)]) {
        self.advance(omega, omega_dot, h, modal_force, unbalance, false);
    }

    fn advance(&mut self, omega: f64, omega_dot: f64, h: f64, modal_force: &[f64], unbalance: &[(f64, f64)], allow_table: bool) {
        let n = self.rotor.modes;
        let s = 2 * n;
        let exact_ready = self.cache.iter().any(|m| m.matches(omega, h));
        let ramp = !self.previous_omega.is_nan() && self.previous_omega.to_bits() != omega.to_bits();
        let use_table = allow_table && ramp && !exact_ready && self.table_max_speed > 0.0 && omega.abs() <= self.table_max_speed;
        if use_table && !matches!(&self.table, Some(t) if crate::linalg::same_step_size(t.h, h)) {
            self.build_speed_table(h);
        }
        let cached = if use_table { usize::MAX } else { self.ensure_matrices(omega, h) };
        self.previous_omega = omega;
        if !allow_table {
            self.advance_held(cached, omega, omega_dot, h, modal_force, unbalance);
            return;
        }
        // Input vector [x; p; Re q; Im q] with the unbalance
        // q_k = (Omega^2 - j Omega') e^{j phi} sum_d me_d e^{j beta_d} U_dk; then
        // x+ = E x + Gamma p + Hc Re q - Hs Im q = Re(...(Hc + j Hs) q) as derived above.
        self.input[..s].copy_from_slice(&self.state);
        self.input[s..s + n].copy_from_slice(modal_force);
        // The rotor angle's cosine and sine only for an unbalance that is there.
        let rotating_force = unbalance.iter().any(|&(me, _)| me != 0.0) && {
            let rotating = c64::new(omega * omega, -omega_dot) * c64::new(self.angle.cos(), self.angle.sin());
            self.input[s + n..].fill(0.0);
            let (re_q, im_q) = self.input[s + n..].split_at_mut(n);
            add_unbalance_forces(&self.rotor.unbalance_shapes, unbalance, rotating, re_q, im_q)
        };
        let width = s + 3 * n;
        // Without a rotating force the Hc, Hs columns multiply zeros: skip them (2 of 5 blocks).
        let used = if rotating_force { width } else { s + n };
        let input = &self.input[..used];
        if use_table {
            let table = self.table.as_ref().expect("built above");
            let (first, w) = table.stencil(omega).expect("omega is inside the table");
            table.entries[first].mul_vec(0, input, &mut self.state, w[0], false);
            table.entries[first + 1].mul_vec(0, input, &mut self.state, w[1], true);
            table.entries[first + 2].mul_vec(0, input, &mut self.state, w[2], true);
        } else {
            self.cache[cached].rows.mul_vec(0, input, &mut self.state, 1.0, false);
        }
        crate::linalg::flush_tiny(&mut self.state);
        self.angle += omega * h;
    }

    /// One sub-step with the forcing of held inputs ([`HeldForcing`]), computed on the first
    /// sub-step of that size with these inputs.
    fn advance_held(&mut self, cached: usize, omega: f64, omega_dot: f64, h: f64, modal_force: &[f64], unbalance: &[(f64, f64)]) {
        let n = self.rotor.modes;
        let s = 2 * n;
        let m = &mut self.cache[cached];
        if !m.held.matches(omega_dot, modal_force, unbalance) {
            let held = &mut m.held;
            held.omega_dot = omega_dot;
            held.modal_force.clear();
            held.modal_force.extend_from_slice(modal_force);
            held.unbalance.clear();
            held.unbalance.extend_from_slice(unbalance);
            // Q0 = (Omega^2 - j Omega') sum_d me_d e^{j beta_d} U_d, so that q = Q0 e^{j phi}.
            let factor = c64::new(omega * omega, -omega_dot);
            self.input[..2 * n].fill(0.0);
            let (re_q, im_q) = self.input[..2 * n].split_at_mut(n);
            held.rotating = add_unbalance_forces(&self.rotor.unbalance_shapes, unbalance, factor, re_q, im_q);
            held.constant.resize(s, 0.0);
            held.cos_part.resize(s, 0.0);
            held.sin_part.resize(s, 0.0);
            m.rows.mul_vec(s, modal_force, &mut held.constant, 1.0, false);
            if held.rotating {
                // Re q = Re Q0 cos - Im Q0 sin, Im q = Re Q0 sin + Im Q0 cos, so with the columns
                // [Hc | -Hs]: the cos part is [Hc | -Hs] [Re Q0; Im Q0], the sin part
                // [Hc | -Hs] [-Im Q0; Re Q0].
                let (q0, swapped) = self.input[..4 * n].split_at_mut(2 * n);
                for k in 0..n {
                    swapped[k] = -q0[n + k];
                    swapped[n + k] = q0[k];
                }
                m.rows.mul_vec(s + n, q0, &mut held.cos_part, 1.0, false);
                m.rows.mul_vec(s + n, swapped, &mut held.sin_part, 1.0, false);
            } else {
                held.cos_part.fill(0.0);
                held.sin_part.fill(0.0);
            }
            held.valid = true;
        }
        let held = &m.held;
        let (cos, sin) = if held.rotating { (self.angle.cos(), self.angle.sin()) } else { (0.0, 0.0) };
        self.input[..s].copy_from_slice(&self.state);
        m.rows.mul_vec(0, &self.input[..s], &mut self.state, 1.0, false);
        for (r, next) in self.state.iter_mut().enumerate() {
            *next = *next + held.constant[r] + cos * held.cos_part[r] + sin * held.sin_part[r];
        }
        crate::linalg::flush_tiny(&mut self.state);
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
