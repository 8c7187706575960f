//! `icada static`: build a model file, solve its static equilibrium, report the probes.

use icada_formats::model_file::read_model;
use icada_preprocessor::structural::{build_structural, BuiltModel, Overrides};
use icada_solver::statics::{solve_static, StaticSolution};
use serde::Serialize;
use std::path::Path;

/// A probe's reference and current position and their difference.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeReport {
    pub name: String,
    /// Position in the deformed configuration (m).
    pub position: Vec<f64>,
    /// Position in the reference configuration (m).
    pub reference: Vec<f64>,
    /// position − reference (m).
    pub displacement: Vec<f64>,
}

/// The JSON summary of `icada static --json`.
#[derive(Debug, Clone, Serialize)]
pub struct StaticReport {
    pub model: String,
    pub converged: bool,
    pub load_steps: usize,
    pub iterations: usize,
    pub coordinates: usize,
    pub free_coordinates: usize,
    pub elements: usize,
    pub probes: Vec<ProbeReport>,
}

/// Reads, builds and solves a model file.
pub fn solve_file(
    path: &Path,
    overrides: &Overrides,
) -> anyhow::Result<(BuiltModel, StaticSolution)> {
    let built = if icada_formats::package::is_package(path) {
        crate::package_io::load(path, overrides)?.structural
    } else {
        build_structural(&read_model(path)?, overrides)?
    };
    let solution = solve_static(&built.model, &built.settings)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok((built, solution))
}

/// Probe reports of a solution.
pub fn probes(built: &BuiltModel, solution: &StaticSolution) -> Vec<ProbeReport> {
    let m = &built.model;
    m.probes
        .iter()
        .map(|p| {
            let position = m.probe_position(p, &solution.p);
            let reference = m.probe_position(p, &m.reference);
            let displacement = position
                .iter()
                .zip(&reference)
                .map(|(a, b)| a - b)
                .collect();
            ProbeReport {
                name: p.name.clone(),
                position,
                reference,
                displacement,
            }
        })
        .collect()
}

/// The full report of one solve.
pub fn report(built: &BuiltModel, solution: &StaticSolution) -> StaticReport {
    let m = &built.model;
    StaticReport {
        model: m.name.clone(),
        converged: true,
        load_steps: solution.steps.len(),
        iterations: solution.iterations,
        coordinates: m.coordinate_count(),
        free_coordinates: m.fixed.iter().filter(|f| !**f).count(),
        elements: m.elements.len(),
        probes: probes(built, solution),
    }
}
