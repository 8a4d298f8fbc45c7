//! The structured singular value `mu` of a complex matrix for the structure of one complex
//! scalar per channel (`Delta = diag(delta_1, ..., delta_n)`), with an upper and a lower bound,
//! and the exact multi-loop (all channels at once) symmetric disk margin built on it (Seiler,
//! Packard and Gahinet, "An introduction to disk margins", IEEE Control Systems 40(5), 2020).
//!
//! `mu(M) = 1 / min { |Delta| : det(I - M Delta) = 0 }` (Packard and Doyle, "The complex
//! structured singular value", Automatica 29(1), 1993). Both bounds here are certified by what
//! they return, whatever the optimiser did:
//! - upper: `mu(M) <= sigma_max(D M D^-1)` for any positive diagonal `D` (the bound is reported
//!   for the `D` it is evaluated at). `log sigma_max(e^X M e^-X)` is convex in the diagonal `X`
//!   (Sezginer and Overton, 1990), so a local minimum is the global one. Osborne's iteration on
//!   `|M|` starts it, then quasi-Newton (BFGS) on smoothed objectives (Schatten `2p`-norms,
//!   `p = 2 .. 128`, smooth even where singular values coincide) and finally on `sigma_max`.
//! - lower: `mu(M) >= rho(M Q)` for any diagonal unitary `Q` (`Delta = Q / lambda` with
//!   `lambda` the dominant eigenvalue of `M Q` makes `I - M Delta` singular, `|Delta| =
//!   1/|lambda|`). `rho(M Q)` is maximised over the phases by the alignment (power-iteration)
//!   step of Packard, Fan and Doyle (1988) with a gradient step as safeguard, from the phases the
//!   optimal `D` suggests (when the top singular value of `D M D^-1` is simple at the optimum,
//!   those phases give `rho = sigma_max` and the bounds meet) and from a few deterministic
//!   pseudo-random starts.
//!
//! For at most three scalar blocks the upper bound equals `mu` (Doyle 1982); the lower bound
//! meeting it is the numerical evidence either way.

use super::random::Lcg;
use super::statespace::StateSpace;
use faer::{c64, Mat};

/// Bounds on `mu(M)` for the complex diagonal structure.
#[derive(Clone, Debug)]
pub struct MuBounds {
    /// `sigma_max(D M D^-1)` at `scaling`.
    pub upper: f64,
    /// `rho(M Q)` at the phases of `perturbation`.
    pub lower: f64,
    /// The diagonal `D` of the upper bound (`d_0 = 1`).
    pub scaling: Vec<f64>,
    /// `Delta = diag(delta_k)`, `|delta_k| = 1 / lower`, with `det(I - M Delta) = 0` (empty when
    /// `lower` is 0: no diagonal perturbation of any size makes `I - M Delta` singular found).
    pub perturbation: Vec<c64>,
}

impl MuBounds {
    /// `(upper - lower) / upper` (0 when both are 0).
    pub fn relative_gap(&self) -> f64 {
        if self.upper > 0.0 {
            (self.upper - self.lower) / self.upper
        } else {
            0.0
        }
    }
}

fn scaled(m: &Mat<c64>, x: &[f64]) -> Mat<c64> {
    Mat::<c64>::from_fn(m.nrows(), m.ncols(), |r, c| m[(r, c)] * (x[r] - x[c]).exp())
}

/// Singular values (descending) with `|u_ik|^2 - |v_ik|^2` for each: the derivative of
/// `log sigma_i(e^X M e^-X)` with respect to `x_k` (from `N_ij = e^{x_i - x_j} M_ij`,
/// `d sigma = Re(u^H dN v)`).
fn svd_with_sensitivities(n: &Mat<c64>) -> Result<(Vec<f64>, Mat<f64>), String> {
    let svd = n.svd().map_err(|e| format!("SVD failed: {e:?}"))?;
    let k = n.nrows();
    let s: Vec<f64> = svd.S().column_vector().iter().map(|z| z.re).collect();
    let (u, v) = (svd.U(), svd.V());
    let sens = Mat::<f64>::from_fn(k, k, |i, j| u[(j, i)].norm_sqr() - v[(j, i)].norm_sqr());
    Ok((s, sens))
}

/// `log` of the Schatten `2p`-norm of `e^X M e^-X` (`p = None`: the largest singular value) and
/// its gradient in `x`.
fn objective(m: &Mat<c64>, x: &[f64], p: Option<f64>) -> Result<(f64, Vec<f64>), String> {
    let n = x.len();
    let (s, sens) = svd_with_sensitivities(&scaled(m, x))?;
    if !(s[0] > 0.0) {
        return Ok((f64::NEG_INFINITY, vec![0.0; n]));
    }
    match p {
        None => Ok((s[0].ln(), (0..n).map(|k| sens[(0, k)]).collect())),
        Some(p) => {
            // Weights (s_i / s_0)^{2p}, normalised against overflow.
            let w: Vec<f64> = s.iter().map(|&si| (si / s[0]).powf(2.0 * p)).collect();
            let total: f64 = w.iter().sum();
            let value = s[0].ln() + total.ln() / (2.0 * p);
            let grad = (0..n).map(|k| (0..s.len()).map(|i| w[i] * sens[(i, k)]).sum::<f64>() / total).collect();
            Ok((value, grad))
        }
    }
}

/// Scalings beyond `e^±LIMIT` are not pursued: a reducible `M` (e.g. triangular) has its
/// infimum only in the limit, and the bound there is already within `e^-LIMIT` of it.
const LOG_SCALING_LIMIT: f64 = 30.0;

/// BFGS with a backtracking (Armijo) line search on one of the objectives, from `x`.
fn bfgs(m: &Mat<c64>, mut x: Vec<f64>, p: Option<f64>, iterations: usize) -> Result<Vec<f64>, String> {
    let n = x.len();
    let (mut f, mut g) = objective(m, &x, p)?;
    let mut h = Mat::<f64>::identity(n, n);
    for _ in 0..iterations {
        let dir: Vec<f64> = (0..n).map(|i| -(0..n).map(|j| h[(i, j)] * g[j]).sum::<f64>()).collect();
        let mut slope: f64 = dir.iter().zip(&g).map(|(d, g)| d * g).sum();
        let dir = if slope < 0.0 {
            dir
        } else {
            // Not a descent direction (nonsmooth objective): restart on the gradient.
            h = Mat::<f64>::identity(n, n);
            slope = -g.iter().map(|v| v * v).sum::<f64>();
            g.iter().map(|v| -v).collect()
        };
        if slope.abs() < 1e-15 {
            break;
        }
        let mut step = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let trial: Vec<f64> = x.iter().zip(&dir).map(|(x, d)| (x + step * d).clamp(-LOG_SCALING_LIMIT, LOG_SCALING_LIMIT)).collect();
            let (ft, gt) = objective(m, &trial, p)?;
            if ft <= f + 1e-4 * step * slope {
                accepted = Some((trial, ft, gt));
                break;
            }
            step *= 0.5;
        }
        let Some((xn, fnew, gn)) = accepted else { break };
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        let improvement = f - fnew;
        x = xn;
        f = fnew;
        g = gn;
        if sy > 1e-16 {
            // H <- (I - rho s y') H (I - rho y s') + rho s s'.
            let rho = 1.0 / sy;
            let hy: Vec<f64> = (0..n).map(|i| (0..n).map(|j| h[(i, j)] * y[j]).sum()).collect();
            let yhy: f64 = y.iter().zip(&hy).map(|(a, b)| a * b).sum();
            h = Mat::<f64>::from_fn(n, n, |i, j| h[(i, j)] - rho * (hy[i] * s[j] + s[i] * hy[j]) + (rho * rho * yhy + rho) * s[i] * s[j]);
        }
        if improvement < 1e-14 * f.abs().max(1.0) {
            break;
        }
    }
    Ok(x)
}

/// Osborne's iteration: `d_i = sqrt(col_i / row_i)` of the off-diagonal 2-norms of `|D M D^-1|`,
/// which minimises the Frobenius norm over `D` (a cheap start for the spectral norm).
fn osborne(m: &Mat<c64>) -> Vec<f64> {
    let n = m.nrows();
    let mut x = vec![0.0f64; n];
    for _ in 0..50 {
        let mut change = 0.0f64;
        for i in 0..n {
            let row: f64 = (0..n).filter(|&c| c != i).map(|c| (m[(i, c)].norm() * (x[i] - x[c]).exp()).powi(2)).sum();
            let col: f64 = (0..n).filter(|&r| r != i).map(|r| (m[(r, i)].norm() * (x[r] - x[i]).exp()).powi(2)).sum();
            if row > 0.0 && col > 0.0 {
                let dx = 0.25 * (col / row).ln();
                x[i] = (x[i] + dx).clamp(-LOG_SCALING_LIMIT, LOG_SCALING_LIMIT);
                change = change.max(dx.abs());
            }
        }
        if change < 1e-10 {
            break;
        }
    }
    x
}

fn normalised(mut x: Vec<f64>) -> Vec<f64> {
    let x0 = x[0];
    x.iter_mut().for_each(|v| *v -= x0);
    x
}

/// The upper bound `min_D sigma_max(D M D^-1)` and its `log D`, from `start` (a warm start, e.g.
/// the neighbouring frequency's) and from Osborne's scaling; the identity is a candidate too, so
/// the bound never exceeds `sigma_max(M)`.
pub fn mu_upper_bound(m: &Mat<c64>, start: Option<&[f64]>) -> Result<(f64, Vec<f64>), String> {
    let n = m.nrows();
    if m.ncols() != n {
        return Err(format!("mu needs a square matrix, got {}x{}", n, m.ncols()));
    }
    if n == 0 {
        return Ok((0.0, Vec::new()));
    }
    if (0..n).any(|r| (0..n).any(|c| !m[(r, c)].re.is_finite() || !m[(r, c)].im.is_finite())) {
        return Err("mu: the matrix has a non-finite entry".into());
    }
    let sigma = |x: &[f64]| -> Result<f64, String> { Ok(objective(m, x, None)?.0.exp()) };
    let mut best = (sigma(&vec![0.0; n])?, vec![0.0; n]);
    let mut starts = vec![osborne(m)];
    if let Some(s) = start {
        if s.len() == n {
            starts.insert(0, s.to_vec());
        }
    }
    for x0 in starts {
        let mut x = x0;
        for p in [2.0, 8.0, 32.0, 128.0] {
            x = bfgs(m, x, Some(p), 100)?;
        }
        x = bfgs(m, x, None, 200)?;
        let value = sigma(&x)?;
        if value < best.0 {
            best = (value, x);
        }
    }
    Ok((best.0, normalised(best.1)))
}

/// The dominant eigenvalue of `a` with right and left eigenvectors (`a r = lambda r`,
/// `l^H a = lambda l^H`).
fn dominant_eigen(a: &Mat<c64>) -> Result<(c64, Vec<c64>, Vec<c64>), String> {
    let n = a.nrows();
    let right = a.eigen().map_err(|e| format!("eigendecomposition failed: {e:?}"))?;
    let lambdas: Vec<c64> = right.S().column_vector().iter().copied().collect();
    let k = (0..n).max_by(|&i, &j| lambdas[i].norm().total_cmp(&lambdas[j].norm())).expect("n > 0");
    let lambda = lambdas[k];
    let r: Vec<c64> = (0..n).map(|i| right.U()[(i, k)]).collect();
    let ah = Mat::<c64>::from_fn(n, n, |i, j| a[(j, i)].conj());
    let left = ah.eigen().map_err(|e| format!("eigendecomposition failed: {e:?}"))?;
    let mus: Vec<c64> = left.S().column_vector().iter().copied().collect();
    let kl = (0..n).min_by(|&i, &j| (mus[i] - lambda.conj()).norm().total_cmp(&(mus[j] - lambda.conj()).norm())).expect("n > 0");
    let l: Vec<c64> = (0..n).map(|i| left.U()[(i, kl)]).collect();
    Ok((lambda, r, l))
}

fn times_phases(m: &Mat<c64>, q: &[c64]) -> Mat<c64> {
    Mat::<c64>::from_fn(m.nrows(), m.ncols(), |r, c| m[(r, c)] * q[c])
}

fn unit(z: c64) -> c64 {
    let r = z.norm();
    if r > 0.0 && r.is_finite() {
        z / r
    } else {
        c64::new(1.0, 0.0)
    }
}

/// Local maximisation of `rho(M Q)` over the phases of `Q`, from `q`.
fn phase_ascent(m: &Mat<c64>, mut q: Vec<c64>, iterations: usize) -> Result<(f64, Vec<c64>, c64), String> {
    let n = q.len();
    let (mut lambda, mut r, mut l) = dominant_eigen(&times_phases(m, &q))?;
    for _ in 0..iterations {
        let rho = lambda.norm();
        if !(rho > 0.0) {
            break;
        }
        // t_i = conj(lambda) conj(z_i) q_i r_i / (l^H r), z = M^H l: d lambda / d theta_i =
        // j lambda t_i / |lambda|^2 and sum t_i = |lambda|^2. Stationary when every t_i is
        // real; the alignment step makes each real positive.
        let lhr: c64 = l.iter().zip(&r).map(|(a, b)| a.conj() * b).sum();
        if !(lhr.norm() > 1e-300) {
            break;
        }
        let z: Vec<c64> = (0..n).map(|i| (0..n).map(|k| m[(k, i)].conj() * l[k]).sum()).collect();
        let t: Vec<c64> = (0..n).map(|i| lambda.conj() * z[i].conj() * q[i] * r[i] / lhr).collect();
        // Gradient of log |lambda| in the phases (dimensionless).
        let gradient: Vec<f64> = t.iter().map(|ti| -ti.im / (rho * rho)).collect();
        let mut candidates: Vec<Vec<c64>> = vec![(0..n).map(|i| q[i] * unit(t[i].conj())).collect()];
        let mut step = 1.0;
        for _ in 0..20 {
            candidates.push((0..n).map(|i| q[i] * c64::new((step * gradient[i]).cos(), (step * gradient[i]).sin())).collect());
            step *= 0.5;
        }
        let mut improved = None;
        for cand in candidates {
            let (lc, rc, lcl) = dominant_eigen(&times_phases(m, &cand))?;
            if lc.norm() > rho * (1.0 + 1e-15) {
                improved = Some((cand, lc, rc, lcl));
                break;
            }
        }
        let Some((qn, ln, rn, lln)) = improved else { break };
        let gain = ln.norm() / rho - 1.0;
        q = qn;
        lambda = ln;
        r = rn;
        l = lln;
        if gain < 1e-14 {
            break;
        }
    }
    Ok((lambda.norm(), q, lambda))
}

/// The lower bound `max_Q rho(M Q)`, from the phases `hint` suggests (e.g. from the upper
/// bound's singular vectors), the identity, and `random_starts` pseudo-random phase sets.
pub fn mu_lower_bound(m: &Mat<c64>, hints: &[Vec<c64>], random_starts: usize) -> Result<(f64, Vec<c64>, c64), String> {
    let n = m.nrows();
    if n == 0 {
        return Ok((0.0, Vec::new(), c64::new(0.0, 0.0)));
    }
    let mut starts: Vec<Vec<c64>> = hints.iter().filter(|h| h.len() == n).cloned().collect();
    starts.push(vec![c64::new(1.0, 0.0); n]);
    let mut rng = Lcg::new(0x5eed_0f_u64 + n as u64);
    for _ in 0..random_starts {
        starts.push((0..n).map(|_| {
            let a = std::f64::consts::PI * rng.uniform();
            c64::new(a.cos(), a.sin())
        }).collect());
    }
    let mut best = (0.0, vec![c64::new(1.0, 0.0); n], c64::new(0.0, 0.0));
    for s in starts {
        let found = phase_ascent(m, s, 200)?;
        if found.0 > best.0 {
            best = found;
        }
    }
    Ok(best)
}

/// The phases `v_k / u_k` of the top singular vectors of `D M D^-1`: when `|u_k| = |v_k|` (the
/// optimality condition of a simple top singular value) `rho(M Q) = sigma_max(D M D^-1)`.
fn phases_from_scaling(m: &Mat<c64>, x: &[f64]) -> Result<Vec<c64>, String> {
    let svd = scaled(m, x).svd().map_err(|e| format!("SVD failed: {e:?}"))?;
    Ok((0..x.len()).map(|k| unit(svd.V()[(k, 0)] * svd.U()[(k, 0)].conj())).collect())
}

/// Both bounds on `mu(M)`, `Delta` the complex diagonal structure (one scalar per channel).
pub fn mu_diagonal(m: &Mat<c64>) -> Result<MuBounds, String> {
    mu_diagonal_from(m, None, &[], 8)
}

/// [`mu_diagonal`] with warm starts (a neighbouring frequency's `log D` and phases) and a choice
/// of how many random starts the lower bound gets.
pub fn mu_diagonal_from(m: &Mat<c64>, log_scaling: Option<&[f64]>, phase_hints: &[Vec<c64>], random_starts: usize) -> Result<MuBounds, String> {
    let (upper, x) = mu_upper_bound(m, log_scaling)?;
    if m.nrows() == 0 {
        return Ok(MuBounds { upper, lower: 0.0, scaling: Vec::new(), perturbation: Vec::new() });
    }
    let mut hints = vec![phases_from_scaling(m, &x)?];
    hints.extend(phase_hints.iter().cloned());
    let (lower, q, lambda) = mu_lower_bound(m, &hints, random_starts)?;
    let perturbation = if lower > 0.0 { q.iter().map(|&qk| qk / lambda).collect() } else { Vec::new() };
    // The lower bound cannot exceed the upper one except by rounding; keep them ordered.
    let upper = upper.max(lower);
    Ok(MuBounds { upper, lower, scaling: x.iter().map(|v| v.exp()).collect(), perturbation })
}

/// The exact multi-loop symmetric disk margin of a loop from its sensitivity `S` at the broken
/// channels: `alpha = 1 / sup_w mu(S(jw) - I/2)` (skew 0; Seiler, Packard and Gahinet 2020,
/// eq. for the multiloop disk margin), bracketed by the two bounds of `mu`.
#[derive(Clone, Debug)]
pub struct MultiloopDiskMargin {
    /// `1 / sup_w (upper bound of mu)`: guaranteed on the frequencies evaluated (grid refined at
    /// its peaks, see [`multiloop_disk_margin`]).
    pub alpha_lower: f64,
    /// `1 / sup_w (lower bound of mu)`: a perturbation of this size destabilises the loop.
    pub alpha_upper: f64,
    /// Frequency of the destabilising perturbation [rad/s].
    pub critical_frequency: f64,
    /// That perturbation, `delta_k` with `|delta_k| = alpha_upper` and `det(I - (S - I/2) Delta)
    /// = 0` at `critical_frequency`: channel `k`'s gain becomes `(1 + delta_k/2) / (1 - delta_k/2)`.
    pub perturbation: Vec<c64>,
    /// Frequency of the largest upper bound of mu [rad/s].
    pub upper_bound_peak_frequency: f64,
    /// Frequencies evaluated.
    pub evaluated_frequencies: usize,
}

impl MultiloopDiskMargin {
    /// `(alpha_upper - alpha_lower) / alpha_upper`.
    pub fn relative_gap(&self) -> f64 {
        (self.alpha_upper - self.alpha_lower) / self.alpha_upper
    }
}

/// `S(jw) - I/2`.
fn shifted_response(s: &StateSpace, w: f64) -> Result<Mat<c64>, String> {
    let mut m = s.frequency_response(w)?;
    for k in 0..m.nrows().min(m.ncols()) {
        m[(k, k)] -= c64::new(0.5, 0.0);
    }
    Ok(m)
}

/// The frequency grid of [`multiloop_disk_margin`] for `s`: `points` log-spaced frequencies over
/// two decades beyond the poles' magnitudes on each side, 0, and seven points across each
/// lightly damped pole (`Im p + k Re p`, `k = -3..3`, damping below 0.3), where narrow peaks are.
pub fn margin_grid(s: &StateSpace, points: usize) -> Result<Vec<f64>, String> {
    let poles = s.poles()?;
    let magnitudes: Vec<f64> = poles.iter().map(|p| p.norm()).filter(|m| *m > 0.0).collect();
    let lo = magnitudes.iter().copied().fold(f64::INFINITY, f64::min).min(1.0) * 1e-2;
    let hi = magnitudes.iter().copied().fold(0.0, f64::max).max(1.0) * 1e2;
    let mut grid: Vec<f64> = (0..points).map(|k| lo * (hi / lo).powf(k as f64 / (points - 1).max(1) as f64)).collect();
    grid.push(0.0);
    for p in &poles {
        if p.im > 0.0 && -p.re < 0.3 * p.norm() {
            for k in -3..=3 {
                let w = p.im + k as f64 * p.re.abs();
                if w > 0.0 {
                    grid.push(w);
                }
            }
        }
    }
    grid.sort_by(|a, b| a.total_cmp(b));
    grid.dedup();
    Ok(grid)
}

/// The upper bound of `mu(S(jw) - I/2)` at each of `frequencies`, warm-started along the grid.
pub fn mu_upper_curve(s: &StateSpace, frequencies: &[f64]) -> Result<Vec<f64>, String> {
    let mut x: Option<Vec<f64>> = None;
    frequencies
        .iter()
        .map(|&w| {
            let (value, xs) = mu_upper_bound(&shifted_response(s, w)?, x.as_deref())?;
            x = Some(xs);
            Ok(value)
        })
        .collect()
}

/// The multi-loop disk margin of the loop whose sensitivity at the broken channels is `s`
/// (stable): the upper bound of `mu(S - I/2)` on [`margin_grid`] (1500 log points), its five
/// largest local maxima refined by golden-section search to 1e-9 relative in frequency, and
/// both bounds of mu (with random starts for the lower) at the refined peaks.
pub fn multiloop_disk_margin(s: &StateSpace) -> Result<MultiloopDiskMargin, String> {
    if s.inputs() != s.outputs() {
        return Err(format!("disk margin: S must be square, is {}x{}", s.outputs(), s.inputs()));
    }
    let grid = margin_grid(s, 1500)?;
    let upper = mu_upper_curve(s, &grid)?;
    let mut peaks: Vec<usize> = (0..grid.len()).filter(|&k| (k == 0 || upper[k] >= upper[k - 1]) && (k + 1 == grid.len() || upper[k] >= upper[k + 1])).collect();
    peaks.sort_by(|&a, &b| upper[b].total_cmp(&upper[a]));
    peaks.truncate(5);
    let mut evaluated = grid.len();
    let mu_up = |w: f64| -> Result<f64, String> { Ok(mu_upper_bound(&shifted_response(s, w)?, None)?.0) };
    let mut sup_upper = (upper.iter().copied().fold(0.0, f64::max), grid[upper.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(k, _)| k).unwrap_or(0)]);
    let mut sup_lower = (0.0, 0.0, Vec::new());
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    for &k in &peaks {
        let (mut a, mut b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(grid.len() - 1)]);
        let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
        let (mut fc, mut fd) = (mu_up(c)?, mu_up(d)?);
        let mut best = (upper[k], grid[k]);
        while (b - a) > 1e-9 * b.max(1e-9) {
            if fc > fd {
                b = d;
                d = c;
                fd = fc;
                c = b - golden * (b - a);
                fc = mu_up(c)?;
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + golden * (b - a);
                fd = mu_up(d)?;
            }
            evaluated += 1;
            for (f, w) in [(fc, c), (fd, d)] {
                if f > best.0 {
                    best = (f, w);
                }
            }
        }
        let bounds = mu_diagonal_from(&shifted_response(s, best.1)?, None, &[], 16)?;
        if bounds.upper > sup_upper.0 {
            sup_upper = (bounds.upper, best.1);
        }
        if bounds.lower > sup_lower.0 {
            sup_lower = (bounds.lower, best.1, bounds.perturbation);
        }
    }
    let alpha = |mu: f64| if mu > 0.0 { 1.0 / mu } else { f64::INFINITY };
    Ok(MultiloopDiskMargin {
        alpha_lower: alpha(sup_upper.0),
        alpha_upper: alpha(sup_lower.0),
        critical_frequency: sup_lower.1,
        perturbation: sup_lower.2,
        upper_bound_peak_frequency: sup_upper.1,
        evaluated_frequencies: evaluated,
    })
}
