//! `icada run`: implicit dynamics of a model file, with a JSON summary and a CSV history.

use icada_formats::results::ResultsWriter;
use icada_preprocessor::multibody_build::BuiltSystem;
use icada_preprocessor::structural::Overrides;
use icada_solver::dynamics::{DynamicSettings, DynamicSolution};
use icada_solver::multibody::integrator::solve_system_with_progress;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Summary printed by `icada run --json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub model: String,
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
}

#[derive(Debug, Clone, Serialize)]
pub struct FinalBody {
    pub name: String,
    pub position: Vec<f64>,
    pub euler_parameters: Vec<f64>,
    /// FFR bodies: the modal coordinates q_f.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub modal_coordinates: Vec<f64>,
}

impl FinalBody {
    /// The pose of body `name` from its coordinates [r, θ(, q_f)].
    pub fn of(name: &str, q: &[f64]) -> FinalBody {
        FinalBody {
            name: name.to_string(),
            position: q[..3].to_vec(),
            euler_parameters: q[3..7].to_vec(),
            modal_coordinates: q[7..].to_vec(),
        }
    }
}

/// The poses of every body of `system` at system coordinates `q`.
pub fn final_bodies(
    system: &icada_solver::multibody::system::MultibodySystem,
    q: &[f64],
) -> Vec<FinalBody> {
    system
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let first = system.body_first(b);
            FinalBody::of(&body.name, &q[first..first + body.coordinate_count()])
        })
        .collect()
}

/// The history of one FFR probe: deformation (body frame) and the axial stress of each
/// element meeting its node, raw and (with a cut-off) low-passed.
#[derive(Debug, Clone, Serialize)]
pub struct FfrProbeSeries {
    pub body: String,
    pub probe: String,
    pub elements: Vec<String>,
    pub t: Vec<f64>,
    pub position: Vec<[f64; 3]>,
    pub deformation: Vec<[f64; 3]>,
    /// Per element, its axial stress over time (Pa).
    pub axial_stress: Vec<Vec<f64>>,
    /// The same, low-passed (empty without a cut-off).
    pub axial_stress_filtered: Vec<Vec<f64>>,
    pub deformation_filtered: Vec<[f64; 3]>,
    /// Per element, its extreme-fiber bending stress at the node over time (Pa): a magnitude,
    /// so it is not low-passed.
    pub bending_stress: Vec<Vec<f64>>,
}

/// Zero-phase low-pass of a uniformly sampled series: a second-order Butterworth section
/// (the `biquad` crate) run forward, then backward (fourth-order magnitude, no phase lag),
/// each pass started from rest at the end value so the ends show no start-up transient.
pub fn low_pass(series: &[f64], sample_rate: f64, cutoff: f64) -> anyhow::Result<Vec<f64>> {
    use biquad::{Biquad, Coefficients, DirectForm2Transposed, ToHertz, Type, Q_BUTTERWORTH_F64};
    anyhow::ensure!(
        cutoff > 0.0 && cutoff < 0.5 * sample_rate,
        "low-pass cut-off {cutoff} Hz must be positive and below half the output rate ({:.6} Hz)",
        0.5 * sample_rate
    );
    let coefficients = Coefficients::<f64>::from_params(
        Type::LowPass,
        sample_rate.hz(),
        cutoff.hz(),
        Q_BUTTERWORTH_F64,
    )
    .map_err(|e| anyhow::anyhow!("low-pass coefficients: {e:?}"))?;
    let settle = (4.0 * sample_rate / cutoff).ceil() as usize;
    let pass = |x: &[f64]| -> Vec<f64> {
        let mut f = DirectForm2Transposed::<f64>::new(coefficients);
        let Some(&first) = x.first() else {
            return Vec::new();
        };
        for _ in 0..settle {
            f.run(first);
        }
        x.iter().map(|&v| f.run(v)).collect()
    };
    let mut forward = pass(series);
    forward.reverse();
    let mut both = pass(&forward);
    both.reverse();
    Ok(both)
}

/// The FFR probes' histories over the samples, low-passed at `cutoff` (Hz) when given
/// (the samples must be uniform in time: set an output interval).
pub fn ffr_probe_series(
    built: &BuiltSystem,
    sol: &DynamicSolution,
    cutoff: Option<f64>,
) -> anyhow::Result<Vec<FfrProbeSeries>> {
    let mut out = Vec::new();
    let t: Vec<f64> = sol.samples.iter().map(|s| s.t).collect();
    let rate = match (cutoff, t.len()) {
        (Some(_), n) if n >= 3 => {
            let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
            let uneven = t.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 1e-6 * dt);
            anyhow::ensure!(
                !uneven,
                "--lowpass needs uniformly spaced samples; set [dynamics] output_interval"
            );
            1.0 / dt
        }
        (Some(_), _) => anyhow::bail!("--lowpass needs at least three samples"),
        (None, _) => 0.0,
    };
    for (b, body) in built.system.bodies.iter().enumerate() {
        let Some(flex) = &body.flexible else {
            continue;
        };
        for (k, p) in flex.probes.iter().enumerate() {
            let readings: Vec<_> = sol
                .samples
                .iter()
                .map(|s| flex.read_probe(k, &s.bodies[b]))
                .collect();
            let elements: Vec<String> = readings
                .first()
                .map(|r| r.axial_stress.iter().map(|(n, _)| n.clone()).collect())
                .unwrap_or_default();
            let axial_stress: Vec<Vec<f64>> = (0..elements.len())
                .map(|e| readings.iter().map(|r| r.axial_stress[e].1).collect())
                .collect();
            let bending_stress: Vec<Vec<f64>> = (0..elements.len())
                .map(|e| readings.iter().map(|r| r.bending_stress[e].1).collect())
                .collect();
            let deformation: Vec<[f64; 3]> = readings.iter().map(|r| r.deformation).collect();
            let (mut axial_stress_filtered, mut deformation_filtered) = (Vec::new(), Vec::new());
            if let Some(fc) = cutoff {
                for series in &axial_stress {
                    axial_stress_filtered.push(low_pass(series, rate, fc)?);
                }
                let comps: Vec<Vec<f64>> = (0..3)
                    .map(|c| {
                        low_pass(
                            &deformation.iter().map(|d| d[c]).collect::<Vec<_>>(),
                            rate,
                            fc,
                        )
                    })
                    .collect::<anyhow::Result<_>>()?;
                deformation_filtered = (0..t.len())
                    .map(|i| [comps[0][i], comps[1][i], comps[2][i]])
                    .collect();
            }
            out.push(FfrProbeSeries {
                body: body.name.clone(),
                probe: p.name.clone(),
                elements,
                t: t.clone(),
                position: readings.iter().map(|r| r.position).collect(),
                deformation,
                axial_stress,
                axial_stress_filtered,
                deformation_filtered,
                bending_stress,
            });
        }
    }
    Ok(out)
}

/// Conservation of the mechanical energy E = T + U + V − W over a run's samples.
///
/// With e(t) = (E(t) − E(0)) / s, s = max(|E(0)|, max T):
/// - `max_deviation` = max |e| (the amplitude of the bounded O(h²) oscillation a
///   conservative scheme such as the trapezoidal rule leaves),
/// - `drift` = 2 |max_{t ≥ T/2} |e| − max_{t < T/2} |e||, the secular part: growth of the
///   error envelope from the first half of the run to the second, scaled so that a linear
///   drift e = c t gives c T. It needs samples dense enough to resolve the oscillation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyStatistics {
    pub max_deviation: f64,
    pub drift: f64,
}

pub fn energy_statistics(sol: &DynamicSolution) -> Option<EnergyStatistics> {
    let energies: Option<Vec<(f64, f64)>> = sol
        .samples
        .iter()
        .map(|s| {
            s.strain_energy.map(|u| {
                (
                    s.t,
                    s.kinetic_energy + u + s.potential_energy - s.external_work,
                )
            })
        })
        .collect();
    let energies = energies?;
    let (t0, e0) = *energies.first()?;
    let t_mid = 0.5 * (t0 + energies.last()?.0);
    let scale = sol
        .samples
        .iter()
        .map(|s| s.kinetic_energy)
        .fold(e0.abs(), f64::max)
        .max(f64::MIN_POSITIVE);
    let envelope = |second_half: bool| {
        energies
            .iter()
            .filter(|(t, _)| (*t >= t_mid) == second_half)
            .map(|(_, e)| (e - e0).abs() / scale)
            .fold(0.0, f64::max)
    };
    if scale <= 1e-20 {
        // No energy to conserve (a model at rest).
        return Some(EnergyStatistics {
            max_deviation: 0.0,
            drift: 0.0,
        });
    }
    let (first, second) = (envelope(false), envelope(true));
    Some(EnergyStatistics {
        max_deviation: first.max(second),
        drift: 2.0 * (second - first).abs(),
    })
}

#[derive(Debug, Clone, Serialize)]
pub struct FinalProbe {
    pub name: String,
    pub position: Vec<f64>,
}

/// Options of [`run_file`] beyond the model's own `[dynamics]`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunOptions {
    /// End time override (s).
    pub t_end: Option<f64>,
    /// Step override (s).
    pub dt: Option<f64>,
    /// Record a sample after every step instead of at the output interval.
    pub every_step: bool,
    /// Keep the structural coordinates in every sample.
    pub record_coordinates: bool,
}

/// Reads, builds and integrates a model file with `options`.
pub fn run_file(
    path: &Path,
    overrides: &Overrides,
    options: &RunOptions,
) -> anyhow::Result<(BuiltSystem, DynamicSettings, DynamicSolution, f64)> {
    let (t_end, dt, every_step) = (options.t_end, options.dt, options.every_step);
    let built = crate::package_io::load(path, overrides)?;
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
    if every_step {
        settings.output_interval = None;
    }
    settings.record_coordinates = options.record_coordinates;
    let start = std::time::Instant::now();
    // A progress bar on stderr, shown once a run has taken more than a second.
    let mut bar: Option<indicatif::ProgressBar> = None;
    let mut progress = |fraction: f64| {
        if bar.is_none() && start.elapsed().as_secs_f64() > 1.0 {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(1000),
                indicatif::ProgressDrawTarget::stderr(),
            );
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {percent}% {elapsed} (eta {eta})",
                )
                .expect("valid template"),
            );
            bar = Some(b);
        }
        if let Some(b) = &bar {
            b.set_position((fraction * 1000.0) as u64);
        }
    };
    let solution = solve_system_with_progress(&built.system, &settings, Some(&mut progress))
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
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
    let energy = energy_statistics(sol);
    RunReport {
        model: model.name.clone(),
        t_end: settings.t_end,
        step: settings.step,
        alpha: settings.alpha,
        alpha_m: settings.alpha_m,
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
    }
}

/// CSV history: t, kinetic and strain energy, external work, then x/y/z of every probe, the
/// coordinates of every body (FFR bodies with their modal coordinates), and each FFR probe's
/// deformation and element axial stresses (raw, then low-passed when filtered).
pub fn csv(built: &BuiltSystem, sol: &DynamicSolution, ffr: &[FfrProbeSeries]) -> String {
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

/// Writes the sampled history as MCAP: `/probes`, `/energy`, `/constraints`, `/solver`
/// (JSON) and `/tf` (foxglove.FrameTransform of every rigid body), plus model metadata.
pub fn write_mcap(
    path: &Path,
    built: &BuiltSystem,
    settings: &DynamicSettings,
    sol: &DynamicSolution,
    ffr: &[FfrProbeSeries],
) -> anyhow::Result<()> {
    let model = &built.system.structural;
    let mut meta = BTreeMap::new();
    meta.insert("name".to_string(), model.name.clone());
    meta.insert(
        "coordinates".to_string(),
        (model.coordinate_count() + built.system.body_coordinate_count()).to_string(),
    );
    meta.insert("elements".to_string(), model.elements.len().to_string());
    meta.insert(
        "bodies".to_string(),
        built
            .system
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .collect::<Vec<_>>()
            .join(","),
    );
    meta.insert(
        "joints".to_string(),
        built
            .system
            .joints
            .iter()
            .map(|j| format!("{}:{}", j.name, j.kind.name()))
            .collect::<Vec<_>>()
            .join(","),
    );
    meta.insert("t_end".to_string(), settings.t_end.to_string());
    meta.insert("step".to_string(), settings.step.to_string());
    meta.insert("alpha".to_string(), settings.alpha.to_string());
    meta.insert(
        "generator".to_string(),
        format!("icada {}", env!("CARGO_PKG_VERSION")),
    );
    let mut w = ResultsWriter::create(path, meta)?;
    for (i, s) in sol.samples.iter().enumerate() {
        let mut probes = serde_json::Map::new();
        for ((p, x), v) in model.probes.iter().zip(&s.probes).zip(&s.probe_velocities) {
            probes.insert(
                p.name.clone(),
                serde_json::json!({ "position": x, "velocity": v }),
            );
        }
        w.json(
            "/probes",
            s.t,
            &serde_json::json!({ "t": s.t, "probes": probes }),
        )?;
        w.json(
            "/energy",
            s.t,
            &serde_json::json!({ "t": s.t, "kinetic": s.kinetic_energy, "strain": s.strain_energy, "potential": s.potential_energy, "external_work": s.external_work }),
        )?;
        w.json("/constraints", s.t, &serde_json::json!({ "t": s.t, "position": s.position_violation, "velocity": s.velocity_violation }))?;
        w.json("/solver", s.t, &serde_json::json!({ "t": s.t, "newton_iterations": s.iterations, "jacobian_evaluations": s.jacobians }))?;
        for p in ffr {
            // {element: value at sample i} of a per-element series.
            let by_element = |series: &[Vec<f64>]| -> serde_json::Value {
                serde_json::Value::Object(
                    p.elements
                        .iter()
                        .zip(series)
                        .map(|(name, v)| (name.clone(), serde_json::json!(v[i])))
                        .collect(),
                )
            };
            let mut record = serde_json::json!({
                "t": s.t,
                "position": p.position[i],
                "deformation": p.deformation[i],
                "axial_stress": by_element(&p.axial_stress),
                "bending_stress": by_element(&p.bending_stress),
            });
            if !p.axial_stress_filtered.is_empty() {
                record["axial_stress_filtered"] = by_element(&p.axial_stress_filtered);
                record["deformation_filtered"] = serde_json::json!(p.deformation_filtered[i]);
            }
            w.json(&format!("/ffr/{}/{}", p.body, p.probe), s.t, &record)?;
        }
        for (b, q) in built.system.bodies.iter().zip(&s.bodies) {
            w.frame_transform(
                s.t,
                "world",
                &b.name,
                [q[0], q[1], q[2]],
                [q[4], q[5], q[6], q[3]],
            )?;
        }
    }
    w.finish()?;
    Ok(())
}
