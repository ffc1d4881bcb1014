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

mod balanced;
mod jacobian;
mod kernel;
mod sampling;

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

impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>, S: SourceDiscretization<T, L>>
    DgOperator<T, L, F, S>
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

    /// Number of DG coefficients.
    pub fn coefficients(&self) -> usize {
        self.mesh.elements() * self.element.modes() * 2
    }

    /// The element at one end (0 or N - 1).
    pub fn end_element(&self, side: Side) -> usize {
        match side {
            Side::Left => 0,
            Side::Right => self.mesh.elements() - 1,
        }
    }

    /// The index of coefficient j of component v in element e.
    pub(crate) fn coefficient_index(&self, e: usize, j: usize, v: usize) -> usize {
        (e * self.element.modes() + j) * 2 + v
    }
}
