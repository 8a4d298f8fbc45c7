//! Gain-scheduled H-infinity synthesis for polytopic plants by LMIs (thesis 3.5.3, eqs.
//! 3.41-3.49; Apkarian, Gahinet and Becker, Automatica 31(9), 1995; the projected LMIs of
//! Gahinet and Apkarian, Int. J. Robust Nonlinear Control 4, 1994). With one vertex it is the LTI
//! LMI synthesis, which must reproduce the Riccati optimum.
//!
//! # Problem
//! Vertex plants `P_i`, inputs `[w; u]`, outputs `[z; y]`, sharing `B2, C2, D12, D21` and with
//! `D22 = 0` (3.42 and its assumptions); `A_i, B1_i, C1_i, D11_i` may differ. Find symmetric `R`,
//! `S` and the least `gamma` with, at every vertex,
//!
//! ```text
//! [N_R 0]' [A R + R A'   R C1'    B1 ] [N_R 0]
//! [ 0  I]  [C1 R        -gamma I  D11] [ 0  I]  < 0          (3.47a)
//!          [B1'          D11'  -gamma I]
//!
//! [N_S 0]' [A'S + S A   S B1     C1' ] [N_S 0]
//! [ 0  I]  [B1' S      -gamma I  D11'] [ 0  I]  < 0          (3.47b)
//!          [C1          D11  -gamma I]
//!
//! [R I; I S] >= 0                                            (3.47c)
//! ```
//!
//! `N_R`, `N_S` orthonormal bases of the null spaces of `[B2' D12']` and `[C2 D21]`. In the
//! projected form the first LMI reads `[F'R N1 + N1'R F - gamma N2'N2, G; G', -gamma I]` with
//! `N_R = [N1; N2]`, `F = A'N1 + C1'N2`, `G = N1'B1 + N2'D11` (and the dual for `S`), which is
//! how it is assembled: linear in the entries of `R` and in `gamma`.
//!
//! # What is solved, and the controllers
//! (3.47) is the projected form of the bounded-real LMI (3.46) of the closed loop: the
//! controller matrices are eliminated (Gahinet and Apkarian 1994). Solved in that form, the
//! vertex controllers must be rebuilt afterwards from the Lyapunov matrix (3.48) by another LMI
//! per vertex; with Clarabel that second LMI failed numerically on simple problems (the
//! Lyapunov matrix of a near-optimal solution is nearly singular). So the unprojected form is
//! solved instead, in the linearising variables of Scherer, Gahinet and Chilali (IEEE TAC 42(7),
//! 1997): `X = R`, `Y = S` and per vertex `A^_i, B^_i, C^_i, D^_i`,
//!
//! ```text
//! [ sym(A X + B2 C^)   A + B2 D^ C2 + A^'   B1 + B2 D^ D21    (C1 X + D12 C^)'     ]
//! [       *            sym(Y A + B^ C2)     Y B1 + B^ D21     (C1 + D12 D^ C2)'    ]  < 0,
//! [       *                  *              -gamma I          (D11 + D12 D^ D21)'  ]
//! [       *                  *                 *              -gamma I             ]
//!
//! [X I; I Y] > 0,
//! ```
//!
//! whose feasible `(X, Y, gamma)` are exactly those of (3.47) (the elimination lemma), so the
//! optimal `gamma` is the same. With `M N' = I - X Y` the vertex controller is explicit:
//! `[A_K B_K; C_K D_K] = [N, Y B2; 0, I]^-1 [A^ - Y A X, B^; C^, D^] [M', 0; C2 X, I]^-1`.
//! Every entry of the LMI is affine in `A_i` and in the controller, and `M`, `N`, `X`, `Y` are
//! common, so the convex combination (3.41) of the vertex controllers, scheduled with the plant's
//! own convex coordinates, satisfies the LMI at every point of the polytope: one Lyapunov
//! function (3.49) for all parameter values, hence stability and `||z||_2 < gamma ||w||_2` over
//! the whole range (Apkarian, Gahinet and Becker 1995).
//!
//! Solved in several problem scalings, each solution checked in the original coordinates
//! ([`lpv_synthesis`]). In each, two solves: the least `gamma`; then, with `gamma <= (1 + slack) gamma_opt`, the `X`, `Y`
//! farthest from the boundary of `[X I; I Y] > 0` in the state coordinates that balance the
//! first solution (where `I - X Y` is nearly singular and the controller formulas would divide
//! by nearly zero).

use crate::sdp::{Sdp, SdpSolution, SymmetricVariable};
use faer::Mat;
use rotorsim::control::dense::*;
use rotorsim::control::{AugmentedPlant, StateSpace};

#[derive(Clone, Copy, Debug)]
pub struct LmiOptions {
    /// Strictness of the LMIs: `< 0` is imposed as `<= -margin I` (and `>= margin I` for
    /// (3.47c)), in the state coordinates the LMIs are solved in.
    pub margin: f64,
    /// The controllers are built with `gamma <= gamma_opt (1 + gamma_slack)`, room that keeps
    /// `I - X Y` invertible.
    pub gamma_slack: f64,
    /// `R, S <= bound I`: keeps `X` and the controllers well conditioned near the optimum.
    pub bound: f64,
    pub verbose: bool,
}

impl Default for LmiOptions {
    fn default() -> Self {
        LmiOptions { margin: 1e-12, gamma_slack: 0.01, bound: 1e8, verbose: false }
    }
}

/// Result of [`lpv_synthesis`].
#[derive(Clone, Debug)]
pub struct LpvDesign {
    /// Least `gamma` of the LMIs (3.47).
    pub gamma: f64,
    /// The `gamma` the vertex controllers are certified for (the LMIs hold there), at most
    /// `gamma (1 + gamma_slack)`.
    pub gamma_controllers: f64,
    /// One controller `u = K_i y` per vertex, in the vertices' order.
    pub controllers: Vec<StateSpace>,
    /// The common closed-loop Lyapunov matrix `X` (3.48), order `2 n`, in the plant's state
    /// coordinates followed by the controllers' (the state order of `lft_lower`).
    pub lyapunov: Mat<f64>,
    /// `R = X` and `S = Y` of the LMIs, in the plant's state coordinates.
    pub r: Mat<f64>,
    pub s: Mat<f64>,
    /// Solver status of the `gamma` problem and of each controller problem.
    pub status: Vec<String>,
    /// Interior-point iterations and solver seconds, all problems and scalings tried.
    pub iterations: u32,
    pub seconds: f64,
    /// The problem scaling the LMIs were solved in.
    pub scaling: ProblemScaling,
    /// The largest vertex Riccati optimum (a lower bound of `gamma`), when every vertex has one.
    pub riccati_lower_bound: Option<f64>,
}

/// The channel blocks of one vertex.
struct Blocks {
    a: Mat<f64>,
    b1: Mat<f64>,
    b2: Mat<f64>,
    c1: Mat<f64>,
    c2: Mat<f64>,
    d11: Mat<f64>,
    d12: Mat<f64>,
    d21: Mat<f64>,
}

fn blocks_of(p: &AugmentedPlant) -> Blocks {
    let (n, nw, nu, nz, ny) = (p.sys.order(), p.nw, p.nu, p.nz, p.ny);
    let s = &p.sys;
    Blocks {
        a: s.a.clone(),
        b1: sub(&s.b, 0, n, 0, nw),
        b2: sub(&s.b, 0, n, nw, nu),
        c1: sub(&s.c, 0, nz, 0, n),
        c2: sub(&s.c, nz, ny, 0, n),
        d11: sub(&s.d, 0, nz, 0, nw),
        d12: sub(&s.d, 0, nz, nw, nu),
        d21: sub(&s.d, nz, ny, 0, nw),
    }
}

fn check_vertices(vertices: &[AugmentedPlant]) -> Result<(), String> {
    let first = vertices.first().ok_or("no vertex plant")?;
    let shape = |p: &AugmentedPlant| (p.sys.order(), p.nw, p.nu, p.nz, p.ny);
    for (i, p) in vertices.iter().enumerate() {
        if shape(p) != shape(first) {
            return Err(format!("vertex {i} has sizes {:?}, vertex 0 {:?} (order, nw, nu, nz, ny)", shape(p), shape(first)));
        }
        if p.sys.sample_time.is_some() {
            return Err(format!("vertex {i} is discrete; the LMIs here are for continuous plants"));
        }
        let (n, nw, nu, nz, ny) = shape(p);
        let d22 = sub(&p.sys.d, nz, ny, nw, nu);
        if sigma_max(&d22) != 0.0 {
            return Err(format!("vertex {i}: D22 is not zero (required by 3.42; remove it by a loop shift first)"));
        }
        let b = blocks_of(p);
        let f = blocks_of(first);
        let scale_of = |m: &Mat<f64>| sigma_max(m).max(f64::MIN_POSITIVE);
        for (name, x, y) in [("B2", &b.b2, &f.b2), ("C2", &b.c2, &f.c2), ("D12", &b.d12, &f.d12), ("D21", &b.d21, &f.d21)] {
            if sigma_max(&(x - y)) > 1e-12 * scale_of(y) {
                return Err(format!("vertex {i}: {name} differs from vertex 0 (it must not depend on the parameter, thesis 3.42)"));
            }
        }
        let _ = n;
    }
    Ok(())
}

fn unit(n: usize, i: usize, j: usize) -> Mat<f64> {
    Mat::<f64>::from_fn(n, n, |r, c| if (r, c) == (i, j) || (r, c) == (j, i) { 1.0 } else { 0.0 })
}

/// The variables of the synthesis LMIs.
struct Variables {
    gamma: usize,
    x: SymmetricVariable,
    y: SymmetricVariable,
    /// Per vertex: first index of `A^` (n x n), `B^` (n x ny), `C^` (nu x n), `D^` (nu x ny), row-major.
    vertex: Vec<[usize; 4]>,
}

/// A value for every variable (a solution, or a unit vector when the LMI's coefficients are
/// extracted: the LMI is affine, so `L(e_k) - L(0)` is exactly the coefficient of variable `k`).
struct Values<'a> {
    x: &'a [f64],
}

impl Values<'_> {
    fn matrix(&self, first: usize, rows: usize, cols: usize) -> Mat<f64> {
        Mat::<f64>::from_fn(rows, cols, |r, c| self.x[first + r * cols + c])
    }
}

/// The LMI matrix of vertex `i` (module documentation), `< 0` wanted.
fn vertex_lmi(v: &Blocks, vars: &Variables, i: usize, values: &Values) -> Mat<f64> {
    let (n, nw, nu, nz, ny) = (v.a.nrows(), v.b1.ncols(), v.b2.ncols(), v.c1.nrows(), v.c2.nrows());
    let x = vars.x.value(values.x);
    let y = vars.y.value(values.x);
    let gamma = values.x[vars.gamma];
    let [fa, fb, fc, fd] = vars.vertex[i];
    let (ah, bh, ch, dh) = (values.matrix(fa, n, n), values.matrix(fb, n, ny), values.matrix(fc, nu, n), values.matrix(fd, nu, ny));
    let sym2 = |m: &Mat<f64>| m + &t(m);
    let a11 = sym2(&(&v.a * &x + &v.b2 * &ch));
    let a12 = &v.a + &v.b2 * &dh * &v.c2 + &t(&ah);
    let a22 = sym2(&(&y * &v.a + &bh * &v.c2));
    let b1 = &v.b1 + &v.b2 * &dh * &v.d21;
    let b2 = &y * &v.b1 + &bh * &v.d21;
    let c1 = &v.c1 * &x + &v.d12 * &ch;
    let c2 = &v.c1 + &v.d12 * &dh * &v.c2;
    let d = &v.d11 + &v.d12 * &dh * &v.d21;
    let gw = scale(&eye(nw), -gamma);
    let gz = scale(&eye(nz), -gamma);
    blocks(&[
        &[&a11, &a12, &b1, &t(&c1)],
        &[&t(&a12), &a22, &b2, &t(&c2)],
        &[&t(&b1), &t(&b2), &gw, &t(&d)],
        &[&c1, &c2, &d, &gz],
    ])
}

/// Adds `-L_i - margin I >= 0` for every vertex, with coefficients extracted from the affine map.
fn add_vertex_lmis(sdp: &mut Sdp, vertices: &[Blocks], vars: &Variables, margin: f64) {
    let total = sdp.variable_count();
    let mut probe = vec![0.0; total];
    for (i, v) in vertices.iter().enumerate() {
        let zero = vertex_lmi(v, vars, i, &Values { x: &probe });
        let size = zero.nrows();
        let mut used: Vec<usize> = vec![vars.gamma];
        used.extend(vars.x.first..vars.x.first + vars.x.count());
        used.extend(vars.y.first..vars.y.first + vars.y.count());
        let [fa, _, _, fd] = vars.vertex[i];
        let (nu, ny) = (v.b2.ncols(), v.c2.nrows());
        used.extend(fa..fd + nu * ny);
        let mut terms = Vec::with_capacity(used.len());
        for k in used {
            probe[k] = 1.0;
            let coefficient = &vertex_lmi(v, vars, i, &Values { x: &probe }) - &zero;
            probe[k] = 0.0;
            terms.push((k, -coefficient));
        }
        let mut constant = -&zero;
        for k in 0..size {
            constant[(k, k)] -= margin;
        }
        sdp.add_lmi(constant, terms);
    }
}

/// Solves the synthesis LMIs. Phase 1 (`gamma_cap` None): least `gamma`. Phase 2: `gamma <=
/// gamma_cap`, largest `tau` with `[X I; I Y] >= tau I`, `X, Y <= bound I`.
fn solve_lmis(vertices: &[Blocks], options: &LmiOptions, gamma_cap: Option<f64>, bound: f64) -> Result<(Vec<f64>, Variables, SdpSolution), String> {
    let first = &vertices[0];
    let (n, nu, ny) = (first.a.nrows(), first.b2.ncols(), first.c2.nrows());
    let mut sdp = Sdp::default();
    let gamma = sdp.add_variables(1);
    let x = sdp.add_symmetric(n);
    let y = sdp.add_symmetric(n);
    let vertex = (0..vertices.len())
        .map(|_| {
            let a = sdp.add_variables(n * n);
            let b = sdp.add_variables(n * ny);
            let c = sdp.add_variables(nu * n);
            let d = sdp.add_variables(nu * ny);
            [a, b, c, d]
        })
        .collect();
    let vars = Variables { gamma, x, y, vertex };
    add_vertex_lmis(&mut sdp, vertices, &vars, options.margin);
    // [X I; I Y] - tau I >= 0.
    let mut coupling = Vec::new();
    for (i, j) in x.entries() {
        let mut m = zeros(2 * n, 2 * n);
        m.as_mut().submatrix_mut(0, 0, n, n).copy_from(unit(n, i, j).as_ref());
        coupling.push((x.index(i, j), m));
    }
    for (i, j) in y.entries() {
        let mut m = zeros(2 * n, 2 * n);
        m.as_mut().submatrix_mut(n, n, n, n).copy_from(unit(n, i, j).as_ref());
        coupling.push((y.index(i, j), m));
    }
    let mut constant = zeros(2 * n, 2 * n);
    for k in 0..n {
        constant[(k, n + k)] = 1.0;
        constant[(n + k, k)] = 1.0;
    }
    match gamma_cap {
        None => {
            sdp.set_cost(gamma, 1.0);
            for k in 0..2 * n {
                constant[(k, k)] -= options.margin;
            }
        }
        Some(cap) => {
            let tau = sdp.add_variables(1);
            sdp.set_cost(tau, -1.0);
            coupling.push((tau, -eye(2 * n)));
            sdp.add_lmi(Mat::<f64>::from_fn(1, 1, |_, _| cap), vec![(gamma, -Mat::<f64>::from_fn(1, 1, |_, _| 1.0))]);
        }
    }
    sdp.add_lmi(constant, coupling);
    for v in [&x, &y] {
        let terms = v.entries().map(|(i, j)| (v.index(i, j), -unit(n, i, j))).collect();
        sdp.add_lmi(scale(&eye(n), bound), terms);
    }
    let solution = sdp.solve(options.verbose)?;
    if !solution.solved {
        return Err(format!(
            "the synthesis LMIs have no solution{}: {} after {} iterations (infeasible: no controller makes all vertex plants stable with one Lyapunov function, or numerically too hard)",
            if gamma_cap.is_some() { " at the controllers' gamma" } else { "" },
            solution.status,
            solution.iterations
        ));
    }
    Ok((solution.x.clone(), vars, solution))
}

/// The vertex controllers of a solution (module documentation), `u = K_i y`.
fn controllers(vertices: &[Blocks], vars: &Variables, x: &[f64]) -> Result<(Vec<StateSpace>, Mat<f64>), String> {
    let first = &vertices[0];
    let (n, nu, ny) = (first.a.nrows(), first.b2.ncols(), first.c2.nrows());
    let xm = vars.x.value(x);
    let ym = vars.y.value(x);
    let coupling = &eye(n) - &xm * &ym;
    let svd = coupling.svd().map_err(|e| format!("SVD of I - XY failed: {e:?}"))?;
    let sv = svd.S().column_vector();
    if (0..n).any(|k| !(sv[k] > 1e-12 * sv[0])) {
        return Err("I - XY is singular: the controller formulas break down (reduce the margin or raise gamma_slack)".into());
    }
    let m = Mat::<f64>::from_fn(n, n, |i, k| svd.U()[(i, k)] * sv[k].sqrt());
    let nn = Mat::<f64>::from_fn(n, n, |i, k| svd.V()[(i, k)] * sv[k].sqrt());
    // Closed-loop Lyapunov matrix (3.48) for the report: X_cl [X I; M' 0] = [I Y; 0 N'].
    let left = blocks(&[&[&xm, &eye(n)], &[&t(&m), &zeros(n, n)]]);
    let right = blocks(&[&[&eye(n), &ym], &[&zeros(n, n), &t(&nn)]]);
    let lyapunov = sym(&solve(&t(&left), &t(&right)));
    let values = Values { x };
    let left = inv(&blocks(&[&[&nn, &(&ym * &first.b2)], &[&zeros(nu, n), &eye(nu)]]), "[N, Y B2; 0, I]")?;
    let right = inv(&blocks(&[&[&t(&m), &zeros(n, ny)], &[&(&first.c2 * &xm), &eye(ny)]]), "[M', 0; C2 X, I]")?;
    let mut out = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let [fa, fb, fc, fd] = vars.vertex[i];
        let (ah, bh, ch, dh) = (values.matrix(fa, n, n), values.matrix(fb, n, ny), values.matrix(fc, nu, n), values.matrix(fd, nu, ny));
        let middle = blocks(&[&[&(&ah - &ym * &v.a * &xm), &bh], &[&ch, &dh]]);
        let k = &left * &middle * &right;
        out.push(StateSpace::new(sub(&k, 0, n, 0, n), sub(&k, 0, n, n, ny), sub(&k, n, nu, 0, n), sub(&k, n, nu, n, ny))?);
    }
    Ok((out, lyapunov))
}

/// `P` with `P^-1 X P^-T = P' Y P = Sigma` (diagonal) and the largest `Sigma`: `X = L L'`,
/// `L' Y L = U Sigma^2 U'`, `P = L U Sigma^-1/2`. Under `x = P x~` the LMI variables transform as
/// `X~ = P^-1 X P^-T`, `Y~ = P' Y P`.
fn balancing_transformation(r: &Mat<f64>, s: &Mat<f64>) -> Result<(Mat<f64>, f64), String> {
    let n = r.nrows();
    let eig = |m: &Mat<f64>, what: &str| m.self_adjoint_eigen(faer::Side::Lower).map_err(|e| format!("eigen-decomposition of {what} failed: {e:?}"));
    let er = eig(&sym(r), "X")?;
    let (vr, lr) = (er.U(), er.S().column_vector());
    if (0..n).any(|k| !(lr[k] > 0.0)) {
        return Err("X of the LMI solution is not positive definite".into());
    }
    let l = Mat::<f64>::from_fn(n, n, |i, k| vr[(i, k)] * lr[k].sqrt());
    let es = eig(&sym(&(&t(&l) * s * &l)), "L'YL")?;
    let (u, sigma2) = (es.U(), es.S().column_vector());
    if (0..n).any(|k| !(sigma2[k] > 0.0)) {
        return Err("Y of the LMI solution is not positive definite".into());
    }
    let lu = &l * u;
    let largest = (0..n).map(|k| sigma2[k].sqrt()).fold(0.0, f64::max);
    Ok((Mat::<f64>::from_fn(n, n, |i, k| lu[(i, k)] / sigma2[k].sqrt().sqrt()), largest))
}

/// The vertex in state coordinates `x = P x~`.
fn transformed(v: &Blocks, p: &Mat<f64>, p_inv: &Mat<f64>) -> Blocks {
    Blocks {
        a: p_inv * &v.a * p,
        b1: p_inv * &v.b1,
        b2: p_inv * &v.b2,
        c1: &v.c1 * p,
        c2: &v.c2 * p,
        d11: v.d11.clone(),
        d12: v.d12.clone(),
        d21: v.d21.clone(),
    }
}

/// The synthesis on vertices already scaled (`lpv_synthesis` tries several scalings).
fn synthesis_in_scaling(vertices: &[AugmentedPlant], options: &LmiOptions) -> Result<LpvDesign, String> {
    let data: Vec<Blocks> = vertices.iter().map(blocks_of).collect();
    // Phase 1, repeated in the coordinates that balance the previous solution's X and Y: the
    // interior-point solution is only as accurate as the problem is scaled, and X, Y of a badly
    // scaled plant spread over many decades. Stops when gamma improves by less than 1e-4.
    let mut data = data;
    let n = vertices[0].sys.order();
    // x (the plant's coordinates) = total x~ (the current ones).
    let mut total = eye(n);
    let (mut x1, mut vars1, mut first) = solve_lmis(&data, options, None, options.bound)?;
    let mut iterations = first.iterations;
    let mut seconds = first.seconds;
    for _ in 0..4 {
        let gamma = x1[vars1.gamma];
        let (p, _) = balancing_transformation(&vars1.x.value(&x1), &vars1.y.value(&x1))?;
        let p_inv = inv(&p, "the balancing transformation of X, Y")?;
        let balanced: Vec<Blocks> = data.iter().map(|v| transformed(v, &p, &p_inv)).collect();
        let attempt = solve_lmis(&balanced, options, None, options.bound);
        if let Ok((_, _, solution)) = &attempt {
            iterations += solution.iterations;
            seconds += solution.seconds;
        }
        match attempt {
            Ok((x, vars, solution)) if x[vars.gamma] <= gamma => {
                let improved = x[vars.gamma] < gamma * (1.0 - 1e-4);
                data = balanced;
                total = &total * &p;
                (x1, vars1, first) = (x, vars, solution);
                if !improved {
                    break;
                }
            }
            _ => break,
        }
    }
    let gamma = x1[vars1.gamma];
    let gamma_central = gamma * (1.0 + options.gamma_slack);
    let (p, sigma_max) = balancing_transformation(&vars1.x.value(&x1), &vars1.y.value(&x1))?;
    let p_inv = inv(&p, "the balancing transformation of X, Y")?;
    let balanced: Vec<Blocks> = data.iter().map(|v| transformed(v, &p, &p_inv)).collect();
    total = &total * &p;
    // Bounded by twice the first solution's largest Sigma, so that the distance from the
    // boundary is not bought with large, ill-conditioned X and Y.
    // When the centring fails at that gamma (it can on stiff plants), with more room: 5 and 25
    // times the slack, then without the tighter bound.
    let mut second_attempt = solve_lmis(&balanced, options, Some(gamma_central), 2.0 * sigma_max);
    for (slack, bound) in [(5.0 * options.gamma_slack, 2.0 * sigma_max), (25.0 * options.gamma_slack, 2.0 * sigma_max), (25.0 * options.gamma_slack, options.bound)] {
        if second_attempt.is_ok() {
            break;
        }
        if options.verbose {
            eprintln!("centring failed ({}); again with gamma slack {slack}, bound {bound:.1e}", second_attempt.as_ref().err().unwrap());
        }
        second_attempt = solve_lmis(&balanced, options, Some(gamma * (1.0 + slack)), bound);
    }
    let (x2, vars2, second) = second_attempt?;
    let (controllers, lyapunov) = controllers(&balanced, &vars2, &x2)?;
    // Back to the plant's coordinates: X~ = P^-1 X P^-T, Y~ = P' Y P, and the closed-loop
    // Lyapunov matrix with D = diag(total^-1, I).
    let total_inv = inv(&total, "the accumulated state transformation")?;
    let nk = controllers[0].order();
    let d = blocks(&[&[&total_inv, &zeros(n, nk)], &[&zeros(nk, n), &eye(nk)]]);
    Ok(LpvDesign {
        gamma,
        gamma_controllers: x2[vars2.gamma],
        controllers,
        lyapunov: sym(&(&t(&d) * &lyapunov * &d)),
        r: sym(&(&total * &vars2.x.value(&x2) * &t(&total))),
        s: sym(&(&t(&total_inv) * &vars2.y.value(&x2) * &total_inv)),
        status: vec![first.status, second.status],
        iterations: iterations + second.iterations,
        seconds: seconds + second.seconds,
        scaling: ProblemScaling { frequency: 1.0, control: 1.0, measurement: 1.0 },
        riccati_lower_bound: None,
    })
}

/// A rescaling of the problem that leaves its `gamma` unchanged: time by `frequency` (`s = frequency
/// s~`: `A~ = A / frequency`, `B~ = B / frequency`), the control inputs by `u = control u~` and the
/// measurements by `y~ = measurement y` (the controller absorbs both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProblemScaling {
    pub frequency: f64,
    pub control: f64,
    pub measurement: f64,
}

impl ProblemScaling {
    fn plant(&self, p: &AugmentedPlant) -> AugmentedPlant {
        let mut p = p.clone();
        let (nw, nu, nz, ny) = (p.nw, p.nu, p.nz, p.ny);
        p.sys.a = scale(&p.sys.a, 1.0 / self.frequency);
        p.sys.b = scale(&p.sys.b, 1.0 / self.frequency);
        for c in nw..nw + nu {
            for r in 0..p.sys.b.nrows() {
                p.sys.b[(r, c)] *= self.control;
            }
            for r in 0..nz + ny {
                p.sys.d[(r, c)] *= self.control;
            }
        }
        for r in nz..nz + ny {
            for c in 0..p.sys.c.ncols() {
                p.sys.c[(r, c)] *= self.measurement;
            }
            for c in 0..nw + nu {
                p.sys.d[(r, c)] *= self.measurement;
            }
        }
        p
    }

    /// The controller of the original problem from that of the scaled one.
    fn controller(&self, k: &StateSpace) -> StateSpace {
        StateSpace {
            a: scale(&k.a, self.frequency),
            b: scale(&k.b, self.frequency * self.measurement),
            c: scale(&k.c, self.control),
            d: scale(&k.d, self.control * self.measurement),
            sample_time: None,
        }
    }

    /// Back to the original problem: the bounded-real LMI of the scaled closed loop is that of
    /// the original with `X = X~ / frequency`; `Y` scales as `X`, `R` as its inverse.
    fn design(&self, mut d: LpvDesign) -> LpvDesign {
        d.controllers = d.controllers.iter().map(|k| self.controller(k)).collect();
        d.lyapunov = scale(&d.lyapunov, 1.0 / self.frequency);
        d.s = scale(&d.s, 1.0 / self.frequency);
        d.r = scale(&d.r, self.frequency);
        d.scaling = *self;
        d
    }
}

/// Largest eigenvalue of the closed loop's bounded-real LMI `[A'X + XA, XB, C'; B'X, -g I, D';
/// C, D, -g I]` relative to the LMI's norm: negative when `X` certifies stability and
/// `||z|| < g ||w||`; up to ~1e-12 it is rounding in forming the matrix.
pub fn bounded_real_lmi(closed: &StateSpace, x: &Mat<f64>, gamma: f64) -> Result<f64, String> {
    let (nw, nz) = (closed.inputs(), closed.outputs());
    let xa = x * &closed.a;
    let m = blocks(&[
        &[&(&xa + &t(&xa)), &(x * &closed.b), &t(&closed.c)],
        &[&(&t(&closed.b) * x), &scale(&eye(nw), -gamma), &t(&closed.d)],
        &[&closed.c, &closed.d, &scale(&eye(nz), -gamma)],
    ]);
    let ev = sym(&m).self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("eigenvalues of the bounded-real LMI failed: {e:?}"))?;
    let largest = *ev.last().unwrap_or(&f64::NEG_INFINITY);
    let size = ev.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    Ok(largest / size.max(f64::MIN_POSITIVE))
}

/// The scalings tried, in order: time scaled by 1, 1e2, 1e3, 1e4 rad/s, each with the
/// measurement and control channels as given and normalised (`||D12|| = ||D21|| = 1`). The
/// interior-point solution of a stiff plant (rotor modes at 1e2 rad/s, weight poles at 1e5 rad/s)
/// depends strongly on the scaling and no single one suits every problem (docs/CONTROL.md).
fn candidate_scalings(p: &AugmentedPlant) -> Vec<ProblemScaling> {
    let (nw, nu, nz, ny) = (p.nw, p.nu, p.nz, p.ny);
    let d12 = sub(&p.sys.d, 0, nz, nw, nu);
    let d21 = sub(&p.sys.d, nz, ny, 0, nw);
    let normalise = |m: &Mat<f64>| {
        let s = sigma_max(m);
        if s > 0.0 && s.is_finite() { 1.0 / s } else { 1.0 }
    };
    let mut out = Vec::new();
    for frequency in [1.0, 1e2, 1e3, 1e4] {
        out.push(ProblemScaling { frequency, control: 1.0, measurement: 1.0 });
        out.push(ProblemScaling { frequency, control: normalise(&d12), measurement: normalise(&d21) });
    }
    out
}

/// Gain-scheduled H-infinity synthesis on the polytope of `vertices` (module documentation);
/// one vertex gives the LTI LMI synthesis.
///
/// The LMIs are solved in several problem scalings ([`ProblemScaling`]). Every solution is
/// checked in the original coordinates: each vertex closed loop must satisfy the bounded-real
/// LMI with the common Lyapunov matrix at the certified `gamma` (which, the LMI being affine in
/// the plant and the controller, certifies the whole polytope). The certified design with the
/// least `gamma` is kept; the search stops early once `gamma` is within 1e-3 of the largest
/// vertex Riccati optimum (a lower bound of the LPV optimum).
pub fn lpv_synthesis(vertices: &[AugmentedPlant], options: &LmiOptions) -> Result<LpvDesign, String> {
    check_vertices(vertices)?;
    let lower_bound = vertices
        .iter()
        .map(|v| rotorsim::control::hinf_synthesis(v, Default::default()).map(|r| r.gamma).ok())
        .try_fold(0.0f64, |acc, g| g.map(|g| acc.max(g)));
    let mut best: Option<LpvDesign> = None;
    let mut failures = Vec::new();
    let mut iterations = 0;
    let mut seconds = 0.0;
    for scaling in candidate_scalings(&vertices[0]) {
        let scaled: Vec<AugmentedPlant> = vertices.iter().map(|v| scaling.plant(v)).collect();
        let design = match synthesis_in_scaling(&scaled, options) {
            Ok(d) => scaling.design(d),
            Err(e) => {
                if options.verbose {
                    eprintln!("{scaling:?}: {e}");
                }
                failures.push(format!("{scaling:?}: {e}"));
                continue;
            }
        };
        iterations += design.iterations;
        seconds += design.seconds;
        // Independent checks at every vertex: the closed loop's norm (Hamiltonian bisection) and
        // the common Lyapunov matrix in the bounded-real LMI.
        let mut worst = f64::NEG_INFINITY;
        let mut norm_ok = true;
        for (v, k) in vertices.iter().zip(&design.controllers) {
            let closed = rotorsim::control::lft_lower(&v.sys, v.nu, v.ny, k)?;
            worst = worst.max(bounded_real_lmi(&closed, &design.lyapunov, design.gamma_controllers)?);
            norm_ok &= closed.is_stable()? && rotorsim::control::hinf_norm(&closed, 1e-6)?.value <= design.gamma_controllers * (1.0 + 1e-6);
        }
        if options.verbose {
            eprintln!("{scaling:?}: gamma {:.6}, certified {:.6}, bounded-real LMI {worst:.3e}", design.gamma, design.gamma_controllers);
        }
        if !(worst < 1e-10) || !norm_ok {
            failures.push(format!("{scaling:?}: the solution does not certify its controllers (bounded-real LMI eigenvalue {worst:.3e} of its norm, vertex norms within gamma: {norm_ok})"));
            continue;
        }
        if best.as_ref().is_none_or(|b| design.gamma < b.gamma) {
            best = Some(design);
        }
        if let (Some(b), Some(lower)) = (&best, lower_bound) {
            if b.gamma <= lower * (1.0 + 1e-3) {
                break;
            }
        }
    }
    let mut best = best.ok_or_else(|| format!("no scaling of the problem gave certified controllers:\n  {}", failures.join("\n  ")))?;
    best.iterations = iterations;
    best.seconds = seconds;
    best.riccati_lower_bound = lower_bound;
    Ok(best)
}

/// Convex coordinates of `theta` on the segment `[low, high]` (the one-parameter polytope of the
/// rotor speed, thesis 3.6): `(1 - l, l)`, `l = (theta - low) / (high - low)`, clamped.
pub fn segment_weights(theta: f64, low: f64, high: f64) -> [f64; 2] {
    let l = ((theta - low) / (high - low)).clamp(0.0, 1.0);
    [1.0 - l, l]
}

/// The convex combination (3.41) of controllers with weights `w`.
pub fn interpolate(controllers: &[StateSpace], w: &[f64]) -> StateSpace {
    let mix = |get: &dyn Fn(&StateSpace) -> &Mat<f64>| {
        let first = get(&controllers[0]);
        let mut out = zeros(first.nrows(), first.ncols());
        for (k, wk) in controllers.iter().zip(w) {
            out = &out + &scale(get(k), *wk);
        }
        out
    };
    StateSpace { a: mix(&|k| &k.a), b: mix(&|k| &k.b), c: mix(&|k| &k.c), d: mix(&|k| &k.d), sample_time: None }
}
