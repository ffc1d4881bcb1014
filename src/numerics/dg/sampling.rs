//! The DG state where the rest of the crate reads it: traces at element
//! ends and at the vessel's ends, values and derivatives inside elements,
//! and the lifting of an end flux onto the coefficients.

use super::*;

impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>, S: SourceDiscretization<T, L>>
    DgOperator<T, L, F, S>
{
    /// The traces of the discrete solution `u` in element `e`: (u_h at its
    /// left end, u_h at its right end), i.e. Σ (-1)^j c_j and Σ c_j.
    pub fn element_traces(&self, u: &[T], e: usize) -> (State<T>, State<T>) {
        let m = self.element.modes();
        let (mut left, mut right) = (State::zeros(), State::zeros());
        for j in 0..m {
            let c = State::new(u[(e * m + j) * 2], u[(e * m + j) * 2 + 1]);
            if j % 2 == 0 {
                left += c;
            } else {
                left -= c;
            }
            right += c;
        }
        (left, right)
    }

    /// Every element end's state of `u` with its position and the law's
    /// coefficients there (the right limit at a breakpoint for an
    /// element's left end, the left limit for its right end), element by
    /// element: (element, z, u_h, point).
    pub fn end_states<'a>(
        &'a self,
        u: &'a [T],
    ) -> impl Iterator<Item = (usize, T, State<T>, &'a L::Point)> + 'a {
        let nodes = self.mesh.nodes();
        (0..self.mesh.elements()).flat_map(move |e| {
            let (left, right) = self.element_traces(u, e);
            [
                (e, nodes[e], left, &self.node_points()[e]),
                (e, nodes[e + 1], right, &self.node_points_from_left()[e + 1]),
            ]
        })
    }

    /// The element end of `u` where the waves are fastest: (z, u_h, the
    /// largest |λ| there), None for an empty mesh.
    pub fn fastest_end_state(&self, u: &[T]) -> Option<(T, State<T>, T)> {
        self.end_states(u)
            .map(|(_, z, v, p)| {
                let [a, b] = self.law().eigenvalues(&v, p);
                (z, v, a.abs().max(b.abs()))
            })
            .fold(None, |best: Option<(T, State<T>, T)>, c| match best {
                Some(b) if c.2 > b.2 => Some(c),
                Some(b) => Some(b),
                None => Some(c),
            })
    }

    /// The trace of the discrete solution `u` at one end, as the end
    /// conditions see it: u_h there, plus u*_e - w_e with the well-balanced
    /// scheme (the end element's fitted steady state; if no member fits,
    /// u_h, and the next right-hand side reports the failure).
    pub fn end_trace(&self, side: Side, u: &[T]) -> State<T> {
        let raw = match side {
            Side::Left => self.element_traces(u, 0).0,
            Side::Right => self.element_traces(u, self.mesh.elements() - 1).1,
        };
        if self.equilibria.is_none() {
            return raw;
        }
        let e = self.end_element(side);
        match self.fitted_member(e, u) {
            Some(member) => raw + member.offset[side as usize],
            None => raw,
        }
    }

    /// The rate of change of [`DgOperator::end_trace`] for the state `u`
    /// changing at the rate `du` (coefficients as in `u`).
    pub fn end_trace_rate(&self, side: Side, u: &[T], du: &[T]) -> State<T> {
        let e = self.end_element(side);
        let raw = match side {
            Side::Left => self.element_traces(du, e).0,
            Side::Right => self.element_traces(du, e).1,
        };
        match self.end_trace_chain(side, u) {
            Some(chain) => raw + chain * self.element_mean(du, e),
            None => raw,
        }
    }

    /// What an end condition sees at `side` at time t with the interior
    /// trace `interior`.
    pub fn end_context(&self, side: Side, t: T, interior: State<T>) -> EndContext<'_, T, L::Point> {
        EndContext {
            side,
            t,
            z: self.end_z(side),
            interior,
            point: self.end_point(side),
        }
    }

    /// The traces of the discrete solution `u` at z = 0 and z = L.
    pub fn end_traces(&self, u: &[T]) -> (State<T>, State<T>) {
        let last = self.mesh.elements() - 1;
        (self.element_traces(u, 0).0, self.element_traces(u, last).1)
    }

    /// Value of the discrete solution in element e at reference coordinate ξ.
    pub fn evaluate_in(&self, u: &[T], e: usize, xi: T) -> (State<T>, State<T>) {
        let m = self.element.modes();
        let (p, dp) = crate::numerics::basis::legendre(self.element.degree, xi.as_f64());
        let mut v = State::zeros();
        let mut d = State::zeros();
        for j in 0..m {
            let c = State::new(u[(e * m + j) * 2], u[(e * m + j) * 2 + 1]);
            v += c * T::of(p[j]);
            d += c * T::of(dp[j]);
        }
        (v, d * self.inv_half_width[e])
    }

    /// The discrete state in element e at reference coordinate ξ and its
    /// z-derivative as the scheme represents it: u_h with the plain scheme;
    /// with the well-balanced ones u_h + (u*_e - w_e), the element's fitted
    /// steady state plus the solution's fluctuation about its projection,
    /// which is exact wherever the solution is a member of the family (u_h
    /// itself carries the projection error of the steady state, e.g. of
    /// A(z) over a steep stenosis, in every pointwise quantity). Use
    /// [`DgOperator::evaluate_in`] for fields that are not states (rates).
    pub fn state_in(&self, u: &[T], e: usize, xi: T) -> (State<T>, State<T>) {
        let (v, d) = self.evaluate_in(u, e, xi);
        let Some(eq) = self.equilibria.as_deref() else {
            return (v, d);
        };
        let data = self.element_data(e, self.element_mean(u, e), eq.moving);
        let left = self.mesh.nodes()[e];
        let offset = self.fitted_member(e, u).and_then(|member| {
            well_balanced::member_offset_at(&self.law, &data, member.theta, left, xi)
        });
        match offset {
            Some((o, dox)) => (v + o, d + dox),
            None => (v, d),
        }
    }

    /// What an end value contributes at the end node, in the form the
    /// lifting uses: F*(0) + J(0) at z = 0 and F*(L) - J(L) at z = L, with
    /// J the jump term of a gradient-dependent source against the exterior
    /// state.
    pub fn lifted_end_flux(
        &self,
        side: Side,
        interior: &State<T>,
        value: &EndValue<T>,
    ) -> State<T> {
        if !self.law.source_uses_gradient() {
            return value.flux;
        }
        let p = self.end_point(side);
        match side {
            Side::Left => value.flux + self.node_jump(&value.exterior, interior, p),
            Side::Right => value.flux - self.node_jump(interior, &value.exterior, p),
        }
    }

    /// ∂(du of coefficient j of the end element)/∂(lifted end flux), the same
    /// for both components: +(2j+1)/h (-1)^j at z = 0, -(2j+1)/h at z = L.
    pub fn end_lift_weight(&self, side: Side, j: usize) -> T {
        let e = self.end_element(side);
        let scale = T::of_usize(2 * j + 1) * T::of(0.5) * self.inv_half_width[e];
        match side {
            Side::Left if j % 2 == 1 => -scale,
            Side::Left => scale,
            Side::Right => -scale,
        }
    }

    /// ∂(end trace)/∂(coefficient l of the end element), the same for both
    /// components: (-1)^l at z = 0, 1 at z = L.
    pub fn end_trace_weight(&self, side: Side, l: usize) -> T {
        match side {
            Side::Left if l % 2 == 1 => -T::one(),
            _ => T::one(),
        }
    }
}
