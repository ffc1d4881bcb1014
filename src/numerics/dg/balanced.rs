//! The well-balanced scheme's part of the operator: the fitted member of
//! each element ([`crate::numerics::well_balanced`]), the traces that follow
//! it and their slopes for the Jacobian.

use super::*;

impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>, S: SourceDiscretization<T, L>>
    DgOperator<T, L, F, S>
{
    /// With the well-balanced schemes, the part of
    /// d([`DgOperator::end_trace`])/d(coefficient 0 of the end element, both
    /// components) beyond [`DgOperator::end_trace_weight`]: the derivative
    /// of the member's offset by the element means (columns: the two
    /// means; zero where no member fits). `None` for the plain scheme.
    pub fn end_trace_chain(&self, side: Side, u: &[T]) -> Option<Matrix2<T>> {
        let eq = self.equilibria.as_deref()?;
        let e = self.end_element(side);
        let mean = self.element_mean(u, e);
        let mut offset = [Matrix2::zeros(); 2];
        let d = self.element_data(e, mean, eq.moving);
        // the offsets only: no residual slopes
        let found = self.fitted_member(e, u).and_then(|member| {
            let slopes = well_balanced::member_slopes(
                &self.law,
                &d,
                T::zero(),
                mean,
                &member,
                eq.moving,
                &mut offset,
                &mut [],
            );
            slopes.ok()
        });
        Some(found.map_or(Matrix2::zeros(), |()| offset[side as usize]))
    }

    /// The member fitted to element `e` of `u` (well-balanced schemes), on
    /// the stack, from the last stage's member.
    pub(super) fn fitted_member(&self, e: usize, u: &[T]) -> Option<Member<T>> {
        let eq = self.equilibria.as_deref()?;
        let nq = self.element.points();
        let mut states = [State::<T>::zeros(); well_balanced::MAX_POINTS];
        let mut gradients = [State::<T>::zeros(); well_balanced::MAX_POINTS];
        let mean = self.element_mean(u, e);
        well_balanced::fit_member(
            &self.law,
            &self.element_data(e, mean, eq.moving),
            T::zero(),
            mean,
            eq.members[e].guess(),
            &mut states[..nq],
            &mut gradients[..nq],
        )
        .ok()
    }

    /// The element means (coefficient 0 of both components) of element `e`.
    pub(super) fn element_mean(&self, u: &[T], e: usize) -> State<T> {
        let m = self.element.modes();
        State::new(u[e * m * 2], u[e * m * 2 + 1])
    }

    /// Element `e` with the element means `mean` as the well-balanced fit
    /// sees it (its members flow with the mean of the second component if
    /// `moving`).
    pub(super) fn element_data(
        &self,
        e: usize,
        mean: State<T>,
        moving: bool,
    ) -> ElementData<'_, T, L::Point> {
        let nq = self.element.points();
        ElementData {
            element: &self.element,
            points: &self.points_quad[e * nq..(e + 1) * nq],
            ends: [&self.points_node[e], &self.points_node_left[e + 1]],
            inv_half_width: self.inv_half_width[e],
            z: self.mesh.nodes()[e] + self.half_width[e],
            gradients: self.law.source_uses_gradient(),
            flow: if moving { mean[1] } else { T::zero() },
        }
    }

    /// Fits the member of every element of `u` into `eq` (well-balanced
    /// scheme).
    #[inline(always)]
    pub(super) fn fit_members(
        &self,
        t: T,
        u: &[T],
        eq: &mut Equilibria<T>,
    ) -> Result<(), NumericsError> {
        let nq = self.element.points();
        let moving = eq.moving;
        let states = eq.states.chunks_exact_mut(nq);
        let gradients = eq.gradients.chunks_exact_mut(nq);
        for (e, ((member, s), g)) in eq.members.iter_mut().zip(states).zip(gradients).enumerate() {
            let mean = self.element_mean(u, e);
            // from the member of the last fit: within a step it moves little
            let guess = member.guess();
            let data = self.element_data(e, mean, moving);
            *member = well_balanced::fit_member(&self.law, &data, t, mean, guess, s, g)?;
        }
        Ok(())
    }

    /// Fits the members of `u` and their derivatives by the element means
    /// into `eq` (the well-balanced Jacobian).
    pub(super) fn member_slopes(
        &self,
        t: T,
        u: &[T],
        eq: &mut Equilibria<T>,
    ) -> Result<(), NumericsError> {
        self.fit_members(t, u, eq)?;
        let m = self.element.modes();
        for e in 0..self.mesh.elements() {
            let mean = self.element_mean(u, e);
            let d = self.element_data(e, mean, eq.moving);
            well_balanced::member_slopes(
                &self.law,
                &d,
                t,
                mean,
                &eq.members[e],
                eq.moving,
                &mut eq.offset_slope[e],
                &mut eq.residual_slope[e * m..(e + 1) * m],
            )?;
        }
        Ok(())
    }
}
