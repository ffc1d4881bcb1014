//! The Jacobian of the DG residual for the Newton solver: volume terms from
//! the law's analytic flux Jacobian and the source's, interfaces from the
//! numerical flux's, the jump terms and the breakpoint couplings by central
//! differences, and the well-balanced members by their chain rule.

use super::*;

impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>, S: SourceDiscretization<T, L>>
    DgOperator<T, L, F, S>
{
    /// The Jacobian ∂L/∂u of the volume terms and interior interfaces at
    /// (t, u), as (row, column, value) triplets over the DG coefficients.
    /// The end fluxes are not included: whoever supplies the end values adds
    /// their blocks (with [`DgOperator::end_lift_weight`] and
    /// [`DgOperator::end_trace_weight`]). Volume terms use the law's analytic
    /// flux Jacobian and the source discretisation's Jacobian (an error if
    /// it provides none), interfaces the numerical flux's Jacobian and the
    /// derivative of the jump term (the variation of N(ū) by central
    /// differences). The triplets (duplicates are to be summed) always come
    /// in the same order with the same indices, so a sparsity pattern can be
    /// reused.
    pub fn jacobian(&mut self, t: T, u: &[T]) -> Result<Vec<(usize, usize, T)>, NumericsError> {
        let mut out = Vec::new();
        self.jacobian_into(t, u, &mut out)?;
        Ok(out)
    }

    /// [`DgOperator::jacobian`] into a reused buffer (cleared first; after
    /// the first call it does not grow, so Newton iterations do not
    /// allocate for it).
    pub fn jacobian_into(
        &mut self,
        t: T,
        u: &[T],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
        let (m, ne) = (self.element.modes(), self.mesh.elements());
        out.clear();
        out.reserve(ne * (3 * m * m * 4));
        // the well-balanced scheme: the fitted members and how their
        // residuals and trace offsets move with the element means
        let mut equilibria = self.equilibria.take();
        if let Some(eq) = equilibria.as_deref_mut() {
            let fitted = self.member_slopes(t, u, eq);
            if fitted.is_err() {
                self.equilibria = equilibria;
                return fitted;
            }
        }
        let result = self.jacobian_blocks(t, u, equilibria.as_deref(), out);
        self.equilibria = equilibria;
        result
    }

    /// The triplets of [`DgOperator::jacobian_into`], with the fitted members
    /// `eq` of the well-balanced scheme.
    pub(super) fn jacobian_blocks(
        &self,
        t: T,
        u: &[T],
        eq: Option<&Equilibria<T>>,
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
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
        // the traces the fluxes see (with the members' offsets)
        let trace = |e: usize, right: bool| {
            let (l, r) = self.element_traces(u, e);
            let k = usize::from(right);
            let offset = eq.map_or(State::zeros(), |eq| eq.members[e].offset[k]);
            if right { r + offset } else { l + offset }
        };
        // d(trace)/d(element means) beyond the trace weight: the offset's
        // derivative (columns: coefficient 0 of both components)
        let chain = |e: usize, right: bool| {
            eq.map_or(Matrix2::zeros(), |eq| {
                eq.offset_slope[e][usize::from(right)]
            })
        };
        let half = T::of(0.5);
        let row_scale = |e: usize, j: usize| T::of_usize(2 * j + 1) * half * self.inv_half_width[e];
        // volume and source
        let mut blocks = [Matrix2::<T>::zeros(); (MAX_DEGREE + 1) * (MAX_DEGREE + 1)];
        let blocks = &mut blocks[..m * m];
        for e in 0..ne {
            let jac = self.inv_half_width[e];
            let h2 = self.half_width[e];
            blocks.fill(Matrix2::zeros());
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
                let z = self.z_quad[e * nq + q];
                let (ju, jdu) = self
                    .source
                    .source_jacobian(&self.law, t, z, &v, &dv, pt)
                    .ok_or(NumericsError::NoSourceJacobian)?;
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
            if let Some(eq) = eq {
                // minus the member's residual, moving with the element means
                for j in 0..m {
                    blocks[j * m] -= eq.residual_slope[e * m + j];
                }
            }
            for j in 0..m {
                for l in 0..m {
                    let b = blocks[j * m + l] * row_scale(e, j);
                    push_block(out, e, j, e, l, &b);
                }
            }
        }
        // interior interfaces
        let gradients = self.law.source_uses_gradient();
        for i in 1..ne {
            let (ul, ur) = (trace(i - 1, true), trace(i, false));
            let pt = &self.points_node[i];
            let (dl, dr) = self.flux.flux_jacobian(&self.law, &ul, &ur, pt);
            // the jump term sees u_h's own traces (see finish_modes)
            let (ul, ur) = (self.element_traces(u, i - 1).1, self.element_traces(u, i).0);
            // the jump term G = ½ N(ū) (u_R - u_L): ∂G/∂u_L = -½N + D,
            // ∂G/∂u_R = ½N + D, D = ½ (∂N/∂ū · ½) (u_R - u_L) (N by differences)
            let (gl, gr) = if gradients {
                let mean = (ul + ur) * half;
                let jump = ur - ul;
                let n = self.law.source_gradient_matrix(&mean, pt) * half;
                let mut dmat = Matrix2::<T>::zeros();
                for c in 0..2 {
                    let h = difference_step(&mean, c);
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
            // at a breakpoint each side has its own flux, and the jump term
            // sees the scheme's traces (see finish_modes)
            let at_breakpoint = self.breakpoint_nodes.binary_search(&i).is_ok();
            let (left_side, right_side, (gl, gr)) = if at_breakpoint {
                let (ul, ur) = (trace(i - 1, true), trace(i, false));
                self.breakpoint_jacobian(t, &ul, &ur, i)?
            } else {
                ((dl, dr), (dl, dr), (gl, gr))
            };
            // element i-1 (right end, φ_j(1) = 1): -(F* - G)
            // element i (left end, φ_j(-1) = (-1)^j): +(F* + G) (-1)^j
            let (vl, vr) = (chain(i - 1, true), chain(i, false));
            for j in 0..m {
                for l in 0..m {
                    // the offsets move with the element means (mode 0) only
                    let (cl, cr) = if l == 0 {
                        (vl, vr)
                    } else {
                        (Matrix2::zeros(), Matrix2::zeros())
                    };
                    // d(trace)/d(coefficient): the raw weight, plus the
                    // offset's chain for the flux's reconstructed traces
                    let (tl, tr) = (Matrix2::identity(), Matrix2::identity() * sign(l));
                    let (jl, jr) = if at_breakpoint {
                        (tl + cl, tr + cr)
                    } else {
                        (tl, tr)
                    };
                    let (gl, gr) = (gl * jl, gr * jr);
                    let (fl, fr) = (left_side.0 * (tl + cl), left_side.1 * (tr + cr));
                    let s_left = row_scale(i - 1, j);
                    push_block(out, i - 1, j, i - 1, l, &((gl - fl) * s_left));
                    push_block(out, i - 1, j, i, l, &((gr - fr) * s_left));
                    let (fl, fr) = (right_side.0 * (tl + cl), right_side.1 * (tr + cr));
                    let s_right = row_scale(i, j) * sign(j);
                    push_block(out, i, j, i - 1, l, &((fl + gl) * s_right));
                    push_block(out, i, j, i, l, &((fr + gr) * s_right));
                }
            }
        }
        Ok(())
    }

    /// The derivatives of the coupling at the breakpoint node i by the
    /// traces `ul`, `ur` (central differences): (∂F*_L/∂u_L, ∂F*_L/∂u_R),
    /// the same of F*_R, and of the jump term.
    #[allow(clippy::type_complexity)]
    pub(super) fn breakpoint_jacobian(
        &self,
        t: T,
        ul: &State<T>,
        ur: &State<T>,
        i: usize,
    ) -> Result<
        (
            (Matrix2<T>, Matrix2<T>),
            (Matrix2<T>, Matrix2<T>),
            (Matrix2<T>, Matrix2<T>),
        ),
        NumericsError,
    > {
        let fail = || self.breakpoint_failure(t, ul, ur, i);
        let mut d = [[Matrix2::<T>::zeros(); 2]; 3];
        for side in 0..2 {
            let u = if side == 0 { ul } else { ur };
            for c in 0..2 {
                let h = difference_step(u, c);
                let mut shifted = [[*ul, *ur]; 2];
                shifted[0][side][c] += h;
                shifted[1][side][c] -= h;
                let [up, dn] = shifted.map(|[l, r]| self.coupling_of(&l, &r, i));
                let (up, dn) = (up.ok_or_else(fail)?, dn.ok_or_else(fail)?);
                let scale = T::one() / (h + h);
                d[0][side].set_column(c, &((up.left_flux - dn.left_flux) * scale));
                d[1][side].set_column(c, &((up.right_flux - dn.right_flux) * scale));
                d[2][side].set_column(c, &((up.jump - dn.jump) * scale));
            }
        }
        let [f_left, f_right, jump] = d;
        Ok((
            (f_left[0], f_left[1]),
            (f_right[0], f_right[1]),
            (jump[0], jump[1]),
        ))
    }
}
