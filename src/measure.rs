//! What a validation run measures, evaluated on a model file: probe displacements after a
//! static solve, mesh mass against an exact volume, forces after a rigid motion, and the
//! volume ratio J over every integration point.

use crate::run_dynamic::RunOptions;
use crate::run_static::solve_file;
use icada_preprocessor::overrides::Overrides;
use icada_samples::{EnergyStatistic, Measure};
use std::path::Path;

/// A measured value with the solver effort behind it.
#[derive(Debug, Clone)]
pub struct Measured {
    pub value: f64,
    pub iterations: Option<usize>,
    /// Element kind of the model's first element.
    pub element: String,
}

/// A dynamic run keeping the structural coordinates of every sample.
fn run_recording(
    path: &Path,
    overrides: &Overrides,
) -> anyhow::Result<(
    icada_preprocessor::package::Package,
    icada_solver::dynamics::DynamicSolution,
)> {
    let (built, _, sol, _) = crate::run_dynamic::run_file(
        path,
        overrides,
        &RunOptions {
            record_coordinates: true,
            ..Default::default()
        },
    )?;
    Ok((built, sol))
}

/// Dynamics to `t`; `value` of body `body`'s final coordinates [r, θ].
fn body_at(
    path: &Path,
    overrides: &Overrides,
    t: f64,
    body: usize,
    value: impl Fn(&[f64]) -> f64,
) -> anyhow::Result<Measured> {
    let (_, _, sol, _) = crate::run_dynamic::run_file(
        path,
        overrides,
        &RunOptions {
            t_end: Some(t),
            ..Default::default()
        },
    )?;
    let q = &sol.samples.last().expect("samples").bodies[body];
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

/// Evaluates `measure` on the model file at `path`.
pub fn measure(
    path: &Path,
    overrides: &Overrides,
    probe: &str,
    measure: &Measure,
) -> anyhow::Result<Measured> {
    match *measure {
        Measure::Displacement(component) => {
            let (built, solution) = solve_file(path, overrides)?;
            let probes = crate::run_static::probes(&built, &solution);
            let p = probes
                .iter()
                .find(|p| p.name == probe)
                .ok_or_else(|| anyhow::anyhow!("{}: no probe named `{probe}`", path.display()))?;
            Ok(Measured {
                value: p.displacement[component],
                iterations: Some(solution.iterations),
                element: first_kind(built.structure()),
            })
        }
        Measure::FinalPosition { component, step } => {
            let (built, _, sol, _) = crate::run_dynamic::run_file(
                path,
                overrides,
                &RunOptions {
                    dt: step,
                    ..Default::default()
                },
            )?;
            let index = built
                .model
                .system
                .structural
                .probes
                .iter()
                .position(|p| p.name == probe)
                .ok_or_else(|| anyhow::anyhow!("{}: no probe named `{probe}`", path.display()))?;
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
            let (_, _, sol, _) = crate::run_dynamic::run_file(
                path,
                overrides,
                &RunOptions {
                    t_end: Some(t_end),
                    dt: Some(step),
                    every_step: true,
                    ..Default::default()
                },
            )?;
            let stats = crate::run_dynamic::energy_statistics(&sol).ok_or_else(|| {
                anyhow::anyhow!("{}: no strain energy for this formulation", path.display())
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
            let (_, _, sol, _) =
                crate::run_dynamic::run_file(path, overrides, &RunOptions::default())?;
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
            let (_, _, sol, _) = crate::run_dynamic::run_file(
                path,
                overrides,
                &RunOptions {
                    t_end: Some(t),
                    ..Default::default()
                },
            )?;
            let w =
                nalgebra::Vector3::from(sol.samples.last().expect("samples").angular_velocities[0]);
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
            let (built, _, sol, _) = crate::run_dynamic::run_file(
                path,
                overrides,
                &RunOptions {
                    t_end: Some(t),
                    ..Default::default()
                },
            )?;
            let model = &built.model.system.structural;
            let index = model
                .probes
                .iter()
                .position(|p| p.name == probe)
                .ok_or_else(|| anyhow::anyhow!("{}: no probe named `{probe}`", path.display()))?;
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
            let (_, _, sol, _) =
                crate::run_dynamic::run_file(path, overrides, &RunOptions::default())?;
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
            let (built, _, sol, _) =
                crate::run_dynamic::run_file(path, overrides, &RunOptions::default())?;
            let rigid_path = path.with_file_name(rigid);
            let (_, _, rsol, _) =
                crate::run_dynamic::run_file(&rigid_path, overrides, &RunOptions::default())?;
            let model = &built.model.system.structural;
            let index = model
                .probes
                .iter()
                .position(|p| p.name == probe)
                .ok_or_else(|| anyhow::anyhow!("{}: no probe named `{probe}`", path.display()))?;
            anyhow::ensure!(
                sol.samples.len() == rsol.samples.len(),
                "{} and {} sample different times",
                path.display(),
                rigid_path.display()
            );
            let s_bar = nalgebra::Vector3::from(body_point);
            let mut worst: f64 = 0.0;
            for (a, b) in sol.samples.iter().zip(&rsol.samples) {
                anyhow::ensure!(
                    (a.t - b.t).abs() < 1e-9,
                    "sample times differ at t = {}",
                    a.t
                );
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
            let locate = |(node, vector): (&str, &str)| -> anyhow::Result<usize> {
                let n =
                    model.nodes.iter().find(|n| n.name == node).ok_or_else(|| {
                        anyhow::anyhow!("{}: no node named `{node}`", path.display())
                    })?;
                let v = n.vectors.iter().position(|x| x == vector).ok_or_else(|| {
                    anyhow::anyhow!("{}: node `{node}` has no vector `{vector}`", path.display())
                })?;
                Ok(n.first_coordinate + v * model.dimension)
            };
            let d3 = model.dimension;
            let dot =
                |p: &[f64], i: usize, j: usize| (0..d3).map(|k| p[i + k] * p[j + k]).sum::<f64>();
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
        Measure::RadialDeviation { prefix } => {
            let (built, sol) = run_recording(path, overrides)?;
            let model = &built.model.system.structural;
            let firsts: Vec<usize> = model
                .nodes
                .iter()
                .filter(|n| n.name.starts_with(prefix))
                .map(|n| n.first_coordinate)
                .collect();
            anyhow::ensure!(
                !firsts.is_empty(),
                "{}: no node named `{prefix}…`",
                path.display()
            );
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
            let built = crate::package_io::open(path, overrides)?;
            let modes = icada_solver::modes::modes(&built.model.system.structural, index)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let mode = modes
                .get(index - 1)
                .ok_or_else(|| anyhow::anyhow!("{}: only {} modes", path.display(), modes.len()))?;
            Ok(Measured {
                value: mode.frequency,
                iterations: None,
                element: first_kind(&built.model.system.structural),
            })
        }
        Measure::FrameFrequency { index, per_member } => {
            let frequencies = frame_frequencies(path, per_member)?;
            let value = *frequencies.get(6 + index - 1).ok_or_else(|| {
                anyhow::anyhow!("{}: only {} modes", path.display(), frequencies.len())
            })?;
            Ok(Measured {
                value,
                iterations: None,
                element: "ffr-beam".into(),
            })
        }
        Measure::FfrFrequency { index } => {
            let built = crate::package_io::open(path, overrides)?;
            let body = built
                .record
                .ffr
                .first()
                .ok_or_else(|| anyhow::anyhow!("{}: no [[ffr_body]]", path.display()))?;
            let value = *body.frequencies.get(index - 1).ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: FFR body `{}` keeps only {} modes",
                    path.display(),
                    body.name,
                    body.frequencies.len()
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
            let built = crate::package_io::open(path, overrides)?;
            let m = built.structure();
            Ok(Measured {
                value: m.mass() / (density * exact_volume) - 1.0,
                iterations: None,
                element: first_kind(m),
            })
        }
        Measure::RigidMotionForce { unit_force } => {
            let built = crate::package_io::open(path, overrides)?;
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
                        nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 2.1) * x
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

fn first_kind(m: &icada_solver::model::StructuralModel) -> String {
    m.elements
        .first()
        .map(|r| r.element.kind().name().to_string())
        .unwrap_or_default()
}

/// Free–free frequencies (Hz, rigid modes first) of the frame tables in `dir`, computed once
/// per directory and mesh.
fn frame_frequencies(dir: &Path, per_member: usize) -> anyhow::Result<Vec<f64>> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    type Frequencies = HashMap<(std::path::PathBuf, usize), Vec<f64>>;
    static CACHE: OnceLock<Mutex<Frequencies>> = OnceLock::new();
    let key = (dir.to_path_buf(), per_member);
    let cache = CACHE.get_or_init(Default::default);
    if let Some(f) = cache.lock().expect("cache lock").get(&key) {
        return Ok(f.clone());
    }
    let frame = icada_preprocessor::ffr_tables::read_frame_tables(
        &dir.join("nodes.csv"),
        &dir.join("elements.csv"),
        &dir.join("sections_tubos_atualizado.csv"),
        per_member,
    )?;
    let f: Vec<f64> = frame.modes(&[], 21)?.iter().map(|m| m.frequency).collect();
    cache.lock().expect("cache lock").insert(key, f.clone());
    Ok(f)
}
