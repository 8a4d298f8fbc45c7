//! A small semidefinite-program builder over Clarabel: scalar variables `x`, a linear cost, and
//! linear matrix inequalities `M0 + sum_k x_k M_k >= 0` (symmetric `M`).
//!
//! Clarabel solves `min c'x` subject to `A x + s = b`, `s` in a product of cones. Its PSD cone
//! takes the scaled upper triangle (column by column, off-diagonal entries times sqrt 2), so an
//! LMI becomes `s = svec(M0) + sum_k x_k svec(M_k)`: `b = svec(M0)`, `A[:, k] = -svec(M_k)`.

#[cfg(feature = "sdp")]
use clarabel::algebra::CscMatrix;
#[cfg(feature = "sdp")]
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::Mat;

/// One LMI `M0 + sum_k x_k M_k >= 0`, each `M_k` as its nonzero entries of `svec(M_k)`.
#[cfg_attr(not(feature = "sdp"), allow(dead_code))] // read by the solver only
struct Lmi {
    constant: Mat<f64>,
    terms: Vec<(usize, Vec<(usize, f64)>)>,
}

/// A sparse symmetric matrix by its upper triangle: `(i, j, value)` with `i <= j` stands for
/// the entries `(i, j)` and `(j, i)`. Repeated positions add up.
pub type SparseSymmetric = Vec<(usize, usize, f64)>;

/// What [`Sdp::solve`] says when the crate is built without its `sdp` feature.
pub const NO_SOLVER: &str = "the SDP solver (Clarabel, linking the system OpenBLAS) is not built in: rebuild with the `sdp` feature of rotorsim-lmi (`--features lmi` of rotorfmu)";

/// Variables, cost and LMIs of one semidefinite program.
#[derive(Default)]
pub struct Sdp {
    variables: usize,
    cost: Vec<f64>,
    lmis: Vec<Lmi>,
}

/// A solved program.
#[derive(Clone, Debug)]
pub struct SdpSolution {
    pub x: Vec<f64>,
    pub status: String,
    pub iterations: u32,
    pub seconds: f64,
    /// The solver reported a solution (full or reduced accuracy).
    pub solved: bool,
}

/// Index of a symmetric matrix variable of order `n`: entry `(i, j)` (either order) is variable
/// `first + index`, upper triangle column by column.
#[derive(Clone, Copy, Debug)]
pub struct SymmetricVariable {
    pub first: usize,
    pub order: usize,
}

impl SymmetricVariable {
    pub fn index(&self, i: usize, j: usize) -> usize {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.first + j * (j + 1) / 2 + i
    }

    pub fn count(&self) -> usize {
        self.order * (self.order + 1) / 2
    }

    /// `(i, j, E_ij)` for every variable: the symmetric unit matrix it multiplies.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize)> {
        let n = self.order;
        (0..n).flat_map(move |j| (0..=j).map(move |i| (i, j)))
    }

    /// The matrix of a solution.
    pub fn value(&self, x: &[f64]) -> Mat<f64> {
        Mat::<f64>::from_fn(self.order, self.order, |i, j| x[self.index(i, j)])
    }
}

impl Sdp {
    /// `count` new scalar variables; returns the first index.
    pub fn add_variables(&mut self, count: usize) -> usize {
        let first = self.variables;
        self.variables += count;
        self.cost.resize(self.variables, 0.0);
        first
    }

    pub fn variable_count(&self) -> usize {
        self.variables
    }

    pub fn add_symmetric(&mut self, order: usize) -> SymmetricVariable {
        let first = self.add_variables(order * (order + 1) / 2);
        SymmetricVariable { first, order }
    }

    pub fn set_cost(&mut self, variable: usize, coefficient: f64) {
        self.cost[variable] = coefficient;
    }

    /// Adds `constant + sum x_k M_k >= 0`; terms with the same variable add up.
    pub fn add_lmi(&mut self, constant: Mat<f64>, terms: Vec<(usize, Mat<f64>)>) {
        debug_assert!(terms.iter().all(|(k, m)| *k < self.variables && m.nrows() == constant.nrows()));
        let terms = terms.into_iter().map(|(k, m)| (k, svec(&m).into_iter().enumerate().filter(|(_, v)| *v != 0.0).collect())).collect();
        self.lmis.push(Lmi { constant, terms });
    }

    /// [`Sdp::add_lmi`] with sparse coefficient matrices: for LMIs in a matrix variable of
    /// order `n` (a Lyapunov inequality has `n^2 / 2` terms of `4 n` nonzeros each), dense
    /// terms would take `n^4 / 2` numbers.
    pub fn add_lmi_sparse(&mut self, constant: Mat<f64>, terms: Vec<(usize, SparseSymmetric)>) {
        let sqrt2 = std::f64::consts::SQRT_2;
        let n = constant.nrows();
        let terms = terms
            .into_iter()
            .map(|(k, entries)| {
                debug_assert!(k < self.variables);
                let mut out: Vec<(usize, f64)> = entries
                    .into_iter()
                    .map(|(i, j, v)| {
                        debug_assert!(i <= j && j < n, "({i}, {j}) not in the upper triangle of order {n}");
                        (j * (j + 1) / 2 + i, if i == j { v } else { sqrt2 * v })
                    })
                    .collect();
                out.sort_by_key(|e| e.0);
                out.dedup_by(|later, first| {
                    if later.0 == first.0 {
                        first.1 += later.1;
                        true
                    } else {
                        false
                    }
                });
                (k, out)
            })
            .collect();
        self.lmis.push(Lmi { constant, terms });
    }

    /// Without the `sdp` feature (Clarabel and the system OpenBLAS are not built in): an error
    /// that says so.
    #[cfg(not(feature = "sdp"))]
    pub fn solve(&self, _verbose: bool) -> Result<SdpSolution, String> {
        Err(NO_SOLVER.to_string())
    }

    #[cfg(feature = "sdp")]
    pub fn solve(&self, verbose: bool) -> Result<SdpSolution, String> {
        let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        let mut cones = Vec::new();
        for lmi in &self.lmis {
            let n = lmi.constant.nrows();
            let offset = b.len();
            b.extend(svec(&lmi.constant));
            for (k, entries) in &lmi.terms {
                for &(r, v) in entries {
                    if v != 0.0 {
                        rows.push(offset + r);
                        cols.push(*k);
                        vals.push(-v);
                    }
                }
            }
            cones.push(SupportedConeT::PSDTriangleConeT(n));
        }
        let a = CscMatrix::new_from_triplets(b.len(), self.variables, rows, cols, vals);
        let p = CscMatrix::<f64>::zeros((self.variables, self.variables));
        let settings = DefaultSettings { verbose, max_iter: 400, ..DefaultSettings::default() };
        let mut solver = DefaultSolver::new(&p, &self.cost, &a, &b, &cones, settings).map_err(|e| format!("SDP setup failed: {e:?}"))?;
        solver.solve();
        let s = &solver.solution;
        Ok(SdpSolution {
            x: s.x.clone(),
            status: format!("{:?}", s.status),
            iterations: s.iterations,
            seconds: s.solve_time,
            solved: matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved),
        })
    }
}

/// Scaled upper triangle, column by column (Clarabel's PSD cone layout).
fn svec(m: &Mat<f64>) -> Vec<f64> {
    let n = m.nrows();
    let sqrt2 = std::f64::consts::SQRT_2;
    let mut out = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            out.push(if i == j { m[(i, j)] } else { sqrt2 * 0.5 * (m[(i, j)] + m[(j, i)]) });
        }
    }
    out
}

#[cfg(all(test, feature = "sdp"))]
mod tests {
    use super::*;

    /// Smallest eigenvalue of a symmetric matrix as an SDP: max t s.t. M - t I >= 0.
    #[test]
    fn the_smallest_eigenvalue_of_a_symmetric_matrix() {
        let m = Mat::<f64>::from_fn(3, 3, |i, j| [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1.0]][i][j]);
        let mut sdp = Sdp::default();
        let t = sdp.add_variables(1);
        sdp.set_cost(t, -1.0);
        sdp.add_lmi(m.clone(), vec![(t, -Mat::<f64>::identity(3, 3))]);
        let solution = sdp.solve(false).unwrap();
        assert!(solution.solved, "{}", solution.status);
        let smallest = m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
        assert!((solution.x[t] - smallest).abs() < 1e-7, "{} vs {smallest}", solution.x[t]);
    }

    /// A symmetric matrix variable: min trace(X) s.t. X >= C gives X = C for C > 0... and the
    /// index layout round-trips.
    #[test]
    fn a_symmetric_matrix_variable() {
        let c = Mat::<f64>::from_fn(3, 3, |i, j| [[2.0, 0.3, 0.0], [0.3, 1.0, -0.4], [0.0, -0.4, 3.0]][i][j]);
        let mut sdp = Sdp::default();
        let x = sdp.add_symmetric(3);
        for i in 0..3 {
            sdp.set_cost(x.index(i, i), 1.0);
        }
        let terms = x.entries().map(|(i, j)| (x.index(i, j), unit(3, i, j))).collect();
        sdp.add_lmi(-c.clone(), terms);
        let solution = sdp.solve(false).unwrap();
        let value = x.value(&solution.x);
        assert!((&value - &c).norm_l2() < 1e-6, "{value:?}");
    }

    fn unit(n: usize, i: usize, j: usize) -> Mat<f64> {
        Mat::<f64>::from_fn(n, n, |r, c| if (r, c) == (i, j) || (r, c) == (j, i) { 1.0 } else { 0.0 })
    }
}
