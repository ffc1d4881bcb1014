//! The right-hand side in its phases (traces, end values, interface
//! fluxes and volume terms), compiled per number of modes and dispatched to
//! the best instruction set, and the coupling across breakpoints.

use super::*;

impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>, S: SourceDiscretization<T, L>>
    DgOperator<T, L, F, S>
{
    /// Phase 1 of a right-hand side: the traces of every element of the
    /// coefficients `u` (entries past the coefficients are ignored), checked
    /// for admissibility. Returns the end traces (u_h at z = 0 and at z = L),
    /// the interior states the end conditions work from.
    pub fn traces(&mut self, t: T, u: &[T]) -> Result<(State<T>, State<T>), NumericsError> {
        let arch = self.arch;
        arch.dispatch(TraceKernel { op: self, t, u })
    }

    /// The end value for an exterior state supplied at `side`: the flux
    /// (physical or numerical, as the state says), the exterior state and
    /// the largest wave speed of both states.
    pub fn end_value(&self, side: Side, interior: &State<T>, end: &EndState<T>) -> EndValue<T> {
        let p = self.end_point(side);
        let ub = end.exterior;
        match end.flux {
            EndFlux::Numerical => {
                let (flux, speed) = match side {
                    Side::Left => self.flux.flux(&self.law, &ub, interior, p),
                    Side::Right => self.flux.flux(&self.law, interior, &ub, p),
                };
                EndValue {
                    flux,
                    exterior: ub,
                    speed,
                }
            }
            EndFlux::Physical => {
                let [a, b] = self.law.eigenvalues(&ub, p);
                let [c, d] = self.law.eigenvalues(interior, p);
                EndValue {
                    flux: self.law.flux(&ub, p),
                    exterior: ub,
                    speed: a.abs().max(b.abs()).max(c.abs()).max(d.abs()),
                }
            }
        }
    }

    /// Phase 3 of a right-hand side: with the end values of this stage, the
    /// interface fluxes, the jump terms and the element terms of `u` (the
    /// coefficients last passed to [`DgOperator::traces`]) into
    /// `du[..coefficients]`. Returns the largest wave speed seen.
    pub fn finish(
        &mut self,
        t: T,
        u: &[T],
        left: &EndValue<T>,
        right: &EndValue<T>,
        du: &mut [T],
    ) -> Result<T, NumericsError> {
        let arch = self.arch;
        arch.dispatch(FinishKernel {
            op: self,
            t,
            u,
            ends: [left, right],
            du,
        })
    }

    /// The traces for MD = k + 1 modes (a compile-time constant in the
    /// kernel, so that the mode loops unroll).
    #[inline(always)]
    pub(super) fn traces_modes<const MD: usize>(
        &mut self,
        t: T,
        u: &[T],
    ) -> Result<(State<T>, State<T>), NumericsError> {
        let ne = self.mesh.elements();
        let coefficients = &u[..ne * MD * 2];
        for (e, ue) in coefficients.chunks_exact(MD * 2).enumerate() {
            let mut r = State::zeros();
            let mut l = State::zeros();
            for j in 0..MD {
                let c = State::new(ue[2 * j], ue[2 * j + 1]);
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
        if let Some(mut eq) = self.equilibria.take() {
            let fitted = self.fit_members(t, u, &mut eq);
            if fitted.is_ok() {
                let traces = self.left_trace.iter_mut().zip(&mut self.right_trace);
                for ((l, r), member) in traces.zip(&eq.members) {
                    *l += member.offset[0];
                    *r += member.offset[1];
                }
            }
            self.equilibria = Some(eq);
            fitted?;
        }
        let nodes = self.mesh.nodes();
        // left traces sit at nodes 0..ne, right traces at nodes 1..=ne
        if let Some(i) = self
            .law
            .first_inadmissible(&self.left_trace, &self.points_node[..ne])
        {
            return Err(self.inadmissible(t, nodes[i], &self.left_trace[i]));
        }
        if let Some(i) = self
            .law
            .first_inadmissible(&self.right_trace, &self.points_node_left[1..])
        {
            return Err(self.inadmissible(t, nodes[i + 1], &self.right_trace[i]));
        }
        Ok((self.left_trace[0], self.right_trace[ne - 1]))
    }

    /// Interface fluxes (in one batch), jump terms, then the element terms,
    /// for MD = k + 1 modes.
    #[inline(always)]
    pub(super) fn finish_modes<const MD: usize>(
        &mut self,
        t: T,
        u: &[T],
        [left, right]: [&EndValue<T>; 2],
        du: &mut [T],
    ) -> Result<T, NumericsError> {
        let ne = self.mesh.elements();
        (self.interface_flux[0], self.interface_speed[0]) = (left.flux, left.speed);
        (self.interface_flux[ne], self.interface_speed[ne]) = (right.flux, right.speed);
        self.flux.flux_batch(
            &self.law,
            &self.right_trace[..ne - 1],
            &self.left_trace[1..],
            &self.points_node[1..ne],
            &mut self.interface_flux[1..ne],
            &mut self.interface_speed[1..ne],
        );

        // A gradient-dependent source N(u) ∂z u also sees the jumps of u_h:
        // the interface delta N(ū) [u] is shared equally by the two
        // neighbours (central path of the non-conservative product). At the
        // two ends the exterior state plays the missing neighbour's part.
        let gradients = self.law.source_uses_gradient();
        if gradients {
            self.interface_jump[0] =
                self.node_jump(&left.exterior, &self.left_trace[0], &self.points_node[0]);
            self.interface_jump[ne] = self.node_jump(
                &self.right_trace[ne - 1],
                &right.exterior,
                &self.points_node[ne],
            );
            let left = &self.right_trace[..ne - 1];
            let right = &self.left_trace[1..ne];
            let points = &self.points_node[1..ne];
            let jumps = &mut self.interface_jump[1..ne];
            for (i, (((g, ul), ur), p)) in jumps
                .iter_mut()
                .zip(left)
                .zip(right)
                .zip(points)
                .enumerate()
            {
                // the jumps of u_h itself (without the well-balanced offsets):
                // with the gradients inside the elements they make up the
                // whole variation of u_h, and the product stays consistent
                let (ul, ur) = match self.equilibria.as_deref() {
                    Some(eq) => (
                        ul - eq.members[i].offset[1],
                        ur - eq.members[i + 1].offset[0],
                    ),
                    None => (*ul, *ur),
                };
                *g = jump_term(&self.law, &ul, &ur, p);
            }
        }
        // the nodes where the coefficients jump replace what was formed
        // there with a single point
        for (k, &i) in self.breakpoint_nodes.iter().enumerate() {
            let c = self.breakpoint_coupling(t, i)?;
            self.interface_flux[i] = c.right_flux;
            self.interface_speed[i] = c.speed;
            self.interface_jump[i] = c.jump;
            self.breakpoint_flux_difference[k] = c.left_flux - c.right_flux;
        }
        let max_speed = lane_max(&self.interface_speed);

        self.volume_terms::<MD>(t, u, du, gradients)?;
        // the left element of a breakpoint sees its own flux there
        let half = T::of(0.5);
        for (k, &i) in self.breakpoint_nodes.iter().enumerate() {
            let e = i - 1;
            let difference = self.breakpoint_flux_difference[k];
            let out = &mut du[e * MD * 2..(e + 1) * MD * 2];
            for j in 0..MD {
                let sc = T::of_usize(2 * j + 1) * half * self.inv_half_width[e];
                out[2 * j] -= difference[0] * sc;
                out[2 * j + 1] -= difference[1] * sc;
            }
        }
        Ok(max_speed)
    }

    /// The coupling across the breakpoint at interior node i of the traces
    /// of the last [`DgOperator::traces`].
    pub(super) fn breakpoint_coupling(
        &self,
        t: T,
        i: usize,
    ) -> Result<breakpoint::Coupling<T>, NumericsError> {
        let (ul, ur) = (self.right_trace[i - 1], self.left_trace[i]);
        self.coupling_of(&ul, &ur, i)
            .ok_or_else(|| self.breakpoint_failure(t, &ul, &ur, i))
    }

    /// The error of a coupling at the breakpoint node i that cannot carry
    /// the traces `ul`, `ur`.
    pub(super) fn breakpoint_failure(
        &self,
        t: T,
        ul: &State<T>,
        ur: &State<T>,
        i: usize,
    ) -> NumericsError {
        NumericsError::Breakpoint {
            t: t.as_f64(),
            z: self.mesh.nodes()[i].as_f64(),
            left: [ul[0].as_f64(), ul[1].as_f64()],
            right: [ur[0].as_f64(), ur[1].as_f64()],
        }
    }

    /// The coupling of the traces `ul`, `ur` across the breakpoint at node i.
    pub(super) fn coupling_of(
        &self,
        ul: &State<T>,
        ur: &State<T>,
        i: usize,
    ) -> Option<breakpoint::Coupling<T>> {
        breakpoint::couple(
            &self.law,
            &self.flux,
            ul,
            ur,
            [&self.points_node_left[i], &self.points_node[i]],
        )
    }

    /// Volume, source and lifting terms of every element for MD = k + 1 modes,
    /// in three passes over the mesh: the solution (and its gradient) at
    /// every quadrature point, the physics at all points in one batch, then
    /// the projection onto the test functions and the lifting of the
    /// interface fluxes.
    #[inline(always)]
    pub(super) fn volume_terms<const MD: usize>(
        &mut self,
        t: T,
        u: &[T],
        du: &mut [T],
        gradients: bool,
    ) -> Result<(), NumericsError> {
        let nq = self.element.points();
        let ne = self.mesh.elements();
        let e_ref = &self.element;
        let (phi, dphi) = (&e_ref.phi[..nq * MD], &e_ref.dphi[..nq * MD]);
        let elements = u[..ne * MD * 2]
            .chunks_exact(MD * 2)
            .zip(self.states.chunks_exact_mut(nq))
            .zip(self.gradients.chunks_exact_mut(nq))
            .zip(&self.inv_half_width);
        for (((ue, states), grads), &jac) in elements {
            let mut c = [State::<T>::zeros(); MD];
            for j in 0..MD {
                c[j] = State::new(ue[2 * j], ue[2 * j + 1]);
            }
            for (s, row) in states.iter_mut().zip(phi.chunks_exact(MD)) {
                let mut v = State::zeros();
                for j in 0..MD {
                    v += c[j] * row[j];
                }
                *s = v;
            }
            if gradients {
                for (g, row) in grads.iter_mut().zip(dphi.chunks_exact(MD)) {
                    let mut d = State::zeros();
                    for j in 0..MD {
                        d += c[j] * row[j];
                    }
                    *g = d * jac;
                }
            }
        }
        if let Some(i) = self.law.first_inadmissible(&self.states, &self.points_quad) {
            return Err(self.inadmissible(t, self.z_quad[i], &self.states[i]));
        }
        let data = QuadratureData {
            t,
            points_per_element: nq,
            z: &self.z_quad,
            states: &self.states,
            gradients: &self.gradients,
            points: &self.points_quad,
        };
        self.source
            .terms(&self.law, &data, &mut self.fluxes, &mut self.sources);
        if let Some(eq) = self.equilibria.as_deref_mut() {
            // the residual of the fitted steady states, removed pointwise
            if let Some(i) = self.law.first_inadmissible(&eq.states, &self.points_quad) {
                let (z, state) = (self.z_quad[i], eq.states[i]);
                return Err(self.inadmissible(t, z, &state));
            }
            self.law.equilibrium_flux_and_source_batch(
                &eq.states,
                &eq.gradients,
                &self.points_quad,
                &mut eq.fluxes,
                &mut eq.sources,
            );
            for (f, g) in self.fluxes.iter_mut().zip(&eq.fluxes) {
                *f -= g;
            }
            for (s, g) in self.sources.iter_mut().zip(&eq.sources) {
                *s -= g;
            }
        }

        let half = T::of(0.5);
        let mut scale = [T::zero(); MD];
        for (j, s) in scale.iter_mut().enumerate() {
            *s = T::of_usize(2 * j + 1) * half;
        }
        let (w_dphi, w_phi) = (&e_ref.w_dphi[..nq * MD], &e_ref.w_phi[..nq * MD]);
        let du = &mut du[..ne * MD * 2];
        for e in 0..ne {
            let fluxes = &self.fluxes[e * nq..(e + 1) * nq];
            let sources = &self.sources[e * nq..(e + 1) * nq];
            let mut acc_f = [State::<T>::zeros(); MD];
            let mut acc_s = [State::<T>::zeros(); MD];
            for q in 0..nq {
                let (f, s) = (fluxes[q], sources[q]);
                let wd = &w_dphi[q * MD..(q + 1) * MD];
                let wp = &w_phi[q * MD..(q + 1) * MD];
                for j in 0..MD {
                    acc_f[j] += f * wd[j];
                    acc_s[j] += s * wp[j];
                }
            }
            let mut fr = self.interface_flux[e + 1];
            let mut fl = self.interface_flux[e];
            if let Some(eq) = self.equilibria.as_deref() {
                fl -= eq.members[e].end_flux[0];
                fr -= eq.members[e].end_flux[1];
            }
            if gradients {
                // +jump φ_j(1) enters like -F*: subtract it from F*_{e+1/2};
                // +jump φ_j(-1) enters like +F* φ_j(-1): add it to F*_{e-1/2}.
                fr -= self.interface_jump[e + 1];
                fl += self.interface_jump[e];
            }
            let (h2, jac) = (self.half_width[e], self.inv_half_width[e]);
            let out = &mut du[e * MD * 2..(e + 1) * MD * 2];
            for j in 0..MD {
                let a = acc_f[j] + acc_s[j] * h2;
                let r = if j % 2 == 0 { a - fr + fl } else { a - fr - fl };
                let sc = scale[j] * jac;
                out[2 * j] = r[0] * sc;
                out[2 * j + 1] = r[1] * sc;
            }
        }
        Ok(())
    }

    /// The jump term N(ū) (u+ - u-)/2 at a node with the states u- (left
    /// of it) and u+ (right of it).
    #[inline]
    pub(super) fn node_jump(&self, minus: &State<T>, plus: &State<T>, p: &L::Point) -> State<T> {
        jump_term(&self.law, minus, plus, p)
    }

    pub(super) fn inadmissible(&self, t: T, z: T, u: &State<T>) -> NumericsError {
        NumericsError::InadmissibleState {
            t: t.as_f64(),
            z: z.as_f64(),
            state: [u[0].as_f64(), u[1].as_f64()],
        }
    }
}

/// The largest entry of `x` (NaN entries ignored, zero for an empty slice),
/// with independent lanes so that the compiler vectorises the scan.
#[inline(always)]
fn lane_max<T: Real>(x: &[T]) -> T {
    const LANES: usize = 8;
    let mut acc = [T::zero(); LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            acc[l] = acc[l].max(c[l]);
        }
    }
    acc.iter().chain(rest).fold(T::zero(), |m, &v| m.max(v))
}

/// Phase 1 of a right-hand side as a unit of work for `pulp`'s runtime
/// instruction-set dispatch: everything inlined into it is compiled for the
/// best instruction set the processor offers (AVX2 on x86-64-v3), without a
/// change in the results (no fused multiply-adds are introduced).
struct TraceKernel<'a, T: Real, L: BalanceLaw<T>, F, S> {
    op: &'a mut DgOperator<T, L, F, S>,
    t: T,
    u: &'a [T],
}

impl<T, L, F, S> pulp::WithSimd for TraceKernel<'_, T, L, F, S>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
{
    type Output = Result<(State<T>, State<T>), NumericsError>;
    #[inline(always)]
    fn with_simd<Simd: pulp::Simd>(self, _simd: Simd) -> Self::Output {
        let (op, t, u) = (self.op, self.t, self.u);
        match op.element.modes() {
            1 => op.traces_modes::<1>(t, u),
            2 => op.traces_modes::<2>(t, u),
            3 => op.traces_modes::<3>(t, u),
            4 => op.traces_modes::<4>(t, u),
            5 => op.traces_modes::<5>(t, u),
            6 => op.traces_modes::<6>(t, u),
            _ => op.traces_modes::<7>(t, u),
        }
    }
}

/// Phase 3 of a right-hand side as a unit of work for `pulp` (see
/// [`TraceKernel`]).
struct FinishKernel<'a, T: Real, L: BalanceLaw<T>, F, S> {
    op: &'a mut DgOperator<T, L, F, S>,
    t: T,
    u: &'a [T],
    ends: [&'a EndValue<T>; 2],
    du: &'a mut [T],
}

impl<T, L, F, S> pulp::WithSimd for FinishKernel<'_, T, L, F, S>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
{
    type Output = Result<T, NumericsError>;
    #[inline(always)]
    fn with_simd<Simd: pulp::Simd>(self, _simd: Simd) -> Self::Output {
        let (op, t, u, ends, du) = (self.op, self.t, self.u, self.ends, self.du);
        match op.element.modes() {
            1 => op.finish_modes::<1>(t, u, ends, du),
            2 => op.finish_modes::<2>(t, u, ends, du),
            3 => op.finish_modes::<3>(t, u, ends, du),
            4 => op.finish_modes::<4>(t, u, ends, du),
            5 => op.finish_modes::<5>(t, u, ends, du),
            6 => op.finish_modes::<6>(t, u, ends, du),
            _ => op.finish_modes::<7>(t, u, ends, du),
        }
    }
}
