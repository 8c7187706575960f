//! `icada run`: implicit dynamics of a model file, with a JSON summary and a CSV history.

use icada_formats::model_file::read_model;
use icada_preprocessor::structural::{build_structural, BuiltModel, Overrides};
use icada_solver::dynamics::{solve_dynamic, DynamicSettings, DynamicSolution};
use serde::Serialize;
use std::path::Path;

/// Summary printed by `icada run --json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub model: String,
    pub t_end: f64,
    pub step: f64,
    pub alpha: f64,
    pub steps: usize,
    pub newton_iterations: usize,
    pub jacobian_evaluations: usize,
    pub step_halvings: usize,
    pub wall_time_s: f64,
    /// Final probe positions (m).
    pub final_probes: Vec<FinalProbe>,
    pub max_kinetic_energy: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FinalProbe {
    pub name: String,
    pub position: Vec<f64>,
}

/// Reads, builds and integrates a model file; `t_end`/`dt` override its `[dynamics]`.
pub fn run_file(
    path: &Path,
    overrides: &Overrides,
    t_end: Option<f64>,
    dt: Option<f64>,
) -> anyhow::Result<(BuiltModel, DynamicSettings, DynamicSolution, f64)> {
    let loaded = read_model(path)?;
    let built = build_structural(&loaded, overrides)?;
    let mut settings = built.dynamics.clone().unwrap_or_default();
    if built.dynamics.is_none() && (t_end.is_none() || dt.is_none()) {
        anyhow::bail!(
            "{}: no [dynamics] table; give --t-end and --dt",
            path.display()
        );
    }
    if let Some(t) = t_end {
        anyhow::ensure!(
            t > 0.0 && t.is_finite(),
            "--t-end must be after the start (0 s), got {t}"
        );
        settings.t_end = t;
    }
    if let Some(h) = dt {
        anyhow::ensure!(h > 0.0 && h.is_finite(), "--dt must be positive, got {h}");
        settings.step = h;
    }
    let start = std::time::Instant::now();
    let solution = solve_dynamic(&built.model, &settings)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok((built, settings, solution, start.elapsed().as_secs_f64()))
}

pub fn report(
    built: &BuiltModel,
    settings: &DynamicSettings,
    sol: &DynamicSolution,
    wall: f64,
) -> RunReport {
    let last = sol.samples.last().expect("at least the initial sample");
    RunReport {
        model: built.model.name.clone(),
        t_end: settings.t_end,
        step: settings.step,
        alpha: settings.alpha,
        steps: sol.steps,
        newton_iterations: sol.newton_iterations,
        jacobian_evaluations: sol.jacobian_evaluations,
        step_halvings: sol.step_halvings,
        wall_time_s: wall,
        final_probes: built
            .model
            .probes
            .iter()
            .zip(&last.probes)
            .map(|(p, r)| FinalProbe {
                name: p.name.clone(),
                position: r.clone(),
            })
            .collect(),
        max_kinetic_energy: sol
            .samples
            .iter()
            .map(|s| s.kinetic_energy)
            .fold(0.0, f64::max),
    }
}

/// CSV history: t, kinetic and strain energy, external work, then x/y/z of every probe.
pub fn csv(built: &BuiltModel, sol: &DynamicSolution) -> String {
    let d = built.model.dimension;
    let mut out = String::from("t,kinetic_energy,strain_energy,external_work");
    for p in &built.model.probes {
        for c in ["x", "y", "z"].iter().take(d) {
            out.push_str(&format!(",{}_{c}", p.name));
        }
    }
    out.push('\n');
    for s in &sol.samples {
        let u = s
            .strain_energy
            .map_or(String::new(), |u| format!("{u:.9e}"));
        out.push_str(&format!(
            "{:.9e},{:.9e},{u},{:.9e}",
            s.t, s.kinetic_energy, s.external_work
        ));
        for p in &s.probes {
            for x in p {
                out.push_str(&format!(",{x:.12e}"));
            }
        }
        out.push('\n');
    }
    out
}
