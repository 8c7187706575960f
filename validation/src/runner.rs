//! Runs the bundled validation cases and reports every value next to its published reference
//! (or null where held out) and source, as `icada validate` prints it.

use icada_preprocessor::{compile::parse_kind, overrides::Overrides};
use icada_samples::{cases, cases_dir, Case, Run};
use icada_solver::elements::Formulation;
use icada_solver::material::Plane;
use serde::Serialize;

use crate::measure::Measurements;

#[derive(Debug, Clone, Serialize)]
pub struct ResultReport {
    /// Table 14 name: the formulation, or HOEL for the higher-order element (absent for
    /// rigid-body cases).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formulation: Option<String>,
    pub element: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plane: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Mode number, for modal results.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode: Option<usize>,
    /// Time of the value (s), for histories.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// Computed value (null when the solve failed; see `error`).
    pub value: Option<f64>,
    pub reference: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_error: Option<f64>,
    /// The relative tolerance the case holds the value to, and whether it does (null
    /// without a reference or a tolerance; false when the solve failed).
    pub tolerance: Option<f64>,
    pub passed: Option<bool>,
    pub source: String,
    pub iterations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    pub case: String,
    pub sample: String,
    pub quantity: String,
    pub unit: String,
    pub results: Vec<ResultReport>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ValidationReport {
    pub cases: Vec<CaseReport>,
}

impl ValidationReport {
    /// Results outside their tolerance or whose solve failed.
    pub fn failures(&self) -> usize {
        self.cases
            .iter()
            .flat_map(|c| &c.results)
            .filter(|r| r.passed == Some(false))
            .count()
    }
}

/// Names of all cases (without building them).
pub fn case_names() -> Vec<&'static str> {
    icada_samples::CASE_NAMES.to_vec()
}

/// Runs one solve of a case.
pub fn run_one(case: &Case, run: &Run) -> ResultReport {
    run_with(&mut Measurements::default(), case, run)
}

/// Runs one solve of a case, sharing what `measurements` has computed before.
fn run_with(measurements: &mut Measurements, case: &Case, run: &Run) -> ResultReport {
    let kind = run
        .element
        .map(|e| parse_kind(e).expect("case names a known element"));
    let formulation = Formulation::parse(run.formulation).expect("case names a known formulation");
    let plane = run.plane.map(|p| {
        if p == "strain" {
            Plane::Strain
        } else {
            Plane::Stress
        }
    });
    let overrides = Overrides {
        kind,
        elements: run.elements,
        mesh: run.mesh,
        formulation: Some(formulation),
        plane,
    };
    let path = cases_dir().join(run.sample.unwrap_or(case.sample));
    let label = match kind {
        Some(k) if k.name() == "beam2d-hoel" => "HOEL".to_string(),
        _ => formulation.name().to_string(),
    };
    let outcome = measurements.measure(&path, &overrides, case.probe, &run.measure);
    let (value, iterations, error, element) = match outcome {
        Ok(m) => (Some(m.value), m.iterations, None, m.element),
        Err(e) => (
            None,
            None,
            Some(e.to_string()),
            kind.map(|k| k.name().to_string()).unwrap_or_default(),
        ),
    };
    let relative_error = match (value, run.reference) {
        (Some(v), Some(r)) if r != 0.0 => Some(((v - r) / r).abs()),
        (Some(v), Some(_)) => Some(v.abs()),
        _ => None,
    };
    ResultReport {
        formulation: (element != "rigid" && element != "ffr-beam").then_some(label),
        element,
        plane: run.plane.map(str::to_string),
        elements: run.elements,
        mesh: run.mesh.map(|[a, b]| format!("{a}x{b}")),
        quantity: run.quantity.map(str::to_string),
        mode: match run.measure {
            icada_samples::Measure::ModeFrequency { index }
            | icada_samples::Measure::FrameFrequency { index, .. }
            | icada_samples::Measure::FfrFrequency { index } => Some(index),
            _ => None,
        },
        t: run.time,
        value,
        reference: run.reference,
        relative_error,
        tolerance: run.tolerance,
        passed: match (&error, relative_error, run.tolerance) {
            (Some(_), _, _) => Some(false),
            (None, Some(rel), Some(tol)) => Some(rel <= tol),
            _ => None,
        },
        source: run.source.to_string(),
        iterations,
        error,
    }
}

/// A case name that is not among the bundled cases.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown validation case `{name}` (known: {known})")]
pub struct UnknownCase {
    pub name: String,
    pub known: String,
}

/// Runs the named cases (all when empty). Unknown names are an error.
pub fn validate(names: &[String]) -> Result<ValidationReport, UnknownCase> {
    let all = cases();
    if let Some(n) = names
        .iter()
        .find(|n| !all.iter().any(|c| c.name == n.as_str()))
    {
        return Err(UnknownCase {
            name: n.clone(),
            known: case_names().join(", "),
        });
    }
    let mut measurements = Measurements::default();
    let mut reports = Vec::new();
    for case in all
        .iter()
        .filter(|c| names.is_empty() || names.iter().any(|n| n == c.name))
    {
        let results = case
            .runs
            .iter()
            .map(|r| run_with(&mut measurements, case, r))
            .collect();
        reports.push(CaseReport {
            case: case.name.to_string(),
            sample: cases_dir().join(case.sample).display().to_string(),
            quantity: case.quantity.to_string(),
            unit: case.unit.to_string(),
            results,
        });
    }
    Ok(ValidationReport { cases: reports })
}
