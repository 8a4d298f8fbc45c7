//! Linear control design: state-space systems, the continuous algebraic Riccati equation,
//! H-infinity synthesis, balanced truncation and zero-order-hold discretisation (SPEC.md
//! section 7, thesis 3.2-3.4).
//!
//! Everything is dense and built on faer; no solver is borrowed from another library, so that the
//! references the tests compare with (python-control / SLICOT) stay independent.

// Checks are written `!(x < bound)` on purpose: a NaN must fail them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod amb_design;
pub mod amb_plant;
pub mod balred;
pub mod care;
pub mod hinf;
pub mod hinf_lpv;
pub mod mu;
pub mod random;
pub mod statespace;

pub use balred::{balanced_truncation, c2d_zoh, BalancedReduction};
pub use care::{care_residual, solve_care, solve_care_factored, Quadratic, solve_lqr_care, solve_lyapunov, CareSolution};
pub use hinf::{hinf_synthesis, hinf_controller_at, read_plant_json, AugmentedPlant, HinfDesign, HinfOptions};
pub use statespace::{hinf_norm, lft_lower, HinfNorm, StateSpace};

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::Mat;

/// Dense helpers shared by the control modules and the design crates (small, allocation is not a
/// concern at design time).
pub mod dense {
    use super::*;

    pub fn t(m: &Mat<f64>) -> Mat<f64> {
        m.transpose().to_owned()
    }

    pub fn eye(n: usize) -> Mat<f64> {
        Mat::<f64>::identity(n, n)
    }

    pub fn zeros(r: usize, c: usize) -> Mat<f64> {
        Mat::<f64>::zeros(r, c)
    }

    /// Rows `r0..r0+nr`, columns `c0..c0+nc`, copied.
    pub fn sub(m: &Mat<f64>, r0: usize, nr: usize, c0: usize, nc: usize) -> Mat<f64> {
        m.as_ref().submatrix(r0, c0, nr, nc).to_owned()
    }

    /// Block matrix from a grid of blocks; every block in a row has the same height and every
    /// block in a column the same width.
    pub fn blocks(grid: &[&[&Mat<f64>]]) -> Mat<f64> {
        let heights: Vec<usize> = grid.iter().map(|row| row[0].nrows()).collect();
        let widths: Vec<usize> = grid[0].iter().map(|b| b.ncols()).collect();
        let (nr, nc) = (heights.iter().sum(), widths.iter().sum());
        let mut out = Mat::<f64>::zeros(nr, nc);
        let mut r0 = 0;
        for (i, row) in grid.iter().enumerate() {
            let mut c0 = 0;
            for (j, b) in row.iter().enumerate() {
                assert!(b.nrows() == heights[i] && b.ncols() == widths[j], "block ({i},{j}) has the wrong shape");
                out.as_mut().submatrix_mut(r0, c0, heights[i], widths[j]).copy_from(b.as_ref());
                c0 += widths[j];
            }
            r0 += heights[i];
        }
        out
    }

    pub fn fro(m: &Mat<f64>) -> f64 {
        m.norm_l2()
    }

    pub fn sym(m: &Mat<f64>) -> Mat<f64> {
        Mat::<f64>::from_fn(m.nrows(), m.ncols(), |r, c| 0.5 * (m[(r, c)] + m[(c, r)]))
    }

    pub fn scale(m: &Mat<f64>, s: f64) -> Mat<f64> {
        Mat::<f64>::from_fn(m.nrows(), m.ncols(), |r, c| s * m[(r, c)])
    }

    /// Largest singular value (0 for an empty matrix).
    pub fn sigma_max(m: &Mat<f64>) -> f64 {
        if m.nrows() == 0 || m.ncols() == 0 {
            return 0.0;
        }
        m.singular_values().map(|s| s[0]).unwrap_or(f64::NAN)
    }

    /// Smallest singular value of a matrix with at least as many rows as columns (or the
    /// transpose case): the distance to rank deficiency.
    pub fn sigma_min(m: &Mat<f64>) -> f64 {
        if m.nrows() == 0 || m.ncols() == 0 {
            return f64::INFINITY;
        }
        m.singular_values().map(|s| *s.last().unwrap()).unwrap_or(f64::NAN)
    }

    /// Inverse through LU with a reciprocal-condition check, so a singular matrix is an error
    /// naming `what`, not a matrix of infinities.
    pub fn inv(m: &Mat<f64>, what: &str) -> Result<Mat<f64>, String> {
        let n = m.nrows();
        if n == 0 {
            return Ok(zeros(0, 0));
        }
        let lu = m.partial_piv_lu();
        let inverse = lu.inverse();
        let rcond = 1.0 / (m.norm_l1_induced() * inverse.norm_l1_induced());
        if !rcond.is_finite() || rcond < 1e-14 {
            return Err(format!("{what} is singular to working precision (reciprocal condition {rcond:.2e})"));
        }
        Ok(inverse)
    }

    /// Solve `m x = rhs` by LU.
    pub fn solve(m: &Mat<f64>, rhs: &Mat<f64>) -> Mat<f64> {
        m.partial_piv_lu().solve(rhs)
    }

    pub trait InducedNorm {
        fn norm_l1_induced(&self) -> f64;
    }
    impl InducedNorm for Mat<f64> {
        /// Maximum absolute column sum.
        fn norm_l1_induced(&self) -> f64 {
            (0..self.ncols()).map(|c| (0..self.nrows()).map(|r| self[(r, c)].abs()).sum::<f64>()).fold(0.0, f64::max)
        }
    }

    /// Largest real part of the eigenvalues (spectral abscissa).
    pub fn spectral_abscissa(m: &Mat<f64>) -> Result<f64, String> {
        if m.nrows() == 0 {
            return Ok(f64::NEG_INFINITY);
        }
        let ev = m.eigenvalues().map_err(|e| format!("eigenvalues failed: {e:?}"))?;
        Ok(ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
    }
}
