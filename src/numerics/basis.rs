//! Modal Legendre basis on the reference element [-1, 1] and Gauss–Legendre
//! quadrature.
//!
//! The basis φ_j = P_j (Legendre polynomials) is L2-orthogonal, so the mass
//! matrix of an element of width h is diagonal: M_jj = h/(2j + 1).

use crate::Real;

/// Largest supported polynomial degree.
pub const MAX_DEGREE: usize = 6;

/// Values P_0..P_n and derivatives P'_0..P'_n at x (three-term recurrence).
pub fn legendre(n: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
    let mut p = vec![0.0; n + 1];
    let mut dp = vec![0.0; n + 1];
    p[0] = 1.0;
    if n >= 1 {
        p[1] = x;
        dp[1] = 1.0;
    }
    for j in 1..n {
        let jf = j as f64;
        p[j + 1] = ((2.0 * jf + 1.0) * x * p[j] - jf * p[j - 1]) / (jf + 1.0);
        // P'_{j+1} = P'_{j-1} + (2j + 1) P_j
        dp[j + 1] = dp[j - 1] + (2.0 * jf + 1.0) * p[j];
    }
    (p, dp)
}

/// Gauss–Legendre nodes (ascending) and weights on [-1, 1] with n >= 1 points,
/// exact for polynomials of degree 2n - 1. Newton iteration on P_n from the
/// Chebyshev-like initial guesses, in f64.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n >= 1, "quadrature needs at least one point");
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut xi = -(core::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, xi);
            let dx = p[n] / dp[n];
            xi -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(n, xi);
        x[i] = xi;
        w[i] = 2.0 / ((1.0 - xi * xi) * dp[n] * dp[n]);
    }
    (x, w)
}

/// Tables of the degree-k modal basis at the quadrature points of one element.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceElement<T> {
    /// Polynomial degree k.
    pub degree: usize,
    /// Quadrature nodes ξ_q in [-1, 1].
    pub nodes: Vec<T>,
    /// Quadrature weights w_q (sum 2).
    pub weights: Vec<T>,
    /// φ_j(ξ_q), stored [q * (k+1) + j].
    pub phi: Vec<T>,
    /// φ_j'(ξ_q) (derivative with respect to ξ), stored [q * (k+1) + j].
    pub dphi: Vec<T>,
    /// w_q φ_j(ξ_q), stored [q * (k+1) + j].
    pub w_phi: Vec<T>,
    /// w_q φ_j'(ξ_q), stored [q * (k+1) + j].
    pub w_dphi: Vec<T>,
}

impl<T: Real> ReferenceElement<T> {
    /// Basis of degree k with `points` Gauss points.
    pub fn new(degree: usize, points: usize) -> Self {
        let (x, w) = gauss_legendre(points);
        let m = degree + 1;
        let mut phi = Vec::with_capacity(points * m);
        let mut dphi = Vec::with_capacity(points * m);
        let mut w_phi = Vec::with_capacity(points * m);
        let mut w_dphi = Vec::with_capacity(points * m);
        for (xq, wq) in x.iter().zip(&w) {
            let (p, dp) = legendre(degree, *xq);
            for j in 0..m {
                phi.push(T::of(p[j]));
                dphi.push(T::of(dp[j]));
                w_phi.push(T::of(wq * p[j]));
                w_dphi.push(T::of(wq * dp[j]));
            }
        }
        Self {
            degree,
            nodes: x.into_iter().map(T::of).collect(),
            weights: w.into_iter().map(T::of).collect(),
            phi,
            dphi,
            w_phi,
            w_dphi,
        }
    }

    /// Number of modes k + 1.
    pub fn modes(&self) -> usize {
        self.degree + 1
    }

    /// Number of quadrature points.
    pub fn points(&self) -> usize {
        self.nodes.len()
    }

    /// The weight of the value at quadrature point q in the L2 projection's
    /// coefficient j: c_j = Σ_q ((2j + 1)/2) w_q φ_j(ξ_q) u(ξ_q). Every
    /// projection of the crate forms its coefficients with it, so that the
    /// same values give the same coefficients to the last bit.
    #[inline(always)]
    pub fn projection_weight(&self, q: usize, j: usize) -> T {
        self.w_phi[q * self.modes() + j] * T::of_usize(2 * j + 1) * T::of(0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rule_integrates_monomials_exactly() {
        for n in 1..=14 {
            let (x, w) = gauss_legendre(n);
            for p in 0..2 * n {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p as i32)).sum();
                let exact = if p % 2 == 1 {
                    0.0
                } else {
                    2.0 / (p as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-14, "n={n} p={p}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn legendre_basis_is_orthogonal() {
        let e = ReferenceElement::<f64>::new(6, 8);
        for i in 0..7 {
            for j in 0..7 {
                let s: f64 = (0..8).map(|q| e.w_phi[q * 7 + i] * e.phi[q * 7 + j]).sum();
                let exact = if i == j {
                    2.0 / (2.0 * i as f64 + 1.0)
                } else {
                    0.0
                };
                assert!((s - exact).abs() < 1e-14);
            }
        }
        // P_j(1) = 1 and derivative P_j'(1) = j (j + 1)/2
        let (p, dp) = legendre(6, 1.0);
        for j in 0..=6 {
            assert!((p[j] - 1.0).abs() < 1e-15);
            assert!((dp[j] - (j * (j + 1)) as f64 / 2.0).abs() < 1e-13);
        }
    }
}
