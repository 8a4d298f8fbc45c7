//! Small dense helpers on faer matrices that faer does not offer: the matrix exponential.

use faer::linalg::solvers::Solve;
use faer::Mat;

/// `exp(A)` by scaling and squaring with the degree-13 Pade approximant (Higham, SIAM J.
/// Matrix Anal. Appl. 26, 2005, Algorithm 2.3; the method of Matlab's `expm`). Accurate to a
/// few ulps times the condition of the problem.
pub fn expm(a: &Mat<f64>) -> Mat<f64> {
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA_13: f64 = 5.371920351148152;
    let n = a.nrows();
    let norm1 = (0..n).map(|c| (0..n).map(|r| a[(r, c)].abs()).sum::<f64>()).fold(0.0, f64::max);
    let s = if norm1 > THETA_13 { (norm1 / THETA_13).log2().ceil() as i32 } else { 0 };
    let scale = 0.5f64.powi(s);
    let a = Mat::<f64>::from_fn(n, n, |r, c| a[(r, c)] * scale);
    let identity = Mat::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let lin = |c6: f64, c4: f64, c2: f64, c0: f64| -> Mat<f64> {
        Mat::<f64>::from_fn(n, n, |r, k| c6 * a6[(r, k)] + c4 * a4[(r, k)] + c2 * a2[(r, k)] + c0 * identity[(r, k)])
    };
    let u_inner = &a6 * &lin(B[13], B[11], B[9], 0.0) + lin(B[7], B[5], B[3], B[1]);
    let u = &a * &u_inner;
    let v = &a6 * &lin(B[12], B[10], B[8], 0.0) + lin(B[6], B[4], B[2], B[0]);
    // (V - U)^-1 (V + U)
    let p = &v + &u;
    let q = &v - &u;
    let mut r = p;
    q.partial_piv_lu().solve_in_place(r.as_mut());
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the closed form of a rotation-and-decay generator,
    /// exp([[-a, w], [-w, -a]] t) = e^{-a t} [[cos wt, sin wt], [-sin wt, cos wt]], at norms
    /// below and far above the scaling threshold.
    #[test]
    fn matches_the_closed_form_of_a_damped_rotation() {
        for &(a, w, t) in &[(0.1, 2.0, 0.3), (5.0, 300.0, 1.0), (1e-3, 6283.0, 0.05)] {
            let m = Mat::<f64>::from_fn(2, 2, |r, c| t * [[-a, w], [-w, -a]][r][c]);
            let e = expm(&m);
            let decay = (-a * t).exp();
            let exact = [[decay * (w * t).cos(), decay * (w * t).sin()], [-decay * (w * t).sin(), decay * (w * t).cos()]];
            for r in 0..2 {
                for c in 0..2 {
                    assert!((e[(r, c)] - exact[r][c]).abs() < 1e-12 * (1.0 + w * t), "{a} {w} {t}: {} vs {}", e[(r, c)], exact[r][c]);
                }
            }
        }
    }

    /// A nilpotent matrix: exp(N) = I + N + N^2/2 exactly.
    #[test]
    fn nilpotent_series_terminates() {
        let nm = Mat::<f64>::from_fn(3, 3, |r, c| if c == r + 1 { 2.0 } else { 0.0 });
        let e = expm(&nm);
        let exact = [[1.0, 2.0, 2.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]];
        for r in 0..3 {
            for c in 0..3 {
                assert!((e[(r, c)] - exact[r][c]).abs() < 1e-14);
            }
        }
    }
}

/// Dot product, the inner loop of every time step. Independent partial sums let the compiler
/// vectorise it (a single running sum fixes the order of the additions). On x86-64 machines with
/// AVX2 and FMA (detected at run time: the binaries target baseline x86-64, so FMUs load
/// anywhere) a 4-wide fused multiply-add version runs instead; the two differ in rounding only.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has the features the function is compiled for (checked above).
            return unsafe { dot_avx2_fma(a, b) };
        }
    }
    dot_portable(a, b)
}

#[inline]
fn dot_portable(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f64>() + tail
}

/// Sixteen partial sums (four AVX registers) hide the fused multiply-add latency.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot_avx2_fma(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 16];
    let (ca, cb) = (a.chunks_exact(16), b.chunks_exact(16));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..16 {
            acc[i] = x[i].mul_add(y[i], acc[i]);
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail = x.mul_add(*y, tail);
    }
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod dot_tests {
    /// Both versions against an exactly representable sum, at lengths around the chunk sizes.
    #[test]
    fn dot_versions_agree_with_the_exact_sum() {
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 40, 100, 101] {
            let a: Vec<f64> = (0..n).map(|i| (i % 7) as f64 - 3.0).collect();
            let b: Vec<f64> = (0..n).map(|i| 0.5 * (i % 5) as f64).collect();
            let exact: f64 = (0..n).map(|i| a[i] * b[i]).sum();
            assert_eq!(super::dot(&a, &b), exact, "n = {n}");
            assert_eq!(super::dot_portable(&a, &b), exact, "n = {n}");
        }
    }
}

/// Below this magnitude a state value is set to zero ([`flush_tiny`]).
pub const TINY: f64 = 1e-250;

/// Sets values below [`TINY`] to zero. A decaying response would otherwise reach subnormal
/// numbers, whose arithmetic is up to a hundred times slower on x86: a rotor left at rest for a
/// few simulated seconds slowed a co-simulation tenfold. Changing the FPU's flush-to-zero mode
/// instead would change the master's floating-point environment too.
#[inline]
pub fn flush_tiny(values: &mut [f64]) {
    for v in values {
        if v.abs() < TINY {
            *v = 0.0;
        }
    }
}

/// Relative difference below which two communication step sizes count as the same, so cached
/// step matrices are reused. Masters that count time in integers (libcosim: nanoseconds) pass
/// `h` as a difference of two doubles near `t`, which wanders by `ulp(t) / h` relative: 1e-12 at
/// t = 0.5 s for h = 1e-4 s, 2e-8 at t = 1e4 s. With a tighter tolerance every step of a long run
/// would recompute its exponential (a thousand steps' worth of work). The error of reusing
/// matrices for a step that differs by 1e-7 relative is that much of one step, and the
/// differences average out, since the master's times themselves are exact.
pub const SAME_STEP_SIZE: f64 = 1e-7;

/// Whether step sizes `a` and `b` count as the same ([`SAME_STEP_SIZE`]).
#[inline]
pub fn same_step_size(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_STEP_SIZE * a.abs()
}

/// Rows per panel of a [`PanelMatrix`]: two AVX registers of `f64`.
pub const PANEL_ROWS: usize = 8;

/// A dense matrix laid out for the matrix-vector product of a time step: the rows in panels
/// of [`PANEL_ROWS`] (the last one padded with zero rows), each panel column-major. The product
/// then streams the matrix once, contiguously, with each panel's eight sums held in registers
/// (a multiply-add per entry and no horizontal reduction), where row-major dot products need a
/// reduction per row; for the rig's 40 x 60 step matrix that is about three times faster.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PanelMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl PanelMatrix {
    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> f64) -> Self {
        let panels = rows.div_ceil(PANEL_ROWS);
        let mut data = vec![0.0; panels * cols * PANEL_ROWS];
        for r in 0..rows {
            for c in 0..cols {
                data[Self::offset(cols, r, c)] = f(r, c);
            }
        }
        PanelMatrix { rows, cols, data }
    }

    #[inline]
    fn offset(cols: usize, r: usize, c: usize) -> usize {
        ((r / PANEL_ROWS) * cols + c) * PANEL_ROWS + r % PANEL_ROWS
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(r, c)`.
    #[inline]
    pub fn get(&self, r: usize, c: usize) -> f64 {
        assert!(r < self.rows && c < self.cols, "entry ({r}, {c}) of a {} x {} matrix", self.rows, self.cols);
        self.data[Self::offset(self.cols, r, c)]
    }

    /// The stored entries, padding included, in an order shared by every matrix of the same
    /// shape (for entry-wise comparisons of such matrices).
    pub fn storage(&self) -> &[f64] {
        &self.data
    }

    /// `y = scale M[:, first..first + x.len()] x`, or `y += ...` with `accumulate`: the product
    /// with the columns from `first` on. `y` has at least `rows` entries; only those are written.
    #[inline]
    pub fn mul_vec(&self, first: usize, x: &[f64], y: &mut [f64], scale: f64, accumulate: bool) {
        assert!(first + x.len() <= self.cols && y.len() >= self.rows, "product of a {} x {} matrix from column {first} with {} entries into {}", self.rows, self.cols, x.len(), y.len());
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU has the features the function is compiled for (checked above).
                return unsafe { panel_mul_avx2_fma(self, first, x, y, scale, accumulate) };
            }
        }
        panel_mul::<false>(self, first, x, y, scale, accumulate)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn panel_mul_avx2_fma(m: &PanelMatrix, first: usize, x: &[f64], y: &mut [f64], scale: f64, accumulate: bool) {
    panel_mul::<true>(m, first, x, y, scale, accumulate)
}

/// The product of [`PanelMatrix::mul_vec`]; `FUSED` uses fused multiply-adds (only where the
/// CPU has them: without, `mul_add` is a slow library call). Four independent sets of partial
/// sums (columns `j mod 4`) hide the multiply-add latency.
#[inline(always)]
fn panel_mul<const FUSED: bool>(m: &PanelMatrix, first: usize, x: &[f64], y: &mut [f64], scale: f64, accumulate: bool) {
    const P: usize = PANEL_ROWS;
    let width = x.len();
    for (p, out) in y[..m.rows].chunks_mut(P).enumerate() {
        let start = (p * m.cols + first) * P;
        let panel = &m.data[start..start + width * P];
        let mut acc = [[0.0f64; P]; 4];
        let blocks = panel.chunks_exact(4 * P);
        let tail = blocks.remainder();
        let x_blocks = x.chunks_exact(4);
        let x_tail = x_blocks.remainder();
        for (block, xs) in blocks.zip(x_blocks) {
            for j in 0..4 {
                for i in 0..P {
                    let a = block[j * P + i];
                    acc[j][i] = if FUSED { a.mul_add(xs[j], acc[j][i]) } else { acc[j][i] + a * xs[j] };
                }
            }
        }
        for (column, &xj) in tail.chunks_exact(P).zip(x_tail) {
            for i in 0..P {
                let a = column[i];
                acc[0][i] = if FUSED { a.mul_add(xj, acc[0][i]) } else { acc[0][i] + a * xj };
            }
        }
        for (i, o) in out.iter_mut().enumerate() {
            let value = scale * ((acc[0][i] + acc[1][i]) + (acc[2][i] + acc[3][i]));
            *o = if accumulate { *o + value } else { value };
        }
    }
}

#[cfg(test)]
mod panel_tests {
    use super::{panel_mul, PanelMatrix};

    /// The product against plain sums on integer-valued entries (every partial sum exact, so
    /// all orders and both versions give the exact result), at sizes around the panel height
    /// and the four-column blocks, for column ranges that start inside the matrix.
    #[test]
    fn panel_products_equal_the_exact_sums() {
        for (rows, cols) in [(1, 1), (7, 3), (8, 8), (9, 13), (17, 4), (40, 60), (41, 101)] {
            let m = PanelMatrix::from_fn(rows, cols, |r, c| ((3 * r + 5 * c) % 11) as f64 - 5.0);
            for first in [0, cols / 3, cols - 1] {
                let x: Vec<f64> = (0..cols - first).map(|j| ((7 * j) % 5) as f64 - 2.0).collect();
                let exact: Vec<f64> = (0..rows).map(|r| (0..x.len()).map(|j| m.get(r, first + j) * x[j]).sum::<f64>()).collect();
                let mut y = vec![1.0; rows + 3];
                m.mul_vec(first, &x, &mut y, 1.0, false);
                assert_eq!(&y[..rows], &exact[..], "{rows} x {cols} from column {first}");
                assert_eq!(&y[rows..], &[1.0; 3], "entries beyond the rows are left alone");
                let mut z = vec![0.5; rows];
                panel_mul::<false>(&m, first, &x, &mut z, 2.0, true);
                let twice: Vec<f64> = exact.iter().map(|e| 0.5 + 2.0 * e).collect();
                assert_eq!(z, twice, "{rows} x {cols} from column {first}, scaled and accumulated");
            }
        }
    }
}
