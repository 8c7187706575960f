//! What a validation run measures, evaluated on a model file: probe displacements after a
//! static solve, final positions, angles, energies and constraint violations of dynamic
//! runs, natural frequencies (structure, frame tables, FFR bodies), mesh mass against an exact
//! volume, elastic forces after a rigid motion, and the volume ratio J over every
//! integration point.

use icada_preprocessor::ffr_frame::FrameError;
use icada_preprocessor::ffr_tables::{read_frame_tables, FrameTableError};
use icada_preprocessor::overrides::Overrides;
use icada_preprocessor::package::{OpenError, Package};
use icada_samples::{EnergyStatistic, Measure};
use icada_solver::compiled::{RunOptions, RunSettingsError};
use icada_solver::dynamics::{DynamicError, DynamicSolution};
use icada_solver::modes::ModesError;
use icada_solver::multibody::integrator::solve_system;
use icada_solver::postprocess::energy_statistics;
use icada_solver::statics::{solve_static, StaticError, StaticSolution};
use icada_solver::terms::contact::{set_contacts, summaries_under};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Why a measure could not be taken, naming the model file.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    #[error(transparent)]
    Open(#[from] OpenError),
    #[error("{path}: {source}")]
    Settings {
        path: PathBuf,
        source: RunSettingsError,
    },
    #[error("{path}: {source}")]
    Static { path: PathBuf, source: StaticError },
    #[error("{path}: {source}")]
    Dynamic { path: PathBuf, source: DynamicError },
    #[error("{path}: {source}")]
    Modes { path: PathBuf, source: ModesError },
    #[error(transparent)]
    FrameTables(#[from] FrameTableError),
    #[error("{dir}: {source}")]
    Frame { dir: PathBuf, source: FrameError },
    /// The model lacks what the case measures (a probe, node, body or mode).
    #[error("{path}: {detail}")]
    Missing { path: PathBuf, detail: String },
}

impl MeasureError {
    fn missing(path: &Path, detail: String) -> Self {
        MeasureError::Missing {
            path: path.to_path_buf(),
            detail,
        }
    }
}

/// What the measures of one validation session share: the frame-table frequencies, computed
/// once per directory and mesh.
#[derive(Debug, Default)]
pub struct Measurements {
    frame_frequencies: HashMap<(PathBuf, usize), Vec<f64>>,
}

/// Compiles a model file with a sweep's overrides.
fn open(path: &Path, overrides: &Overrides) -> Result<Package, MeasureError> {
    Ok(overrides.open(path)?)
}

/// Reads, builds and solves a model file's static equilibrium.
fn solve_file(
    path: &Path,
    overrides: &Overrides,
) -> Result<(Package, StaticSolution), MeasureError> {
    let built = open(path, overrides)?;
    let solution = solve_static(&built.model.system, &built.model.statics).map_err(|source| {
        MeasureError::Static {
            path: path.to_path_buf(),
            source,
        }
    })?;
    Ok((built, solution))
}

/// Reads, builds and integrates a model file with `options`.
fn run(
    path: &Path,
    overrides: &Overrides,
    options: &RunOptions,
) -> Result<(Package, DynamicSolution), MeasureError> {
    let built = open(path, overrides)?;
    let settings =
        built
            .model
            .dynamic_settings(options)
            .map_err(|source| MeasureError::Settings {
                path: path.to_path_buf(),
                source,
            })?;
    let solution =
        solve_system(&built.model.system, &settings).map_err(|source| MeasureError::Dynamic {
            path: path.to_path_buf(),
            source,
        })?;
    Ok((built, solution))
}

/// A measured value with the solver effort behind it.
#[derive(Debug, Clone)]
pub struct Measured {
    pub value: f64,
    pub iterations: Option<usize>,
    /// Element kind of the model's first element.
    pub element: String,
}

/// A dynamic run to time `t`.
fn run_until(
    path: &Path,
    overrides: &Overrides,
    t: f64,
) -> Result<(Package, DynamicSolution), MeasureError> {
    let options = RunOptions {
        t_end: Some(t),
        ..Default::default()
    };
    run(path, overrides, &options)
}

/// A dynamic run keeping the structural coordinates of every sample.
fn run_recording(
    path: &Path,
    overrides: &Overrides,
) -> Result<(Package, DynamicSolution), MeasureError> {
    run(
        path,
        overrides,
        &RunOptions {
            record_coordinates: true,
            ..Default::default()
        },
    )
}

/// Dynamics to `t`; `value` of body `body`'s final coordinates [r, θ].
fn body_at(
    path: &Path,
    overrides: &Overrides,
    t: f64,
    body: usize,
    value: impl Fn(&[f64]) -> f64,
) -> Result<Measured, MeasureError> {
    let (_, sol) = run_until(path, overrides, t)?;
    let q = sol
        .samples
        .last()
        .and_then(|s| s.bodies.get(body))
        .ok_or_else(|| MeasureError::missing(path, format!("no body {body}")))?;
    Ok(Measured {
        value: value(q),
        iterations: Some(sol.newton_iterations),
        element: "rigid".into(),
    })
}

/// A value measured on a dynamic run.
fn from_run(
    value: f64,
    sol: &icada_solver::dynamics::DynamicSolution,
    model: &icada_solver::model::StructuralModel,
) -> Measured {
    Measured {
        value,
        iterations: Some(sol.newton_iterations),
        element: first_kind(model),
    }
}

impl Measurements {
    /// Evaluates `measure` on the model file at `path`.
    pub fn measure(
        &mut self,
        path: &Path,
        overrides: &Overrides,
        probe: &str,
        measure: &Measure,
    ) -> Result<Measured, MeasureError> {
        match *measure {
            Measure::Displacement(component) => {
                let (built, solution) = solve_file(path, overrides)?;
                let m = built.structure();
                let p = &m.probes[probe_index(m, path, probe)?];
                let position = m.probe_position(p, &solution.q[..m.coordinate_count()]);
                let reference = m.probe_position(p, &m.reference);
                Ok(Measured {
                    value: position[component] - reference[component],
                    iterations: Some(solution.iterations),
                    element: first_kind(built.structure()),
                })
            }
            Measure::FinalPosition { component, step } => {
                let (built, sol) = run(
                    path,
                    overrides,
                    &RunOptions {
                        dt: step,
                        ..Default::default()
                    },
                )?;
                let index = probe_index(&built.model.system.structural, path, probe)?;
                let last = sol.samples.last().expect("initial sample at least");
                Ok(Measured {
                    value: last.probes[index][component],
                    iterations: Some(sol.newton_iterations),
                    element: first_kind(&built.model.system.structural),
                })
            }
            Measure::BodyRotation { t, axis } => {
                body_at(path, overrides, t, 0, |q| 2.0 * q[3 + axis].atan2(q[3]))
            }
            Measure::BodyAngle { t, body, axis } => {
                body_at(path, overrides, t, body, |q| 2.0 * q[3 + axis].atan2(q[3]))
            }
            Measure::BodyPosition { t, body, component } => {
                body_at(path, overrides, t, body, |q| q[component])
            }
            Measure::Energy {
                t_end,
                step,
                statistic,
            } => {
                let (_, sol) = run(
                    path,
                    overrides,
                    &RunOptions {
                        t_end: Some(t_end),
                        dt: Some(step),
                        every_step: true,
                        ..Default::default()
                    },
                )?;
                let stats = energy_statistics(&sol).ok_or_else(|| {
                    MeasureError::missing(path, "no strain energy for this formulation".to_string())
                })?;
                Ok(Measured {
                    value: match statistic {
                        EnergyStatistic::Drift => stats.drift,
                        EnergyStatistic::MaxDeviation => stats.max_deviation,
                    },
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::AngularMomentumDrift => {
                let (_, sol) = run(path, overrides, &RunOptions::default())?;
                let h0 = nalgebra::Vector3::from(sol.samples[0].angular_momenta[0]);
                let worst = sol
                    .samples
                    .iter()
                    .map(|s| (nalgebra::Vector3::from(s.angular_momenta[0]) - h0).norm())
                    .fold(0.0, f64::max);
                Ok(Measured {
                    value: worst / h0.norm(),
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::AngularVelocityError { t, reference } => {
                let (_, sol) = run_until(path, overrides, t)?;
                let w = nalgebra::Vector3::from(
                    sol.samples.last().expect("samples").angular_velocities[0],
                );
                let r = nalgebra::Vector3::from(reference);
                Ok(Measured {
                    value: (w - r).norm() / r.norm(),
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::ProbeAt {
                t,
                component,
                displacement,
            } => {
                let (built, sol) = run_until(path, overrides, t)?;
                let model = &built.model.system.structural;
                let index = probe_index(model, path, probe)?;
                let last = sol.samples.last().expect("samples");
                let mut value = last.probes[index][component];
                if displacement {
                    value -= sol.samples[0].probes[index][component];
                }
                Ok(Measured {
                    value,
                    iterations: Some(sol.newton_iterations),
                    element: first_kind(model),
                })
            }
            Measure::ConstraintViolation { velocity } => {
                let (_, sol) = run(path, overrides, &RunOptions::default())?;
                let v = if velocity {
                    sol.max_velocity_violation
                } else {
                    sol.max_position_violation
                };
                Ok(Measured {
                    value: v,
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::RigidDeviation { rigid, body_point } => {
                let (built, sol) = run(path, overrides, &RunOptions::default())?;
                let rigid_path = path.with_file_name(rigid);
                let (_, rsol) = run(&rigid_path, overrides, &RunOptions::default())?;
                let model = &built.model.system.structural;
                let index = probe_index(model, path, probe)?;
                if sol.samples.len() != rsol.samples.len() {
                    return Err(MeasureError::missing(
                        path,
                        format!("{} samples different times", rigid_path.display()),
                    ));
                }
                let s_bar = nalgebra::Vector3::from(body_point);
                let mut worst: f64 = 0.0;
                for (a, b) in sol.samples.iter().zip(&rsol.samples) {
                    if (a.t - b.t).abs() >= 1e-9 {
                        return Err(MeasureError::missing(
                            path,
                            format!("sample times differ at t = {}", a.t),
                        ));
                    }
                    let q = &b.bodies[0];
                    let th = nalgebra::Vector4::new(q[3], q[4], q[5], q[6]);
                    let tip = nalgebra::Vector3::new(q[0], q[1], q[2])
                        + icada_solver::multibody::rotation::rotation(&th) * s_bar;
                    let p = nalgebra::Vector3::from_column_slice(&a.probes[index]);
                    worst = worst.max((p - tip).norm());
                }
                Ok(from_run(worst, &sol, model))
            }
            Measure::NodalDots { a, b, c, d } => {
                let (built, sol) = run_recording(path, overrides)?;
                let model = &built.model.system.structural;
                let locate = |(node, vector): (&str, &str)| -> Result<usize, MeasureError> {
                    let n = model.nodes.iter().find(|n| n.name == node).ok_or_else(|| {
                        MeasureError::missing(path, format!("no node named `{node}`"))
                    })?;
                    let v = n.vectors.iter().position(|x| x == vector).ok_or_else(|| {
                        MeasureError::missing(
                            path,
                            format!("node `{node}` has no vector `{vector}`"),
                        )
                    })?;
                    Ok(n.first_coordinate + v * model.dimension)
                };
                let d3 = model.dimension;
                let dot = |p: &[f64], i: usize, j: usize| {
                    (0..d3).map(|k| p[i + k] * p[j + k]).sum::<f64>()
                };
                let (ia, ib) = (locate(a)?, locate(b)?);
                let second = match (c, d) {
                    (Some(c), Some(d)) => Some((locate(c)?, locate(d)?)),
                    _ => None,
                };
                let worst = sol
                    .samples
                    .iter()
                    .map(|smp| {
                        let p = &smp.coordinates;
                        let first = dot(p, ia, ib);
                        match second {
                            Some((ic, id)) => (first - dot(p, ic, id)).abs(),
                            None => first.abs(),
                        }
                    })
                    .fold(0.0, f64::max);
                Ok(from_run(worst, &sol, model))
            }
            Measure::ContactPenetration { set } => {
                let (built, sol) = run(path, overrides, &RunOptions::default())?;
                let system = &built.model.system;
                if set >= system.contacts.len() {
                    return Err(MeasureError::missing(path, format!("no contact set {set}")));
                }
                let deepest = set_contacts(system, set, &sol.q, &sol.v)
                    .iter()
                    .flatten()
                    .map(|c| c.penetration)
                    .fold(0.0, f64::max);
                Ok(Measured {
                    value: deepest,
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::StaticPenetration { set } => {
                let (built, solution) = solve_file(path, overrides)?;
                let system = &built.model.system;
                let summary = summaries_under(
                    system,
                    &solution.q,
                    &vec![0.0; solution.q.len()],
                    icada_solver::multibody::system::Loading::Static(1.0),
                );
                let Some(found) = summary.get(set) else {
                    return Err(MeasureError::missing(path, format!("no contact set {set}")));
                };
                Ok(Measured {
                    value: found.max_penetration,
                    iterations: Some(solution.iterations),
                    element: "rigid".into(),
                })
            }
            Measure::SlopeAcceleration {
                body,
                direction,
                times,
            } => {
                let (_, sol) = run(path, overrides, &RunOptions::default())?;
                let x = along(path, &sol, body, direction, &times)?;
                let dt = times[1] - times[0];
                Ok(Measured {
                    value: (x[0] - 2.0 * x[1] + x[2]) / (dt * dt),
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::SlopeSpeed {
                body,
                direction,
                times,
            } => {
                let (_, sol) = run(path, overrides, &RunOptions::default())?;
                let x = along(path, &sol, body, direction, &times)?;
                Ok(Measured {
                    value: (x[1] - x[0]) / (times[1] - times[0]),
                    iterations: Some(sol.newton_iterations),
                    element: "rigid".into(),
                })
            }
            Measure::RadialDeviation { prefix } => {
                let (built, sol) = run_recording(path, overrides)?;
                let model = &built.model.system.structural;
                let firsts: Vec<usize> = model
                    .nodes
                    .iter()
                    .filter(|n| n.name.starts_with(prefix))
                    .map(|n| n.first_coordinate)
                    .collect();
                if firsts.is_empty() {
                    return Err(MeasureError::missing(
                        path,
                        format!("no node named `{prefix}…`"),
                    ));
                }
                let radius = |p: &[f64], f: usize| p[f].hypot(p[f + 1]);
                let p0 = &sol.samples[0].coordinates;
                let worst = sol
                    .samples
                    .iter()
                    .flat_map(|smp| {
                        firsts
                            .iter()
                            .map(|&f| (radius(&smp.coordinates, f) / radius(p0, f) - 1.0).abs())
                            .collect::<Vec<_>>()
                    })
                    .fold(0.0, f64::max);
                Ok(from_run(worst, &sol, model))
            }
            Measure::ModeFrequency { index } => {
                let built = open(path, overrides)?;
                let modes = icada_solver::modes::modes(&built.model.system.structural, index)
                    .map_err(|source| MeasureError::Modes {
                        path: path.to_path_buf(),
                        source,
                    })?;
                let mode = modes.get(index - 1).ok_or_else(|| {
                    MeasureError::missing(path, format!("only {} modes", modes.len()))
                })?;
                Ok(Measured {
                    value: mode.frequency,
                    iterations: None,
                    element: first_kind(&built.model.system.structural),
                })
            }
            Measure::FrameFrequency { index, per_member } => {
                let frequencies = self.frame_frequencies(path, per_member)?;
                let value = *frequencies.get(6 + index - 1).ok_or_else(|| {
                    MeasureError::missing(path, format!("only {} modes", frequencies.len()))
                })?;
                Ok(Measured {
                    value,
                    iterations: None,
                    element: "ffr-beam".into(),
                })
            }
            Measure::FfrFrequency { index } => {
                let built = open(path, overrides)?;
                let body =
                    built.record.ffr.first().ok_or_else(|| {
                        MeasureError::missing(path, "no [[ffr_body]]".to_string())
                    })?;
                let value = *body.frequencies.get(index - 1).ok_or_else(|| {
                    MeasureError::missing(
                        path,
                        format!(
                            "FFR body `{}` keeps only {} modes",
                            body.name,
                            body.frequencies.len()
                        ),
                    )
                })?;
                Ok(Measured {
                    value,
                    iterations: None,
                    element: "ffr-beam".into(),
                })
            }
            Measure::VolumeRatioDeviation => {
                let (built, solution) = solve_file(path, overrides)?;
                let m = built.structure();
                let mut worst: f64 = 0.0;
                for rec in &m.elements {
                    let e: Vec<f64> = rec.coordinates.iter().map(|&i| solution.q[i]).collect();
                    for j in rec.element.volume_ratios(&e) {
                        worst = worst.max((j - 1.0).abs());
                    }
                }
                Ok(Measured {
                    value: worst,
                    iterations: Some(solution.iterations),
                    element: first_kind(m),
                })
            }
            Measure::MassError {
                exact_volume,
                density,
            } => {
                let built = open(path, overrides)?;
                let m = built.structure();
                Ok(Measured {
                    value: m.mass() / (density * exact_volume) - 1.0,
                    iterations: None,
                    element: first_kind(m),
                })
            }
            Measure::RigidMotionForce { unit_force } => {
                let built = open(path, overrides)?;
                let m = built.structure();
                let d = m.dimension;
                let rotation = nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(0.3, -0.5, 0.8)),
                    2.1,
                );
                let mut p = m.reference.clone();
                for node in &m.nodes {
                    for v in 0..node.vectors.len() {
                        let base = node.first_coordinate + v * d;
                        let mut x = nalgebra::Vector3::zeros();
                        x.as_mut_slice()[..d].copy_from_slice(&p[base..base + d]);
                        let mut y = if d == 3 {
                            rotation * x
                        } else {
                            nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 2.1)
                                * x
                        };
                        if v == 0 {
                            y += nalgebra::Vector3::new(1.5, -0.7, 4.0);
                        }
                        p[base..base + d].copy_from_slice(&y.as_slice()[..d]);
                    }
                }
                let mut worst: f64 = 0.0;
                for rec in &m.elements {
                    let e: Vec<f64> = rec.coordinates.iter().map(|&i| p[i]).collect();
                    let mut q = vec![0.0; e.len()];
                    rec.element.add_elastic(&e, &mut q, None);
                    worst = q.iter().fold(worst, |w, x| w.max(x.abs()));
                }
                Ok(Measured {
                    value: worst / unit_force,
                    iterations: None,
                    element: first_kind(m),
                })
            }
        }
    }
}

/// Body `body`'s centre position along `direction` at each of the sample `times`.
fn along(
    path: &Path,
    sol: &DynamicSolution,
    body: usize,
    direction: [f64; 3],
    times: &[f64],
) -> Result<Vec<f64>, MeasureError> {
    times
        .iter()
        .map(|&t| {
            let sample = sol
                .samples
                .iter()
                .find(|s| (s.t - t).abs() < 1e-9)
                .ok_or_else(|| MeasureError::missing(path, format!("no sample at t = {t} s")))?;
            let q = sample
                .bodies
                .get(body)
                .ok_or_else(|| MeasureError::missing(path, format!("no body {body}")))?;
            Ok((0..3).map(|k| q[k] * direction[k]).sum())
        })
        .collect()
}

/// Index of the structural probe named `probe`.
fn probe_index(
    model: &icada_solver::model::StructuralModel,
    path: &Path,
    probe: &str,
) -> Result<usize, MeasureError> {
    model
        .probes
        .iter()
        .position(|p| p.name == probe)
        .ok_or_else(|| MeasureError::missing(path, format!("no probe named `{probe}`")))
}

fn first_kind(m: &icada_solver::model::StructuralModel) -> String {
    m.elements
        .first()
        .map(|r| r.element.kind().name().to_string())
        .unwrap_or_default()
}

impl Measurements {
    /// Free–free frequencies (Hz, rigid modes first) of the frame tables in `dir`, computed
    /// once per directory and mesh.
    fn frame_frequencies(
        &mut self,
        dir: &Path,
        per_member: usize,
    ) -> Result<Vec<f64>, MeasureError> {
        let key = (dir.to_path_buf(), per_member);
        if let Some(f) = self.frame_frequencies.get(&key) {
            return Ok(f.clone());
        }
        let frame = read_frame_tables(
            &dir.join("nodes.csv"),
            &dir.join("elements.csv"),
            &dir.join("sections_tubos_atualizado.csv"),
            per_member,
        )?;
        let f: Vec<f64> = frame
            .modes(&[], 21)
            .map_err(|source| MeasureError::Frame {
                dir: dir.to_path_buf(),
                source,
            })?
            .iter()
            .map(|m| m.frequency)
            .collect();
        self.frame_frequencies.insert(key, f.clone());
        Ok(f)
    }
}
