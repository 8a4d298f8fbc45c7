//! H-infinity synthesis by the two-Riccati formulas (Glover and Doyle 1988; the general D11 case
//! of Zhou, Doyle and Glover, "Robust and Optimal Control", 1996, Theorem 17.1), with the gamma
//! iteration and normalisation that SLICOT SB10AD and Matlab's hinfsyn use (SPEC.md section 7).
//!
//! Plant `P` maps `[w; u]` (nw disturbances, nu controls) to `[z; y]` (nz performance outputs, ny
//! measurements). Steps:
//! 1. D22 is set aside and restored at the end by the loop shift `K = K0 (I + D22 K0)^-1`.
//! 2. Safonov-Limebeer-Chiang normalisation: SVDs `D12 = U12 [0; S12] V12'`,
//!    `D21 = U21 [0, S21] V21'` turn `D12` into `[0; I]` and `D21` into `[0, I]` by orthogonal
//!    changes of `z` and `w` (norm preserving) and invertible changes of `u` and `y` (absorbed
//!    into the controller).
//! 3. At a trial gamma: X and Y from the two Riccati equations with the indefinite weights
//!    `R = D1.'D1. - diag(gamma^2 I, 0)`, `R~ = D.1 D.1' - diag(gamma^2 I, 0)`; feasible when
//!    gamma exceeds the Parrott bound, both solutions are stabilising and PSD and
//!    `rho(XY) < gamma^2`. Bisection on gamma to a relative tolerance.
//! 4. The central controller of Theorem 17.1 a relative margin (default 1e-5) above the smallest
//!    feasible gamma found (see `HinfOptions::final_gamma_margin`).
//!
//! A gamma counts as feasible only when both Riccati solutions meet the solver's full accuracy
//! (relative residual below 1e-9). Close to the optimum X grows without bound, so gammas that
//! SB10AD still accepts are rejected here (the largest rejected gamma was up to 7e-6 above
//! SB10AD's optimum on the fixtures). Accepting residuals up to 1e-6 instead gave controllers
//! whose closed-loop norm exceeded gamma by a few 1e-6, as SB10AD's own controllers do (hinfsyn's
//! closed loop exceeds its gamma by 8e-4 on the one-axis AMB fixture).

use super::care::{min_symmetric_eigenvalue, solve_care_factored, Quadratic};
use super::dense::*;
use super::statespace::{lft_lower, StateSpace};
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat, Side};

/// An augmented (generalised) plant with its channel sizes; inputs ordered `[w; u]`, outputs
/// `[z; y]`.
#[derive(Clone, Debug)]
pub struct AugmentedPlant {
    pub sys: StateSpace,
    pub nw: usize,
    pub nu: usize,
    pub nz: usize,
    pub ny: usize,
}

impl AugmentedPlant {
    pub fn new(sys: StateSpace, nw: usize, nu: usize, nz: usize, ny: usize) -> Result<Self, String> {
        if sys.inputs() != nw + nu {
            return Err(format!("plant has {} inputs, nw + nu = {}", sys.inputs(), nw + nu));
        }
        if sys.outputs() != nz + ny {
            return Err(format!("plant has {} outputs, nz + ny = {}", sys.outputs(), nz + ny));
        }
        if nu == 0 || ny == 0 {
            return Err("plant needs at least one control input (nu) and one measurement (ny)".into());
        }
        Ok(AugmentedPlant { sys, nw, nu, nz, ny })
    }
}

#[derive(serde::Deserialize)]
#[allow(non_snake_case)]
struct PlantJson {
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    C: Vec<Vec<f64>>,
    D: Vec<Vec<f64>>,
    nw: usize,
    nu: usize,
    nz: usize,
    ny: usize,
}

fn rows_to_mat(rows: &[Vec<f64>], nr: usize, nc: usize, name: &str) -> Result<Mat<f64>, String> {
    if rows.len() != nr || rows.iter().any(|r| r.len() != nc) {
        return Err(format!("{name}: expected {nr} rows of {nc} numbers"));
    }
    Ok(Mat::<f64>::from_fn(nr, nc, |r, c| rows[r][c]))
}

/// An augmented plant from JSON: `{"A": [[..], ..], "B": .., "C": .., "D": .., "nw": .., "nu": ..,
/// "nz": .., "ny": ..}` with matrices as arrays of rows (an order-0 plant has `"A": []` and B, C
/// with empty rows); other fields are ignored. The format of `rotorsim/tests/data/hinf/*.json`.
pub fn read_plant_json(text: &str) -> Result<AugmentedPlant, String> {
    let p: PlantJson = serde_json::from_str(text).map_err(|e| format!("plant JSON: {e}"))?;
    let n = p.A.len();
    let (m, q) = (p.nw + p.nu, p.nz + p.ny);
    let a = rows_to_mat(&p.A, n, n, "A")?;
    let b = if n == 0 { zeros(0, m) } else { rows_to_mat(&p.B, n, m, "B")? };
    let c = if n == 0 { zeros(q, 0) } else { rows_to_mat(&p.C, q, n, "C")? };
    let d = rows_to_mat(&p.D, q, m, "D")?;
    AugmentedPlant::new(StateSpace::new(a, b, c, d)?, p.nw, p.nu, p.nz, p.ny)
}

/// Options of the gamma iteration.
#[derive(Clone, Copy, Debug)]
pub struct HinfOptions {
    /// Stop bisecting when `(gamma_feasible - gamma_infeasible) <= relative_tolerance * gamma_feasible`.
    pub relative_tolerance: f64,
    /// Give up when no gamma below this is feasible.
    pub gamma_max: f64,
    /// The controller is built at `(1 + final_gamma_margin)` times the smallest feasible gamma
    /// found. At the bisection's own end point the central controller is so ill-conditioned
    /// (`(I - YX/gamma^2)^-1` nearly singular) that rounding lifted the closed-loop norm 4e-7
    /// above gamma on the textbook problem; a small step back keeps `||F_l(P, K)|| <= gamma`.
    pub final_gamma_margin: f64,
}

impl Default for HinfOptions {
    fn default() -> Self {
        HinfOptions { relative_tolerance: 1e-6, gamma_max: 1e12, final_gamma_margin: 1e-5 }
    }
}

/// A synthesised controller `u = K y` with its bounds.
#[derive(Clone, Debug)]
pub struct HinfDesign {
    pub controller: StateSpace,
    /// The gamma the controller was built at (smallest feasible gamma found, times
    /// `1 + final_gamma_margin`): `||F_l(P, K)||_inf < gamma`.
    pub gamma: f64,
    /// The largest gamma rejected: infeasible, or so close to the optimum that a Riccati solution
    /// missed full accuracy. Within about 1e-5 of the optimum this is not a strict lower bound on
    /// the achievable norm (SLICOT's controllers can do a few 1e-6 better).
    pub gamma_infeasible: f64,
    pub closed_loop: StateSpace,
    /// Gamma values tried.
    pub iterations: usize,
}

/// The plant after normalisation (D22 removed, D12 = [0; I], D21 = [0, I]).
pub(super) struct Normalised {
    pub(super) a: Mat<f64>,
    pub(super) b1: Mat<f64>,
    pub(super) b2: Mat<f64>,
    pub(super) c1: Mat<f64>,
    pub(super) c2: Mat<f64>,
    pub(super) d11: Mat<f64>,
    pub(super) d12: Mat<f64>,
    pub(super) d21: Mat<f64>,
    /// u = u_scale * u~
    pub(super) u_scale: Mat<f64>,
    /// y~ = y_scale * y
    pub(super) y_scale: Mat<f64>,
    /// Parrott lower bound on gamma.
    pub(super) gamma_parrott: f64,
}

fn rank_tolerance(s_max: f64) -> f64 {
    1e-12 * s_max.max(f64::MIN_POSITIVE)
}

pub(super) fn normalise(p: &AugmentedPlant) -> Result<Normalised, String> {
    let (nw, nu, nz, ny) = (p.nw, p.nu, p.nz, p.ny);
    let n = p.sys.order();
    let s = &p.sys;
    let b1 = sub(&s.b, 0, n, 0, nw);
    let b2 = sub(&s.b, 0, n, nw, nu);
    let c1 = sub(&s.c, 0, nz, 0, n);
    let c2 = sub(&s.c, nz, ny, 0, n);
    let d11 = sub(&s.d, 0, nz, 0, nw);
    let d12 = sub(&s.d, 0, nz, nw, nu);
    let d21 = sub(&s.d, nz, ny, 0, nw);
    if nz < nu {
        return Err(format!("D12 ({nz}x{nu}) cannot have full column rank: fewer performance outputs than controls"));
    }
    if nw < ny {
        return Err(format!("D21 ({ny}x{nw}) cannot have full row rank: fewer disturbances than measurements"));
    }
    // D12 = Uf [S; 0] V'  ->  with U = [Uf(:, nu..), Uf(:, ..nu)]:  D12 = U [0; S] V'.
    let svd12 = d12.svd().map_err(|e| format!("SVD of D12 failed: {e:?}"))?;
    let s12: Vec<f64> = svd12.S().column_vector().iter().copied().collect();
    if !(s12[nu - 1] > rank_tolerance(s12[0]) && s12[0] > 0.0) {
        return Err(format!("D12 does not have full column rank (singular values {s12:?}): every control must be penalised in z"));
    }
    let uf = svd12.U();
    let u12 = Mat::<f64>::from_fn(nz, nz, |r, c| if c < nz - nu { uf[(r, c + nu)] } else { uf[(r, c - (nz - nu))] });
    let u_scale = Mat::<f64>::from_fn(nu, nu, |r, c| svd12.V()[(r, c)] / s12[c]);
    // D21 = U [S, 0] Vf'  ->  with V = [Vf(:, ny..), Vf(:, ..ny)]:  D21 = U [0, S] V'.
    let svd21 = d21.svd().map_err(|e| format!("SVD of D21 failed: {e:?}"))?;
    let s21: Vec<f64> = svd21.S().column_vector().iter().copied().collect();
    if !(s21[ny - 1] > rank_tolerance(s21[0]) && s21[0] > 0.0) {
        return Err(format!("D21 does not have full row rank (singular values {s21:?}): every measurement must carry noise"));
    }
    let vf = svd21.V();
    let v21 = Mat::<f64>::from_fn(nw, nw, |r, c| if c < nw - ny { vf[(r, c + ny)] } else { vf[(r, c - (nw - ny))] });
    let y_scale = Mat::<f64>::from_fn(ny, ny, |r, c| svd21.U()[(c, r)] / s21[r]);
    // z~ = U12' z, w = V21 w~, u = u_scale u~, y~ = y_scale y
    let u12t = t(&u12);
    let nd11 = &u12t * &d11 * &v21;
    let nd12 = &u12t * &d12 * &u_scale;
    let nd21 = &y_scale * &d21 * &v21;
    let gamma_parrott = sigma_max(&sub(&nd11, 0, nz - nu, 0, nw)).max(sigma_max(&sub(&nd11, 0, nz, 0, nw - ny)));
    Ok(Normalised {
        a: s.a.clone(),
        b1: &b1 * &v21,
        b2: &b2 * &u_scale,
        c1: &u12t * &c1,
        c2: &y_scale * &c2,
        d11: nd11,
        d12: nd12,
        d21: nd21,
        u_scale,
        y_scale,
        gamma_parrott,
    })
}

/// True when the Hamiltonian `m` has an eigenvalue on the imaginary axis: `|Re| <= 1e-8 |lambda|`
/// (a damping ratio of 1e-8; rotor modes have 1e-4 and more) or within rounding of zero,
/// `100 eps |m|_F`. A threshold relative to `|m|` alone flagged the bending modes of the flexible
/// rotor fixture, whose Hamiltonian has norm 9e9 from the weights' fast poles.
/// The eigenvalues and the floor are taken after a diagonal (Osborne) balancing of `m`, which
/// leaves the eigenvalues unchanged: a dynamic displacement weight puts `C1'C1` entries of 1e15
/// into the rig's Hamiltonian, and a floor on the unbalanced norm (66 there) flagged every
/// lightly damped rotor mode as an imaginary-axis zero.
fn has_imaginary_axis_eigenvalue(m: &Mat<f64>) -> Result<bool, String> {
    let t = super::amb_plant::balancing_scaling(m);
    let m = Mat::<f64>::from_fn(m.nrows(), m.ncols(), |r, c| m[(r, c)] * t[c] / t[r]);
    let ev = m.eigenvalues().map_err(|e| format!("eigenvalues failed: {e:?}"))?;
    let floor = 100.0 * f64::EPSILON * fro(&m);
    Ok(ev.iter().any(|l| l.re.abs() <= 1e-8 * l.norm() + floor))
}

/// PBH test: every eigenvalue `lambda` of `A` with `Re >= 0` must satisfy
/// `rank [A - lambda I, B] = n`.
fn stabilisable(a: &Mat<f64>, b: &Mat<f64>) -> Result<bool, String> {
    let n = a.nrows();
    if n == 0 {
        return Ok(true);
    }
    let ev = a.eigenvalues().map_err(|e| format!("eigenvalues of A failed: {e:?}"))?;
    let scale = fro(a) + fro(b);
    for l in ev.iter().filter(|l| l.re >= -1e-12 * scale) {
        let m = b.ncols();
        let pbh = Mat::<c64>::from_fn(n, n + m, |r, c| {
            if c < n {
                c64::new(a[(r, c)], 0.0) - if r == c { *l } else { c64::new(0.0, 0.0) }
            } else {
                c64::new(b[(r, c - n)], 0.0)
            }
        });
        let s = pbh.singular_values().map_err(|e| format!("PBH SVD failed: {e:?}"))?;
        // 1e-12 relative: a truly uncontrollable mode gives ~n eps; physical units make honest
        // ones small too (a flexible-rotor plant in m and m/s measured 2e-10 relative).
        if !(s[n - 1] > 1e-12 * scale) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Assumption checks of the two-Riccati theory on the normalised plant, with errors naming the
/// failing one.
pub(super) fn check_assumptions(np: &Normalised) -> Result<(), String> {
    if !stabilisable(&np.a, &np.b2)? {
        return Err("(A, B2) is not stabilisable: an unstable mode cannot be reached by the controls".into());
    }
    if !stabilisable(&t(&np.a), &t(&np.c2))? {
        return Err("(C2, A) is not detectable: an unstable mode is not seen by the measurements".into());
    }
    // The gamma -> infinity Hamiltonians (the H2 ones). With D12 = [0; I]:
    // [A - B2 D12'C1, -B2 B2'; -C1'(I - D12 D12')C1, -(A - B2 D12'C1)'] has an imaginary eigenvalue
    // exactly when P12 = (A, B2, C1, D12) has a zero or an uncontrollable/unobservable mode on it.
    let nz = np.c1.nrows();
    let a12 = &np.a - &np.b2 * &t(&np.d12) * &np.c1;
    let q12 = &t(&np.c1) * &(&eye(nz) - &np.d12 * &t(&np.d12)) * &np.c1;
    let h12 = blocks(&[&[&a12, &scale(&(&np.b2 * &t(&np.b2)), -1.0)], &[&scale(&q12, -1.0), &scale(&t(&a12), -1.0)]]);
    if has_imaginary_axis_eigenvalue(&h12)? {
        return Err("P12 = (A, B2, C1, D12) has a zero on the imaginary axis (rank [A - jwI, B2; C1, D12] < n + nu)".into());
    }
    let a21 = &np.a - &np.b1 * &t(&np.d21) * &np.c2;
    let q21 = &np.b1 * &(&eye(np.b1.ncols()) - &t(&np.d21) * &np.d21) * &t(&np.b1);
    let h21 = blocks(&[&[&t(&a21), &scale(&(&t(&np.c2) * &np.c2), -1.0)], &[&scale(&q21, -1.0), &scale(&a21, -1.0)]]);
    if has_imaginary_axis_eigenvalue(&h21)? {
        return Err("P21 = (A, B1, C2, D21) has a zero on the imaginary axis (rank [A - jwI, B1; C2, D21] < n + ny)".into());
    }
    Ok(())
}

/// `I - D R^-1 D'` cancels exactly in common cases (e.g. D21 square: the Y Riccati's constant
/// term is zero); entries at rounding level of an O(1) matrix are set to zero so that the Riccati
/// solver is not handed noise as its constant term.
fn without_rounding(m: &Mat<f64>) -> Mat<f64> {
    let floor = 64.0 * f64::EPSILON * (1.0 + m.norm_max());
    Mat::<f64>::from_fn(m.nrows(), m.ncols(), |r, c| if m[(r, c)].abs() < floor { 0.0 } else { m[(r, c)] })
}

/// Controller `u~ = K~ y~` for the normalised plant at `gamma` (central controller of ZDG
/// Theorem 17.1), or why gamma is infeasible.
fn central_controller(np: &Normalised, gamma: f64) -> Result<StateSpace, String> {
    let (x, y) = riccati_pair(np, gamma)?;
    controller_from_pair(np, gamma, &x, &y)
}

/// `R = D1.'D1. - diag(gamma^2 I, 0)` and `R~ = D.1 D.1' - diag(gamma^2 I, 0)` with their
/// inverses, and `B = [B1 B2]`, `C = [C1; C2]`, `D1. = [D11 D12]`, `D.1 = [D11; D21]`.
struct RiccatiWeights {
    b: Mat<f64>,
    c: Mat<f64>,
    d1_: Mat<f64>,
    d_1: Mat<f64>,
    r_inv: Mat<f64>,
    rt_inv: Mat<f64>,
}

fn riccati_weights(np: &Normalised, gamma: f64) -> Result<RiccatiWeights, String> {
    let (nw, nz) = (np.b1.ncols(), np.c1.nrows());
    let g2 = gamma * gamma;
    if !(gamma > np.gamma_parrott) {
        return Err(format!("gamma {gamma} is not above the Parrott bound {}", np.gamma_parrott));
    }
    let b = blocks(&[&[&np.b1, &np.b2]]);
    let c = blocks(&[&[&np.c1], &[&np.c2]]);
    let d1_ = blocks(&[&[&np.d11, &np.d12]]); // D1. = [D11 D12], nz x (nw+nu)
    let d_1 = blocks(&[&[&np.d11], &[&np.d21]]); // D.1 = [D11; D21], (nz+ny) x nw
    let mut r = &t(&d1_) * &d1_;
    for i in 0..nw {
        r[(i, i)] -= g2;
    }
    let mut r_t = &d_1 * &t(&d_1);
    for i in 0..nz {
        r_t[(i, i)] -= g2;
    }
    // Invertible when gamma exceeds the Parrott bound (checked above); no condition check, since
    // entries gamma^2 beside entries 1 make the condition number large at large gamma by design.
    let r_inv = r.partial_piv_lu().inverse();
    let rt_inv = r_t.partial_piv_lu().inverse();
    Ok(RiccatiWeights { b, c, d1_, d_1, r_inv, rt_inv })
}

/// The stabilising solutions `X`, `Y` of the two Riccati equations of ZDG Theorem 17.1 at
/// `gamma`, checked positive semidefinite and coupled (`rho(XY) < gamma^2`), or why not.
pub(super) fn riccati_pair(np: &Normalised, gamma: f64) -> Result<(Mat<f64>, Mat<f64>), String> {
    let n = np.a.nrows();
    let (nw, nz) = (np.b1.ncols(), np.c1.nrows());
    let g2 = gamma * gamma;
    let RiccatiWeights { b, c, d1_, d_1, r_inv, rt_inv } = riccati_weights(np, gamma)?;
    // X: H_inf = [A 0; -C1'C1 -A'] - [B; -C1'D1.] R^-1 [D1.'C1, B']
    let ax = &np.a - &b * &r_inv * &t(&d1_) * &np.c1;

    let qx = sym(&(&t(&np.c1) * &without_rounding(&(&eye(nz) - &d1_ * &r_inv * &t(&d1_))) * &np.c1));
    let x = solve_care_factored(&ax, &Quadratic { b: b.clone(), r_inv: sym(&r_inv) }, &qx).map_err(|e| format!("X Riccati: {e}"))?.x;
    // Y: J_inf = [A' 0; -B1B1' -A] - [C'; -B1D.1'] R~^-1 [D.1 B1', C]
    let ay = &t(&np.a) - &t(&c) * &rt_inv * &d_1 * &t(&np.b1);

    let qy = sym(&(&np.b1 * &without_rounding(&(&eye(nw) - &t(&d_1) * &rt_inv * &d_1)) * &t(&np.b1)));
    let y = solve_care_factored(&ay, &Quadratic { b: t(&c), r_inv: sym(&rt_inv) }, &qy).map_err(|e| format!("Y Riccati: {e}"))?.x;
    let psd_tol = |m: &Mat<f64>| -1e-9 * sigma_max(m).max(1.0);
    let (x_min, y_min) = (min_symmetric_eigenvalue(&x)?, min_symmetric_eigenvalue(&y)?);
    if x_min < psd_tol(&x) {
        return Err(format!("X is not positive semidefinite (smallest eigenvalue {x_min:.3e})"));
    }
    if y_min < psd_tol(&y) {
        return Err(format!("Y is not positive semidefinite (smallest eigenvalue {y_min:.3e})"));
    }
    let rho = if n == 0 { 0.0 } else { (&x * &y).eigenvalues().map_err(|e| format!("eig(XY): {e:?}"))?.iter().map(|l| l.norm()).fold(0.0, f64::max) };
    if !(rho < g2) {
        return Err(format!("spectral radius of XY {rho:.6e} is not below gamma^2 = {g2:.6e}"));
    }
    Ok((x, y))
}

/// The central controller of ZDG Theorem 17.1 for the normalised plant at `gamma`, built from
/// given `X`, `Y` (the Riccati solutions, or any pair the caller has shown to satisfy the
/// Riccati inequalities; the caller checks the closed loop).
pub(super) fn controller_from_pair(np: &Normalised, gamma: f64, x: &Mat<f64>, y: &Mat<f64>) -> Result<StateSpace, String> {
    let n = np.a.nrows();
    let (nw, nu, nz, ny) = (np.b1.ncols(), np.b2.ncols(), np.c1.nrows(), np.c2.nrows());
    let g2 = gamma * gamma;
    let RiccatiWeights { b, c, d1_, d_1, r_inv, rt_inv } = riccati_weights(np, gamma)?;
    // F = -R^-1 (D1.'C1 + B'X), L = -(B1 D.1' + Y C') R~^-1
    let f = scale(&(&r_inv * &(&t(&d1_) * &np.c1 + &t(&b) * x)), -1.0);
    let l = scale(&(&(&np.b1 * &t(&d_1) + y * &t(&c)) * &rt_inv), -1.0);
    let f2 = sub(&f, nw, nu, 0, n);
    let f12 = sub(&f, nw - ny, ny, 0, n);
    let l2 = sub(&l, 0, n, nz, ny);
    let l12 = sub(&l, 0, n, nz - nu, nu);
    let (p1, q1) = (nz - nu, nw - ny);
    let d1111 = sub(&np.d11, 0, p1, 0, q1);
    let d1112 = sub(&np.d11, 0, p1, q1, ny);
    let d1121 = sub(&np.d11, p1, nu, 0, q1);
    let d1122 = sub(&np.d11, p1, nu, q1, ny);
    let inv_a = inv(&(&scale(&eye(p1), g2) - &d1111 * &t(&d1111)), "gamma^2 I - D1111 D1111'")?;
    let inv_b = inv(&(&scale(&eye(q1), g2) - &t(&d1111) * &d1111), "gamma^2 I - D1111' D1111")?;
    let dk11 = scale(&(&(&d1121 * &t(&d1111) * &inv_a * &d1112) + &d1122), -1.0);
    let m12 = sym(&(&eye(nu) - &d1121 * &inv_b * &t(&d1121)));
    let m21 = sym(&(&eye(ny) - &t(&d1112) * &inv_a * &d1112));
    let dk12 = m12.llt(Side::Lower).map_err(|_| "I - D1121 (gamma^2 I - D1111'D1111)^-1 D1121' is not positive definite".to_string())?.L().to_owned();
    let dk21 = t(&m21.llt(Side::Lower).map_err(|_| "I - D1112'(gamma^2 I - D1111 D1111')^-1 D1112 is not positive definite".to_string())?.L().to_owned());
    let z = inv(&(&eye(n) - &scale(&(y * x), 1.0 / g2)), "I - Y X / gamma^2")?;
    let bk2 = &z * &(&np.b2 + &l12) * &dk12;
    let ck2 = scale(&(&dk21 * &(&np.c2 + &f12)), -1.0);
    let dk12_inv = inv(&dk12, "D^12")?;
    let dk21_inv = inv(&dk21, "D^21")?;
    let bk1 = &scale(&(&z * &l2), -1.0) + &bk2 * &dk12_inv * &dk11;
    let ck1 = &f2 + &dk11 * &dk21_inv * &ck2;
    let ak = &(&np.a + &b * &f) + &bk1 * &dk21_inv * &ck2;
    StateSpace::new(ak, bk1, ck1, dk11)
}

/// Undo the normalisation and the D22 loop shift: `u = u_scale K~ y_scale y` is `K0`, then
/// `K = K0 (I + D22 K0)^-1`.
pub(super) fn controller_for_plant(p: &AugmentedPlant, np: &Normalised, k_n: StateSpace) -> Result<StateSpace, String> {
    let k0 = StateSpace { a: k_n.a, b: &k_n.b * &np.y_scale, c: &np.u_scale * &k_n.c, d: &np.u_scale * &k_n.d * &np.y_scale, sample_time: None };
    let d22 = sub(&p.sys.d, p.nz, p.ny, p.nw, p.nu);
    if fro(&d22) == 0.0 {
        return Ok(k0);
    }
    // u = Ck xk + Dk (y - D22 u)  =>  u = M (Ck xk + Dk y), M = (I + Dk D22)^-1
    let m = inv(&(&eye(p.nu) + &k0.d * &d22), "I + Dk D22 (loop shift of D22)")?;
    let bd = &k0.b * &d22 * &m;
    Ok(StateSpace {
        a: &k0.a - &bd * &k0.c,
        b: &k0.b - &bd * &k0.d,
        c: &m * &k0.c,
        d: &m * &k0.d,
        sample_time: None,
    })
}

/// A controller achieving `||F_l(P, K)||_inf < gamma`, or why none exists at this gamma.
pub fn hinf_controller_at(p: &AugmentedPlant, gamma: f64) -> Result<StateSpace, String> {
    let np = normalise(p)?;
    check_assumptions(&np)?;
    let k = central_controller(&np, gamma)?;
    controller_for_plant(p, &np, k)
}

/// Optimal H-infinity synthesis: bisection on gamma between an infeasible and a feasible value to
/// `options.relative_tolerance`, and the central controller at the feasible end.
pub fn hinf_synthesis(p: &AugmentedPlant, options: HinfOptions) -> Result<HinfDesign, String> {
    if p.sys.sample_time.is_some() {
        return Err("H-infinity synthesis: continuous-time plants only (discretise the controller afterwards)".into());
    }
    let np = normalise(p)?;
    check_assumptions(&np)?;
    let mut iterations = 0;
    let mut lo = np.gamma_parrott;
    let mut hi = (10.0 * lo).max(1.0);
    let mut best = loop {
        iterations += 1;
        match central_controller(&np, hi) {
            Ok(k) => break k,
            Err(_) if hi < options.gamma_max => {
                lo = hi;
                hi *= 10.0;
            }
            Err(e) => return Err(format!("no gamma below {:.3e} is feasible (last reason: {e})", options.gamma_max)),
        }
    };
    while hi - lo > options.relative_tolerance * hi {
        iterations += 1;
        let mid = if lo > 0.0 && hi / lo > 4.0 { (lo * hi).sqrt() } else { 0.5 * (lo + hi) };
        match central_controller(&np, mid) {
            Ok(k) => {
                hi = mid;
                best = k;
            }
            Err(_) => lo = mid,
        }
    }
    let gamma = hi * (1.0 + options.final_gamma_margin);
    if options.final_gamma_margin > 0.0 {
        best = central_controller(&np, gamma).map_err(|e| format!("controller at gamma {gamma} (margin above the feasible {hi}): {e}"))?;
    }
    let controller = controller_for_plant(p, &np, best)?;
    let closed_loop = lft_lower(&p.sys, p.nu, p.ny, &controller)?;
    Ok(HinfDesign { controller, gamma, gamma_infeasible: lo, closed_loop, iterations })
}
