//! Stenosis pressure losses in a vessel's momentum equation (the crate's
//! `physics::loss`): the distributed separation loss behind a throat and
//! the Young–Tsai loss spread over a segment.

use bloodflow1d::Error;
use bloodflow1d::physics::loss::{AnyLoss, ExpansionLoss, SegmentLoss, YoungTsai};
use pyo3::prelude::*;

use crate::errors::{IntoPy, configuration};
use crate::physics::PyVesselType;

/// A stenosis pressure loss, added to a vessel by ``loss=`` of ``Solver``
/// or ``SolverSpec`` (and so of a network's vessel). Build one with
/// ``Loss.expansion`` or ``Loss.young_tsai``.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Loss {
    kind: LossKind,
    description: String,
}

#[derive(Clone)]
enum LossKind {
    /// The coefficient K, or the closure's alpha where `None`.
    Expansion(Option<f64>),
    YoungTsai {
        law: YoungTsai<f64>,
        range: Option<(f64, f64)>,
        keep_wall_friction: bool,
    },
}

impl Loss {
    /// The crate's loss on `vessel` (its closure gives the expansion's
    /// default coefficient, its fluid the Young–Tsai loss's viscosity).
    pub fn on(&self, vessel: &PyVesselType) -> Result<AnyLoss<f64>, Error> {
        Ok(match &self.kind {
            LossKind::Expansion(None) => ExpansionLoss::of_closure(&vessel.closure).into(),
            LossKind::Expansion(Some(k)) => ExpansionLoss::new(*k)?.into(),
            LossKind::YoungTsai {
                law,
                range,
                keep_wall_friction,
            } => {
                let mut loss = SegmentLoss::new(*law, &vessel.fluid);
                if let Some((z0, z1)) = range {
                    loss = loss.over(*z0, *z1)?;
                }
                if *keep_wall_friction {
                    loss = loss.keeping_wall_friction();
                }
                loss.into()
            }
        })
    }
}

#[pymethods]
impl Loss {
    /// The separation loss behind every throat of R0(z), spread over the
    /// widening stretch: it takes K (rho/2)(U_t - U_d)^2 from the pressure
    /// recovered between the throat (U_t) and the wide end (U_d), with K =
    /// ``coefficient`` (by default the velocity profile's alpha).
    #[staticmethod]
    #[pyo3(signature = (coefficient = None))]
    fn expansion(coefficient: Option<f64>) -> PyResult<Self> {
        if let Some(k) = coefficient {
            ExpansionLoss::new(k).py()?;
        }
        Ok(Self {
            kind: LossKind::Expansion(coefficient),
            description: match coefficient {
                Some(k) => format!("Loss.expansion({k})"),
                None => "Loss.expansion()".into(),
            },
        })
    }

    /// The Young–Tsai loss of a lesion (vessel diameter D0, throat diameter
    /// D1, lesion length Ls; the published coefficients), spread over the
    /// vessel, or over [z0, z1] where both are given. It replaces the wall
    /// friction there unless ``keep_wall_friction``.
    #[staticmethod]
    #[pyo3(signature = (
        normal_diameter, throat_diameter, lesion_length, *, z0 = None, z1 = None,
        keep_wall_friction = false
    ))]
    fn young_tsai(
        normal_diameter: f64,
        throat_diameter: f64,
        lesion_length: f64,
        z0: Option<f64>,
        z1: Option<f64>,
        keep_wall_friction: bool,
    ) -> PyResult<Self> {
        let law = YoungTsai::new(normal_diameter, throat_diameter, lesion_length).py()?;
        let range = match (z0, z1) {
            (Some(a), Some(b)) => Some((a, b)),
            (None, None) => None,
            _ => {
                return Err(configuration(
                    "give both z0 and z1 (the loss's range), or neither",
                ));
            }
        };
        Ok(Self {
            kind: LossKind::YoungTsai {
                law,
                range,
                keep_wall_friction,
            },
            description: format!(
                "Loss.young_tsai({normal_diameter}, {throat_diameter}, {lesion_length}, \
                 z0={z0:?}, z1={z1:?}, keep_wall_friction={keep_wall_friction})"
            ),
        })
    }

    /// ``"expansion"`` or ``"young-tsai"`` (the names of the Rust examples'
    /// ``--stenosis-loss``).
    #[getter]
    fn name(&self) -> &'static str {
        match self.kind {
            LossKind::Expansion(_) => "expansion",
            LossKind::YoungTsai { .. } => "young-tsai",
        }
    }

    pub fn __repr__(&self) -> String {
        self.description.clone()
    }
}
