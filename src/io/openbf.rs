//! openBF model files: the YAML network descriptions of the openBF solver
//! (Melis, INSIGNEO; v2 format), read into an [`OpenBfModel`] and turned
//! into a [`NetworkBuilder`] (feature `serde`).
//!
//! # What is read, and how it converts
//!
//! All quantities are SI (m, Pa, m³/s, kg/m³, Pa s), as in openBF.
//!
//! | key | meaning | default when absent |
//! |---|---|---|
//! | `project_name` | name | required |
//! | `inlet_file` | inflow table `t Q` (one cycle, period = last time) | `<project_name>_inlet.dat` |
//! | `write_results`, `output_directory` | openBF output options | ignored |
//! | `blood.rho`, `blood.mu` | density, dynamic viscosity | required |
//! | `solver.Ccfl`, `cycles`, `jump`, `convergence_tolerance` | openBF's CFL, cycle limit, samples per cycle, tolerance in mmHg | 0.9, 100, 100, 1.0 |
//! | `label`, `sn`, `tn` | vessel name, start and end node | required |
//! | `L`, `E` | length, Young's modulus | required |
//! | `R0` or `Rp`, `Rd` | radius; inlet and outlet radius of a linear taper | `Rp` = `R0`, `Rd` = `Rp` |
//! | `h0` | wall thickness | h0 = R0 (0.2802 e^(-505.3 R0) + 0.1324 e^(-11.14 R0)) at every point |
//! | `gamma_profile` | velocity-profile exponent γ: friction 2 (γ + 2) π μ | 2 |
//! | `Pext` | external pressure (p = Pext at A = A0) | 0 |
//! | `M` | openBF's number of cells | kept in [`OpenBfVessel::cells`]; our mesh is [`OpenBfOptions`]' |
//! | `R1`, `R2`, `Cc` | outlet Windkessel | see below |
//! | `Rt` | outlet reflection coefficient | none |
//! | `Pout` | Windkessel venous pressure | 0 |
//! | `inlet_impedance_matching` | R1 = Z0 = ρ c0 / A0 | false |
//! | `initial_flow` | initial Q | 0 |
//! | `outlet`, `initial_pressure`, `to_save` | openBF options without effect on the model | ignored |
//! | `visco-elastic` | openBF's viscoelastic wall | only `false` is accepted |
//!
//! * Tube law: p = Pext + β'(√(A/A0) - 1) with β' = (4/3) E h0 / R0, i.e.
//!   √(π/A0) h0 E / (1 - σ²) with σ = 1/2, evaluated with the local R0(z)
//!   (and the local empirical h0 when `h0` is absent):
//!   [`SqrtAreaWall::thin_shell_local`] or
//!   [`SqrtAreaWall::thin_shell_empirical_thickness`].
//! * Geometry: R0 varies linearly from `Rp` to `Rd` ([`LinearTaper`]). openBF
//!   2.8 computes its taper with a spurious factor Δx (R0 at the outlet is
//!   Rp + (Rd - Rp) Δx), so its runs are in effect untapered; we build the
//!   taper the file describes.
//! * Profile: openBF takes the momentum-flux coefficient α = 1 with the
//!   friction of `gamma_profile`; [`Momentum::OpenBf`] (the default) does
//!   the same, [`Momentum::Profile`] uses the profile's own
//!   α = (γ + 2)/(γ + 1).
//! * Inlets: every boundary inlet (a vessel whose start node no other vessel
//!   ends at) takes the inflow table as a flow, interpolated linearly and
//!   repeated with the period of its last time, as openBF does
//!   ([`PeriodicSpline::piecewise_linear`]: a cubic spline overshoots on
//!   the circle-of-Willis table).
//! * Outlets (every boundary outlet): `R1`, `R2`, `Cc` all given: a
//!   three-element Windkessel; `R1` and `Cc` without `R2` (the Matthys and
//!   circle-of-Willis files): R1 is the total resistance, split into the
//!   characteristic impedance Z0 = ρ c0 / A0 and R1 - Z0 (openBF 1.x; openBF
//!   2.8 sets R2 = R1 - Z0 and keeps R1 as the proximal resistance, so its
//!   total is 2 R1 - Z0; an `R2` of 0 counts as absent, as in openBF);
//!   `R2` and `Cc` with `R1` 0 or absent: the two-element RC Windkessel
//!   (openBF divides by R1 there); `R1` and/or `R2` without `Cc`: a
//!   resistance (not in openBF); `Rt` alone: a reflection coefficient
//!   (`Rt: 0`, the absorbing outlet). Anything else is an error naming the
//!   key: a negative value, `Cc: 0` (openBF divides by it), `Cc` without a
//!   resistance, resistances that are all 0, `Rt` together with
//!   Windkessel keys, or no outlet key at all.
//! * Junctions: every node shared by two or more vessel ends.
//!
//! # Unknown keys
//!
//! openBF ignores keys it does not know, so a misspelled key silently takes
//! its default (its own Matthys and circle-of-Willis files spell
//! `gamma profile`, and run with γ = 2). [`Strictness::Strict`] refuses
//! them with an [`Error::InvalidInput`] naming the key, the vessel and the
//! line; [`Strictness::Lenient`] records a [`ReadWarning`] and goes on (with
//! the default, as openBF). The same holds for inflow tables whose times do
//! not increase (the circle-of-Willis table has four such samples): strict
//! refuses, lenient drops each such sample (openBF's interpolation never
//! uses them either) with a warning.
//!
//! May import: everything (it builds networks).

use std::path::{Path, PathBuf};

use serde_norway::Value;

use crate::boundary::BoundaryCondition;
use crate::boundary::outlet::{Resistance, ThreeElementWindkessel};
use crate::boundary::waveform::{PeriodicSpline, Table, read_table};
use crate::error::Error;
use crate::io::yaml_limits;
use crate::network::junction::{JunctionCoupling, PressureContinuity};
use crate::network::topology::{Topology, VesselEnd};
use crate::numerics::ends::Side;
use crate::numerics::law::{BalanceLaw, State};
use crate::numerics::newton::{NewtonReport, SteadySolver};
use crate::physics::any_model::{AnyModel, ModelKind};
use crate::physics::closure::PowerLawProfile;
use crate::physics::fluid::Fluid;
use crate::physics::geometry::LinearTaper;
use crate::physics::model::Model;
use crate::physics::vessel::Vessel;
use crate::physics::wall::SqrtAreaWall;
use crate::solver::End;
use crate::solver::builder::SolverBuilder;
use crate::solver::limits::Limits;
use crate::solver::network::{NetworkBuilder, NetworkSolver};

/// The model type of every vessel of a network read from an openBF file.
pub type OpenBfVesselModel =
    AnyModel<f64, LinearTaper<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// What to do with unknown keys and out-of-order inflow samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strictness {
    /// Refuse them with an error naming the key (or sample), the vessel and
    /// the line (the default).
    #[default]
    Strict,
    /// Warn ([`OpenBfModel::warnings`]) and go on as openBF does.
    Lenient,
}

/// A problem the lenient reader went past.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadWarning {
    /// The file.
    pub path: String,
    /// The line (1-based; 0 if unknown).
    pub line: usize,
    /// What was found and what was done.
    pub message: String,
}

impl core::fmt::Display for ReadWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}:{}: {}", self.path, self.line, self.message)
    }
}

/// openBF's solver settings (used by our runs only where noted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenBfSolver {
    /// openBF's CFL number (its MUSCL scheme's, not ours).
    pub ccfl: f64,
    /// The cycle limit (our default `--cycles-max`).
    pub cycles: usize,
    /// Samples per cycle of openBF's periodicity test.
    pub jump: usize,
    /// The periodicity tolerance in mmHg (our default criterion).
    pub convergence_tolerance: f64,
}

/// One vessel of an openBF file, as read (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenBfVessel {
    /// `label`.
    pub label: String,
    /// The line of its list entry.
    pub line: usize,
    /// Start node `sn`.
    pub start_node: usize,
    /// End node `tn`.
    pub end_node: usize,
    /// `L`.
    pub length: f64,
    /// `E`.
    pub young_modulus: f64,
    /// `Rp` (or `R0`).
    pub inlet_radius: f64,
    /// `Rd` (default `Rp`).
    pub outlet_radius: f64,
    /// `h0`, if given.
    pub wall_thickness: Option<f64>,
    /// `gamma_profile` (default 2).
    pub gamma_profile: f64,
    /// `Pext` (default 0).
    pub external_pressure: f64,
    /// openBF's cell count `M`, if given.
    pub cells: Option<usize>,
    /// `R1`, `R2`, `Cc`, `Rt`, if given (which of them are given decides
    /// the outlet: see the [module docs](self)).
    pub r1: Option<f64>,
    /// See `r1`.
    pub r2: Option<f64>,
    /// See `r1`.
    pub compliance: Option<f64>,
    /// See `r1`.
    pub reflection: Option<f64>,
    /// `Pout` (default 0).
    pub outflow_pressure: f64,
    /// `inlet_impedance_matching` (default false).
    pub impedance_matching: bool,
    /// `initial_flow` (default 0).
    pub initial_flow: f64,
}

/// An openBF model file, read (see the [module docs](self)).
///
/// ```
/// use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, Strictness};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/openbf/ibif.yaml");
/// let model = OpenBfModel::read(path, Strictness::Strict)?;
/// assert_eq!(model.vessels.len(), 3);
/// let mut network = model.network(&OpenBfOptions::default())?.build()?;
/// network.advance_to(0.01)?;
/// assert!(network.evaluate(1, 0.085)?.pressure.is_finite());
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct OpenBfModel {
    /// The file read.
    pub path: PathBuf,
    /// `project_name`.
    pub project_name: String,
    /// The inflow table's path (resolved next to the model file).
    pub inlet_file: PathBuf,
    /// The inflow, if the model has an inlet.
    pub inflow: Option<PeriodicSpline<f64>>,
    /// `blood.rho`.
    pub density: f64,
    /// `blood.mu`.
    pub viscosity: f64,
    /// `solver`.
    pub solver: OpenBfSolver,
    /// `network`, in file order.
    pub vessels: Vec<OpenBfVessel>,
    /// What the lenient reader went past (empty when strict).
    pub warnings: Vec<ReadWarning>,
}

/// How α is chosen (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Momentum {
    /// α = 1, as openBF (the default).
    #[default]
    OpenBf,
    /// α = (γ + 2)/(γ + 1) of the power-law profile.
    Profile,
}

/// How a network is built from an [`OpenBfModel`] (`OpenBfOptions::default()
/// .degree(3).element_length(0.01)`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct OpenBfOptions {
    /// The model in every vessel (default classical).
    pub model: ModelKind,
    /// DG polynomial degree (default 2).
    pub degree: usize,
    /// The longest element, m: a vessel of length L gets ⌈L / h⌉ elements
    /// (default 0.02 m).
    pub element_length: f64,
    /// α (default [`Momentum::OpenBf`]).
    pub momentum: Momentum,
    /// Which pressure junctions keep continuous (default total).
    pub continuity: PressureContinuity,
    /// CFL number of the global time step (default 0.5).
    pub cfl: f64,
    /// The largest meshes and model (default [`Limits::default`]),
    /// checked before any vessel is meshed.
    pub limits: Limits,
}

crate::setters::setters!(impl[] OpenBfOptions {
    model: ModelKind,
    degree: usize,
    element_length: f64,
    momentum: Momentum,
    continuity: PressureContinuity,
    cfl: f64,
    limits: Limits,
});

impl Default for OpenBfOptions {
    fn default() -> Self {
        Self {
            model: ModelKind::Classical,
            degree: 2,
            element_length: 0.02,
            momentum: Momentum::OpenBf,
            continuity: PressureContinuity::Total,
            cfl: 0.5,
            limits: Limits::default(),
        }
    }
}

/// Where a key sits, for line numbers.
#[derive(Debug, Clone, Copy)]
enum Place<'a> {
    Top,
    Section(&'a str),
    Vessel(usize),
}

/// Line lookup in the file's text (block-style YAML, as openBF writes it).
struct Lines<'a> {
    text: &'a str,
}

impl Lines<'_> {
    fn key_of(line: &str) -> Option<&str> {
        let s = line.trim_start();
        let s = s.strip_prefix("- ").unwrap_or(s).trim_start();
        let (key, _) = s.split_once(':')?;
        Some(key.trim().trim_matches('"').trim_matches('\''))
    }

    /// The 1-based line of `key` at `place` (0 if not found).
    fn line(&self, place: Place<'_>, key: &str) -> usize {
        let lines: Vec<&str> = self.text.lines().collect();
        let indent = |l: &str| l.len() - l.trim_start().len();
        let block = |header: &str| -> Option<(usize, usize)> {
            let start = lines
                .iter()
                .position(|l| indent(l) == 0 && Self::key_of(l) == Some(header))?;
            let end = (start + 1..lines.len())
                .find(|&k| indent(lines[k]) == 0 && !lines[k].trim().is_empty())
                .unwrap_or(lines.len());
            Some((start + 1, end))
        };
        let range = match place {
            Place::Top => Some((0, lines.len())),
            Place::Section(name) => block(name),
            Place::Vessel(i) => block("network").and_then(|(s, e)| {
                let items: Vec<usize> = (s..e)
                    .filter(|&k| lines[k].trim_start().starts_with("- ") || lines[k].trim() == "-")
                    .collect();
                let first = *items.get(i)?;
                let last = items.get(i + 1).copied().unwrap_or(e);
                Some((first, last))
            }),
        };
        let Some((s, e)) = range else { return 0 };
        (s..e)
            .find(|&k| {
                Self::key_of(lines[k]) == Some(key)
                    && (!matches!(place, Place::Top) || indent(lines[k]) == 0)
            })
            .map_or(0, |k| k + 1)
    }

    /// The line of the `i`-th vessel's list entry.
    fn vessel_line(&self, i: usize) -> usize {
        let lines: Vec<&str> = self.text.lines().collect();
        let start = lines
            .iter()
            .position(|l| Self::key_of(l) == Some("network"))
            .unwrap_or(0);
        (start..lines.len())
            .filter(|&k| lines[k].trim_start().starts_with("- ") || lines[k].trim() == "-")
            .nth(i)
            .map_or(0, |k| k + 1)
    }
}

/// Keys of each place, with whether they are read.
const TOP_KEYS: [&str; 6] = [
    "project_name",
    "inlet_file",
    "write_results",
    "output_directory",
    "blood",
    "solver",
];
const BLOOD_KEYS: [&str; 2] = ["rho", "mu"];
const SOLVER_KEYS: [&str; 4] = ["Ccfl", "cycles", "jump", "convergence_tolerance"];
const VESSEL_KEYS: [&str; 25] = [
    "label",
    "sn",
    "tn",
    "L",
    "E",
    "R0",
    "Rp",
    "Rd",
    "h0",
    "gamma_profile",
    "Pext",
    "M",
    "R1",
    "R2",
    "Cc",
    "Rt",
    "Pout",
    "inlet_impedance_matching",
    "initial_flow",
    "outlet",
    "initial_pressure",
    "to_save",
    "visco-elastic",
    "phi",
    "Cv",
];

/// The closest known key to an unknown one (ignoring case, spaces, dashes
/// and underscores), for the hint.
fn suggestion<'k>(key: &str, known: &[&'k str]) -> Option<&'k str> {
    let norm = |s: &str| {
        s.chars()
            .filter(|c| c.is_alphanumeric())
            .flat_map(char::to_lowercase)
            .collect::<String>()
    };
    let k = norm(key);
    known.iter().find(|c| norm(c) == k).copied()
}

struct Reader<'a> {
    path: String,
    lines: Lines<'a>,
    strictness: Strictness,
    warnings: Vec<ReadWarning>,
}

impl Reader<'_> {
    fn error(&self, line: usize, reason: String) -> Error {
        Error::InvalidInput {
            path: self.path.clone(),
            line,
            reason,
        }
    }

    fn unknown_keys(
        &mut self,
        map: &serde_norway::Mapping,
        known: &[&str],
        place: Place<'_>,
        what: &str,
    ) -> Result<(), Error> {
        for (k, _) in map {
            let key = match k {
                Value::String(s) => s.clone(),
                other => format!("{other:?}"),
            };
            if known.contains(&key.as_str()) {
                continue;
            }
            let line = self.lines.line(place, &key);
            let hint = suggestion(&key, known)
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            let message = format!("unknown key `{key}` in {what}{hint}");
            match self.strictness {
                Strictness::Strict => return Err(self.error(line, message)),
                Strictness::Lenient => self.warnings.push(ReadWarning {
                    path: self.path.clone(),
                    line,
                    message: format!("{message}; ignored, as openBF does"),
                }),
            }
        }
        Ok(())
    }

    fn number(
        &self,
        map: &serde_norway::Mapping,
        key: &str,
        place: Place<'_>,
        what: &str,
    ) -> Result<Option<f64>, Error> {
        let Some(v) = map.get(key) else {
            return Ok(None);
        };
        let x = match v {
            Value::Number(n) => n.as_f64(),
            Value::String(s) => s.trim().parse::<f64>().ok(),
            _ => None,
        };
        match x {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(self.error(
                self.lines.line(place, key),
                format!("`{key}` in {what} is {v:?}, not a finite number"),
            )),
        }
    }

    fn required(
        &self,
        map: &serde_norway::Mapping,
        key: &str,
        place: Place<'_>,
        what: &str,
        line: usize,
    ) -> Result<f64, Error> {
        self.number(map, key, place, what)?
            .ok_or_else(|| self.error(line, format!("{what} has no `{key}`")))
    }

    fn count(
        &self,
        map: &serde_norway::Mapping,
        key: &str,
        place: Place<'_>,
        what: &str,
    ) -> Result<Option<usize>, Error> {
        match self.number(map, key, place, what)? {
            None => Ok(None),
            Some(x) if x >= 0.0 && x.fract() == 0.0 => Ok(Some(x as usize)),
            Some(x) => Err(self.error(
                self.lines.line(place, key),
                format!("`{key}` in {what} is {x}, not a whole number"),
            )),
        }
    }

    fn flag(
        &self,
        map: &serde_norway::Mapping,
        key: &str,
        place: Place<'_>,
        what: &str,
    ) -> Result<bool, Error> {
        match map.get(key) {
            None => Ok(false),
            Some(Value::Bool(b)) => Ok(*b),
            Some(v) => Err(self.error(
                self.lines.line(place, key),
                format!("`{key}` in {what} is {v:?}, not true or false"),
            )),
        }
    }

    fn text(&self, map: &serde_norway::Mapping, key: &str) -> Option<String> {
        match map.get(key)? {
            Value::String(s) => Some(s.clone()),
            Value::Number(n) => Some(n.to_string()),
            _ => None,
        }
    }

    fn section<'v>(
        &self,
        top: &'v serde_norway::Mapping,
        name: &str,
    ) -> Result<&'v serde_norway::Mapping, Error> {
        match top.get(name) {
            Some(Value::Mapping(m)) => Ok(m),
            Some(_) => Err(self.error(
                self.lines.line(Place::Top, name),
                format!("`{name}` is not a mapping"),
            )),
            None => Err(self.error(0, format!("the model has no `{name}` section"))),
        }
    }

    fn vessel(&mut self, i: usize, v: &Value) -> Result<OpenBfVessel, Error> {
        let line = self.lines.vessel_line(i);
        let Value::Mapping(map) = v else {
            return Err(self.error(line, format!("network entry {} is not a mapping", i + 1)));
        };
        let place = Place::Vessel(i);
        let label = self
            .text(map, "label")
            .ok_or_else(|| self.error(line, format!("network entry {} has no `label`", i + 1)))?;
        let what = format!("vessel `{label}`");
        self.unknown_keys(map, &VESSEL_KEYS, place, &what)?;
        let node = |r: &Self, key: &str| -> Result<usize, Error> {
            r.count(map, key, place, &what)?
                .ok_or_else(|| r.error(line, format!("{what} has no `{key}`")))
        };
        let (start_node, end_node) = (node(self, "sn")?, node(self, "tn")?);
        let length = self.required(map, "L", place, &what, line)?;
        let young_modulus = self.required(map, "E", place, &what, line)?;
        let inlet_radius = match (
            self.number(map, "Rp", place, &what)?,
            self.number(map, "R0", place, &what)?,
        ) {
            (Some(r), _) | (None, Some(r)) => r,
            (None, None) => {
                return Err(self.error(line, format!("{what} has neither `R0` nor `Rp`")));
            }
        };
        let outlet_radius = self
            .number(map, "Rd", place, &what)?
            .unwrap_or(inlet_radius);
        if self.flag(map, "visco-elastic", place, &what)? {
            return Err(self.error(
                self.lines.line(place, "visco-elastic"),
                format!("{what}: openBF's viscoelastic wall is not supported"),
            ));
        }
        for unused in ["phi", "Cv"] {
            if map.contains_key(unused) {
                return Err(self.error(
                    self.lines.line(place, unused),
                    format!("{what}: `{unused}` (viscoelastic wall) is not supported"),
                ));
            }
        }
        let zero = |r: &Self, key: &str| -> Result<f64, Error> {
            Ok(r.number(map, key, place, &what)?.unwrap_or(0.0))
        };
        Ok(OpenBfVessel {
            line,
            start_node,
            end_node,
            length,
            young_modulus,
            inlet_radius,
            outlet_radius,
            wall_thickness: self.number(map, "h0", place, &what)?,
            gamma_profile: self
                .number(map, "gamma_profile", place, &what)?
                .unwrap_or(2.0),
            external_pressure: zero(self, "Pext")?,
            cells: self.count(map, "M", place, &what)?,
            r1: self.number(map, "R1", place, &what)?,
            r2: self.number(map, "R2", place, &what)?,
            compliance: self.number(map, "Cc", place, &what)?,
            reflection: self.number(map, "Rt", place, &what)?,
            outflow_pressure: zero(self, "Pout")?,
            impedance_matching: self.flag(map, "inlet_impedance_matching", place, &what)?,
            initial_flow: zero(self, "initial_flow")?,
            label,
        })
    }

    /// The inflow table, with out-of-order samples refused or dropped.
    fn inflow(&mut self, path: &Path) -> Result<PeriodicSpline<f64>, Error> {
        let Table { t, y, lines } = read_table(path)?;
        let shown = path.display().to_string();
        let (mut kt, mut ky) = (Vec::with_capacity(t.len()), Vec::with_capacity(t.len()));
        for k in 0..t.len() {
            if let Some(&last) = kt.last()
                && t[k] <= last
            {
                let message = format!(
                    "time {:e} is not after the previous sample's {:e}",
                    t[k], last
                );
                match self.strictness {
                    Strictness::Strict => {
                        return Err(Error::InvalidInput {
                            path: shown,
                            line: lines[k],
                            reason: format!("{message}: the times must increase strictly"),
                        });
                    }
                    Strictness::Lenient => {
                        self.warnings.push(ReadWarning {
                            path: shown.clone(),
                            line: lines[k],
                            message: format!("{message}; sample dropped"),
                        });
                        continue;
                    }
                }
            }
            kt.push(t[k]);
            ky.push(y[k]);
        }
        PeriodicSpline::new(&kt, &ky)
            .map(PeriodicSpline::piecewise_linear)
            .map_err(|e| Error::InvalidInput {
                path: shown,
                line: 0,
                reason: e.to_string(),
            })
    }
}

impl OpenBfModel {
    /// Reads an openBF YAML model and its inflow table.
    pub fn read(path: impl AsRef<Path>, strictness: Strictness) -> Result<Self, Error> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text =
            crate::files::read_bounded(path, yaml_limits::MAX_YAML_BYTES).map_err(|reason| {
                Error::InvalidInput {
                    path: shown.clone(),
                    line: 0,
                    reason,
                }
            })?;
        yaml_limits::check(&text).map_err(|(line, reason)| Error::InvalidInput {
            path: shown.clone(),
            line,
            reason,
        })?;
        let doc: Value = serde_norway::from_str(&text).map_err(|e| Error::InvalidInput {
            path: shown.clone(),
            line: e.location().map_or(0, |l| l.line()),
            reason: format!("not valid YAML: {e}"),
        })?;
        let mut r = Reader {
            path: shown,
            lines: Lines { text: &text },
            strictness,
            warnings: Vec::new(),
        };
        let Value::Mapping(top) = &doc else {
            return Err(r.error(0, "the model is not a YAML mapping".into()));
        };
        let mut top_keys = TOP_KEYS.to_vec();
        top_keys.push("network");
        r.unknown_keys(top, &top_keys, Place::Top, "the model")?;
        let project_name = r
            .text(top, "project_name")
            .ok_or_else(|| r.error(0, "the model has no `project_name`".into()))?;
        let blood = r.section(top, "blood")?;
        r.unknown_keys(blood, &BLOOD_KEYS, Place::Section("blood"), "`blood`")?;
        let blood_line = r.lines.line(Place::Top, "blood");
        let density = r.required(blood, "rho", Place::Section("blood"), "`blood`", blood_line)?;
        let viscosity = r.required(blood, "mu", Place::Section("blood"), "`blood`", blood_line)?;
        let solver = match top.get("solver") {
            None => None,
            Some(_) => Some(r.section(top, "solver")?),
        };
        let place = Place::Section("solver");
        let mut settings = OpenBfSolver {
            ccfl: 0.9,
            cycles: 100,
            jump: 100,
            convergence_tolerance: 1.0,
        };
        if let Some(s) = solver {
            r.unknown_keys(s, &SOLVER_KEYS, place, "`solver`")?;
            settings.ccfl = r
                .number(s, "Ccfl", place, "`solver`")?
                .unwrap_or(settings.ccfl);
            settings.cycles = r
                .count(s, "cycles", place, "`solver`")?
                .unwrap_or(settings.cycles);
            settings.jump = r
                .count(s, "jump", place, "`solver`")?
                .unwrap_or(settings.jump);
            settings.convergence_tolerance = r
                .number(s, "convergence_tolerance", place, "`solver`")?
                .unwrap_or(settings.convergence_tolerance);
        }
        let network = match top.get("network") {
            Some(Value::Sequence(s)) if !s.is_empty() => s,
            _ => {
                return Err(r.error(
                    r.lines.line(Place::Top, "network"),
                    "the model has no `network` list of vessels".into(),
                ));
            }
        };
        let mut vessels = Vec::with_capacity(network.len());
        for (i, v) in network.iter().enumerate() {
            let vessel = r.vessel(i, v)?;
            if let Some(other) = vessels
                .iter()
                .find(|o: &&OpenBfVessel| o.label == vessel.label)
            {
                return Err(r.error(
                    vessel.line,
                    format!(
                        "the label `{}` is used twice (also line {})",
                        vessel.label, other.line
                    ),
                ));
            }
            vessels.push(vessel);
        }
        let inlet_name = r
            .text(top, "inlet_file")
            .unwrap_or_else(|| format!("{project_name}_inlet.dat"));
        let dir = path.parent().unwrap_or(Path::new("."));
        let inlet_file = dir.join(&inlet_name);
        let mut model = Self {
            path: path.to_path_buf(),
            project_name,
            inlet_file,
            inflow: None,
            density,
            viscosity,
            solver: settings,
            vessels,
            warnings: Vec::new(),
        };
        let topology = model.topology()?;
        if topology.boundary_ends().any(|e| e.side == Side::Left) {
            model.inflow = Some(r.inflow(&model.inlet_file.clone())?);
        }
        model.warnings = r.warnings;
        Ok(model)
    }

    /// The topology from the vessels' nodes.
    pub fn topology(&self) -> Result<Topology, Error> {
        let nodes: Vec<(usize, usize)> = self
            .vessels
            .iter()
            .map(|v| (v.start_node, v.end_node))
            .collect();
        Topology::from_nodes(&nodes)
    }

    /// The model of vessel `v` (see the [module docs](self)).
    pub fn vessel_model(
        &self,
        v: &OpenBfVessel,
        options: &OpenBfOptions,
    ) -> Result<OpenBfVesselModel, Error> {
        let in_vessel = |e: Error| Error::InVessel {
            vessel: v.label.clone(),
            index: None,
            source: Box::new(e),
        };
        let geometry = LinearTaper::new(v.length, v.inlet_radius, v.outlet_radius)
            .map_err(|e| in_vessel(e.into()))?;
        let wall = match v.wall_thickness {
            Some(h0) => {
                SqrtAreaWall::thin_shell_local(h0, v.young_modulus, 0.5, v.external_pressure)
            }
            None => SqrtAreaWall::thin_shell_empirical_thickness(
                v.young_modulus,
                0.5,
                v.external_pressure,
            ),
        }
        .map_err(|e| in_vessel(e.into()))?;
        let mut closure =
            PowerLawProfile::from_gamma(v.gamma_profile).map_err(|e| in_vessel(e.into()))?;
        if options.momentum == Momentum::OpenBf {
            closure = closure
                .with_momentum_coefficient(1.0)
                .map_err(|e| in_vessel(e.into()))?;
        }
        let fluid = Fluid::with_dynamic_viscosity(self.density, self.viscosity)?;
        let vessel = Vessel::new(geometry, wall, closure, fluid).map_err(in_vessel)?;
        Ok(options.model.build(vessel))
    }

    /// The outlet condition of vessel `v` from its `R1`, `R2`, `Cc`, `Rt`
    /// (see the [module docs](self)).
    fn outlet(
        &self,
        v: &OpenBfVessel,
        model: &OpenBfVesselModel,
    ) -> Result<Box<dyn crate::numerics::ends::EndCondition<f64, OpenBfVesselModel>>, Error> {
        let bad = |reason: String| Error::InvalidInput {
            path: self.path.display().to_string(),
            line: v.line,
            reason: format!("outlet of vessel `{}`: {reason}", v.label),
        };
        let p = model.point(model.length());
        let a0 = model.reference_area(&p);
        let c0 = model.eigenvalues(&State::new(a0, 0.0), &p)[1];
        let z0 = self.density * c0 / a0;
        let keys = [("R1", v.r1), ("R2", v.r2), ("Cc", v.compliance)];
        if let Some((key, x)) = keys
            .iter()
            .find_map(|&(k, x)| x.filter(|&x| x < 0.0).map(|x| (k, x)))
        {
            return Err(bad(format!(
                "`{key}` = {x:e} is negative (resistances and compliances are >= 0)"
            )));
        }
        let resistances = v.r1.is_some() || v.r2.is_some();
        if v.reflection.is_some() && (resistances || v.compliance.is_some()) {
            return Err(bad(
                "`Rt` and Windkessel keys (`R1`, `R2`, `Cc`) are both given: give one kind \
                 of outlet"
                    .into(),
            ));
        }
        // openBF takes R2 = 0 as R2 absent
        let (mut r1, mut r2) = (v.r1.unwrap_or(0.0), v.r2.unwrap_or(0.0));
        if v.impedance_matching {
            let total = r1 + r2;
            r1 = z0;
            r2 = total - z0;
        }
        let venous = v.outflow_pressure;
        if let Some(compliance) = v.compliance {
            if compliance == 0.0 {
                return Err(bad(
                    "`Cc` = 0: a Windkessel needs a positive compliance (leave `Cc` out for \
                     a resistance outlet)"
                        .into(),
                ));
            }
            if r1 == 0.0 && r2 == 0.0 {
                return Err(bad(
                    "`Cc` is given without a resistance: a Windkessel needs `R1` > 0 (the \
                     total, split at Z0) or `R2` > 0"
                        .into(),
                ));
            }
            if r2 == 0.0 {
                // R1 is the total resistance: Z0 in series with R1 - Z0
                if r1 <= z0 {
                    return Err(bad(format!(
                        "`R1` = {r1:e} without `R2` is the total resistance, split into \
                         Z0 = {z0:e} Pa s/m³ and R1 - Z0, which is not positive"
                    )));
                }
                r2 = r1 - z0;
                r1 = z0;
            }
            if r2 <= 0.0 {
                // inlet_impedance_matching takes Z0 off the total
                return Err(bad(format!(
                    "the distal resistance R2 = {r2:e} is not positive (the total resistance \
                     less Z0 = {z0:e} Pa s/m³)"
                )));
            }
            return Ok(Box::new(
                ThreeElementWindkessel::new(r1, r2, compliance, venous)
                    .map_err(|e| bad(e.to_string()))?,
            ));
        }
        if r1 + r2 > 0.0 {
            return Ok(Box::new(
                Resistance::new(r1 + r2, venous).map_err(|e| bad(e.to_string()))?,
            ));
        }
        if resistances {
            return Err(bad(
                "`R1` and `R2` are 0: a resistance outlet needs a positive resistance (`Rt: 0` \
                 is the absorbing outlet)"
                    .into(),
            ));
        }
        if let Some(rt) = v.reflection {
            return Ok(Box::new(
                BoundaryCondition::reflection(rt).map_err(|e| bad(e.to_string()))?,
            ));
        }
        Err(bad(
            "no outlet keys: give `Rt` (a reflection coefficient), `R1` and `Cc` (R1 the \
             total resistance, split at Z0) or `R1`, `R2` and `Cc` (three elements)"
                .into(),
        ))
    }

    /// Drives `network` (built from this model) to the steady state at the
    /// inflow's mean, Windkessel capacitors charged, and restores the
    /// periodic inflow: the start of a periodic run that needs fewer cycles
    /// than one from rest (see [`NetworkSolver::settle_with`]).
    pub fn settle(
        &self,
        network: &mut NetworkSolver<f64, OpenBfVesselModel>,
        newton: &SteadySolver,
    ) -> Result<NewtonReport, Error> {
        let inflow = self
            .inflow
            .as_ref()
            .ok_or_else(|| Error::Configuration("the model has no inflow".into()))?;
        let mean = BoundaryCondition::flow(inflow.mean());
        let inlets: Vec<_> = network
            .topology()
            .boundary_ends()
            .filter(|e| e.side == Side::Left)
            .map(|e| (e.vessel, Side::Left, Box::new(mean.clone()) as End<f64, _>))
            .collect();
        network.settle_with(newton, inlets)
    }

    /// A network builder of the model: one vessel per entry (named by its
    /// label), the inflow at every boundary inlet, the outlets of the
    /// module docs, junctions at shared nodes.
    pub fn network(
        &self,
        options: &OpenBfOptions,
    ) -> Result<NetworkBuilder<f64, OpenBfVesselModel>, Error> {
        if !(options.element_length > 0.0 && options.element_length.is_finite()) {
            return Err(crate::ParameterError::new(
                "element_length",
                options.element_length,
                "a positive element length in metres",
            )
            .into());
        }
        let topology = self.topology()?;
        let mut net = NetworkBuilder::new();
        net.coupling(JunctionCoupling {
            continuity: options.continuity,
            ..Default::default()
        });
        net.cfl(options.cfl);
        net.limits(options.limits);
        for (i, v) in self.vessels.iter().enumerate() {
            let model = self.vessel_model(v, options).map_err(|e| match e {
                Error::InVessel { vessel, source, .. } => Error::InVessel {
                    vessel,
                    index: Some(i),
                    source,
                },
                e => e,
            })?;
            let count = (v.length / options.element_length).ceil().max(1.0);
            options
                .limits
                .check_elements(v.length, count)
                .map_err(|e| Error::InVessel {
                    vessel: v.label.clone(),
                    index: Some(i),
                    source: Box::new(e),
                })?;
            let elements = count as usize;
            let outlet = if topology.role(VesselEnd::outlet(i)) == crate::network::EndRole::Boundary
            {
                Some(self.outlet(v, &model)?)
            } else {
                None
            };
            let mut b = SolverBuilder::new(model)
                .elements(elements)
                .degree(options.degree);
            if v.initial_flow != 0.0 {
                b = b.initial_condition(crate::solver::InitialCondition::UniformFlow(
                    v.initial_flow,
                ));
            }
            if topology.role(VesselEnd::inlet(i)) == crate::network::EndRole::Boundary {
                let inflow = self.inflow.clone().ok_or_else(|| {
                    Error::Configuration(format!(
                        "vessel `{}` is an inlet but the model has no inflow",
                        v.label
                    ))
                })?;
                b = b.inlet(BoundaryCondition::flow(inflow));
            }
            if let Some(o) = outlet {
                b = b.outlet(o);
            }
            net.add_vessel(v.label.clone(), b);
        }
        for ends in topology.junctions() {
            net.join(ends.iter().copied());
        }
        Ok(net)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_found_on_their_lines() {
        let text = "project_name: x\nblood:\n  rho: 1\n  mu: 2\nnetwork:\n  - label: a\n    sn: 1\n    gamma profile: 9\n  - label: b\n    gamma profile: 3\n";
        let l = Lines { text };
        assert_eq!(l.line(Place::Top, "project_name"), 1);
        assert_eq!(l.line(Place::Section("blood"), "mu"), 4);
        assert_eq!(l.line(Place::Vessel(0), "gamma profile"), 8);
        assert_eq!(l.line(Place::Vessel(1), "gamma profile"), 10);
        assert_eq!(l.line(Place::Vessel(1), "label"), 9);
        assert_eq!(l.vessel_line(1), 9);
        assert_eq!(
            suggestion("gamma profile", &VESSEL_KEYS),
            Some("gamma_profile")
        );
    }
}
