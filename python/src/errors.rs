//! The crate's typed errors as Python exceptions that carry their fields.
//!
//! Every exception derives from `BloodflowError` and has `kind` (the Rust
//! variant's name), `fields` (a dict) and each field as an attribute, e.g.
//! `err.t`, `err.z`, `err.area` of a `NonPhysicalStateError`. A failure in
//! one vessel of a network raises the inner error's class with the extra
//! field `vessel`.

use bloodflow1d::Error;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    bloodflow1d,
    BloodflowError,
    PyException,
    "Base class of every error of bloodflow1d: `kind` names the Rust variant, `fields` holds its \
     fields (also attributes)."
);
pyo3::create_exception!(
    bloodflow1d,
    ParameterError,
    BloodflowError,
    "A parameter outside its admissible range: `parameter`, `value`, `expected`."
);
pyo3::create_exception!(
    bloodflow1d,
    ConfigurationError,
    BloodflowError,
    "An incomplete or inconsistent configuration (also a property jump off the mesh nodes)."
);
pyo3::create_exception!(
    bloodflow1d,
    InvalidGeometryError,
    BloodflowError,
    "R0 not positive and finite: `z`, `radius`."
);
pyo3::create_exception!(
    bloodflow1d,
    NonPhysicalStateError,
    BloodflowError,
    "The solution left the physical range: `t`, `z`, `area`, `flow`; the solver keeps the last \
     admissible state."
);
pyo3::create_exception!(
    bloodflow1d,
    BoundaryError,
    BloodflowError,
    "A boundary condition could not be imposed: `t`, `z`, `reason`."
);
pyo3::create_exception!(
    bloodflow1d,
    InvalidTimeStepError,
    BloodflowError,
    "The time step became invalid: `t`, `dt`, `max_speed`."
);
pyo3::create_exception!(
    bloodflow1d,
    NotConvergedError,
    BloodflowError,
    "A steady, periodic, Newton, junction or radial iteration did not converge (see `kind` and \
     `fields`)."
);
pyo3::create_exception!(
    bloodflow1d,
    NumericalError,
    BloodflowError,
    "The discretisation met a state it cannot treat (a well-balanced fit, a breakpoint \
     coupling, an inconsistent user implementation)."
);
pyo3::create_exception!(
    bloodflow1d,
    InvalidInputError,
    BloodflowError,
    "An input file could not be read: `path`, `line`, `reason`."
);

/// A field's value.
enum Value {
    F(f64),
    U(usize),
    S(String),
    V(Vec<f64>),
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::F(v)
    }
}
impl From<usize> for Value {
    fn from(v: usize) -> Self {
        Value::U(v)
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::S(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::S(v.to_string())
    }
}

type Fields = Vec<(&'static str, Value)>;

macro_rules! fields {
    ($($name:ident),*) => {
        vec![$((stringify!($name), Value::from($name.clone()))),*]
    };
}

/// The exception class of a variant.
type Class = fn(Python<'_>) -> Bound<'_, pyo3::types::PyType>;

/// The exception class, the variant's name and its fields.
fn describe(e: &Error) -> (Class, &'static str, Fields) {
    use pyo3::PyTypeInfo;
    macro_rules! class {
        ($t:ty) => {
            |py: Python<'_>| <$t>::type_object(py)
        };
    }
    match e {
        Error::Parameter(p) => (
            class!(ParameterError),
            "Parameter",
            vec![
                ("parameter", p.parameter.into()),
                ("value", p.value.into()),
                ("expected", p.expected.into()),
            ],
        ),
        Error::InvalidGeometry { z, radius } => (
            class!(InvalidGeometryError),
            "InvalidGeometry",
            fields!(z, radius),
        ),
        Error::NonPhysicalState { t, z, area, flow } => (
            class!(NonPhysicalStateError),
            "NonPhysicalState",
            fields!(t, z, area, flow),
        ),
        Error::Boundary { t, z, reason } => {
            (class!(BoundaryError), "Boundary", fields!(t, z, reason))
        }
        Error::InvalidTimeStep { t, dt, max_speed } => (
            class!(InvalidTimeStepError),
            "InvalidTimeStep",
            fields!(t, dt, max_speed),
        ),
        Error::SteadyStateNotReached {
            t,
            steps,
            residual,
            tolerance,
        } => (
            class!(NotConvergedError),
            "SteadyStateNotReached",
            fields!(t, steps, residual, tolerance),
        ),
        Error::PeriodicStateNotReached {
            cycles,
            measure,
            change,
            distance,
            tolerance,
        } => (
            class!(NotConvergedError),
            "PeriodicStateNotReached",
            fields!(cycles, measure, change, distance, tolerance),
        ),
        Error::InvalidInput { path, line, reason } => (
            class!(InvalidInputError),
            "InvalidInput",
            fields!(path, line, reason),
        ),
        Error::SteadyNewtonNotConverged {
            iterations,
            residual,
            tolerance,
            floor,
            target,
            history,
        } => {
            let mut f = fields!(iterations, residual, tolerance, floor, target);
            f.push(("history", Value::V(history.clone())));
            (class!(NotConvergedError), "SteadyNewtonNotConverged", f)
        }
        Error::RadialNotConverged {
            z,
            iterations,
            residual,
        } => (
            class!(NotConvergedError),
            "RadialNotConverged",
            fields!(z, iterations, residual),
        ),
        Error::RadialResonance {
            z,
            mode,
            beta_axis,
            margin,
        } => (
            class!(NumericalError),
            "RadialResonance",
            fields!(z, mode, beta_axis, margin),
        ),
        Error::InconsistentImplementation {
            what,
            z,
            at,
            value,
            expected,
        } => (
            class!(NumericalError),
            "InconsistentImplementation",
            vec![
                ("what", (*what).into()),
                ("z", (*z).into()),
                ("at", (*at).into()),
                ("value", (*value).into()),
                ("expected", (*expected).into()),
            ],
        ),
        Error::JunctionNotConverged {
            junction,
            ends,
            t,
            iterations,
            residual,
            reason,
        } => (
            class!(NotConvergedError),
            "JunctionNotConverged",
            fields!(junction, ends, t, iterations, residual, reason),
        ),
        Error::EquilibriumFit {
            t,
            z,
            area,
            flow,
            reason,
        } => (
            class!(NumericalError),
            "EquilibriumFit",
            fields!(t, z, area, flow, reason),
        ),
        Error::BreakpointOffMesh { z, nearest_node } => (
            class!(ConfigurationError),
            "BreakpointOffMesh",
            fields!(z, nearest_node),
        ),
        Error::BreakpointCoupling {
            t,
            z,
            left_area,
            left_flow,
            right_area,
            right_flow,
        } => (
            class!(NumericalError),
            "BreakpointCoupling",
            fields!(t, z, left_area, left_flow, right_area, right_flow),
        ),
        Error::Configuration(reason) => (
            class!(ConfigurationError),
            "Configuration",
            vec![("reason", reason.clone().into())],
        ),
        Error::Io(io) => (
            class!(BloodflowError),
            "Io",
            vec![("reason", io.to_string().into())],
        ),
        Error::InVessel {
            vessel,
            index,
            source,
        } => {
            let (class, kind, mut f) = describe(source);
            f.push(("vessel", vessel.clone().into()));
            if let Some(i) = index {
                f.push(("vessel_index", (*i).into()));
            }
            (class, kind, f)
        }
        Error::TooManyElements {
            length,
            element_length,
            elements,
            limit,
        } => (
            class!(ConfigurationError),
            "TooManyElements",
            vec![
                ("length", (*length).into()),
                ("element_length", (*element_length).into()),
                ("elements", (*elements).into()),
                ("limit", (*limit).into()),
            ],
        ),
        Error::TooManyUnknowns { unknowns, limit } => (
            class!(ConfigurationError),
            "TooManyUnknowns",
            vec![("unknowns", (*unknowns).into()), ("limit", (*limit).into())],
        ),
        Error::UnresolvedInitialState {
            z,
            area,
            flow,
            element,
            elements,
            degree,
        } => (
            class!(NumericalError),
            "UnresolvedInitialState",
            vec![
                ("z", (*z).into()),
                ("area", (*area).into()),
                ("flow", (*flow).into()),
                ("element", (*element).into()),
                ("elements", (*elements).into()),
                ("degree", (*degree).into()),
            ],
        ),
        Error::InvalidDerivedQuantity { quantity, z, value } => (
            class!(ConfigurationError),
            "InvalidDerivedQuantity",
            vec![
                ("quantity", (*quantity).into()),
                ("z", (*z).into()),
                ("value", (*value).into()),
            ],
        ),
        Error::InvalidEndStart {
            side,
            unknown,
            value,
        } => (
            class!(ConfigurationError),
            "InvalidEndStart",
            vec![
                ("side", (*side).into()),
                ("unknown", unknown.clone().into()),
                ("value", (*value).into()),
            ],
        ),
        Error::StiffEnd {
            side,
            relaxation_time,
            capped_step,
            wave_step,
        } => (
            class!(ConfigurationError),
            "StiffEnd",
            vec![
                ("side", (*side).into()),
                ("relaxation_time", (*relaxation_time).into()),
                ("capped_step", (*capped_step).into()),
                ("wave_step", (*wave_step).into()),
            ],
        ),
        Error::TimeStepCollapsed {
            t,
            dt,
            floor,
            cause,
        } => (
            class!(InvalidTimeStepError),
            "TimeStepCollapsed",
            vec![
                ("t", (*t).into()),
                ("dt", (*dt).into()),
                ("floor", (*floor).into()),
                ("cause", cause.clone().into()),
            ],
        ),
        Error::SteadyStateUntrusted {
            iterations,
            residual,
            floor,
            rounding_units,
        } => (
            class!(NotConvergedError),
            "SteadyStateUntrusted",
            vec![
                ("iterations", (*iterations).into()),
                ("residual", (*residual).into()),
                ("floor", (*floor).into()),
                ("rounding_units", (*rounding_units).into()),
            ],
        ),
        // the crate's Error is non-exhaustive: a variant added there before
        // this list is raised as the base class with its message
        _ => (
            class!(BloodflowError),
            "Other",
            vec![("reason", e.to_string().into())],
        ),
    }
}

/// The Python exception of a crate error, with its fields.
pub fn to_py(e: Error) -> PyErr {
    Python::attach(|py| {
        let (class, kind, fields) = describe(&e);
        let err = PyErr::from_type(class(py), e.to_string());
        let value = err.value(py);
        let dict = PyDict::new(py);
        // attributes on an exception instance cannot fail short of memory
        // exhaustion; a failure here would only lose a field, not the error
        for (name, v) in fields {
            let obj: PyResult<Bound<'_, PyAny>> = match v {
                Value::F(x) => x.into_bound_py_any(py),
                Value::U(x) => x.into_bound_py_any(py),
                Value::S(x) => x.into_bound_py_any(py),
                Value::V(x) => x.into_bound_py_any(py),
            };
            if let Ok(obj) = obj {
                let _ = value.setattr(name, &obj);
                let _ = dict.set_item(name, obj);
            }
        }
        let _ = value.setattr("kind", kind);
        let _ = value.setattr("fields", dict);
        err
    })
}

/// `Result<T, Error>` into a Python result.
pub trait IntoPy<T> {
    /// The error as its Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T, E: Into<Error>> IntoPy<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| to_py(e.into()))
    }
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("BloodflowError", py.get_type::<BloodflowError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("ConfigurationError", py.get_type::<ConfigurationError>())?;
    m.add(
        "InvalidGeometryError",
        py.get_type::<InvalidGeometryError>(),
    )?;
    m.add(
        "NonPhysicalStateError",
        py.get_type::<NonPhysicalStateError>(),
    )?;
    m.add("BoundaryError", py.get_type::<BoundaryError>())?;
    m.add(
        "InvalidTimeStepError",
        py.get_type::<InvalidTimeStepError>(),
    )?;
    m.add("NotConvergedError", py.get_type::<NotConvergedError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    Ok(())
}

/// A Python-side argument error of the bindings themselves (a wrong name
/// or shape), raised as `ParameterError`-like `ConfigurationError`.
pub fn configuration(reason: impl Into<String>) -> PyErr {
    to_py(Error::Configuration(reason.into()))
}

/// The solver behind `m`, or an error if it is running (a Python callable
/// it calls used it, or another thread runs it: waiting would deadlock in
/// the first case) or a panic poisoned it.
pub fn acquire<T>(m: &std::sync::Mutex<T>) -> Result<std::sync::MutexGuard<'_, T>, Error> {
    m.try_lock().map_err(|e| match e {
        std::sync::TryLockError::WouldBlock => Error::Configuration(
            "the solver is busy: it is running now (a callable it calls must not use it, and \
             one solver is not run from two threads at once)"
                .into(),
        ),
        std::sync::TryLockError::Poisoned(_) => {
            Error::Configuration("the solver was poisoned by a panic".into())
        }
    })
}
