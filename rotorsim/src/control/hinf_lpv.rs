//! Gain-scheduled H-infinity synthesis on a speed segment by two Riccati equations: a certified
//! alternative to the LMIs (3.47) for plants the interior-point solver cannot handle (the thesis
//! rig, docs/CONTROL.md).
//!
//! The polytope has two vertex plants that differ in `A` only (thesis Fig. 3.19: the gyroscopic
//! term is fed back around the plant at rest, so `A(Omega) = A_c + theta dA`, `theta` in
//! [-1, 1]). Write `dA = D E` (SVD, rank r). The LPV problem is feasible at `gamma` if one pair
//! `X, Y` satisfies the Riccati *inequalities* of ZDG Theorem 17.1 at every `theta` with
//! `rho(XY) < gamma^2` (the projected LMIs (3.47) in Riccati form, Gahinet and Apkarian 1994).
//! Such a pair is found from one Riccati pair: the H-infinity problem of the centre plant with
//! `r` extra disturbances entering through `s D` and `r` extra performance outputs `(gamma / s)
//! E x`. Its X equation is the centre's plus `(s/gamma)^2 X D D' X + (gamma/s)^2 E'E`, and since
//! `theta (X D E + E'D' X) <= (s/gamma)^2 X D D' X + (gamma/s)^2 E'E` for `|theta| <= 1`, its
//! solution satisfies every vertex's X inequality (likewise Y, with `s^2 D D' + Y E'E Y / s^2`).
//! This is Petersen's quadratic-stabilisation bound: sufficient, not necessary, so the gamma
//! found is an upper bound of the LMI optimum; the scalar `s` is searched.
//!
//! The vertex controllers are the central controller of Theorem 17.1 built with that one `X, Y`
//! and the vertex's `A`. Only the controller's `A_K` depends on `A`, affinely, so the convex
//! combination of the two vertex controllers (3.41) is the central controller of the
//! interpolated plant, and the closed loop is affine in `theta`.
//!
//! Nothing above is taken on trust: the result counts only when one closed-loop Lyapunov matrix
//! satisfies the bounded-real LMI of both vertex closed loops, checked by eigenvalues in the
//! coordinates where it is the identity, against a rounding bound ([`bounded_real_check`]). The
//! LMI being affine in the closed loop for a fixed Lyapunov matrix, that certifies every speed of
//! the segment (3.49). The candidates are the vertex closed loops' own storage functions (the
//! stabilising solutions of their bounded-real Riccati equations), their mean, and the same for
//! the centre closed loop with Petersen's channels. The design runs on plants shifted by a decay
//! rate (`RiccatiLpvOptions::decay_rate`), which gives the certificate strict slack.

use super::dense::*;
use super::hinf::{check_assumptions, controller_for_plant, controller_from_pair, normalise, riccati_pair, AugmentedPlant};
use super::statespace::{hinf_norm, lft_lower, StateSpace};
use faer::Mat;

/// Options of [`riccati_lpv_synthesis`].
#[derive(Clone, Copy, Debug)]
pub struct RiccatiLpvOptions {
    /// Stop bisecting gamma at this relative width.
    pub relative_tolerance: f64,
    /// Points per decade of the search over the uncertainty scale `s`.
    pub scale_points_per_decade: usize,
    /// Size of an extra disturbance `eps I` on every state and performance output `eps x`,
    /// relative to `||B1||` and `||C1||` (default 0: off). It makes `X` and `Y` positive
    /// definite; the certificate does not need that, and on the rig it only raised gamma.
    pub regularisation: f64,
    /// Decay rate `a` [1/s] the design guarantees: the synthesis runs on the plants shifted by
    /// `a I` and the controllers are shifted back, so every closed-loop pole lies left of `-a`
    /// and the certificate has slack `2 a P` along every direction. Without it the bounded-real
    /// inequality of the rig's loop is singular to rounding along modes that neither w moves nor
    /// z sees, and no Lyapunov matrix certifies two different vertices.
    pub decay_rate: f64,
    pub verbose: bool,
}

impl Default for RiccatiLpvOptions {
    fn default() -> Self {
        RiccatiLpvOptions { relative_tolerance: 1e-4, scale_points_per_decade: 4, regularisation: 0.0, decay_rate: 0.5, verbose: false }
    }
}

/// A certified gain-scheduled controller on the segment between two vertex plants.
#[derive(Clone, Debug)]
pub struct RiccatiLpvDesign {
    /// Certified level: every frozen speed of the segment has closed-loop norm below it.
    pub gamma: f64,
    /// The level the Riccati pair and the controllers were built at.
    pub riccati_gamma: f64,
    /// One controller per vertex; they differ in `A` only.
    pub controllers: Vec<StateSpace>,
    /// The common closed-loop Lyapunov matrix (plant states, then controller states).
    pub lyapunov: Mat<f64>,
    /// Each vertex's bounded-real LMI with the common Lyapunov matrix at `gamma`.
    pub certificate: Vec<BoundedRealCheck>,
    /// Each vertex closed loop's H-infinity norm (Hamiltonian bisection), at most `gamma`.
    pub vertex_norms: Vec<f64>,
    /// The uncertainty scale `s` of the design and the rank of `dA`.
    pub scale: f64,
    pub rank: usize,
    /// Each vertex's LTI Riccati optimum: lower bounds of any LPV gamma.
    pub vertex_optima: Vec<f64>,
    /// Riccati pairs tried.
    pub evaluations: usize,
}

/// The bounded-real LMI `[A'P + PA, PB, C'; B'P, -g I, D'; C, D, -g I] < 0` of a closed loop,
/// checked in the coordinates where `P = I` (`P = L L'`, `A~ = L'A L^-T`, `B~ = L'B`,
/// `C~ = C L^-T`; a congruence, so definiteness is the same). There its state block is
/// `A~ + A~'`, whose eigenvalues are decay rates [1/s]: forming `A'P + PA` directly cancels the
/// oscillation of lightly damped modes and leaves only rounding.
#[derive(Clone, Copy, Debug)]
pub struct BoundedRealCheck {
    /// Largest eigenvalue of the transformed LMI: negative when certified.
    pub largest: f64,
    /// Rounding bound on `largest`: `n eps (2 |A~| + |B~| + |C~| + |D| + g) cond(L)`, with
    /// `cond(L)` the growth of the triangular transformations.
    pub rounding: f64,
}

impl BoundedRealCheck {
    pub fn certified(&self) -> bool {
        self.largest < -self.rounding
    }
}

pub fn bounded_real_check(closed: &StateSpace, p: &Mat<f64>, gamma: f64) -> Result<BoundedRealCheck, String> {
    let (nw, nz) = (closed.inputs(), closed.outputs());
    let n = closed.order();
    let Ok(llt) = sym(p).llt(faer::Side::Lower) else {
        return Ok(BoundedRealCheck { largest: f64::INFINITY, rounding: 0.0 });
    };
    let l = llt.L().to_owned();
    let l_inv = inv(&l, "the Cholesky factor of the Lyapunov matrix")?;
    let a = &(&t(&l) * &closed.a) * &t(&l_inv);
    let b = &t(&l) * &closed.b;
    let c = &closed.c * &t(&l_inv);
    let m = blocks(&[
        &[&(&a + &t(&a)), &b, &t(&c)],
        &[&t(&b), &scale(&eye(nw), -gamma), &t(&closed.d)],
        &[&c, &closed.d, &scale(&eye(nz), -gamma)],
    ]);
    let ev = sym(&m).self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("eigenvalues of the bounded-real LMI failed: {e:?}"))?;
    let largest = *ev.last().unwrap_or(&f64::NEG_INFINITY);
    let growth = sigma_max(&l) * sigma_max(&l_inv);
    let size = (n + nw + nz) as f64;
    let rounding = size * f64::EPSILON * (2.0 * sigma_max(&a) + sigma_max(&b) + sigma_max(&c) + sigma_max(&closed.d) + gamma) * growth;
    Ok(BoundedRealCheck { largest, rounding })
}

/// The closed-loop bounded-real Riccati equation of the certificate is solved this factor above
/// the level of the controllers, and the certificate checked at `CERTIFICATE_GAMMA_FACTOR`: a
/// Riccati equation makes the bounded-real inequality hold with equality along the worst-case
/// disturbance, so it is strict only above its own level.
const RICCATI_GAMMA_FACTOR: f64 = 1.001;
pub const CERTIFICATE_GAMMA_FACTOR: f64 = 1.01;

fn same(a: &Mat<f64>, b: &Mat<f64>) -> bool {
    fro(&(a - b)) <= 1e-12 * (fro(a) + fro(b)).max(f64::MIN_POSITIVE)
}

/// The plant with state matrix `a` and extra disturbances `w_d` entering through `bd` and extra
/// performance outputs `z_d = ce x`: inputs `[w; w_d; u]`, outputs `[z; z_d; y]`.
fn with_channels(p: &AugmentedPlant, a: &Mat<f64>, bd: &Mat<f64>, ce: &Mat<f64>) -> Result<AugmentedPlant, String> {
    let (n, nw, nu, nz, ny) = (p.sys.order(), p.nw, p.nu, p.nz, p.ny);
    let r = bd.ncols();
    assert_eq!(ce.nrows(), r, "one extra output per extra input");
    let sys = &p.sys;
    let b = blocks(&[&[&sub(&sys.b, 0, n, 0, nw), bd, &sub(&sys.b, 0, n, nw, nu)]]);
    let c = blocks(&[&[&sub(&sys.c, 0, nz, 0, n)], &[ce], &[&sub(&sys.c, nz, ny, 0, n)]]);
    let dm = blocks(&[
        &[&sub(&sys.d, 0, nz, 0, nw), &zeros(nz, r), &sub(&sys.d, 0, nz, nw, nu)],
        &[&zeros(r, nw), &zeros(r, r), &zeros(r, nu)],
        &[&sub(&sys.d, nz, ny, 0, nw), &zeros(ny, r), &sub(&sys.d, nz, ny, nw, nu)],
    ]);
    AugmentedPlant::new(StateSpace::new(a.clone(), b, c, dm)?, nw + r, nu, nz + r, ny)
}

/// The plant with `eps_w I` added to its disturbances and `eps_z I` to its performance outputs
/// (zero feedthrough): its closed-loop norm bounds the original's.
fn regularised(p: &AugmentedPlant, eps_w: f64, eps_z: f64) -> Result<AugmentedPlant, String> {
    let n = p.sys.order();
    let d = eye(n);
    with_channels(p, &p.sys.a, &scale(&d, eps_w), &scale(&d, eps_z))
}

/// A common Lyapunov matrix for the two vertex closed loops, or why none was found. The closed
/// loop is affine in `theta` too (`A_cl = A_c + theta dA_cl`, `dA_cl = D_cl E_cl`), so the same
/// bound applies: the stabilising solution of the bounded-real Riccati equation of the centre
/// closed loop with the channels `s D_cl`, `(g / s) E_cl` (it exists when that loop's norm is
/// below `g`) satisfies both vertices' bounded-real inequalities. It is searched over `s` and
/// checked, at `CERTIFICATE_GAMMA_FACTOR` above the Riccati level, where the inequality is strict.
/// The stabilising solution of the bounded-real Riccati equation of `sys` at level `g`
/// (`A'P + PA + (PB + C'D) R^-1 (B'P + D'C) + C'C = 0`, `R = g^2 I - D'D`), divided by `g`
/// (the normalisation of [`bounded_real_check`]).
fn bounded_real_storage(sys: &StateSpace, g: f64) -> Result<Mat<f64>, String> {
    let (b, c, dm) = (&sys.b, &sys.c, &sys.d);
    let mut r = scale(&(&t(dm) * dm), -1.0);
    for i in 0..r.nrows() {
        r[(i, i)] += g * g;
    }
    let r_inv = sym(&inv(&r, "g^2 I - D'D")?);
    // As the CARE A_h'P + P A_h - P (-B R^-1 B') P + C'(I + D R^-1 D')C = 0, A_h = A + B R^-1 D'C.
    let a_h = &sys.a + &(b * &r_inv * &t(dm) * c);
    let q = sym(&(&t(c) * &(&eye(c.nrows()) + &(dm * &r_inv * &t(dm))) * c));
    let sol = super::care::solve_care_factored(&a_h, &super::care::Quadratic { b: b.clone(), r_inv: scale(&r_inv, -1.0) }, &q)?;
    Ok(scale(&sym(&sol.x), 1.0 / g))
}

/// The least level, from `start` up in steps of 5 % to `stop`, at which [`common_lyapunov`]
/// certifies both vertex closed loops.
fn certified_level(shifted: &[StateSpace], closed: &[StateSpace], start: f64, stop: f64) -> Result<(Mat<f64>, Vec<BoundedRealCheck>, f64), String> {
    let mut levels = Vec::new();
    let mut level = start;
    while level < stop {
        levels.push(level);
        level *= 1.05;
    }
    levels.push(stop);
    let mut last = String::new();
    for level in levels {
        match common_lyapunov(shifted, closed, level / CERTIFICATE_GAMMA_FACTOR) {
            Ok((p, margins)) => return Ok((p, margins, level)),
            Err(e) => last = e,
        }
    }
    Err(format!("no level in [{start:.4e}, {stop:.4e}] certified: {last}"))
}

/// The candidates are built from the closed loops of the shifted design (`shifted`) and checked
/// on the true ones (`closed`, `A_cl - a I`), where they have the slack `2 a P`.
fn common_lyapunov(shifted: &[StateSpace], closed: &[StateSpace], gamma: f64) -> Result<(Mat<f64>, Vec<BoundedRealCheck>), String> {
    let (c0, c1) = (&shifted[0], &shifted[1]);
    let g_check = gamma * CERTIFICATE_GAMMA_FACTOR;
    // First the vertices' own storage functions and their mean: when the speed changes the
    // loop little, one of them already serves both.
    let mut candidates = Vec::new();
    for cl in shifted {
        if let Ok(p) = bounded_real_storage(cl, gamma * RICCATI_GAMMA_FACTOR) {
            candidates.push(p);
        }
    }
    if candidates.len() == 2 {
        candidates.push(scale(&(&candidates[0] + &candidates[1]), 0.5));
    }
    // A storage function is only semidefinite along closed-loop modes that neither w moves nor
    // z sees (the bounded-real LMI is then singular there); `delta L`, with `A_c'L + L A_c = -I`
    // for the centre loop, makes it strict in every direction at the cost of a little slack.
    let centre_a = scale(&(&c0.a + &c1.a), 0.5);
    let lyap = super::care::solve_lyapunov(&centre_a, &eye(centre_a.nrows())).ok().map(|l| sym(&l));
    for p in &candidates {
        for delta in [0.0, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2] {
            let trial = match (&lyap, delta > 0.0) {
                (Some(l), true) => p + &scale(l, delta * sigma_max(p) / sigma_max(l)),
                (None, true) => continue,
                _ => p.clone(),
            };
            let checks = closed.iter().map(|cl| bounded_real_check(cl, &trial, g_check)).collect::<Result<Vec<_>, _>>()?;
            if checks.iter().all(|c| c.certified()) {
                return Ok((trial, checks));
            }
        }
    }
    let n = c0.order();
    let centre = scale(&(&c0.a + &c1.a), 0.5);
    let svd = scale(&(&c1.a - &c0.a), 0.5).svd().map_err(|e| format!("SVD of the closed loops' difference failed: {e:?}"))?;
    let sv: Vec<f64> = svd.S().column_vector().iter().copied().collect();
    // 1e-9: the closed loops are formed from entries up to 1e6, so their difference carries
    // rounding of ~1e-10 relative that is not a direction of the speed dependence.
    let rank = sv.iter().take_while(|&&x| x > 1e-9 * sv[0].max(f64::MIN_POSITIVE)).count();
    let d = Mat::<f64>::from_fn(n, rank, |r, c| svd.U()[(r, c)] * sv[c].sqrt());
    let e = Mat::<f64>::from_fn(rank, n, |r, c| svd.V()[(c, r)] * sv[r].sqrt());
    let g_riccati = gamma * RICCATI_GAMMA_FACTOR;
    let (nw, nz) = (c0.inputs(), c0.outputs());
    let mut last = String::from("no scale tried");
    for k in -8..=8 {
        let s = gamma.sqrt() * 10f64.powf(k as f64 / 2.0);
        let b = blocks(&[&[&c0.b, &scale(&d, s)]]);
        let c = blocks(&[&[&c0.c], &[&scale(&e, g_riccati / s)]]);
        let dm = blocks(&[&[&c0.d, &zeros(nz, rank)], &[&zeros(rank, nw), &zeros(rank, rank)]]);
        let with_bound = StateSpace { a: centre.clone(), b, c, d: dm, sample_time: None };
        let p = match bounded_real_storage(&with_bound, g_riccati) {
            Ok(p) => p,
            Err(err) => {
                last = format!("s = {s:.2e}: {err}");
                continue;
            }
        };
        let checks = closed.iter().map(|cl| bounded_real_check(cl, &p, g_check)).collect::<Result<Vec<_>, _>>()?;
        if checks.iter().all(|c| c.certified()) {
            return Ok((p, checks));
        }
        last = format!("s = {s:.2e}: bounded-real LMIs {checks:?}");
    }
    Err(format!("no common Lyapunov matrix certifies both vertex closed loops (last: {last})"))
}

/// One trial: the Riccati pair of the plant with uncertainty channels at `(s, gamma)`, the
/// vertex controllers and their certificate: at the design level, or (`least_level`) the least
/// level that certifies.
fn attempt(problem: &Problem, s: f64, gamma: f64, least_level: bool) -> Result<RiccatiLpvDesign, String> {
    let vertices = &problem.vertices;
    // The uncertainty channels `s D`, `(gamma / s) E` (module documentation).
    let augmented = with_channels(&vertices[0], &problem.centre, &scale(&problem.d, s), &scale(&problem.e, gamma / s))?;
    let (x, y) = riccati_pair(&normalise(&augmented)?, gamma)?;
    let mut controllers = Vec::new();
    let mut shifted = Vec::new();
    let mut closed = Vec::new();
    let a = problem.decay_rate;
    for v in vertices {
        let np = normalise(v)?;
        let k = controller_for_plant(v, &np, controller_from_pair(&np, gamma, &x, &y)?)?;
        let cl = lft_lower(&v.sys, v.nu, v.ny, &k)?;
        // Back from the shifted design: K(s) = K_a(s + a), and the closed loop is the shifted
        // one moved left by a.
        let mut k_true = k;
        k_true.a = &k_true.a - &scale(&eye(k_true.a.nrows()), a);
        let mut cl_true = cl.clone();
        cl_true.a = &cl_true.a - &scale(&eye(cl_true.a.nrows()), a);
        if !cl.is_stable()? {
            return Err("a vertex closed loop is unstable".into());
        }
        controllers.push(k_true);
        shifted.push(cl);
        closed.push(cl_true);
    }
    let design_level = gamma * CERTIFICATE_GAMMA_FACTOR;
    let (lyapunov, certificate, level, vertex_norms) = if least_level {
        let vertex_norms = closed.iter().map(|cl| hinf_norm(cl, 1e-6).map(|h| h.value)).collect::<Result<Vec<_>, _>>()?;
        // From just above the larger vertex norm (the least it can be) up to the design level.
        let largest = vertex_norms.iter().copied().fold(0.0, f64::max);
        let (p, m, level) = certified_level(&shifted, &closed, largest * 1.01, design_level.max(largest * 1.01))?;
        (p, m, level, vertex_norms)
    } else {
        let (p, m) = common_lyapunov(&shifted, &closed, gamma)?;
        (p, m, design_level, Vec::new())
    };
    Ok(RiccatiLpvDesign { gamma: level, riccati_gamma: gamma, controllers, lyapunov, certificate, vertex_norms, scale: s, rank: problem.d.ncols(), vertex_optima: problem.vertex_optima.clone(), evaluations: 0 })
}

/// `T` with `T' X T = T^-1 Y T^-T` diagonal: the state coordinates in which the LTI Riccati
/// pair of the centre plant is balanced. The uncertainty bound's split `dA = D E` (an SVD) is
/// only as good as the coordinates it is made in: in the rig's, `|Y| / |X|` is 1e10, and a
/// split that ignores it asks the estimator for velocities it cannot know.
fn balancing_coordinates(x: &Mat<f64>, y: &Mat<f64>) -> Result<Mat<f64>, String> {
    let n = x.nrows();
    // Both are only semidefinite (weight states that w or z do not reach); a floor of 1e-12 of
    // each one's norm keeps the transformation finite.
    let x = &sym(x) + &scale(&eye(n), 1e-12 * sigma_max(x).max(f64::MIN_POSITIVE));
    let y = &sym(y) + &scale(&eye(n), 1e-12 * sigma_max(y).max(f64::MIN_POSITIVE));
    let r = y.llt(faer::Side::Lower).map_err(|_| "balancing: Y is not positive definite".to_string())?.L().to_owned();
    let m = sym(&(&t(&r) * &x * &r));
    let eig = m.self_adjoint_eigen(faer::Side::Lower).map_err(|e| format!("balancing: eigenvalues failed: {e:?}"))?;
    let u = eig.U();
    let sv: Vec<f64> = eig.S().column_vector().iter().map(|&l| l.max(f64::MIN_POSITIVE).sqrt()).collect();
    // T = R U Sigma^-1/2 with Sigma = sqrt(eig(R'XR)).
    Ok(Mat::<f64>::from_fn(n, n, |i, j| (0..n).map(|k| r[(i, k)] * u[(k, j)]).sum::<f64>() / sv[j].sqrt()))
}

/// Two vertex plants of one speed segment that differ in `A` only (Fig. 3.19), or why not.
fn check_segment(vertices: &[AugmentedPlant], method: &str) -> Result<(), String> {
    if vertices.len() != 2 {
        return Err(format!("{method}: two vertex plants (a speed segment), got {}", vertices.len()));
    }
    let (v0, v1) = (&vertices[0], &vertices[1]);
    if (v0.nw, v0.nu, v0.nz, v0.ny) != (v1.nw, v1.nu, v1.nz, v1.ny) || v0.sys.order() != v1.sys.order() {
        return Err(format!("{method}: the vertex plants differ in their sizes"));
    }
    for (name, a, b) in [("B", &v0.sys.b, &v1.sys.b), ("C", &v0.sys.c, &v1.sys.c), ("D", &v0.sys.d, &v1.sys.d)] {
        if !same(a, b) {
            return Err(format!("{method}: the vertex plants differ in {name}; only A may depend on the scheduling parameter (thesis Fig. 3.19)"));
        }
    }
    Ok(())
}

/// The plant in the state coordinates `x = T x~`.
fn in_coordinates(p: &AugmentedPlant, tm: &Mat<f64>, tm_inv: &Mat<f64>) -> Result<AugmentedPlant, String> {
    let s = &p.sys;
    AugmentedPlant::new(StateSpace::new(tm_inv * &s.a * tm, tm_inv * &s.b, &s.c * tm, s.d.clone())?, p.nw, p.nu, p.nz, p.ny)
}

/// The two vertex plants prepared for the search: in the coordinates that balance the centre
/// plant's Riccati pair, regularised, with `dA = D E`.
struct Problem {
    originals: Vec<AugmentedPlant>,
    vertices: Vec<AugmentedPlant>,
    centre: Mat<f64>,
    d: Mat<f64>,
    e: Mat<f64>,
    tm_inv: Mat<f64>,
    vertex_optima: Vec<f64>,
    decay_rate: f64,
}

fn prepare(vertices: &[AugmentedPlant], options: &RiccatiLpvOptions) -> Result<Problem, String> {
    check_segment(vertices, "Riccati LPV synthesis")?;
    let (v0, v1) = (&vertices[0], &vertices[1]);
    for v in vertices {
        check_assumptions(&normalise(v)?)?;
    }
    let mut vertex_optima = Vec::new();
    for v in vertices {
        vertex_optima.push(super::hinf_synthesis(v, Default::default())?.gamma);
    }
    let lower = vertex_optima.iter().copied().fold(0.0, f64::max);
    let n = v0.sys.order();
    // Balanced coordinates of the centre plant's Riccati pair at 1.2 times the vertex optimum.
    let mut centre_plant = v0.clone();
    centre_plant.sys.a = scale(&(&v0.sys.a + &v1.sys.a), 0.5);
    let (x0, y0) = riccati_pair(&normalise(&centre_plant)?, 1.2 * lower).map_err(|e| format!("Riccati LPV synthesis: the centre plant at 1.2 times the vertex optimum: {e}"))?;
    // Plants whose pair is too degenerate to balance (exactly singular X and Y of the textbook
    // fixtures) are left in their own coordinates.
    let tm = balancing_coordinates(&x0, &y0).unwrap_or_else(|_| eye(n));
    let tm_inv = inv(&tm, "the balancing transformation")?;
    let balanced = vertices.iter().map(|v| in_coordinates(v, &tm, &tm_inv)).collect::<Result<Vec<_>, _>>()?;
    let b = &balanced[0].sys;
    let (eps_w, eps_z) = (options.regularisation * sigma_max(&sub(&b.b, 0, n, 0, v0.nw)), options.regularisation * sigma_max(&sub(&b.c, 0, v0.nz, 0, n)));
    let regular = if options.regularisation > 0.0 { balanced.iter().map(|v| regularised(v, eps_w, eps_z)).collect::<Result<Vec<_>, _>>()? } else { balanced.clone() };
    // The synthesis plants, shifted by the decay rate (RiccatiLpvOptions::decay_rate).
    let shift = scale(&eye(n), options.decay_rate);
    let mut regular = regular;
    for v in &mut regular {
        v.sys.a = &v.sys.a + &shift;
    }
    let (b0, b1) = (&balanced[0], &balanced[1]);
    let centre = &scale(&(&b0.sys.a + &b1.sys.a), 0.5) + &shift;
    let svd = scale(&(&b1.sys.a - &b0.sys.a), 0.5).svd().map_err(|e| format!("SVD of the vertices' difference in A failed: {e:?}"))?;
    let sv: Vec<f64> = svd.S().column_vector().iter().copied().collect();
    let rank = sv.iter().take_while(|&&x| x > 1e-12 * sv[0].max(f64::MIN_POSITIVE)).count();
    if options.verbose {
        eprintln!("rank of dA {rank}, singular values {:?}", &sv[..rank.min(sv.len())]);
    }
    let d = Mat::<f64>::from_fn(n, rank, |r, c| svd.U()[(r, c)] * sv[c].sqrt());
    let e = Mat::<f64>::from_fn(rank, n, |r, c| svd.V()[(c, r)] * sv[r].sqrt());
    Ok(Problem { originals: vertices.to_vec(), vertices: regular, centre, d, e, tm_inv, vertex_optima, decay_rate: options.decay_rate })
}

/// The design back in the plant's own coordinates, its certificate and norms recomputed on the
/// plants as given (sub-systems of the regularised ones, so the certificate carries over; it is
/// checked rather than assumed).
fn finish(problem: &Problem, mut design: RiccatiLpvDesign) -> Result<RiccatiLpvDesign, String> {
    // x~ = T^-1 x, so P = diag(T^-T, I) P~ diag(T^-1, I).
    let (n, nk) = (problem.centre.nrows(), design.controllers[0].order());
    let back = blocks(&[&[&problem.tm_inv, &zeros(n, nk)], &[&zeros(nk, n), &eye(nk)]]);
    design.lyapunov = sym(&(&t(&back) * &design.lyapunov * &back));
    // The certificate stays the one checked in the balanced coordinates (the same systems up to
    // the similarity T): in the plant's own coordinates the Cholesky factor of P is too badly
    // conditioned for the rounding bound to resolve the slack.
    design.vertex_norms.clear();
    for (v, k) in problem.originals.iter().zip(&design.controllers) {
        let closed = lft_lower(&v.sys, v.nu, v.ny, k)?;
        if !closed.is_stable()? {
            return Err("Riccati LPV synthesis: a vertex closed loop of the plant as given is unstable".into());
        }
        design.vertex_norms.push(hinf_norm(&closed, 1e-6)?.value);
    }
    Ok(design)
}

/// One design at the uncertainty scale `s` and level `gamma`, certified at the least level it
/// can be (experiments and tests).
pub fn riccati_lpv_at(vertices: &[AugmentedPlant], options: &RiccatiLpvOptions, s: f64, gamma: f64) -> Result<RiccatiLpvDesign, String> {
    let problem = prepare(vertices, options)?;
    let design = attempt(&problem, s, gamma, true)?;
    finish(&problem, design)
}

/// Gain-scheduled synthesis on the segment between two vertex plants sharing `B`, `C`, `D`
/// (module documentation). The search: for each `s` on a logarithmic grid, the least design
/// level whose controllers the certificate accepts (at that level), by bisection; the best
/// design is then certified at the least level it can be.
pub fn riccati_lpv_synthesis(vertices: &[AugmentedPlant], options: &RiccatiLpvOptions) -> Result<RiccatiLpvDesign, String> {
    let problem = prepare(vertices, options)?;
    let lower = problem.vertex_optima.iter().copied().fold(0.0, f64::max);
    let mut evaluations = 0;
    let mut best: Option<RiccatiLpvDesign> = None;
    let mut last_error = String::new();
    let per_decade = options.scale_points_per_decade.max(1) as i32;
    for k in -4 * per_decade..=4 * per_decade {
        let s = lower.sqrt() * 10f64.powf(k as f64 / per_decade as f64);
        let mut hi = lower * 1.05;
        let mut found = None;
        for _ in 0..40 {
            if best.as_ref().is_some_and(|b| hi > b.riccati_gamma) {
                break;
            }
            evaluations += 1;
            match attempt(&problem, s, hi, false) {
                Ok(design) => {
                    found = Some(design);
                    break;
                }
                Err(err) => {
                    last_error = format!("s = {s:.3e}, gamma = {hi:.4e}: {err}");
                    if options.verbose {
                        eprintln!("{last_error}");
                    }
                    hi *= 1.5;
                }
            }
        }
        let Some(mut design) = found else { continue };
        let mut lo = if hi > lower * 1.05 { hi / 1.5 } else { lower };
        while hi - lo > options.relative_tolerance * hi {
            let mid = 0.5 * (lo + hi);
            evaluations += 1;
            match attempt(&problem, s, mid, false) {
                Ok(trial) => {
                    hi = mid;
                    design = trial;
                }
                Err(_) => lo = mid,
            }
        }
        if options.verbose {
            eprintln!("s = {s:.3e}: least design level {:.5e}", design.riccati_gamma);
        }
        if best.as_ref().is_none_or(|b| design.riccati_gamma < b.riccati_gamma) {
            best = Some(design);
        }
    }
    let best = best.ok_or_else(|| format!("Riccati LPV synthesis: no certified controller on the segment up to gamma {:.3e} (last: {last_error})", lower * 1.5f64.powi(40)))?;
    let mut design = attempt(&problem, best.scale, best.riccati_gamma, true)?;
    design.evaluations = evaluations + 1;
    finish(&problem, design)
}

/// Options of [`central_scheduled_synthesis`].
#[derive(Clone, Copy, Debug)]
pub struct CentralScheduledOptions {
    /// The Riccati pair is built at this factor above the centre plant's optimum: the optimum's
    /// pair is singular (`rho(XY) -> gamma^2`) and its controller has fast poles.
    pub gamma_factor: f64,
    /// Decay rate `a` [1/s]: the design runs on the plants shifted by `a I`, so the centre loop's
    /// poles lie left of `-a` (and, as measured, every speed's on the rig).
    pub decay_rate: f64,
}

impl Default for CentralScheduledOptions {
    fn default() -> Self {
        CentralScheduledOptions { gamma_factor: 1.05, decay_rate: 2.0 }
    }
}

/// A gain-scheduled controller whose vertex controllers are the central controller of the centre
/// plant's Riccati pair with each vertex's `A` inside.
#[derive(Clone, Debug)]
pub struct CentralScheduledDesign {
    /// The centre plant's LTI optimum (of the plant shifted by the decay rate).
    pub centre_optimum: f64,
    /// The level the Riccati pair and the controllers were built at.
    pub riccati_gamma: f64,
    pub controllers: Vec<StateSpace>,
    /// Each vertex closed loop's H-infinity norm at its frozen speed (Hamiltonian bisection).
    pub vertex_norms: Vec<f64>,
    /// The common closed-loop Lyapunov matrix and the level it certifies, when the candidates of
    /// the certified method (vertex storages, their mean, Petersen's bound on the closed loop)
    /// find one; otherwise why not. Without it the design holds for frozen speeds only.
    pub certificate: Result<(f64, Mat<f64>), String>,
}

/// Gain scheduling without a common Lyapunov function (docs/CONTROL.md, "The central controller
/// scheduled on the speed"): the Riccati pair `X, Y` of ZDG Theorem 17.1 for the centre plant of
/// the segment, and the central controller built from that one pair with each vertex's `A`. Its
/// `A_K = A + B1 B1'X / gamma^2 + B2 F + Z L C2` contains the plant's own `A(Omega)` while the
/// gains `F`, `L`, `Z` stay those of the centre, so the controller's model of the rotor follows
/// the speed exactly (the gyroscopic splitting of the bending modes that makes an LTI design
/// fail away from its speed), and, `A_K` being affine in `A`, the convex combination (3.41) of
/// the two vertex controllers is the same family at every speed. Nothing guarantees frozen-speed
/// stability away from the centre: the caller checks it on a speed grid. The vertex closed loops
/// are checked stable here, and a common Lyapunov matrix is searched (one level, 1.1 times the
/// larger vertex norm) but not required.
pub fn central_scheduled_synthesis(vertices: &[AugmentedPlant], options: &CentralScheduledOptions) -> Result<CentralScheduledDesign, String> {
    check_segment(vertices, "scheduled central controller")?;
    let v0 = &vertices[0];
    if !(options.gamma_factor > 1.0 && options.gamma_factor.is_finite()) {
        return Err(format!("scheduled central controller: the gamma factor must exceed 1, got {}", options.gamma_factor));
    }
    if !(options.decay_rate >= 0.0 && options.decay_rate.is_finite()) {
        return Err(format!("scheduled central controller: the decay rate must be >= 0, got {}", options.decay_rate));
    }
    let n = v0.sys.order();
    let shift = scale(&eye(n), options.decay_rate);
    let shifted: Vec<AugmentedPlant> = vertices
        .iter()
        .map(|v| {
            let mut v = v.clone();
            v.sys.a = &v.sys.a + &shift;
            v
        })
        .collect();
    let mut centre = shifted[0].clone();
    centre.sys.a = scale(&(&shifted[0].sys.a + &shifted[1].sys.a), 0.5);
    let centre_optimum = super::hinf_synthesis(&centre, Default::default()).map_err(|e| format!("scheduled central controller: the centre plant: {e}"))?.gamma;
    let gamma = options.gamma_factor * centre_optimum;
    let (x, y) = riccati_pair(&normalise(&centre)?, gamma).map_err(|e| format!("scheduled central controller: the centre plant's Riccati pair at {gamma:.6}: {e}"))?;
    let mut controllers = Vec::new();
    let mut shifted_loops = Vec::new();
    let mut loops = Vec::new();
    for (v, original) in shifted.iter().zip(vertices) {
        let np = normalise(v)?;
        check_assumptions(&np)?;
        let k_shifted = controller_for_plant(v, &np, controller_from_pair(&np, gamma, &x, &y)?)?;
        shifted_loops.push(lft_lower(&v.sys, v.nu, v.ny, &k_shifted)?);
        // Back from the shifted design: K(s) = K_a(s + a).
        let mut k = k_shifted;
        k.a = &k.a - &scale(&eye(k.a.nrows()), options.decay_rate);
        let closed = lft_lower(&original.sys, original.nu, original.ny, &k)?;
        if !closed.is_stable()? {
            return Err("scheduled central controller: a vertex closed loop is unstable".into());
        }
        controllers.push(k);
        loops.push(closed);
    }
    let vertex_norms = loops.iter().map(|cl| hinf_norm(cl, 1e-6).map(|h| h.value)).collect::<Result<Vec<_>, _>>()?;
    let level = 1.1 * vertex_norms.iter().copied().fold(0.0, f64::max);
    let certificate = common_lyapunov(&shifted_loops, &loops, level / CERTIFICATE_GAMMA_FACTOR).map(|(p, _)| (level, p));
    Ok(CentralScheduledDesign { centre_optimum, riccati_gamma: gamma, controllers, vertex_norms, certificate })
}
