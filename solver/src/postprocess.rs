//! Post-processing of a run's samples: FFR probe histories (deformation, axial and bending
//! stress per element) with an optional zero-phase low-pass (the `biquad` crate's
//! second-order Butterworth section run forward and backward), and the conservation of the
//! mechanical energy E = T + U + V − W; body poses for reports.

use crate::dynamics::DynamicSolution;
use crate::multibody::system::MultibodySystem;
use serde::Serialize;

/// Why a series cannot be post-processed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PostprocessError {
    #[error("low-pass cut-off {cutoff} Hz must be positive and below half the output rate ({nyquist:.6} Hz)")]
    Cutoff { cutoff: f64, nyquist: f64 },
    #[error("low-pass coefficients: {0}")]
    Coefficients(String),
    #[error("--lowpass needs uniformly spaced samples; set [dynamics] output_interval")]
    Uneven,
    #[error("--lowpass needs at least three samples")]
    TooFewSamples,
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
pub fn low_pass(
    series: &[f64],
    sample_rate: f64,
    cutoff: f64,
) -> Result<Vec<f64>, PostprocessError> {
    use biquad::{Biquad, Coefficients, DirectForm2Transposed, ToHertz, Type, Q_BUTTERWORTH_F64};
    if !(cutoff > 0.0 && cutoff < 0.5 * sample_rate) {
        return Err(PostprocessError::Cutoff {
            cutoff,
            nyquist: 0.5 * sample_rate,
        });
    }
    let coefficients = Coefficients::<f64>::from_params(
        Type::LowPass,
        sample_rate.hz(),
        cutoff.hz(),
        Q_BUTTERWORTH_F64,
    )
    .map_err(|e| PostprocessError::Coefficients(format!("{e:?}")))?;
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
/// (the samples must be uniform in time, but for a last one off the grid: set an output
/// interval).
pub fn ffr_probe_series(
    system: &MultibodySystem,
    sol: &DynamicSolution,
    cutoff: Option<f64>,
) -> Result<Vec<FfrProbeSeries>, PostprocessError> {
    let mut out = Vec::new();
    let t: Vec<f64> = sol.samples.iter().map(|s| s.t).collect();
    // An interrupted or failed run ends with its last completed step, off the output grid:
    // the filter runs over the uniform samples before it, and that last sample carries the
    // last filtered value.
    let (rate, uniform) = match (cutoff, t.len()) {
        (Some(_), n) if n >= 3 => {
            let dt = t[1] - t[0];
            let on_grid = 1 + t
                .windows(2)
                .take_while(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt)
                .count();
            if on_grid + 1 < n || on_grid < 3 || dt.is_nan() || dt <= 0.0 {
                return Err(PostprocessError::Uneven);
            }
            (1.0 / dt, on_grid)
        }
        (Some(_), _) => return Err(PostprocessError::TooFewSamples),
        (None, n) => (0.0, n),
    };
    let filtered = |series: &[f64], fc: f64| -> Result<Vec<f64>, PostprocessError> {
        let mut out = low_pass(&series[..uniform], rate, fc)?;
        let last = out.last().copied().unwrap_or(0.0);
        out.resize(series.len(), last);
        Ok(out)
    };
    for (b, body) in system.bodies.iter().enumerate() {
        let Some(flex) = body.modal() else {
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
                    axial_stress_filtered.push(filtered(series, fc)?);
                }
                let comps: Vec<Vec<f64>> = (0..3)
                    .map(|c| filtered(&deformation.iter().map(|d| d[c]).collect::<Vec<_>>(), fc))
                    .collect::<Result<_, _>>()?;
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

/// A body's pose [r, θ] (and FFR modal coordinates) in a report.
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
pub fn final_bodies(system: &MultibodySystem, q: &[f64]) -> Vec<FinalBody> {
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
