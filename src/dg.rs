//! The discontinuous Galerkin semi-discretisation (modal Legendre P^k).
//!
//! On each element I_e = [z_e, z_{e+1}] of width h the solution is
//! u_h = Σ_j c_j φ_j(ξ), ξ = 2 (z - z_e)/h - 1, and for every test function
//!
//!   (h/(2j+1)) dc_j/dt = ∫ F(u_h) ∂z φ_j dz + ∫ S φ_j dz
//!                        - F*_{e+1/2} φ_j(1) + F*_{e-1/2} φ_j(-1),
//!
//! with Gauss quadrature for the integrals, a [`NumericalFlux`] at interior
//! interfaces and a [`BoundaryFlux`] at z = 0 and z = L. The operator knows
//! a model only as a [`BalanceLaw`].
//!
//! Unknowns are stored flat, `[(e * (k+1) + j) * 2 + v]`, followed by four
//! slots whose time derivatives are the boundary fluxes F*(0) and F*(L): a
//! time integrator therefore accumulates ∫ F* dt consistently with the
//! scheme (used for exact mass bookkeeping).

use crate::Real;
use crate::basis::ReferenceElement;
use crate::error::NumericsError;
use crate::flux::NumericalFlux;
use crate::law::{BalanceLaw, State};
use crate::mesh::Mesh;
use crate::source::{ElementData, SourceDiscretization};
use crate::time::SemiDiscretization;
use nalgebra::Matrix2;

/// Which end of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// z = 0 (inlet).
    Left,
    /// z = L (outlet).
    Right,
}

/// A boundary treatment: the flux through a domain end.
pub trait BoundaryFlux<T: Real, L: BalanceLaw<T>> {
    /// Flux in the +z direction through the boundary on `side` at time t,
    /// given the interior trace, and the largest wave speed there.
    fn boundary_flux<F: NumericalFlux<T>>(
        &self,
        law: &L,
        flux: &F,
        side: Side,
        t: T,
        interior: &State<T>,
        p: &L::Point,
    ) -> Result<(State<T>, T), NumericsError>;
}

/// Number of trailing bookkeeping slots (∫ F*(0) dt and ∫ F*(L) dt).
pub const BOUNDARY_SLOTS: usize = 4;

/// The DG operator L(t, u).
#[derive(Debug, Clone)]
pub struct DgOperator<T: Real, L: BalanceLaw<T>, F, S, B> {
    law: L,
    flux: F,
    source: S,
    left: B,
    right: B,
    mesh: Mesh<T>,
    element: ReferenceElement<T>,
    /// z at quadrature points, [e * nq + q].
    z_quad: Vec<T>,
    /// Coefficients at quadrature points, [e * nq + q].
    points_quad: Vec<L::Point>,
    /// Coefficients at the nodes.
    points_node: Vec<L::Point>,
    /// 2/h and h/2 per element.
    inv_half_width: Vec<T>,
    half_width: Vec<T>,
    // scratch, sized at construction
    left_trace: Vec<State<T>>,
    right_trace: Vec<State<T>>,
    interface_flux: Vec<State<T>>,
    interface_jump: Vec<State<T>>,
    states: Vec<State<T>>,
    gradients: Vec<State<T>>,
    fluxes: Vec<State<T>>,
    sources: Vec<State<T>>,
}

impl<T, L, F, S, B> DgOperator<T, L, F, S, B>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T>,
    S: SourceDiscretization<T, L>,
    B: BoundaryFlux<T, L>,
{
    /// Assembles the operator: precomputes the law's coefficients at every
    /// quadrature point and node.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        law: L,
        flux: F,
        source: S,
        left: B,
        right: B,
        mesh: Mesh<T>,
        degree: usize,
        quadrature_points: usize,
    ) -> Self {
        let element = ReferenceElement::new(degree, quadrature_points);
        let ne = mesh.elements();
        let nq = element.points();
        let mut z_quad = Vec::with_capacity(ne * nq);
        let mut half_width = Vec::with_capacity(ne);
        for e in 0..ne {
            let h2 = mesh.width(e) * T::of(0.5);
            half_width.push(h2);
            let mid = mesh.nodes()[e] + h2;
            for &xi in &element.nodes {
                z_quad.push(mid + h2 * xi);
            }
        }
        let points_quad = z_quad.iter().map(|&z| law.point(z)).collect();
        let points_node = mesh.nodes().iter().map(|&z| law.point(z)).collect();
        Self {
            law,
            flux,
            source,
            left,
            right,
            inv_half_width: half_width.iter().map(|&h| T::one() / h).collect(),
            half_width,
            z_quad,
            points_quad,
            points_node,
            left_trace: vec![State::zeros(); ne],
            right_trace: vec![State::zeros(); ne],
            interface_flux: vec![State::zeros(); ne + 1],
            interface_jump: vec![State::zeros(); ne + 1],
            states: vec![State::zeros(); nq],
            gradients: vec![State::zeros(); nq],
            fluxes: vec![State::zeros(); nq],
            sources: vec![State::zeros(); nq],
            mesh,
            element,
        }
    }

    /// The balance law.
    pub fn law(&self) -> &L {
        &self.law
    }
    /// The mesh.
    pub fn mesh(&self) -> &Mesh<T> {
        &self.mesh
    }
    /// The reference element (degree, quadrature).
    pub fn reference_element(&self) -> &ReferenceElement<T> {
        &self.element
    }
    /// Quadrature-point coordinates, [e * nq + q].
    pub fn quadrature_z(&self) -> &[T] {
        &self.z_quad
    }
    /// Law coefficients at the quadrature points, [e * nq + q].
    pub fn quadrature_points(&self) -> &[L::Point] {
        &self.points_quad
    }
    /// The boundary treatments (left, right).
    pub fn boundaries(&self) -> (&B, &B) {
        (&self.left, &self.right)
    }
    /// Number of DG coefficients (without the bookkeeping slots).
    pub fn coefficients(&self) -> usize {
        self.mesh.elements() * self.element.modes() * 2
    }

    /// Value of the discrete solution in element e at reference coordinate ξ.
    pub fn evaluate_in(&self, u: &[T], e: usize, xi: T) -> (State<T>, State<T>) {
        let m = self.element.modes();
        let (p, dp) = crate::basis::legendre(self.element.degree, xi.as_f64());
        let mut v = State::zeros();
        let mut d = State::zeros();
        for j in 0..m {
            let c = State::new(u[(e * m + j) * 2], u[(e * m + j) * 2 + 1]);
            v += c * T::of(p[j]);
            d += c * T::of(dp[j]);
        }
        (v, d * self.inv_half_width[e])
    }

    /// Volume, source and lifting terms of every element for MD = k + 1 modes.
    #[inline(always)]
    fn volume_terms<const MD: usize>(
        &mut self,
        t: T,
        u: &[T],
        du: &mut [T],
        gradients: bool,
    ) -> Result<(), NumericsError> {
        let nq = self.element.points();
        let ne = self.mesh.elements();
        let e_ref = &self.element;
        let half = T::of(0.5);
        let mut scale = [T::zero(); MD];
        for (j, s) in scale.iter_mut().enumerate() {
            *s = T::of_usize(2 * j + 1) * half;
        }
        for e in 0..ne {
            let jac = self.inv_half_width[e];
            let pts = &self.points_quad[e * nq..(e + 1) * nq];
            let ue = &u[e * MD * 2..(e + 1) * MD * 2];
            let mut c = [State::<T>::zeros(); MD];
            for j in 0..MD {
                c[j] = State::new(ue[2 * j], ue[2 * j + 1]);
            }
            for q in 0..nq {
                let phi = &e_ref.phi[q * MD..(q + 1) * MD];
                let mut v = State::zeros();
                for j in 0..MD {
                    v += c[j] * phi[j];
                }
                if !self.law.is_admissible(&v, &pts[q]) {
                    return Err(NumericsError::InadmissibleState {
                        t: t.as_f64(),
                        z: self.z_quad[e * nq + q].as_f64(),
                        state: [v[0].as_f64(), v[1].as_f64()],
                    });
                }
                self.states[q] = v;
                if gradients {
                    let dphi = &e_ref.dphi[q * MD..(q + 1) * MD];
                    let mut d = State::zeros();
                    for j in 0..MD {
                        d += c[j] * dphi[j];
                    }
                    self.gradients[q] = d * jac;
                }
            }
            let data = ElementData {
                t,
                element: e,
                z: &self.z_quad[e * nq..(e + 1) * nq],
                states: &self.states[..nq],
                gradients: &self.gradients[..nq],
                points: pts,
            };
            self.source.element_terms(
                &self.law,
                &data,
                &mut self.fluxes[..nq],
                &mut self.sources[..nq],
            );
            let h2 = self.half_width[e];
            let mut acc = [State::<T>::zeros(); MD];
            for q in 0..nq {
                let f = self.fluxes[q];
                let s = self.sources[q] * h2;
                let wd = &e_ref.w_dphi[q * MD..(q + 1) * MD];
                let wp = &e_ref.w_phi[q * MD..(q + 1) * MD];
                for j in 0..MD {
                    acc[j] += f * wd[j] + s * wp[j];
                }
            }
            let mut fr = self.interface_flux[e + 1];
            let mut fl = self.interface_flux[e];
            if gradients {
                // +jump φ_j(1) enters like -F*: subtract it from F*_{e+1/2};
                // +jump φ_j(-1) enters like +F* φ_j(-1): add it to F*_{e-1/2}.
                fr -= self.interface_jump[e + 1];
                fl += self.interface_jump[e];
            }
            let out = &mut du[e * MD * 2..(e + 1) * MD * 2];
            for j in 0..MD {
                let r = if j % 2 == 0 {
                    acc[j] - fr + fl
                } else {
                    acc[j] - fr - fl
                };
                let sc = scale[j] * jac;
                out[2 * j] = r[0] * sc;
                out[2 * j + 1] = r[1] * sc;
            }
        }
        Ok(())
    }

    /// The Jacobian ∂L/∂u of the semi-discrete operator at (t, u), as
    /// (row, column, value) triplets over the DG coefficients (bookkeeping
    /// slots excluded). Volume terms use the law's analytic flux and source
    /// Jacobians (the pointwise source discretisation), interfaces the
    /// numerical flux's Jacobian and the derivative of the jump term (the
    /// variation of N(ū) by central differences); the boundary fluxes are
    /// differentiated by central differences in the interior trace. The
    /// triplets (duplicates are to be summed) always come in the same order
    /// with the same indices, so a sparsity pattern can be reused.
    pub fn jacobian(&mut self, t: T, u: &[T]) -> Result<Vec<(usize, usize, T)>, NumericsError> {
        let m = self.element.modes();
        let nq = self.element.points();
        let ne = self.mesh.elements();
        let idx = |e: usize, j: usize, v: usize| (e * m + j) * 2 + v;
        let coef = |e: usize, j: usize| State::new(u[(e * m + j) * 2], u[(e * m + j) * 2 + 1]);
        let sign = |j: usize| {
            if j.is_multiple_of(2) {
                T::one()
            } else {
                -T::one()
            }
        };
        let mut out = Vec::with_capacity(ne * (3 * m * m * 4));
        let push_block = |out: &mut Vec<(usize, usize, T)>,
                          e: usize,
                          j: usize,
                          f: usize,
                          l: usize,
                          b: &Matrix2<T>| {
            // every entry, zeros included: the pattern (and the order of
            // the triplets) is then the same at every call
            for v in 0..2 {
                for w in 0..2 {
                    out.push((idx(e, j, v), idx(f, l, w), b[(v, w)]));
                }
            }
        };
        let trace = |e: usize, right: bool| {
            let mut s = State::zeros();
            for j in 0..m {
                if right {
                    s += coef(e, j);
                } else {
                    s += coef(e, j) * sign(j);
                }
            }
            s
        };
        let half = T::of(0.5);
        let row_scale = |e: usize, j: usize| T::of_usize(2 * j + 1) * half * self.inv_half_width[e];
        // volume and source
        for e in 0..ne {
            let jac = self.inv_half_width[e];
            let h2 = self.half_width[e];
            let mut blocks = vec![Matrix2::<T>::zeros(); m * m];
            for q in 0..nq {
                let pt = &self.points_quad[e * nq + q];
                let mut v = State::zeros();
                let mut dv = State::zeros();
                for j in 0..m {
                    v += coef(e, j) * self.element.phi[q * m + j];
                    dv += coef(e, j) * self.element.dphi[q * m + j];
                }
                dv *= jac;
                if !self.law.is_admissible(&v, pt) {
                    return Err(self.inadmissible(t, self.z_quad[e * nq + q], &v));
                }
                let jf = self.law.flux_jacobian(&v, pt);
                let (ju, jdu) = self.law.source_jacobian(&v, &dv, pt);
                for j in 0..m {
                    let wd = self.element.w_dphi[q * m + j];
                    let wp = self.element.w_phi[q * m + j] * h2;
                    for l in 0..m {
                        let phi = self.element.phi[q * m + l];
                        let dphi = self.element.dphi[q * m + l] * jac;
                        blocks[j * m + l] += jf * (wd * phi) + ju * (wp * phi) + jdu * (wp * dphi);
                    }
                }
            }
            for j in 0..m {
                for l in 0..m {
                    let b = blocks[j * m + l] * row_scale(e, j);
                    push_block(&mut out, e, j, e, l, &b);
                }
            }
        }
        // interior interfaces
        let gradients = self.law.source_uses_gradient();
        for i in 1..ne {
            let (ul, ur) = (trace(i - 1, true), trace(i, false));
            let pt = &self.points_node[i];
            let (dl, dr) = self.flux.flux_jacobian(&self.law, &ul, &ur, pt);
            // the jump term G = ½ N(ū) (u_R - u_L): ∂G/∂u_L = -½N + D,
            // ∂G/∂u_R = ½N + D, D = ½ (∂N/∂ū · ½) (u_R - u_L) (N by differences)
            let (gl, gr) = if gradients {
                let mean = (ul + ur) * half;
                let jump = ur - ul;
                let n = self.law.source_gradient_matrix(&mean, pt) * half;
                let mut dmat = Matrix2::<T>::zeros();
                for c in 0..2 {
                    let h = T::of(1e-7) * mean[c].abs().max(T::of(1e-7) * mean[0].abs());
                    let (mut up, mut dn) = (mean, mean);
                    up[c] += h;
                    dn[c] -= h;
                    let dn_dc = (self.law.source_gradient_matrix(&up, pt)
                        - self.law.source_gradient_matrix(&dn, pt))
                        / (h + h);
                    let col = dn_dc * jump * (half * half);
                    dmat[(0, c)] = col[0];
                    dmat[(1, c)] = col[1];
                }
                (dmat - n, dmat + n)
            } else {
                (Matrix2::zeros(), Matrix2::zeros())
            };
            // element i-1 (right end, φ_j(1) = 1): -(F* - G)
            // element i (left end, φ_j(-1) = (-1)^j): +(F* + G) (-1)^j
            for j in 0..m {
                for l in 0..m {
                    let s_left = row_scale(i - 1, j);
                    push_block(&mut out, i - 1, j, i - 1, l, &((gl - dl) * s_left));
                    push_block(&mut out, i - 1, j, i, l, &((gr - dr) * (s_left * sign(l))));
                    let s_right = row_scale(i, j) * sign(j);
                    push_block(&mut out, i, j, i - 1, l, &((dl + gl) * s_right));
                    push_block(&mut out, i, j, i, l, &((dr + gr) * (s_right * sign(l))));
                }
            }
        }
        // boundaries: central differences in the interior trace
        for (side, e) in [(Side::Left, 0), (Side::Right, ne - 1)] {
            let (ub, pt, bc) = match side {
                Side::Left => (trace(0, false), &self.points_node[0], &self.left),
                Side::Right => (trace(ne - 1, true), &self.points_node[ne], &self.right),
            };
            let mut db = Matrix2::<T>::zeros();
            for c in 0..2 {
                let h = T::of(1e-7) * ub[c].abs().max(T::of(1e-7) * ub[0].abs());
                let (mut up, mut dn) = (ub, ub);
                up[c] += h;
                dn[c] -= h;
                let fp = bc.boundary_flux(&self.law, &self.flux, side, t, &up, pt)?.0;
                let fm = bc.boundary_flux(&self.law, &self.flux, side, t, &dn, pt)?.0;
                let d = (fp - fm) / (h + h);
                db[(0, c)] = d[0];
                db[(1, c)] = d[1];
            }
            for j in 0..m {
                for l in 0..m {
                    let b = match side {
                        Side::Left => db * (row_scale(e, j) * sign(j) * sign(l)),
                        Side::Right => -db * row_scale(e, j),
                    };
                    push_block(&mut out, e, j, e, l, &b);
                }
            }
        }
        Ok(out)
    }

    fn inadmissible(&self, t: T, z: T, u: &State<T>) -> NumericsError {
        NumericsError::InadmissibleState {
            t: t.as_f64(),
            z: z.as_f64(),
            state: [u[0].as_f64(), u[1].as_f64()],
        }
    }
}

impl<T, L, F, S, B> SemiDiscretization<T> for DgOperator<T, L, F, S, B>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T>,
    S: SourceDiscretization<T, L>,
    B: BoundaryFlux<T, L>,
{
    fn len(&self) -> usize {
        self.coefficients() + BOUNDARY_SLOTS
    }

    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError> {
        let m = self.element.modes();
        let ne = self.mesh.elements();
        let coef = |e: usize, j: usize| State::new(u[(e * m + j) * 2], u[(e * m + j) * 2 + 1]);

        // Traces at both ends of every element.
        for e in 0..ne {
            let mut r = State::zeros();
            let mut l = State::zeros();
            for j in 0..m {
                let c = coef(e, j);
                r += c;
                if j % 2 == 0 {
                    l += c;
                } else {
                    l -= c;
                }
            }
            self.left_trace[e] = l;
            self.right_trace[e] = r;
        }
        let nodes = self.mesh.nodes();
        for i in 0..=ne {
            let bad = if i < ne
                && !self
                    .law
                    .is_admissible(&self.left_trace[i], &self.points_node[i])
            {
                Some(self.left_trace[i])
            } else if i > 0
                && !self
                    .law
                    .is_admissible(&self.right_trace[i - 1], &self.points_node[i])
            {
                Some(self.right_trace[i - 1])
            } else {
                None
            };
            if let Some(b) = bad {
                return Err(self.inadmissible(t, nodes[i], &b));
            }
        }

        // Interface fluxes.
        let mut max_speed = T::zero();
        let (f0, s0) = self.left.boundary_flux(
            &self.law,
            &self.flux,
            Side::Left,
            t,
            &self.left_trace[0],
            &self.points_node[0],
        )?;
        self.interface_flux[0] = f0;
        max_speed = max_speed.max(s0);
        for i in 1..ne {
            let (f, s) = self.flux.flux(
                &self.law,
                &self.right_trace[i - 1],
                &self.left_trace[i],
                &self.points_node[i],
            );
            self.interface_flux[i] = f;
            max_speed = max_speed.max(s);
        }
        let (fl, sl) = self.right.boundary_flux(
            &self.law,
            &self.flux,
            Side::Right,
            t,
            &self.right_trace[ne - 1],
            &self.points_node[ne],
        )?;
        self.interface_flux[ne] = fl;
        max_speed = max_speed.max(sl);

        // A gradient-dependent source N(u) ∂z u also sees the jumps of u_h:
        // the interface delta N(ū) [u] is shared equally by the two
        // neighbours (central path of the non-conservative product).
        let gradients = self.law.source_uses_gradient();
        if gradients {
            let half = T::of(0.5);
            self.interface_jump[0] = State::zeros();
            self.interface_jump[ne] = State::zeros();
            for i in 1..ne {
                let (ul, ur) = (self.right_trace[i - 1], self.left_trace[i]);
                let mean = (ul + ur) * half;
                let n = self.law.source_gradient_matrix(&mean, &self.points_node[i]);
                self.interface_jump[i] = n * (ur - ul) * half;
            }
        }

        // Volume and source integrals, element by element, with the number of
        // modes as a compile-time constant so the mode loops unroll.
        match m {
            1 => self.volume_terms::<1>(t, u, du, gradients)?,
            2 => self.volume_terms::<2>(t, u, du, gradients)?,
            3 => self.volume_terms::<3>(t, u, du, gradients)?,
            4 => self.volume_terms::<4>(t, u, du, gradients)?,
            5 => self.volume_terms::<5>(t, u, du, gradients)?,
            6 => self.volume_terms::<6>(t, u, du, gradients)?,
            _ => self.volume_terms::<7>(t, u, du, gradients)?,
        }
        let tail = self.coefficients();
        du[tail] = self.interface_flux[0][0];
        du[tail + 1] = self.interface_flux[0][1];
        du[tail + 2] = self.interface_flux[ne][0];
        du[tail + 3] = self.interface_flux[ne][1];
        Ok(max_speed)
    }
}
