//! `icada static`: build a model file, solve its static equilibrium (one statics for
//! structures and multibody systems, [`icada_solver::statics`]), report probes, body poses,
//! joint reactions, spring loads and FFR probes.

use icada_preprocessor::overrides::Overrides;
use icada_preprocessor::package::Package;
use icada_solver::statics::{joint_reactions, StaticSolution};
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
    /// Multibody statics: the bodies' equilibrium poses (and FFR modal coordinates).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<crate::run_dynamic::FinalBody>,
    /// Multibody statics: each joint's force on its child end (world, N).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointReaction>,
    /// Multibody statics: each spring's tension (N) or moment (N m).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<SpringLoad>,
    /// Multibody statics: the FFR probes' position, deformation, axial and bending stresses.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ffr_probes: Vec<FfrProbeReport>,
    /// What each contact set carries at equilibrium.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<icada_solver::contact::ContactSummary>,
}

/// A spring's load at equilibrium.
#[derive(Debug, Clone, Serialize)]
pub struct SpringLoad {
    pub name: String,
    /// Tension (N, linear) or moment (N m, torsional).
    pub load: f64,
}

/// An FFR probe at equilibrium.
#[derive(Debug, Clone, Serialize)]
pub struct FfrProbeReport {
    pub body: String,
    pub probe: String,
    #[serde(flatten)]
    pub reading: icada_solver::multibody::ffr::ProbeReading,
}

/// A joint's reaction force at equilibrium.
#[derive(Debug, Clone, Serialize)]
pub struct JointReaction {
    pub name: String,
    /// Force on the child end (its parent end when the child is the ground), world (N).
    pub force: [f64; 3],
}

/// Reads, builds and solves a model file's structure.
pub fn solve_file(path: &Path, overrides: &Overrides) -> anyhow::Result<(Package, StaticSolution)> {
    let built = crate::package_io::open(path, overrides)?;
    let mut bar = crate::progress::Bar::new("load factor");
    let solution = icada_solver::statics::solve_static_with_progress(
        &built.model.system,
        &built.model.statics,
        &mut |factor| bar.set(factor, ""),
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    bar.finish();
    Ok((built, solution))
}

/// Probe reports of a solution.
pub fn probes(built: &Package, solution: &StaticSolution) -> Vec<ProbeReport> {
    let m = built.structure();
    m.probes
        .iter()
        .map(|p| {
            let position = m.probe_position(p, &solution.q[..m.coordinate_count()]);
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
pub fn report(built: &Package, solution: &StaticSolution) -> StaticReport {
    let m = built.structure();
    StaticReport {
        model: m.name.clone(),
        converged: true,
        load_steps: solution.steps.len(),
        iterations: solution.iterations,
        coordinates: solution.q.len(),
        free_coordinates: m.fixed.iter().filter(|f| !**f).count()
            + built.model.system.body_coordinate_count(),
        elements: m.elements.len(),
        probes: probes(built, solution),
        bodies: Vec::new(),
        joints: Vec::new(),
        springs: Vec::new(),
        ffr_probes: Vec::new(),
        contacts: Vec::new(),
    }
}

/// Solves a package or assembly file's static equilibrium and reports it (with the built
/// model); with `state`, also writes the solution there for `icada run --initial`.
pub fn solve_and_report(
    path: &Path,
    state: Option<&Path>,
) -> anyhow::Result<(StaticReport, Package)> {
    let (built, solution) = solve_file(path, &Overrides::default())?;
    if let Some(out) = state {
        icada_formats::state::StateFile::new(
            &built.model.system.structural.name,
            "static",
            solution.q.clone(),
            solution.lambda.clone(),
        )
        .write(out)?;
    }
    let mut out = report(&built, &solution);
    out.bodies = crate::run_dynamic::final_bodies(&built.model.system, &solution.q);
    out.joints = built
        .model
        .system
        .joints
        .iter()
        .zip(joint_reactions(
            &built.model.system,
            &solution.q,
            &solution.lambda,
        ))
        .map(|(j, force)| JointReaction {
            name: j.name.clone(),
            force,
        })
        .collect();
    let at_rest = vec![0.0; solution.q.len()];
    out.contacts = icada_solver::terms::contact::summaries_under(
        &built.model.system,
        &solution.q,
        &at_rest,
        icada_solver::multibody::system::Loading::Static(1.0),
    );
    out.springs = built
        .model
        .system
        .force_elements
        .iter()
        .map(|f| SpringLoad {
            name: f.name.clone(),
            load: f.load(&solution.q, &at_rest),
        })
        .collect();
    for (b, body) in built.model.system.bodies.iter().enumerate() {
        let Some(flex) = body.modal() else {
            continue;
        };
        let first = built.model.system.body_first(b);
        let q = &solution.q[first..first + body.coordinate_count()];
        for (k, p) in flex.probes.iter().enumerate() {
            out.ffr_probes.push(FfrProbeReport {
                body: body.name.clone(),
                probe: p.name.clone(),
                reading: flex.read_probe(k, q),
            });
        }
    }
    Ok((out, built))
}
