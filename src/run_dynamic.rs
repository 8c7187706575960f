//! `icada run`: implicit dynamics of a model file, with a JSON summary and a CSV history.

use icada_formats::model_file::read_model;
use icada_preprocessor::multibody_build::{build_system, BuiltSystem};
use icada_preprocessor::structural::Overrides;
use icada_solver::dynamics::{DynamicSettings, DynamicSolution};
use icada_solver::multibody::integrator::solve_system;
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
    /// Final rigid-body poses: position (m) and Euler parameters.
    pub final_bodies: Vec<FinalBody>,
    pub max_kinetic_energy: f64,
    /// max |E(t) − E(0)| / max(|E(0)|, max T) for E = T + U + V − W (when U exists).
    pub energy_drift: Option<f64>,
    pub max_position_violation: f64,
    pub max_velocity_violation: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FinalBody {
    pub name: String,
    pub position: Vec<f64>,
    pub euler_parameters: Vec<f64>,
}

/// Relative drift of the mechanical energy T + U + V − W over the samples.
pub fn energy_drift(sol: &DynamicSolution) -> Option<f64> {
    let energies: Option<Vec<f64>> = sol
        .samples
        .iter()
        .map(|s| {
            s.strain_energy
                .map(|u| s.kinetic_energy + u + s.potential_energy - s.external_work)
        })
        .collect();
    let energies = energies?;
    let e0 = energies[0];
    let scale = sol
        .samples
        .iter()
        .map(|s| s.kinetic_energy)
        .fold(e0.abs(), f64::max)
        .max(f64::MIN_POSITIVE);
    Some(energies.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / scale)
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
) -> anyhow::Result<(BuiltSystem, DynamicSettings, DynamicSolution, f64)> {
    let loaded = read_model(path)?;
    let built = build_system(&loaded, overrides)?;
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
    let solution = solve_system(&built.system, &settings)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok((built, settings, solution, start.elapsed().as_secs_f64()))
}

pub fn report(
    built: &BuiltSystem,
    settings: &DynamicSettings,
    sol: &DynamicSolution,
    wall: f64,
) -> RunReport {
    let last = sol.samples.last().expect("at least the initial sample");
    let model = &built.system.structural;
    RunReport {
        model: model.name.clone(),
        t_end: settings.t_end,
        step: settings.step,
        alpha: settings.alpha,
        steps: sol.steps,
        newton_iterations: sol.newton_iterations,
        jacobian_evaluations: sol.jacobian_evaluations,
        step_halvings: sol.step_halvings,
        wall_time_s: wall,
        final_probes: model
            .probes
            .iter()
            .zip(&last.probes)
            .map(|(p, r)| FinalProbe {
                name: p.name.clone(),
                position: r.clone(),
            })
            .collect(),
        final_bodies: built
            .system
            .bodies
            .iter()
            .zip(&last.bodies)
            .map(|(b, q)| FinalBody {
                name: b.name.clone(),
                position: q[..3].to_vec(),
                euler_parameters: q[3..].to_vec(),
            })
            .collect(),
        max_kinetic_energy: sol
            .samples
            .iter()
            .map(|s| s.kinetic_energy)
            .fold(0.0, f64::max),
        energy_drift: energy_drift(sol),
        max_position_violation: sol.max_position_violation,
        max_velocity_violation: sol.max_velocity_violation,
    }
}

/// CSV history: t, kinetic and strain energy, external work, then x/y/z of every probe.
pub fn csv(built: &BuiltSystem, sol: &DynamicSolution) -> String {
    let model = &built.system.structural;
    let d = model.dimension;
    let mut out = String::from("t,kinetic_energy,strain_energy,potential_energy,external_work,position_violation,velocity_violation");
    for p in &model.probes {
        for c in ["x", "y", "z"].iter().take(d) {
            out.push_str(&format!(",{}_{c}", p.name));
        }
    }
    for b in &built.system.bodies {
        for c in ["x", "y", "z", "e0", "e1", "e2", "e3"] {
            out.push_str(&format!(",{}_{c}", b.name));
        }
    }
    out.push('\n');
    for s in &sol.samples {
        let u = s
            .strain_energy
            .map_or(String::new(), |u| format!("{u:.9e}"));
        out.push_str(&format!(
            "{:.9e},{:.9e},{u},{:.9e},{:.9e},{:.3e},{:.3e}",
            s.t,
            s.kinetic_energy,
            s.potential_energy,
            s.external_work,
            s.position_violation,
            s.velocity_violation
        ));
        for x in s.probes.iter().chain(&s.bodies).flatten() {
            out.push_str(&format!(",{x:.12e}"));
        }
        out.push('\n');
    }
    out
}
