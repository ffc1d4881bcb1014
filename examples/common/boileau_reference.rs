//! Comparison with the 3D references of the Boileau et al. (2015) benchmark
//! (Xiao, Alastruey and Figueroa's 3D FSI solutions, from the paper's CC0
//! data supplement, doi:10.6084/m9.figshare.1586944): the paper's error
//! measures (its Eqs. 10-13), the time alignment that reproduces its
//! tables, and the six 1D codes' published errors (Tables IV, VI, VIII).
//! Shared by `examples/boileau.rs` and `tests/networks/boileau.rs`.
//!
//! A reference file has one row per ms over one cycle: t [s], P [kPa],
//! Q [ml/s], dr [mm] and, for single vessels, dP [kPa]. The 3D cycle's time
//! τ corresponds to the 1D time k T + φ + τ with the inflow started at
//! t = 0; the last cycle k that a record holds whole is compared.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use bloodflow1d::solver::TimeSeries;

/// A quantity of the benchmark's tables, in the files' units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity3d {
    /// Pressure, kPa.
    P,
    /// Flow, ml/s.
    Q,
    /// Radius change from the diastolic radius, mm.
    Dr,
    /// Pressure difference inlet - outlet of the vessel, kPa.
    Dp,
}

impl Quantity3d {
    pub const ALL: [Quantity3d; 4] = [Self::P, Self::Q, Self::Dr, Self::Dp];

    pub fn name(self) -> &'static str {
        match self {
            Self::P => "P",
            Self::Q => "Q",
            Self::Dr => "dr",
            Self::Dp => "dP",
        }
    }

    /// The column in a reference file.
    pub fn column(self) -> usize {
        match self {
            Self::P => 1,
            Self::Q => 2,
            Self::Dr => 3,
            Self::Dp => 4,
        }
    }
}

/// The four error measures, in the order of the tables.
pub const MEASURES: [&str; 4] = ["RMS", "MAX", "SYS", "DIAS"];

/// The names of the six codes, in the order of the tables.
pub const CODES: [&str; 6] = ["DCG", "LCG", "FEM", "FVM", "McC", "STM"];

/// One measuring site of a case.
#[derive(Debug, Clone, Copy)]
pub struct Site {
    /// The suffix of the example's columns and `E_` lines ("" for the
    /// midpoint of a single vessel).
    pub name: &'static str,
    /// The reference files' stem after `3D`/`FVM` ("" or `_aorta_mid`).
    pub file_suffix: &'static str,
    pub quantities: &'static [Quantity3d],
}

/// A case of the benchmark with its 3D reference.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    pub case: &'static str,
    /// Cardiac period T, s.
    pub period: f64,
    /// The alignment φ, s.
    pub phase: f64,
    pub sites: &'static [Site],
}

const SINGLE: &[Quantity3d] = &Quantity3d::ALL;
const NETWORK: &[Quantity3d] = &[Quantity3d::P, Quantity3d::Q, Quantity3d::Dr];

pub const CCA: Reference = Reference {
    case: "cca",
    period: 1.1,
    phase: 0.056,
    sites: &[Site {
        name: "",
        file_suffix: "",
        quantities: SINGLE,
    }],
};

pub const UTA: Reference = Reference {
    case: "uta",
    period: 0.955,
    phase: 0.002,
    sites: &[Site {
        name: "",
        file_suffix: "",
        quantities: SINGLE,
    }],
};

pub const IBIF: Reference = Reference {
    case: "ibif",
    period: 1.1,
    phase: 0.001,
    sites: &[
        Site {
            name: "aorta_mid",
            file_suffix: "_aorta_mid",
            quantities: NETWORK,
        },
        Site {
            name: "aorta_end",
            file_suffix: "_aorta_end",
            quantities: NETWORK,
        },
        Site {
            name: "iliac_mid",
            file_suffix: "_iliac_mid",
            quantities: NETWORK,
        },
    ],
};

impl Reference {
    pub fn by_name(name: &str) -> Option<Reference> {
        [CCA, UTA, IBIF].into_iter().find(|r| r.case == name)
    }

    /// The 3D reference of `site`: its rows.
    pub fn read_3d(&self, dir: &Path, site: &Site) -> Result<Vec<Vec<f64>>, String> {
        read_table(&self.file(dir, "3D", site))
    }

    /// The benchmark's FVM results at `site`: their rows (absolute time).
    pub fn read_fvm(&self, dir: &Path, site: &Site) -> Result<Vec<Vec<f64>>, String> {
        read_table(&self.file(dir, "FVM", site))
    }

    fn file(&self, dir: &Path, code: &str, site: &Site) -> PathBuf {
        dir.join(self.case)
            .join(format!("{code}{}.txt", site.file_suffix))
    }
}

/// The six codes' published errors (the paper's Tables IV, VI and VIII),
/// per cent, transcribed in `tests/data/boileau2015/published_errors.csv`:
/// one row per case, site ("" for a single vessel's midpoint), measure and
/// quantity, the codes in the order of [`CODES`].
pub struct PublishedErrors {
    rows: Vec<(String, String, usize, Quantity3d, [f64; 6])>,
}

impl PublishedErrors {
    pub const FILE: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/boileau2015/published_errors.csv"
    );

    pub fn read() -> Result<Self, String> {
        let path = Path::new(Self::FILE);
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let header = format!("case,site,measure,quantity,{}", CODES.join(","));
        if text.lines().next() != Some(header.as_str()) {
            return Err(format!(
                "{}: the first line is not `{header}`",
                path.display()
            ));
        }
        let mut rows = Vec::new();
        for (i, line) in text.lines().enumerate().skip(1) {
            let at = |what: &str| format!("{}:{}: {what}", path.display(), i + 1);
            let fields: Vec<&str> = line.split(',').collect();
            let [case, site, measure, quantity, values @ ..] = fields.as_slice() else {
                return Err(at("fewer than four fields"));
            };
            let measure = MEASURES
                .iter()
                .position(|m| m == measure)
                .ok_or_else(|| at(&format!("unknown measure `{measure}`")))?;
            let quantity = Quantity3d::ALL
                .into_iter()
                .find(|q| q.name() == *quantity)
                .ok_or_else(|| at(&format!("unknown quantity `{quantity}`")))?;
            let values: Vec<f64> = values
                .iter()
                .map(|v| v.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| at(&e.to_string()))?;
            let values = <[f64; 6]>::try_from(values)
                .map_err(|v| at(&format!("{} codes, not {}", v.len(), CODES.len())))?;
            rows.push((
                case.to_string(),
                site.to_string(),
                measure,
                quantity,
                values,
            ));
        }
        Ok(Self { rows })
    }

    /// The six codes' values for `measure` (an index into [`MEASURES`]) of
    /// `quantity` at `site` of `case`.
    pub fn get(
        &self,
        case: &str,
        site: &str,
        measure: usize,
        quantity: Quantity3d,
    ) -> Result<[f64; 6], String> {
        self.rows
            .iter()
            .find(|r| r.0 == case && r.1 == site && r.2 == measure && r.3 == quantity)
            .map(|r| r.4)
            .ok_or_else(|| {
                format!(
                    "{}: no row for {case} {site} {} {}",
                    Self::FILE,
                    MEASURES[measure],
                    quantity.name()
                )
            })
    }
}

/// Where the reference data are: `../shared/benchmarks/boileau2015` beside
/// the crate when present, else the copy in `tests/data/boileau2015`.
pub fn default_dir() -> Option<PathBuf> {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    [
        crate_dir.join("../shared/benchmarks/boileau2015"),
        crate_dir.join("tests/data/boileau2015"),
    ]
    .into_iter()
    .find(|d| d.join("cca/3D.txt").is_file())
}

/// A whitespace-separated table of numbers, one row per line.
pub fn read_table(path: &Path) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row = line
            .split_whitespace()
            .map(|v| v.parse::<f64>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))?;
        if rows
            .first()
            .is_some_and(|r: &Vec<f64>| r.len() != row.len())
        {
            return Err(format!(
                "{}:{}: {} columns, the first row has {}",
                path.display(),
                i + 1,
                row.len(),
                rows[0].len()
            ));
        }
        rows.push(row);
    }
    if rows.len() < 2 {
        return Err(format!("{}: fewer than two rows", path.display()));
    }
    Ok(rows)
}

/// The column `j` of `rows`.
pub fn column(rows: &[Vec<f64>], j: usize) -> Vec<f64> {
    rows.iter().map(|r| r[j]).collect()
}

/// The start k T + φ of the last aligned cycle that the record `t`
/// (increasing) holds whole, for the reference times `tau`.
pub fn aligned_start(t: &[f64], period: f64, phase: f64, tau: &[f64]) -> Result<f64, String> {
    let (first, last) = (t[0], t[t.len() - 1]);
    let span = tau[tau.len() - 1];
    // the 1e-9 s slack: the files' times are printed in ms
    let k = ((last - phase - span + 1e-9) / period).floor();
    let start = k * period + phase;
    if k < 0.0 || start < first - 1e-9 {
        return Err(format!(
            "the record [{first}, {last}] s holds no whole cycle aligned at {phase} s + k {period} s"
        ));
    }
    Ok(start)
}

/// `y(t)` linearly interpolated at `s` (inside the record).
pub fn interpolate(t: &[f64], y: &[f64], s: f64) -> f64 {
    let i = t.partition_point(|&ti| ti <= s).clamp(1, t.len() - 1);
    let (t0, t1) = (t[i - 1], t[i]);
    let w = if t1 > t0 { (s - t0) / (t1 - t0) } else { 0.0 };
    y[i - 1] + w * (y[i] - y[i - 1])
}

/// The record `(t, y)` at the 3D reference's times `tau`, aligned.
pub fn aligned(
    t: &[f64],
    y: &[f64],
    period: f64,
    phase: f64,
    tau: &[f64],
) -> Result<Vec<f64>, String> {
    let start = aligned_start(t, period, phase, tau)?;
    Ok(tau.iter().map(|&s| interpolate(t, y, start + s)).collect())
}

/// The benchmark's four errors of `y` against `reference` (same points),
/// in per cent: RMS, MAX, SYS, DIAS (the paper's Eqs. 10-13). The
/// pressure is normalised by the reference pointwise (RMS, MAX) and by its
/// minimum (DIAS); the other quantities by the reference's maximum.
pub fn errors(quantity: Quantity3d, y: &[f64], reference: &[f64]) -> [f64; 4] {
    let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
    let min = |v: &[f64]| v.iter().cloned().fold(f64::MAX, f64::min);
    let (r_max, r_min) = (max(reference), min(reference));
    let pointwise = quantity == Quantity3d::P;
    let scale = |r: f64| if pointwise { r } else { r_max };
    let n = y.len() as f64;
    let mut sum = 0.0;
    let mut worst: f64 = 0.0;
    for (&yi, &ri) in y.iter().zip(reference) {
        let e = (yi - ri) / scale(ri);
        sum += e * e;
        worst = worst.max(e.abs());
    }
    let diastolic = if pointwise { r_min } else { r_max };
    [
        (sum / n).sqrt(),
        worst,
        (max(y) - r_max).abs() / r_max,
        (min(y) - r_min).abs() / diastolic,
    ]
    .map(|e| 100.0 * e)
}

/// One measure of one quantity at one site against the 3D reference.
#[derive(Debug, Clone)]
pub struct Line {
    /// `E_<RMS|MAX|SYS|DIAS>_<P|Q|dr|dP>[_<site>]`.
    pub key: String,
    pub measure: usize,
    pub quantity: Quantity3d,
    pub site: &'static str,
    /// Per cent.
    pub value: f64,
    /// The six codes' published values, per cent.
    pub published: [f64; 6],
}

impl Line {
    /// The largest of the six codes' published values.
    pub fn published_max(&self) -> f64 {
        self.published.iter().cloned().fold(f64::MIN, f64::max)
    }

    /// The smallest of the six codes' published values.
    pub fn published_min(&self) -> f64 {
        self.published.iter().cloned().fold(f64::MAX, f64::min)
    }
}

/// One quantity at one site over the aligned cycle.
#[derive(Debug, Clone)]
pub struct Aligned {
    pub site: &'static str,
    pub quantity: Quantity3d,
    /// `<q>` or `<q>_<site>`.
    pub label: String,
    /// The 3D cycle's times τ, s.
    pub tau: Vec<f64>,
    /// The 1D result at k T + φ + τ.
    pub ours: Vec<f64>,
    /// The 3D reference.
    pub reference: Vec<f64>,
    /// The benchmark's FVM code at k T + φ + τ, where its file is there.
    pub fvm: Option<Vec<f64>>,
}

/// The measures of a 1D result at every site of `reference`, and the
/// aligned cycles they were taken over: `series(site, quantity)` gives the
/// result's record (absolute time, the files' units).
pub fn compare(
    reference: &Reference,
    dir: &Path,
    mut series: impl FnMut(&Site, Quantity3d) -> (Vec<f64>, Vec<f64>),
) -> Result<(Vec<Line>, Vec<Aligned>), String> {
    let (period, phase) = (reference.period, reference.phase);
    let published = PublishedErrors::read()?;
    let mut lines = Vec::new();
    let mut cycles = Vec::new();
    for site in reference.sites {
        let rows = reference.read_3d(dir, site)?;
        let tau = column(&rows, 0);
        // the FVM's results are optional (they accompany the figures), but
        // a file that is there must be readable
        let fvm_file = reference.file(dir, "FVM", site);
        let fvm = match fvm_file.is_file() {
            true => Some(read_table(&fvm_file)?),
            false => None,
        };
        let suffix = if site.name.is_empty() {
            String::new()
        } else {
            format!("_{}", site.name)
        };
        for &q in site.quantities {
            let (t, y) = series(site, q);
            let ours = aligned(&t, &y, period, phase, &tau)?;
            let r = column(&rows, q.column());
            for (m, &value) in errors(q, &ours, &r).iter().enumerate() {
                lines.push(Line {
                    key: format!("E_{}_{}{suffix}", MEASURES[m], q.name()),
                    measure: m,
                    quantity: q,
                    site: site.name,
                    value,
                    published: published.get(reference.case, site.name, m, q)?,
                });
            }
            let fvm = match &fvm {
                Some(f) => Some(aligned(
                    &column(f, 0),
                    &column(f, q.column()),
                    period,
                    phase,
                    &tau,
                )?),
                None => None,
            };
            cycles.push(Aligned {
                site: site.name,
                quantity: q,
                label: format!("{}{suffix}", q.name()),
                tau: tau.clone(),
                ours,
                reference: r,
                fvm,
            });
        }
    }
    Ok((lines, cycles))
}

/// The benchmark's FVM results at every site through [`compare`]: these
/// reproduce the FVM column of the tables (a test of the measures and the
/// alignment, not of this crate's solver).
pub fn compare_fvm(reference: &Reference, dir: &Path) -> Result<Vec<Line>, String> {
    let mut fvm = Vec::new();
    for site in reference.sites {
        fvm.push(reference.read_fvm(dir, site)?);
    }
    let (lines, _) = compare(reference, dir, |site, q| {
        let k = reference
            .sites
            .iter()
            .position(|s| s.name == site.name)
            .expect("a site of the reference");
        (column(&fvm[k], 0), column(&fvm[k], q.column()))
    })?;
    Ok(lines)
}

/// A 1D result at named sites: the probes' records (SI units) and the
/// diastolic radius R_d of the vessel at each site (dr = R - R_d). A single
/// vessel's sites are `in`, `mid` and `out`; its reference is the midpoint.
pub struct SiteRecords<'a> {
    pub sites: &'a [&'a str],
    pub probes: &'a [TimeSeries<f64>],
    pub diastolic_radius: &'a [f64],
}

impl SiteRecords<'_> {
    /// The record of `quantity` at the reference's `site` ("" for a single
    /// vessel) in the reference files' units (kPa, ml/s, mm): (t, values).
    pub fn series(&self, site: &str, quantity: Quantity3d) -> (Vec<f64>, Vec<f64>) {
        let k = |name: &str| {
            self.sites
                .iter()
                .position(|s| *s == name)
                .unwrap_or_else(|| panic!("no site `{name}` in {:?}", self.sites))
        };
        let i = k(if site.is_empty() { "mid" } else { site });
        let probe = &self.probes[i];
        let values = match quantity {
            Quantity3d::P => probe.pressure.iter().map(|p| p * 1e-3).collect(),
            Quantity3d::Q => probe.flow.iter().map(|q| q * 1e6).collect(),
            Quantity3d::Dr => probe
                .area
                .iter()
                .map(|a| ((a / std::f64::consts::PI).sqrt() - self.diastolic_radius[i]) * 1e3)
                .collect(),
            Quantity3d::Dp => {
                let (inlet, outlet) = (&self.probes[k("in")], &self.probes[k("out")]);
                inlet
                    .pressure
                    .iter()
                    .zip(&outlet.pressure)
                    .map(|(a, b)| (a - b) * 1e-3)
                    .collect()
            }
        };
        (probe.t.clone(), values)
    }
}
