//! The discontinuous Galerkin semi-discretisation (modal Legendre P^k).
//!
//! On each element I_e = [z_e, z_{e+1}] of width h the solution is
//! u_h = Σ_j c_j φ_j(ξ), ξ = 2 (z - z_e)/h - 1, and for every test function
//!
//!   (h/(2j+1)) dc_j/dt = ∫ F(u_h) ∂z φ_j dz + ∫ S φ_j dz
//!                        - F*_{e+1/2} φ_j(1) + F*_{e-1/2} φ_j(-1),
//!
//! with Gauss quadrature for the integrals, a [`NumericalFlux`] at interior
//! interfaces and end values supplied from outside at z = 0 and z = L. The
//! operator knows a model only as a [`BalanceLaw`].
//!
//! A right-hand side is evaluated in phases, so that whatever lies beyond
//! the ends (an [`EndCondition`](crate::numerics::ends::EndCondition), later
//! a junction of several domains) sees the traces of a stage before the
//! fluxes are formed: [`DgOperator::traces`] computes the traces of every
//! element; the caller turns the two end traces into [`EndValue`]s (with
//! [`DgOperator::end_value`]); [`DgOperator::finish`] forms the interface
//! fluxes and the volume terms. [`DgSemidiscretization`](crate::numerics::semidiscretization::DgSemidiscretization)
//! does this for one domain with two end conditions.
//!
//! Coefficients are stored flat, `[(e * (k+1) + j) * 2 + v]`.
//!
//! May import: the scalar, [`crate::error`] and the other numerics modules.

use crate::Real;
use crate::error::NumericsError;
use crate::numerics::basis::{MAX_DEGREE, ReferenceElement};
use crate::numerics::breakpoint;
use crate::numerics::ends::{EndContext, EndFlux, EndState, EndValue, Side};
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{BalanceLaw, State, difference_step, jump_term};
use crate::numerics::mesh::Mesh;
use crate::numerics::source::{QuadratureData, SourceDiscretization};
use crate::numerics::well_balanced::{self, ElementData, Equilibria, Member, Scheme};
use nalgebra::Matrix2;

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

/// Which instructions the right-hand side may use.
///
/// The kernel is written once; with [`InstructionSet::Detect`] (the
/// default) it is compiled a second time for x86-64-v3 (AVX2) and that
/// version runs when the processor supports it. Both versions perform the
/// same IEEE operations in the same order (no fused multiply-adds), so the
/// results are bitwise identical; [`InstructionSet::Baseline`] exists to
/// show that and to time the difference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InstructionSet {
    /// The widest vector instructions the processor offers.
    #[default]
    Detect,
    /// The compilation target's baseline (SSE2 on x86-64).
    Baseline,
}

/// The DG operator L(t, u).
#[derive(Debug, Clone)]
pub struct DgOperator<T: Real, L: BalanceLaw<T>, F, S> {
    law: L,
    flux: F,
    source: S,
    mesh: Mesh<T>,
    element: ReferenceElement<T>,
    /// z at quadrature points, [e * nq + q].
    z_quad: Vec<T>,
    /// Coefficients at quadrature points, [e * nq + q].
    points_quad: Vec<L::Point>,
    /// Coefficients at the nodes (at a breakpoint, the limit from the right).
    points_node: Vec<L::Point>,
    /// ... and as the nodes are approached from the left (node 0: the same).
    points_node_left: Vec<L::Point>,
    /// The nodes at breakpoints of the law's coefficients
    /// ([`crate::numerics::breakpoint`]), ascending, and per breakpoint the
    /// left element's flux minus the right one's of the last right-hand side.
    breakpoint_nodes: Vec<usize>,
    breakpoint_flux_difference: Vec<State<T>>,
    /// 2/h and h/2 per element.
    inv_half_width: Vec<T>,
    half_width: Vec<T>,
    // scratch, sized at construction; the per-point arrays cover every
    // quadrature point of the mesh, [e * nq + q]
    left_trace: Vec<State<T>>,
    right_trace: Vec<State<T>>,
    interface_flux: Vec<State<T>>,
    interface_jump: Vec<State<T>>,
    interface_speed: Vec<T>,
    instruction_set: InstructionSet,
    arch: pulp::Arch,
    states: Vec<State<T>>,
    gradients: Vec<State<T>>,
    fluxes: Vec<State<T>>,
    sources: Vec<State<T>>,
    /// The fitted steady states of the well-balanced scheme (`None`: plain).
    equilibria: Option<Box<Equilibria<T>>>,
}

impl<T, L, F, S> DgOperator<T, L, F, S>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
{
    /// Assembles the operator: precomputes the law's coefficients at every
    /// quadrature point and node. Every breakpoint of the law
    /// ([`BalanceLaw::breakpoints`]) must be a node of the mesh (within
    /// 1e-12 of the length; the node then takes the breakpoint's
    /// coefficients from both sides), else
    /// [`NumericsError::BreakpointOffMesh`] ([`Mesh::uniform_with_breakpoints`]
    /// builds such meshes).
    pub fn new(
        law: L,
        flux: F,
        source: S,
        mesh: Mesh<T>,
        degree: usize,
        quadrature_points: usize,
    ) -> Result<Self, NumericsError> {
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
        let mut points_node: Vec<_> = mesh.nodes().iter().map(|&z| law.point(z)).collect();
        // the right end as the vessel's interior reaches it (a wall segment
        // may start exactly at L)
        points_node[ne] = law.point_from_left(mesh.length());
        let mut points_node_left = points_node.clone();
        let mut breakpoints = law.breakpoints();
        breakpoints.sort_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
        let mut breakpoint_nodes = mesh.breakpoint_nodes(&breakpoints)?;
        // breakpoints closer than the node tolerance share a node: its left
        // side is the first one's left limit, its right side the last one's
        // right limit
        for (k, (&i, &z)) in breakpoint_nodes.iter().zip(&breakpoints).enumerate() {
            if k == 0 || breakpoint_nodes[k - 1] != i {
                points_node_left[i] = law.point_from_left(z);
            }
            points_node[i] = law.point(z);
        }
        breakpoint_nodes.dedup();
        Ok(Self {
            breakpoint_flux_difference: vec![State::zeros(); breakpoint_nodes.len()],
            breakpoint_nodes,
            points_node_left,
            law,
            flux,
            source,
            inv_half_width: half_width.iter().map(|&h| T::one() / h).collect(),
            half_width,
            z_quad,
            points_quad,
            points_node,
            left_trace: vec![State::zeros(); ne],
            right_trace: vec![State::zeros(); ne],
            interface_flux: vec![State::zeros(); ne + 1],
            interface_jump: vec![State::zeros(); ne + 1],
            interface_speed: vec![T::zero(); ne + 1],
            instruction_set: InstructionSet::Detect,
            arch: pulp::Arch::new(),
            states: vec![State::zeros(); ne * nq],
            gradients: vec![State::zeros(); ne * nq],
            fluxes: vec![State::zeros(); ne * nq],
            sources: vec![State::zeros(); ne * nq],
            equilibria: None,
            mesh,
            element,
        })
    }

    /// Chooses the instruction set of the right-hand side (results do not
    /// depend on it).
    pub fn set_instruction_set(&mut self, set: InstructionSet) {
        self.instruction_set = set;
        self.arch = match set {
            InstructionSet::Detect => pulp::Arch::new(),
            InstructionSet::Baseline => pulp::Arch::Scalar,
        };
    }

    /// Chooses the space discretisation, plain or well-balanced
    /// ([`crate::numerics::well_balanced`]). The well-balanced schemes need
    /// the law's family of steady states ([`BalanceLaw::equilibrium`]), the
    /// moving one its moving members
    /// ([`BalanceLaw::has_moving_equilibria`]): without them the first
    /// right-hand side fails (the solver builders check first).
    pub fn set_scheme(&mut self, scheme: Scheme) {
        let scratch = |moving| {
            Some(Box::new(Equilibria::new(
                self.mesh.elements(),
                self.element.points(),
                self.element.modes(),
                moving,
            )))
        };
        self.equilibria = match scheme {
            Scheme::Plain => None,
            Scheme::WellBalanced => scratch(false),
            Scheme::WellBalancedMoving => scratch(true),
        };
    }

    /// The space discretisation in use.
    pub fn scheme(&self) -> Scheme {
        match self.equilibria.as_deref() {
            None => Scheme::Plain,
            Some(eq) if eq.moving => Scheme::WellBalancedMoving,
            Some(_) => Scheme::WellBalanced,
        }
    }

    /// The instruction set in use.
    pub fn instruction_set(&self) -> InstructionSet {
        self.instruction_set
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
    /// The numerical flux.
    pub fn numerical_flux(&self) -> &F {
        &self.flux
    }
    /// Law coefficients at the element nodes (node 0 is z = 0, node N is
    /// z = L; at a breakpoint, the limit from the right).
    pub fn node_points(&self) -> &[L::Point] {
        &self.points_node
    }
    /// Law coefficients as the element nodes are approached from the left
    /// (different from [`DgOperator::node_points`] only at breakpoints).
    pub fn node_points_from_left(&self) -> &[L::Point] {
        &self.points_node_left
    }
    /// The nodes at the breakpoints of the law's coefficients, ascending
    /// (see [`crate::numerics::breakpoint`]).
    pub fn breakpoint_nodes(&self) -> &[usize] {
        &self.breakpoint_nodes
    }
    /// The law's coefficients at one end.
    pub fn end_point(&self, side: Side) -> &L::Point {
        match side {
            Side::Left => &self.points_node[0],
            Side::Right => &self.points_node[self.mesh.elements()],
        }
    }
    /// The position of one end (0 or L).
    pub fn end_z(&self, side: Side) -> T {
        match side {
            Side::Left => self.mesh.nodes()[0],
            Side::Right => self.mesh.length(),
        }
    }
    /// The stable explicit time step for a CFL number and the largest wave
    /// speed: dt = CFL h_min / ((2k + 1) max |λ|), the one CFL rule of the
    /// crate (the factor 1/(2k + 1) is the stability limit of P^k DG with
    /// SSP Runge–Kutta, up to the CFL number).
    pub fn stable_time_step(&self, cfl: T, max_speed: T) -> T {
        cfl * self.mesh.min_width() / (T::of_usize(2 * self.element.degree + 1) * max_speed)
    }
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
    fn fitted_member(&self, e: usize, u: &[T]) -> Option<Member<T>> {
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
    fn element_mean(&self, u: &[T], e: usize) -> State<T> {
        let m = self.element.modes();
        State::new(u[e * m * 2], u[e * m * 2 + 1])
    }

    /// Element `e` with the element means `mean` as the well-balanced fit
    /// sees it (its members flow with the mean of the second component if
    /// `moving`).
    fn element_data(&self, e: usize, mean: State<T>, moving: bool) -> ElementData<'_, T, L::Point> {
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
    fn fit_members(&self, t: T, u: &[T], eq: &mut Equilibria<T>) -> Result<(), NumericsError> {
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
    /// Number of DG coefficients.
    pub fn coefficients(&self) -> usize {
        self.mesh.elements() * self.element.modes() * 2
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
    fn traces_modes<const MD: usize>(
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
    fn finish_modes<const MD: usize>(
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
    fn breakpoint_coupling(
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
    fn breakpoint_failure(&self, t: T, ul: &State<T>, ur: &State<T>, i: usize) -> NumericsError {
        NumericsError::Breakpoint {
            t: t.as_f64(),
            z: self.mesh.nodes()[i].as_f64(),
            left: [ul[0].as_f64(), ul[1].as_f64()],
            right: [ur[0].as_f64(), ur[1].as_f64()],
        }
    }

    /// The coupling of the traces `ul`, `ur` across the breakpoint at node i.
    fn coupling_of(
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

    /// Fits the members of `u` and their derivatives by the element means
    /// into `eq` (the well-balanced Jacobian).
    fn member_slopes(&self, t: T, u: &[T], eq: &mut Equilibria<T>) -> Result<(), NumericsError> {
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

    /// The triplets of [`DgOperator::jacobian_into`], with the fitted members
    /// `eq` of the well-balanced scheme.
    fn jacobian_blocks(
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
    fn breakpoint_jacobian(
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

    /// The element at one end (0 or N - 1).
    pub fn end_element(&self, side: Side) -> usize {
        match side {
            Side::Left => 0,
            Side::Right => self.mesh.elements() - 1,
        }
    }

    /// The index of coefficient j of component v in element e.
    pub fn coefficient_index(&self, e: usize, j: usize, v: usize) -> usize {
        (e * self.element.modes() + j) * 2 + v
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

    /// The jump term N(ū) (u+ - u-)/2 at a node with the states u- (left
    /// of it) and u+ (right of it).
    #[inline]
    fn node_jump(&self, minus: &State<T>, plus: &State<T>, p: &L::Point) -> State<T> {
        jump_term(&self.law, minus, plus, p)
    }

    fn inadmissible(&self, t: T, z: T, u: &State<T>) -> NumericsError {
        NumericsError::InadmissibleState {
            t: t.as_f64(),
            z: z.as_f64(),
            state: [u[0].as_f64(), u[1].as_f64()],
        }
    }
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
