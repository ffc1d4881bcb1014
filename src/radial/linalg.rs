//! Small dense and tridiagonal kernels of the radial solvers: a tridiagonal
//! solve with partial pivoting, eigenvalues of a symmetric tridiagonal
//! matrix by Sturm bisection, and Chebyshev collocation (points,
//! differentiation matrix, barycentric interpolation). Plain f64; nothing
//! here knows about blood.

/// Solves the tridiagonal system with sub-diagonal `dl` (n-1), diagonal `d`
/// (n) and super-diagonal `du` (n-1) for the right-hand side `b` (n),
/// overwriting `b` with the solution, by Gaussian elimination with partial
/// pivoting (the algorithm of LAPACK's dgtsv). All three diagonals are
/// overwritten. Returns `None` for a singular matrix.
pub(crate) fn solve_tridiagonal(
    dl: &mut [f64],
    d: &mut [f64],
    du: &mut [f64],
    b: &mut [f64],
) -> Option<()> {
    let n = d.len();
    if n == 0 {
        return Some(());
    }
    if n == 1 {
        if d[0] == 0.0 {
            return None;
        }
        b[0] /= d[0];
        return Some(());
    }
    // dl[i] is reused for the second super-diagonal that row swaps create
    for i in 0..n - 1 {
        if d[i].abs() >= dl[i].abs() {
            if d[i] == 0.0 {
                return None;
            }
            let fact = dl[i] / d[i];
            d[i + 1] -= fact * du[i];
            b[i + 1] -= fact * b[i];
            dl[i] = 0.0;
        } else {
            let fact = d[i] / dl[i];
            d[i] = dl[i];
            let temp = d[i + 1];
            d[i + 1] = du[i] - fact * temp;
            if i + 2 < n {
                dl[i] = du[i + 1];
                du[i + 1] = -fact * dl[i];
            } else {
                dl[i] = 0.0;
            }
            du[i] = temp;
            let temp = b[i];
            b[i] = b[i + 1];
            b[i + 1] = temp - fact * b[i + 1];
        }
    }
    if d[n - 1] == 0.0 {
        return None;
    }
    b[n - 1] /= d[n - 1];
    b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2];
    for i in (0..n - 2).rev() {
        b[i] = (b[i] - du[i] * b[i + 1] - dl[i] * b[i + 2]) / d[i];
    }
    b.iter().all(|x| x.is_finite()).then_some(())
}

/// A symmetric tridiagonal matrix: diagonal `d` (n) and off-diagonal `e`
/// (n-1).
pub(crate) struct SymmetricTridiagonal {
    pub d: Vec<f64>,
    pub e: Vec<f64>,
}

impl SymmetricTridiagonal {
    /// How many eigenvalues are below `x` (Sturm count).
    pub fn count_below(&self, x: f64) -> usize {
        let mut count = 0;
        let mut q = 1.0f64;
        for i in 0..self.d.len() {
            let off = if i == 0 { 0.0 } else { self.e[i - 1] };
            q = self.d[i] - x - if i == 0 { 0.0 } else { off * off / q };
            if q == 0.0 {
                q = f64::MIN_POSITIVE;
            }
            if q < 0.0 {
                count += 1;
            }
        }
        count
    }

    /// Gershgorin bounds of the spectrum.
    fn bounds(&self) -> (f64, f64) {
        let n = self.d.len();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let r = if i > 0 { self.e[i - 1].abs() } else { 0.0 }
                + if i + 1 < n { self.e[i].abs() } else { 0.0 };
            lo = lo.min(self.d[i] - r);
            hi = hi.max(self.d[i] + r);
        }
        (lo, hi)
    }

    /// The k-th smallest eigenvalue (k = 0 is the smallest), by bisection.
    pub fn eigenvalue(&self, k: usize) -> f64 {
        let (mut lo, mut hi) = self.bounds();
        let span = (hi - lo).max(f64::MIN_POSITIVE);
        lo -= 1e-12 * span;
        hi += 1e-12 * span;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.count_below(mid) > k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// Chebyshev–Gauss–Lobatto points t_k = cos(π k/n), k = 0..n (from 1 to -1).
pub(crate) fn chebyshev_points(n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| (std::f64::consts::PI * k as f64 / n as f64).cos())
        .collect()
}

/// The Chebyshev differentiation matrix on `chebyshev_points(n)`, row-major
/// (n+1)^2, with the diagonal from the negative row sums (exact for
/// constants).
pub(crate) fn chebyshev_differentiation(t: &[f64]) -> Vec<f64> {
    let m = t.len();
    let n = m - 1;
    let c = |k: usize| {
        let s = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        if k == 0 || k == n { 2.0 * s } else { s }
    };
    let mut dm = vec![0.0; m * m];
    for i in 0..m {
        let mut sum = 0.0;
        for j in 0..m {
            if i != j {
                let v = c(i) / c(j) / (t[i] - t[j]);
                dm[i * m + j] = v;
                sum += v;
            }
        }
        dm[i * m + i] = -sum;
    }
    dm
}

/// Barycentric interpolation at `x` of the values `f` at the Chebyshev
/// points `t`.
pub(crate) fn chebyshev_interpolate(t: &[f64], f: &[f64], x: f64) -> f64 {
    let n = t.len() - 1;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..=n {
        let dx = x - t[k];
        if dx == 0.0 {
            return f[k];
        }
        let mut w = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        if k == 0 || k == n {
            w *= 0.5;
        }
        num += w / dx * f[k];
        den += w / dx;
    }
    num / den
}

/// Four-point Lagrange interpolation at `x` of values on the uniform grid
/// x_j = j/n, j = 0..n (fourth order; the stencil is shifted inside the
/// grid at the ends).
pub(crate) fn uniform_interpolate(f: &[f64], x: f64) -> f64 {
    let n = f.len() - 1;
    if n < 3 {
        let j = ((x * n as f64).floor() as usize).min(n - 1);
        let w = x * n as f64 - j as f64;
        return f[j] * (1.0 - w) + f[j + 1] * w;
    }
    let pos = x * n as f64;
    let j0 = (pos.floor() as isize - 1).clamp(0, n as isize - 3) as usize;
    let mut out = 0.0;
    for a in 0..4 {
        let mut w = 1.0;
        for b in 0..4 {
            if a != b {
                w *= (pos - (j0 + b) as f64) / (a as f64 - b as f64);
            }
        }
        out += w * f[j0 + a];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_solve_matches_dense_elimination() {
        // a matrix that needs pivoting (small diagonal entries)
        let n = 9;
        let dl: Vec<f64> = (0..n - 1).map(|i| 1.0 + 0.3 * i as f64).collect();
        let d: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64 - 4.0)).collect();
        let du: Vec<f64> = (0..n - 1).map(|i| -0.7 + 0.1 * i as f64).collect();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.2).collect();
        let mut b = vec![0.0; n];
        for i in 0..n {
            b[i] = d[i] * x[i];
            if i > 0 {
                b[i] += dl[i - 1] * x[i - 1];
            }
            if i + 1 < n {
                b[i] += du[i] * x[i + 1];
            }
        }
        let rhs = b.clone();
        let (mut dl2, mut d2, mut du2) = (dl.clone(), d.clone(), du.clone());
        solve_tridiagonal(&mut dl2, &mut d2, &mut du2, &mut b).unwrap();
        // backward stable: the residual is at rounding level; the forward
        // error is that times the condition number (about 1e3 here)
        for i in 0..n {
            let mut ax = d[i] * b[i];
            if i > 0 {
                ax += dl[i - 1] * b[i - 1];
            }
            if i + 1 < n {
                ax += du[i] * b[i + 1];
            }
            assert!((ax - rhs[i]).abs() < 1e-14, "row {i}: {ax} vs {}", rhs[i]);
            assert!((b[i] - x[i]).abs() < 1e-9, "{i}: {} vs {}", b[i], x[i]);
        }
        // without pivoting the first elimination step would divide by
        // d[0] = -4e-3 and lose about six digits; check that it pivoted
        assert!(d[0].abs() < dl[0].abs());
        let mut z = vec![1.0, 1.0];
        assert!(solve_tridiagonal(&mut [1.0], &mut [1.0, 1.0], &mut [1.0], &mut z).is_none());
    }

    #[test]
    fn sturm_bisection_finds_the_eigenvalues_of_the_second_difference() {
        // eigenvalues of tridiag(1, -2, 1) of size n: -4 sin^2(k π / (2(n+1)))
        let n = 50;
        let m = SymmetricTridiagonal {
            d: vec![-2.0; n],
            e: vec![1.0; n - 1],
        };
        for k in 0..n {
            let exact = -4.0
                * ((n - k) as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64))
                    .sin()
                    .powi(2);
            assert!((m.eigenvalue(k) - exact).abs() < 1e-12, "{k}");
        }
        assert_eq!(m.count_below(0.0), n);
        assert_eq!(m.count_below(-4.0), 0);
    }

    #[test]
    fn chebyshev_differentiates_and_interpolates_polynomials_exactly() {
        let t = chebyshev_points(8);
        let dm = chebyshev_differentiation(&t);
        let f: Vec<f64> = t.iter().map(|x| x.powi(5) - 2.0 * x).collect();
        for i in 0..t.len() {
            let d: f64 = (0..t.len()).map(|j| dm[i * t.len() + j] * f[j]).sum();
            assert!((d - (5.0 * t[i].powi(4) - 2.0)).abs() < 1e-12);
        }
        let x = 0.3217;
        assert!((chebyshev_interpolate(&t, &f, x) - (x.powi(5) - 2.0 * x)).abs() < 1e-14);
        let g: Vec<f64> = (0..=10).map(|j| (j as f64 / 10.0).powi(3)).collect();
        assert!((uniform_interpolate(&g, 0.537) - 0.537f64.powi(3)).abs() < 1e-14);
        assert!((uniform_interpolate(&g, 0.98) - 0.98f64.powi(3)).abs() < 1e-14);
    }
}
