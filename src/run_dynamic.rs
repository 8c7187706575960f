//! `icada run`: implicit dynamics of a model file, with a JSON summary and a CSV history.

use icada_formats::run_channels::{
    write_run, BodyPose, ContactSetState, FfrProbeState, ProbeState, RunHeader, SampleRecord,
};
use icada_preprocessor::overrides::Overrides;
use icada_preprocessor::package::Package;
use icada_solver::dynamics::{DynamicSettings, DynamicSolution, RunEnd};
use icada_solver::multibody::integrator::integrate;
use serde::Serialize;
use std::path::Path;

/// Summary printed by `icada run --json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub model: String,
    /// `completed`, `interrupted` or `failed`; `reached` is the last sample's time.
    pub end: String,
    pub reached: f64,
    pub t_end: f64,
    pub step: f64,
    /// HHT α (= −α_f of the generalized-α scheme).
    pub alpha: f64,
    /// Inertia weight α_m (0 for HHT).
    pub alpha_m: f64,
    pub steps: usize,
    pub newton_iterations: usize,
    pub jacobian_evaluations: usize,
    pub step_halvings: usize,
    pub wall_time_s: f64,
    /// Where the integration's time went.
    pub profile: icada_solver::dynamics::RunProfile,
    /// Peak resident memory of the process (MB; Linux `VmHWM`, absent elsewhere).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_memory_mb: Option<f64>,
    /// Final probe positions (m).
    pub final_probes: Vec<FinalProbe>,
    /// Final rigid-body poses: position (m) and Euler parameters.
    pub final_bodies: Vec<FinalBody>,
    pub max_kinetic_energy: f64,
    /// Secular energy drift over the output samples (see [`EnergyStatistics`]).
    pub energy_drift: Option<f64>,
    /// Largest energy deviation over the output samples (see [`EnergyStatistics`]).
    pub energy_error_max: Option<f64>,
    pub max_position_violation: f64,
    pub max_velocity_violation: f64,
    /// What each contact set carries at the end (its contact points left out).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub final_contacts: Vec<icada_solver::contact::ContactSummary>,
}

pub use icada_solver::postprocess::{
    energy_statistics, ffr_probe_series, final_bodies, low_pass, EnergyStatistics, FfrProbeSeries,
    FinalBody,
};

#[derive(Debug, Clone, Serialize)]
pub struct FinalProbe {
    pub name: String,
    pub position: Vec<f64>,
}

pub use icada_solver::compiled::RunOptions;

static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether Ctrl-C (SIGINT) or SIGTERM has asked the run to stop.
fn interrupted() -> bool {
    INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed)
}

/// From here on, Ctrl-C (SIGINT) and SIGTERM stop a run after its current step instead of
/// killing the process, so its results are written up to that step; a second one kills it.
pub fn stop_runs_on_interrupt() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, std::sync::atomic::Ordering::Relaxed) {
            std::process::exit(130);
        }
    });
}

/// Reads, builds and integrates a model file with `options`: the solution ends
/// [`RunEnd::Completed`], or interrupted or failed with the results up to the last step.
pub fn run_file(
    path: &Path,
    overrides: &Overrides,
    options: &RunOptions,
) -> anyhow::Result<(Package, DynamicSettings, DynamicSolution, f64)> {
    let out = run_file_from(path, overrides, options, None)?;
    if let RunEnd::Failed(e) = &out.2.end {
        anyhow::bail!("{}: {e}", path.display());
    }
    Ok(out)
}

/// As [`run_file`], starting at rest from the state file `initial` (`icada static -o`) when
/// one is given.
pub fn run_file_from(
    path: &Path,
    overrides: &Overrides,
    options: &RunOptions,
    initial: Option<&Path>,
) -> anyhow::Result<(Package, DynamicSettings, DynamicSolution, f64)> {
    let mut built = crate::package_io::open(path, overrides)?;
    if let Some(state) = initial {
        let system = &mut built.model.system;
        let count = system.initial_state().0.len();
        let read = icada_formats::state::StateFile::read(state, &system.structural.name, count)?;
        system.start = Some(icada_solver::multibody::system::StartState {
            q: read.q,
            lambda: read.lambda,
        });
        for name in loads_not_at_full_value(system) {
            eprintln!(
                "warning: {}: {name} is not at its full value at t = 0, where statics applied all of it: the run starts out of equilibrium",
                state.display()
            );
        }
    }
    let settings = built
        .model
        .dynamic_settings(options)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let start = std::time::Instant::now();
    let mut bar = crate::progress::Bar::new("simulated");
    let t_end = settings.t_end;
    let mut steps = 0usize;
    let mut progress = |fraction: f64| {
        steps += 1;
        let rate = steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
        bar.set(
            fraction,
            &format!(
                "t = {:.4} of {t_end} s, {rate:.0} steps/s",
                fraction * t_end
            ),
        );
    };
    let mut control = |fraction: f64| {
        progress(fraction);
        !interrupted()
    };
    let solution = integrate(&built.model.system, &settings, &mut control)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    bar.finish();
    Ok((built, settings, solution, start.elapsed().as_secs_f64()))
}

/// The loads whose time history is not 1 at t = 0 (statics applied them in full).
fn loads_not_at_full_value(
    system: &icada_solver::multibody::system::MultibodySystem,
) -> Vec<String> {
    let s = &system.structural;
    let off = |f: &icada_solver::time_function::TimeFunction| (f.value(0.0) - 1.0).abs() > 1e-12;
    let mut out: Vec<String> = s
        .pressures
        .iter()
        .filter(|p| off(&p.function))
        .map(|p| format!("pressure `{}`", p.name))
        .collect();
    out.extend(
        s.load_sets
            .iter()
            .enumerate()
            .filter(|(_, l)| off(&l.function))
            .map(|(k, _)| format!("load set {k}")),
    );
    out.extend(
        system
            .body_loads
            .iter()
            .filter(|l| off(&l.function))
            .map(|l| format!("the load on body `{}`", system.bodies[l.body].name)),
    );
    out
}

/// The process's peak resident set (MB) from `/proc/self/status`, where there is one.
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn report(
    built: &Package,
    settings: &DynamicSettings,
    sol: &DynamicSolution,
    wall: f64,
) -> RunReport {
    let last = sol.samples.last().expect("at least the initial sample");
    let model = &built.model.system.structural;
    let energy = energy_statistics(sol);
    RunReport {
        model: model.name.clone(),
        end: end_name(&sol.end).to_string(),
        reached: last.t,
        t_end: settings.t_end,
        step: settings.step,
        alpha: settings.alpha,
        alpha_m: settings.alpha_m,
        steps: sol.steps,
        newton_iterations: sol.newton_iterations,
        jacobian_evaluations: sol.jacobian_evaluations,
        step_halvings: sol.step_halvings,
        wall_time_s: wall,
        profile: sol.profile.clone(),
        peak_memory_mb: peak_memory_mb(),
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
            .model
            .system
            .bodies
            .iter()
            .zip(&last.bodies)
            .map(|(b, q)| FinalBody::of(&b.name, q))
            .collect(),
        max_kinetic_energy: sol
            .samples
            .iter()
            .map(|s| s.kinetic_energy)
            .fold(0.0, f64::max),
        energy_drift: energy.map(|e| e.drift),
        energy_error_max: energy.map(|e| e.max_deviation),
        max_position_violation: sol.max_position_violation,
        max_velocity_violation: sol.max_velocity_violation,
        final_contacts: last
            .contacts
            .iter()
            .map(|c| icada_solver::contact::ContactSummary {
                points: Vec::new(),
                ..c.clone()
            })
            .collect(),
    }
}

/// CSV history: t, kinetic and strain energy, external work, then x/y/z of every probe, the
/// coordinates of every body (FFR bodies with their modal coordinates), and each FFR probe's
/// deformation and element axial stresses (raw, then low-passed when filtered).
pub fn csv(built: &Package, sol: &DynamicSolution, ffr: &[FfrProbeSeries]) -> String {
    let model = &built.model.system.structural;
    let d = model.dimension;
    let mut out = String::from("t,kinetic_energy,strain_energy,potential_energy,external_work,position_violation,velocity_violation");
    for p in &model.probes {
        for c in ["x", "y", "z"].iter().take(d) {
            out.push_str(&format!(",{}_{c}", p.name));
        }
    }
    for b in &built.model.system.bodies {
        for c in ["x", "y", "z", "e0", "e1", "e2", "e3"] {
            out.push_str(&format!(",{}_{c}", b.name));
        }
        for k in 0..b.coordinate_count() - 7 {
            out.push_str(&format!(",{}_q{}", b.name, k + 1));
        }
    }
    for p in ffr {
        let tag = format!("{}.{}", p.body, p.probe);
        for c in ["ux", "uy", "uz"] {
            out.push_str(&format!(",{tag}_{c}"));
        }
        for e in &p.elements {
            out.push_str(&format!(",{tag}_sigma[{e}]"));
        }
        for e in &p.elements {
            out.push_str(&format!(",{tag}_sigma_bending[{e}]"));
        }
        if !p.axial_stress_filtered.is_empty() {
            for c in ["ux", "uy", "uz"] {
                out.push_str(&format!(",{tag}_{c}_filtered"));
            }
            for e in &p.elements {
                out.push_str(&format!(",{tag}_sigma[{e}]_filtered"));
            }
        }
    }
    out.push('\n');
    for (i, s) in sol.samples.iter().enumerate() {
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
        for p in ffr {
            let mut values: Vec<f64> = p.deformation[i].to_vec();
            values.extend(p.axial_stress.iter().map(|e| e[i]));
            values.extend(p.bending_stress.iter().map(|e| e[i]));
            if !p.axial_stress_filtered.is_empty() {
                values.extend(p.deformation_filtered[i]);
                values.extend(p.axial_stress_filtered.iter().map(|e| e[i]));
            }
            for x in values {
                out.push_str(&format!(",{x:.12e}"));
            }
        }
        out.push('\n');
    }
    out
}

/// `completed`, `interrupted` or `failed`.
pub fn end_name(end: &RunEnd) -> &'static str {
    match end {
        RunEnd::Completed => "completed",
        RunEnd::Interrupted { .. } => "interrupted",
        RunEnd::Failed(_) => "failed",
    }
}

/// Cells per element edge of the `/scene` surfaces.
const SCENE_DIVISIONS: usize = 2;

/// Writes the sampled history as MCAP ([`icada_formats::run_channels`] has the layout).
pub fn write_mcap(
    path: &Path,
    built: &Package,
    settings: &DynamicSettings,
    sol: &DynamicSolution,
    ffr: &[FfrProbeSeries],
) -> anyhow::Result<()> {
    let system = &built.model.system;
    let model = &system.structural;
    let header = RunHeader {
        name: model.name.clone(),
        coordinates: model.coordinate_count() + system.body_coordinate_count(),
        elements: model.elements.len(),
        bodies: system.bodies.iter().map(|b| b.name.clone()).collect(),
        joints: system
            .joints
            .iter()
            .map(|j| format!("{}:{}", j.name, j.kind.name()))
            .collect(),
        t_end: settings.t_end,
        step: settings.step,
        alpha: settings.alpha,
        generator: format!("icada {}", env!("CARGO_PKG_VERSION")),
        end: end_name(&sol.end).to_string(),
        reached: sol.samples.last().map_or(0.0, |s| s.t),
        failure: match &sol.end {
            RunEnd::Failed(e) => Some(e.to_string()),
            _ => None,
        },
    };
    let at = |series: &[Vec<f64>], i: usize| series.iter().map(|v| v[i]).collect::<Vec<_>>();
    let grooves = built.grooved_surfaces();
    let samples = sol.samples.iter().enumerate().map(|(i, s)| SampleRecord {
        t: s.t,
        surfaces: if s.coordinates.is_empty() {
            Vec::new()
        } else {
            icada_preprocessor::tessellate::plate_surfaces(
                model,
                &s.coordinates,
                &grooves,
                SCENE_DIVISIONS,
            )
        },
        state: &s.coordinates,
        probes: model
            .probes
            .iter()
            .zip(&s.probes)
            .zip(&s.probe_velocities)
            .map(|((p, x), v)| ProbeState {
                name: &p.name,
                position: x,
                velocity: v,
            })
            .collect(),
        kinetic_energy: s.kinetic_energy,
        strain_energy: s.strain_energy,
        potential_energy: s.potential_energy,
        external_work: s.external_work,
        position_violation: s.position_violation,
        velocity_violation: s.velocity_violation,
        iterations: s.iterations,
        jacobians: s.jacobians,
        ffr: ffr
            .iter()
            .map(|p| FfrProbeState {
                body: &p.body,
                probe: &p.probe,
                elements: &p.elements,
                position: p.position[i],
                deformation: p.deformation[i],
                axial_stress: at(&p.axial_stress, i),
                bending_stress: at(&p.bending_stress, i),
                filtered: (!p.axial_stress_filtered.is_empty())
                    .then(|| (at(&p.axial_stress_filtered, i), p.deformation_filtered[i])),
            })
            .collect(),
        contacts: s
            .contacts
            .iter()
            .map(|c| ContactSetState {
                name: &c.name,
                points_in_contact: c.points_in_contact,
                normal_force: c.normal_force,
                friction_force: c.friction_force,
                total_force: c.total_force,
                patch_centre: c.patch_centre,
                max_point_force: c.max_point_force,
                max_penetration: c.max_penetration,
                points: &c.points,
            })
            .collect(),
        poses: system
            .bodies
            .iter()
            .zip(&s.bodies)
            .zip(s.velocities.iter().zip(&s.angular_velocities))
            .map(|((b, q), (v, w))| BodyPose {
                name: &b.name,
                translation: [q[0], q[1], q[2]],
                rotation: [q[4], q[5], q[6], q[3]],
                velocity: *v,
                angular_velocity: *w,
            })
            .collect(),
    });
    let visuals = (
        built.record.visuals.as_slice(),
        built.record.visual_meshes.as_slice(),
    );
    write_run(path, &header, visuals, samples)?;
    Ok(())
}
