//! Deterministic random test problems, shared by the tests, the bench and
//! `scripts/hinf_reference.py` (which implements the same generator, so both sides solve the same
//! matrices). Not for anything statistical.

use faer::Mat;

/// Knuth's MMIX linear congruential generator.
pub struct Lcg {
    state: u64,
}

impl Lcg {
    pub fn new(seed: u64) -> Self {
        Lcg { state: seed }
    }

    /// Uniform in [-1, 1): the top 53 bits of the state.
    pub fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// Entries drawn row by row.
    pub fn matrix(&mut self, rows: usize, cols: usize) -> Mat<f64> {
        let mut m = Mat::<f64>::zeros(rows, cols);
        for r in 0..rows {
            for c in 0..cols {
                m[(r, c)] = self.uniform();
            }
        }
        m
    }
}

/// A random LQR problem `(A, B, Q = C'C, R = I)` of order `n` with `m = p = max(1, n/4)` inputs
/// and outputs; generically stabilisable and detectable, with unstable open-loop modes.
pub fn random_lqr_problem(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut rng = Lcg::new(seed);
    let m = (n / 4).max(1);
    let a = rng.matrix(n, n);
    let b = rng.matrix(n, m);
    let c = rng.matrix(m, n);
    let q = c.transpose() * &c;
    (a, b, q, Mat::<f64>::identity(m, m))
}
