//! Waveforms (numbers, periodic tables, Fourier series, Python callables)
//! and the end conditions of a vessel.

use std::sync::{Arc, Mutex};

use bloodflow1d::boundary::{
    BoundaryCondition, FourierSeries as RsFourier, PeriodicSpline as RsSpline, Resistance,
    ThreeElementWindkessel, Waveform,
};
use bloodflow1d::numerics::ends::EndCondition;
use bloodflow1d::physics::model::Model;
use pyo3::prelude::*;

use crate::errors::{IntoPy, configuration};

/// Where a Python callable's exception waits until the solve returns (the
/// waveform itself can only return a number: NaN, which stops the run).
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// The exception a Python callable raised during the last operation, if any
/// (taken, so that it is raised once).
pub fn take_callback_error(slots: &[ErrorSlot]) -> Option<PyErr> {
    slots
        .iter()
        .find_map(|s| s.lock().ok().and_then(|mut e| e.take()))
}

/// A periodic table (t_i, y_i) interpolated by the periodic C2 cubic spline
/// (or linearly with ``linear=True``).
///
/// Closed by default: the last sample one period after the first, repeating
/// its value (openBF's ``.dat`` files). Give ``period`` for an open table.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct PeriodicSpline {
    pub inner: RsSpline<f64>,
}

#[pymethods]
impl PeriodicSpline {
    #[new]
    #[pyo3(signature = (t, y, period = None, linear = false))]
    fn new(t: Vec<f64>, y: Vec<f64>, period: Option<f64>, linear: bool) -> PyResult<Self> {
        let mut inner = match period {
            None => RsSpline::new(&t, &y).py()?,
            Some(p) => RsSpline::with_period(&t, &y, p).py()?,
        };
        if linear {
            inner = inner.piecewise_linear();
        }
        Ok(Self { inner })
    }

    /// Reads a two-column table (t, value) such as openBF's inflow ``.dat``
    /// (closed: the last sample one period after the first). ``linear``
    /// interpolates linearly, as openBF does (a cubic spline through a
    /// sparse table with a sharp systole can swing below its samples).
    #[staticmethod]
    #[pyo3(signature = (path, linear = false))]
    fn read(path: std::path::PathBuf, linear: bool) -> PyResult<Self> {
        let mut inner = RsSpline::read(path).py()?;
        if linear {
            inner = inner.piecewise_linear();
        }
        Ok(Self { inner })
    }

    /// The table's times (closed: the last one period after the first).
    #[getter]
    fn times(&self) -> Vec<f64> {
        self.inner.times().to_vec()
    }

    /// The table's values.
    #[getter]
    fn values(&self) -> Vec<f64> {
        self.inner.values().to_vec()
    }

    /// Whether it interpolates linearly.
    #[getter]
    fn linear(&self) -> bool {
        self.inner.is_piecewise_linear()
    }

    /// The table with its times and values multiplied by ``time`` and ``value``
    /// (unit conversion).
    fn scaled(&self, time: f64, value: f64) -> PyResult<Self> {
        Ok(Self {
            inner: self.inner.scaled(time, value).py()?,
        })
    }

    /// The value at t (periodic).
    fn __call__(&self, t: f64) -> f64 {
        self.inner.at(t)
    }

    /// The period.
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// The mean over a period (exact for the interpolant).
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }
}

/// y(t) = mean + sum_k (cos_k cos(2 pi k t / T) + sin_k sin(2 pi k t / T)).
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct FourierSeries {
    pub inner: RsFourier<f64>,
}

#[pymethods]
impl FourierSeries {
    #[new]
    fn new(period: f64, mean: f64, cos: Vec<f64>, sin: Vec<f64>) -> PyResult<Self> {
        Ok(Self {
            inner: RsFourier::new(period, mean, cos, sin).py()?,
        })
    }

    /// The value at t.
    fn __call__(&self, t: f64) -> f64 {
        self.inner.at(t)
    }

    /// The period.
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// The mean.
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }
}

/// A waveform as given: ready, or a Python callable whose Rust closure
/// (and the slot its exceptions go to) is made anew for every solver built,
/// so that each solver sees only its own callable's exceptions.
#[derive(Clone)]
pub enum WaveSpec {
    Ready(Waveform<f64>),
    Callable(Arc<Py<PyAny>>),
}

impl WaveSpec {
    /// The waveform for one solver; a callable's slot is added to `slots`.
    pub fn realize(&self, slots: &mut Vec<ErrorSlot>) -> Waveform<f64> {
        match self {
            Self::Ready(w) => w.clone(),
            Self::Callable(f) => {
                let f = f.clone();
                let slot: ErrorSlot = Arc::new(Mutex::new(None));
                slots.push(slot.clone());
                Waveform::function(move |t: f64| {
                    Python::attach(|py| {
                        match f.call1(py, (t,)).and_then(|v| v.extract::<f64>(py)) {
                            Ok(v) => v,
                            Err(e) => {
                                if let Ok(mut s) = slot.lock() {
                                    s.get_or_insert(e);
                                }
                                // a NaN boundary value stops the run at this time
                                f64::NAN
                            }
                        }
                    })
                })
            }
        }
    }
}

/// A waveform from a Python object.
pub fn waveform(obj: &Bound<'_, PyAny>) -> PyResult<WaveSpec> {
    if let Ok(s) = obj.extract::<PyRef<'_, PeriodicSpline>>() {
        return Ok(WaveSpec::Ready(s.inner.clone().into()));
    }
    if let Ok(s) = obj.extract::<PyRef<'_, FourierSeries>>() {
        return Ok(WaveSpec::Ready(s.inner.clone().into()));
    }
    if let Ok(c) = obj.extract::<f64>() {
        return Ok(WaveSpec::Ready(Waveform::Constant(c)));
    }
    if obj.is_callable() {
        return Ok(WaveSpec::Callable(Arc::new(obj.clone().unbind())));
    }
    Err(configuration(format!(
        "a waveform must be a number, a PeriodicSpline, a FourierSeries or a callable f(t), not \
         {}",
        obj.get_type().name()?
    )))
}

/// An end condition as data.
#[derive(Clone)]
pub enum EndSpec {
    /// A condition of a waveform, made for each solver.
    OfWaveform(fn(Waveform<f64>) -> BoundaryCondition<f64>, WaveSpec),
    Characteristic(BoundaryCondition<f64>),
    Windkessel(ThreeElementWindkessel<f64>),
    Resistance(Resistance<f64>),
}

impl EndSpec {
    /// The boxed end condition for one solver of model `M` (a callable's
    /// slot is added to `slots`).
    pub fn boxed<M: Model<f64> + 'static>(
        &self,
        slots: &mut Vec<ErrorSlot>,
    ) -> Box<dyn EndCondition<f64, M>> {
        match self {
            Self::OfWaveform(make, w) => Box::new(make(w.realize(slots))),
            Self::Characteristic(b) => Box::new(b.clone()),
            Self::Windkessel(w) => Box::new(w.clone()),
            Self::Resistance(r) => Box::new(*r),
        }
    }
}

/// The condition at one end of a vessel (inlet or outlet).
///
/// ``Boundary.flow(q)``, ``Boundary.pressure(p)`` and
/// ``Boundary.poiseuille_peak_velocity(v)`` take a waveform: a number, a
/// ``PeriodicSpline``, a ``FourierSeries`` or a callable ``f(t) -> float``
/// (the callable is called from Rust at every Runge-Kutta stage, with the
/// GIL taken for the call: it works everywhere, tables are faster).
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Boundary {
    pub spec: EndSpec,
    description: String,
}

impl Boundary {
    /// The condition `make` of the waveform `obj`.
    fn of_waveform(
        obj: &Bound<'_, PyAny>,
        make: fn(Waveform<f64>) -> BoundaryCondition<f64>,
        name: &'static str,
    ) -> PyResult<Self> {
        let w = waveform(obj)?;
        // the condition's own checks, on a sample of it
        make(w.realize(&mut Vec::new())).check_values(name).py()?;
        Ok(Self {
            spec: EndSpec::OfWaveform(make, w),
            description: format!("Boundary.{name}({})", obj.repr()?),
        })
    }

    fn characteristic(b: BoundaryCondition<f64>, d: String) -> Self {
        Self {
            spec: EndSpec::Characteristic(b),
            description: d,
        }
    }
}

#[pymethods]
impl Boundary {
    /// A prescribed flow rate Q(t) (positive into the vessel at the inlet).
    #[staticmethod]
    fn flow(q: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::of_waveform(q, BoundaryCondition::flow, "flow")
    }

    /// A prescribed pressure p(t) (for the extended model the total
    /// p = p1 + p2, as every sampled pressure).
    #[staticmethod]
    fn pressure(p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::of_waveform(p, BoundaryCondition::pressure, "pressure")
    }

    /// The flow of a Poiseuille profile of the given peak velocity over the
    /// inlet's reference area (the paper's inlet: 45 cm/s).
    #[staticmethod]
    fn poiseuille_peak_velocity(v: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::of_waveform(
            v,
            BoundaryCondition::poiseuille_peak_velocity,
            "poiseuille_peak_velocity",
        )
    }

    /// Absorbing: no incoming wave, about the state at this end at t = 0.
    #[staticmethod]
    fn non_reflecting() -> Self {
        Self::characteristic(
            BoundaryCondition::non_reflecting(),
            "Boundary.non_reflecting()".into(),
        )
    }

    /// A reflection coefficient Rt in [-1, 1] about the initial state.
    #[staticmethod]
    fn reflection(coefficient: f64) -> PyResult<Self> {
        Ok(Self::characteristic(
            BoundaryCondition::reflection(coefficient).py()?,
            format!("Boundary.reflection({coefficient})"),
        ))
    }

    /// A three-element Windkessel outlet (R1, R2, C, venous pressure), its
    /// capacitor pressure integrated with the vessel.
    #[staticmethod]
    #[pyo3(signature = (r1, r2, compliance, venous_pressure = 0.0))]
    fn windkessel(r1: f64, r2: f64, compliance: f64, venous_pressure: f64) -> PyResult<Self> {
        Ok(Self {
            spec: EndSpec::Windkessel(
                ThreeElementWindkessel::new(r1, r2, compliance, venous_pressure).py()?,
            ),
            description: format!(
                "Boundary.windkessel({r1}, {r2}, {compliance}, {venous_pressure})"
            ),
        })
    }

    /// A resistance R to the pressure p_out beyond it: p_end = p_out + R Q_out.
    #[staticmethod]
    #[pyo3(signature = (resistance, outflow_pressure = 0.0))]
    fn resistance(resistance: f64, outflow_pressure: f64) -> PyResult<Self> {
        Ok(Self {
            spec: EndSpec::Resistance(Resistance::new(resistance, outflow_pressure).py()?),
            description: format!("Boundary.resistance({resistance}, {outflow_pressure})"),
        })
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}
