//! Error types: one enum per layer, wrapped by the crate-level [`enum@Error`].
//!
//! * [`ParameterError`]: a value given to a constructor or builder is outside
//!   its admissible range (construction time).
//! * [`NumericsError`]: the discretisation met a state it cannot advance
//!   (run time, reported in the numerics layer's own terms).
//! * [`enum@Error`]: what the public API returns; run-time failures are translated
//!   into physical terms ([`Error::NonPhysicalState`] carries t, z, A and Q).

use thiserror::Error;

/// A parameter outside its admissible range.
///
/// Carries the parameter's name, the offending value and the admissible
/// range in words, e.g. `severity = 1.2, expected a fraction in (0, 1)`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{parameter}` = {value}: expected {expected}")]
#[non_exhaustive]
pub struct ParameterError {
    /// Name of the parameter as it appears in the API.
    pub parameter: &'static str,
    /// The value that was rejected (converted to `f64`).
    pub value: f64,
    /// The admissible range, in words.
    pub expected: &'static str,
}

impl ParameterError {
    /// Creates an error for `parameter = value` that should have been `expected`.
    pub fn new(parameter: &'static str, value: f64, expected: &'static str) -> Self {
        Self {
            parameter,
            value,
            expected,
        }
    }
}

/// Checks `value` with `ok` and returns it, or a [`ParameterError`].
///
/// Non-finite values are always rejected.
pub(crate) fn check<T: crate::Real>(
    parameter: &'static str,
    value: T,
    expected: &'static str,
    ok: impl FnOnce(T) -> bool,
) -> Result<T, ParameterError> {
    if value.is_finite() && ok(value) {
        Ok(value)
    } else {
        Err(ParameterError::new(parameter, value.as_f64(), expected))
    }
}

/// Checks that the count `n` is at least `min`, or a [`ParameterError`].
pub(crate) fn check_at_least(
    parameter: &'static str,
    n: usize,
    min: usize,
    expected: &'static str,
) -> Result<usize, ParameterError> {
    if n >= min {
        Ok(n)
    } else {
        Err(ParameterError::new(parameter, n as f64, expected))
    }
}

/// The entry of `all` whose `name` is `s`, or a [`Error::Configuration`]
/// naming what was asked for (`what`) and the names accepted.
pub(crate) fn parse_name<K: Copy>(
    s: &str,
    all: &[K],
    name: impl Fn(K) -> &'static str,
    what: &str,
) -> Result<K, Error> {
    all.iter().copied().find(|k| name(*k) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|k| name(*k)).collect();
        Error::Configuration(format!(
            "unknown {what} `{s}` (expected one of: {})",
            names.join(", ")
        ))
    })
}

/// Failures of the discretisation layer (it knows states, not blood).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum NumericsError {
    /// A state outside the admissible set of the balance law (or non-finite)
    /// was met at position `z` and time `t`.
    #[error("inadmissible state {state:?} at z = {z}, t = {t}")]
    InadmissibleState {
        /// Time of the stage at which the state was met.
        t: f64,
        /// Position.
        z: f64,
        /// The two conserved variables there.
        state: [f64; 2],
    },
    /// A boundary condition could not be satisfied.
    #[error("boundary condition at z = {z}, t = {t} failed: {reason}")]
    Boundary {
        /// Time.
        t: f64,
        /// Position of the boundary.
        z: f64,
        /// What went wrong.
        reason: String,
    },
    /// The time step became zero, negative or non-finite.
    #[error("invalid time step dt = {dt} at t = {t} (largest wave speed {max_speed})")]
    InvalidTimeStep {
        /// Time.
        t: f64,
        /// The time step that was computed.
        dt: f64,
        /// The largest wave speed it was computed from.
        max_speed: f64,
    },
    /// A Jacobian was needed (by the steady Newton solver) but the source
    /// discretisation provides none.
    #[error(
        "the source discretisation provides no Jacobian (implement \
         SourceDiscretization::source_jacobian to use it with the Newton solver)"
    )]
    NoSourceJacobian,
    /// A failure inside one domain of a coupled system (one vessel of a
    /// network), by its index.
    #[error("in domain {domain}: {source}")]
    InDomain {
        /// The domain's index.
        domain: usize,
        /// What went wrong there.
        source: Box<NumericsError>,
    },
    /// The well-balanced scheme found no steady state of the law's family
    /// with an element's mean
    /// ([`crate::numerics::well_balanced`]).
    #[error(
        "no steady state fits the element at z = {z}, t = {t} (element mean {mean:?}): {reason}"
    )]
    Equilibrium {
        /// Stage time.
        t: f64,
        /// The element's middle.
        z: f64,
        /// The element mean of the two conserved variables.
        mean: [f64; 2],
        /// What failed.
        reason: String,
    },
    /// A breakpoint of the law's coefficients
    /// ([`crate::numerics::law::BalanceLaw::breakpoints`]) is not a node of
    /// the mesh.
    #[error(
        "the coefficients jump at z = {z}, which is not a mesh node (nearest node z = \
         {nearest_node}): give nodes that include it, or a number of elements and let the \
         builder place them"
    )]
    BreakpointOffMesh {
        /// The breakpoint.
        z: f64,
        /// The mesh node nearest to it.
        nearest_node: f64,
    },
    /// Neither trace at a breakpoint could be carried to the other side
    /// along a steady state of the law's family
    /// ([`crate::numerics::breakpoint`]).
    #[error(
        "no steady state carries the traces across the breakpoint at z = {z}, t = {t} \
         (left {left:?}, right {right:?})"
    )]
    Breakpoint {
        /// Stage time.
        t: f64,
        /// The breakpoint.
        z: f64,
        /// The trace from the left.
        left: [f64; 2],
        /// The trace from the right.
        right: [f64; 2],
    },
    /// The coupling conditions at a junction of domains could not be
    /// solved.
    #[error(
        "junction {junction} at t = {t}: {reason} (residual {residual:e} after {iterations} \
         iterations)"
    )]
    Junction {
        /// The junction's index.
        junction: usize,
        /// Stage time.
        t: f64,
        /// Newton iterations taken.
        iterations: usize,
        /// The relative residual at the last iterate.
        residual: f64,
        /// Why the solve failed.
        reason: String,
    },
}

/// The crate-level error.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its admissible range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The reference radius is not positive and finite at z.
    #[error(
        "invalid geometry at z = {z}: R0 = {radius}, expected a positive, finite radius with finite derivatives"
    )]
    InvalidGeometry {
        /// Position.
        z: f64,
        /// R0 there.
        radius: f64,
    },
    /// The solution left the physical range (A <= 0 or a non-finite value).
    /// The run stopped; the solver keeps the last admissible state.
    #[error(
        "non-physical state at t = {t}, z = {z}: A = {area}, Q = {flow} \
         (A must be positive and both finite)"
    )]
    NonPhysicalState {
        /// Time at which it was detected.
        t: f64,
        /// Position.
        z: f64,
        /// Cross-sectional area there.
        area: f64,
        /// Flow rate there.
        flow: f64,
    },
    /// A boundary condition could not be imposed (e.g. the boundary state is
    /// supercritical or the pressure cannot be reached).
    #[error("boundary condition at z = {z}, t = {t} failed: {reason}")]
    Boundary {
        /// Time.
        t: f64,
        /// Position of the boundary.
        z: f64,
        /// What went wrong.
        reason: String,
    },
    /// The time step became invalid.
    #[error("invalid time step dt = {dt} at t = {t} (largest wave speed {max_speed})")]
    InvalidTimeStep {
        /// Time.
        t: f64,
        /// The time step that was computed.
        dt: f64,
        /// The largest wave speed.
        max_speed: f64,
    },
    /// A steady state was requested but not reached.
    #[error(
        "steady state not reached by t = {t} after {steps} steps: residual {residual:e} \
         > tolerance {tolerance:e}"
    )]
    SteadyStateNotReached {
        /// Time reached.
        t: f64,
        /// Steps taken.
        steps: usize,
        /// Residual reached (relative change per unit time).
        residual: f64,
        /// Requested tolerance.
        tolerance: f64,
    },
    /// A periodic run did not settle within its cycle limit.
    #[error(
        "periodic state not reached after {cycles} cycles by its {measure}: RMS pressure change \
         between the last two cycles {change:e}, estimated distance from the periodic state \
         {distance:e}, tolerance {tolerance:e} (more cycles may reach it: a Windkessel with a \
         large R2 C charges over many periods)"
    )]
    PeriodicStateNotReached {
        /// Cycles run.
        cycles: usize,
        /// The measure compared with the tolerance
        /// ([`PeriodicMeasure::name`](crate::solver::PeriodicMeasure::name)).
        measure: &'static str,
        /// The last cycle-to-cycle change (largest over the probes).
        change: f64,
        /// The estimated distance from the periodic state (largest over the
        /// probes; infinite before the third cycle or while the change does
        /// not shrink).
        distance: f64,
        /// Requested tolerance.
        tolerance: f64,
    },
    /// An input file could not be read.
    #[error("{path}:{line}: {reason}")]
    InvalidInput {
        /// The file.
        path: String,
        /// The line (1-based; 0 for the file as a whole).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The Newton steady-state solver did not converge. The solver keeps
    /// the best state reached (the one with the smallest residual).
    #[error(
        "Newton steady solve did not converge: best residual {residual:e} after {iterations} \
         iterations, target {target:e} (tolerance {tolerance:e}, round-off floor {floor:e}); \
         the solver keeps the best state"
    )]
    SteadyNewtonNotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Smallest residual reached (that of the state the solver keeps).
        residual: f64,
        /// Requested tolerance.
        tolerance: f64,
        /// Estimated round-off floor of the residual at the best state.
        floor: f64,
        /// The target the residual had to reach: max(tolerance,
        /// round_off_factor × floor).
        target: f64,
        /// Residual before each iteration and after the last.
        history: Vec<f64>,
    },
    /// Newton's method stopped on a round-off floor so high against the
    /// problem's own time scale that the state cannot be trusted (see
    /// [`UNTRUSTED_FLOOR`](crate::numerics::newton::UNTRUSTED_FLOOR)): the
    /// discrete steady state is swamped by rounding, as on a mesh far too
    /// coarse for the geometry or in a too short scalar type. The solver
    /// keeps the state reached.
    #[error(
        "Newton stopped at residual {residual:e} on a round-off floor of {floor:e} (1/time), \
         {rounding_units:e} rounding units of the state per wave step (a healthy solve has \
         under 10): the state cannot be trusted; refine the mesh (a stenosis or taper on too \
         few elements), raise the degree, or use f64"
    )]
    SteadyStateUntrusted {
        /// Iterations taken.
        iterations: usize,
        /// The residual reached.
        residual: f64,
        /// The estimated round-off floor.
        floor: f64,
        /// floor × (the waves' step at CFL 1) / machine epsilon.
        rounding_units: f64,
    },
    /// The radial-momentum reconstruction did not converge.
    #[error(
        "radial momentum reconstruction at z = {z} did not converge: residual {residual:e} after {iterations} Newton iterations"
    )]
    RadialNotConverged {
        /// Position of the section.
        z: f64,
        /// Iterations taken.
        iterations: usize,
        /// Residual reached.
        residual: f64,
    },
    /// The radial momentum reconstruction met a resonance: at this section
    /// its linearised operator is (within `margin`) singular, so the
    /// forced problem has no well-determined solution.
    #[error(
        "radial momentum reconstruction at z = {z}: the linearised radial operator is \
         within {margin:.2e} (of j_1,1^2) of its resonance number {mode} (a zero of the \
         Bessel function J1; beta(0) = {beta_axis:.4}): no well-determined solution"
    )]
    RadialResonance {
        /// Position of the section.
        z: f64,
        /// Which resonance (1 for the first zero of J1, 2 for the second...).
        mode: usize,
        /// β on the axis, R^2 u_z(0) ∂z ln R0/ν (negative on converging
        /// sections).
        beta_axis: f64,
        /// Distance from the resonance: the operator's eigenvalue nearest to
        /// zero over j_{1,1}^2.
        margin: f64,
    },
    /// A user's implementation of a physics trait disagrees with itself
    /// (found by [`crate::physics::check`]).
    #[error(
        "{what} is inconsistent at z = {z} (argument {at}): {value:e}, but differences of \
         the implementation give {expected:e}"
    )]
    InconsistentImplementation {
        /// The method that disagrees.
        what: &'static str,
        /// Position.
        z: f64,
        /// The argument (area, or z for a geometry).
        at: f64,
        /// What the method returned.
        value: f64,
        /// What differences of the primary function give.
        expected: f64,
    },
    /// A failure in one vessel of a network.
    #[error("in vessel `{vessel}`: {source}")]
    InVessel {
        /// The vessel's name (`#i` where the name is not known yet).
        vessel: String,
        /// The vessel's index in the network, where known (a network reports
        /// it always; an openBF file's vessel read on its own does not).
        index: Option<usize>,
        /// What went wrong there.
        source: Box<Error>,
    },
    /// A junction of a network could not be solved at some stage. The run
    /// stopped; the solver keeps the last state of a completed step.
    #[error(
        "junction {junction} ({ends}) at t = {t}: {reason} (residual {residual:e} after \
         {iterations} Newton iterations); a smaller time step or a finer mesh near the \
         junction may help"
    )]
    JunctionNotConverged {
        /// The junction's index.
        junction: usize,
        /// The ends that meet there, e.g. `parent outlet, d1 inlet, d2 inlet`.
        ends: String,
        /// Stage time.
        t: f64,
        /// Newton iterations taken.
        iterations: usize,
        /// The relative residual at the last iterate.
        residual: f64,
        /// Why the solve failed.
        reason: String,
    },
    /// The well-balanced scheme could not fit a state at rest to an element
    /// (the element's mean is far from any: a state that left the
    /// physical range, often from too long a time step or inconsistent
    /// units).
    #[error(
        "well-balanced scheme: no state at rest fits the element at z = {z}, t = {t} \
         (mean A = {area}, Q = {flow}): {reason}; check the time step, the mesh and the units"
    )]
    EquilibriumFit {
        /// Stage time.
        t: f64,
        /// The element's middle.
        z: f64,
        /// Element mean of A.
        area: f64,
        /// Element mean of Q.
        flow: f64,
        /// What failed.
        reason: String,
    },
    /// The vessel's R0 or wall properties jump at z, which is not a mesh
    /// node.
    #[error(
        "the vessel's properties jump at z = {z}, which is not a mesh node (nearest node z = \
         {nearest_node}): give nodes that include it, or a number of elements and let the \
         builder place them"
    )]
    BreakpointOffMesh {
        /// The breakpoint.
        z: f64,
        /// The mesh node nearest to it.
        nearest_node: f64,
    },
    /// The flow could not be carried across a jump of the vessel's
    /// properties (a flow that would choke in the narrower side, or a
    /// state that left the physical range).
    #[error(
        "no steady flow carries the state across the jump of the vessel's properties at z = \
         {z}, t = {t} (left A = {left_area}, Q = {left_flow}; right A = {right_area}, Q = \
         {right_flow}); check the time step, the mesh and the units, or whether the flow chokes \
         in the narrower side"
    )]
    BreakpointCoupling {
        /// Stage time.
        t: f64,
        /// The breakpoint.
        z: f64,
        /// Area of the trace from the left.
        left_area: f64,
        /// Flow of the trace from the left.
        left_flow: f64,
        /// Area of the trace from the right.
        right_area: f64,
        /// Flow of the trace from the right.
        right_flow: f64,
    },
    /// A vessel's mesh has more elements than the
    /// [`Limits`](crate::solver::Limits) allow; refused before anything is
    /// allocated.
    #[error(
        "a vessel of length {length:e} meshed with elements of length {element_length:e} \
         needs {elements:e} elements, more than the limit of {limit} per vessel \
         (Limits::max_elements_per_vessel): a length or an element length in the wrong \
         units, or raise the limit"
    )]
    TooManyElements {
        /// The vessel's length.
        length: f64,
        /// The element length asked for (the length over the count).
        element_length: f64,
        /// The element count asked for (a real number: it may fit no
        /// integer).
        elements: f64,
        /// The limit.
        limit: usize,
    },
    /// A model has more DG unknowns than the
    /// [`Limits`](crate::solver::Limits) allow; refused before anything is
    /// allocated.
    #[error(
        "the model needs {unknowns:e} DG unknowns, more than the limit of {limit} \
         (Limits::max_unknowns): fewer elements or a lower degree, or raise the limit"
    )]
    TooManyUnknowns {
        /// The unknowns asked for.
        unknowns: f64,
        /// The limit.
        limit: usize,
    },
    /// The DG projection of the initial state leaves the physical range
    /// (A <= 0 or a non-finite value) inside an element, although the
    /// initial condition itself is physical at the quadrature points: the
    /// mesh cannot represent the vessel's geometry there (a steep taper or
    /// a severe stenosis on too few elements).
    #[error(
        "the initial state projected onto P{degree} has A = {area:e}, Q = {flow:e} at \
         z = {z} (element {element} of {elements}): the mesh is too coarse for the \
         geometry there (a steep taper or a stenosis on too few elements); refine the \
         mesh there"
    )]
    UnresolvedInitialState {
        /// Where.
        z: f64,
        /// The projected area there.
        area: f64,
        /// The projected flow there.
        flow: f64,
        /// The element (0-based).
        element: usize,
        /// The mesh's element count.
        elements: usize,
        /// The polynomial degree.
        degree: usize,
    },
    /// A quantity the model derives from its parameters (the pressure or
    /// the wave speed of the reference state) is not finite or not
    /// positive where it must be: a parameter that overflows (a Young's
    /// modulus, wall thickness or density near the largest float), or one
    /// in the wrong units.
    #[error(
        "the {quantity} of the reference state at z = {z} is {value:e}: the wall and blood \
         parameters overflow or are in the wrong units (check E, h0, rho and R0)"
    )]
    InvalidDerivedQuantity {
        /// Which quantity (`pressure`, `wave speed`).
        quantity: &'static str,
        /// Where.
        z: f64,
        /// Its value.
        value: f64,
    },
    /// An end's auxiliary unknown (a Windkessel's capacitor pressure, say)
    /// is not finite after its initialisation from the initial state.
    #[error(
        "the {side}'s auxiliary unknown `{unknown}` starts at {value}: the initial state \
         at that end is not usable (check the initial condition and the end's parameters)"
    )]
    InvalidEndStart {
        /// The end (`inlet` or `outlet`).
        side: &'static str,
        /// The unknown's name.
        unknown: String,
        /// Its initial value.
        value: f64,
    },
    /// An end's auxiliary unknowns relax so much faster than the waves of
    /// its vessel travel that every explicit step would be a minute
    /// fraction of the waves' step (see
    /// [`STIFF_END_RATIO`](crate::solver::limits::STIFF_END_RATIO)): in
    /// practice a run that never ends.
    #[error(
        "the {side}'s auxiliary unknowns relax in {relaxation_time:e} s, which would cut the \
         time step to {capped_step:e} s against the waves' {wave_step:e} s: a compliance or \
         resistance far too small (or in the wrong units) for this vessel"
    )]
    StiffEnd {
        /// The end (`inlet` or `outlet`).
        side: &'static str,
        /// The end's relaxation time τ.
        relaxation_time: f64,
        /// The step it forces (2 CFL τ).
        capped_step: f64,
        /// The step the waves allow.
        wave_step: f64,
    },
    /// The stable time step fell below the run's floor (see
    /// [`StepFloor`](crate::solver::limits::StepFloor)): a run that would
    /// take practically forever. The step that fell below was taken; the
    /// solver keeps its state and can go on with other settings.
    #[error("the time step collapsed to {dt:e} at t = {t} (floor {floor:e}): {cause}")]
    TimeStepCollapsed {
        /// Time after the step.
        t: f64,
        /// The step.
        dt: f64,
        /// The floor it fell below.
        floor: f64,
        /// What limited it and the likely cause.
        cause: String,
    },
    /// A configuration is incomplete or inconsistent.
    #[error("invalid configuration: {0}")]
    Configuration(String),
    /// An I/O error while writing output.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

impl From<NumericsError> for Error {
    fn from(e: NumericsError) -> Self {
        match e {
            NumericsError::InadmissibleState { t, z, state } => Error::NonPhysicalState {
                t,
                z,
                area: state[0],
                flow: state[1],
            },
            NumericsError::Boundary { t, z, reason } => Error::Boundary { t, z, reason },
            NumericsError::InvalidTimeStep { t, dt, max_speed } => {
                Error::InvalidTimeStep { t, dt, max_speed }
            }
            e @ NumericsError::NoSourceJacobian => Error::Configuration(e.to_string()),
            NumericsError::Equilibrium { t, z, mean, reason } => Error::EquilibriumFit {
                t,
                z,
                area: mean[0],
                flow: mean[1],
                reason,
            },
            NumericsError::BreakpointOffMesh { z, nearest_node } => {
                Error::BreakpointOffMesh { z, nearest_node }
            }
            NumericsError::Breakpoint { t, z, left, right } => Error::BreakpointCoupling {
                t,
                z,
                left_area: left[0],
                left_flow: left[1],
                right_area: right[0],
                right_flow: right[1],
            },
            NumericsError::InDomain { domain, source } => Error::InVessel {
                vessel: format!("#{domain}"),
                index: Some(domain),
                source: Box::new(Error::from(*source)),
            },
            NumericsError::Junction {
                junction,
                t,
                iterations,
                residual,
                reason,
            } => Error::JunctionNotConverged {
                junction,
                ends: format!("junction #{junction}"),
                t,
                iterations,
                residual,
                reason,
            },
        }
    }
}
