//! Time functions of loads and the `[dynamics]` settings, checked with their keys.

use super::*;
use icada_formats::model_file::{DynamicsInput, TimeFunctionInput};
use icada_solver::time_function::TimeFunction;

/// Largest `anderson_depth`: beyond it the differences are nearly dependent anyway.
const MAX_ANDERSON_DEPTH: i64 = 20;

/// The `[static]` settings, checked, and the `[dynamics]` settings if given.
pub(super) fn read_settings(
    loaded: &LoadedModel,
) -> Result<(StaticSettings, Option<DynamicSettings>), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let s = &m.statics;
    let at = |k: &str| root("static").key(k);
    if !(1..=100_000).contains(&s.load_steps) {
        return Err(err(
            at("load_steps"),
            format!("must be between 1 and 100000, got {}", s.load_steps),
        ));
    }
    if !(1..=1000).contains(&s.max_iterations) {
        return Err(err(
            at("max_iterations"),
            format!("must be between 1 and 1000, got {}", s.max_iterations),
        ));
    }
    for (key, v) in [
        ("residual_tolerance", s.residual_tolerance),
        ("increment_tolerance", s.increment_tolerance),
    ] {
        if !(v > 0.0 && v < 1.0) {
            return Err(err(at(key), format!("must lie in (0, 1), got {v}")));
        }
    }
    let settings = StaticSettings {
        load_steps: s.load_steps as usize,
        max_iterations: s.max_iterations as usize,
        residual_tolerance: s.residual_tolerance,
        increment_tolerance: s.increment_tolerance,
        ..StaticSettings::default()
    };
    let dynamics = match &m.dynamics {
        None => None,
        Some(d) => {
            Some(dynamic_settings(d).map_err(|(key, msg)| err(root("dynamics").key(key), msg))?)
        }
    };
    Ok((settings, dynamics))
}

/// Checks and converts a load time history (shared with the multibody builder).
pub fn time_function_of(t: &TimeFunctionInput) -> Result<TimeFunction, String> {
    time_function(t)
}

/// Checks and converts a load time history.
pub(super) fn time_function(t: &TimeFunctionInput) -> Result<TimeFunction, String> {
    let finite = |v: f64, what: &str| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{what} must be finite"))
        }
    };
    Ok(match t {
        TimeFunctionInput::Constant => TimeFunction::Constant,
        TimeFunctionInput::Ramp { duration } => {
            if !(*duration > 0.0 && duration.is_finite()) {
                return Err(format!("ramp duration must be positive, got {duration}"));
            }
            TimeFunction::Ramp {
                duration: *duration,
            }
        }
        TimeFunctionInput::Step { time } => TimeFunction::Step {
            time: finite(*time, "step time")?,
        },
        TimeFunctionInput::PiecewiseLinear { points } => {
            if points.is_empty() {
                return Err("piecewise-linear needs at least one point".to_string());
            }
            for w in points.windows(2) {
                if w[1][0] < w[0][0] || w[1][0].is_nan() {
                    return Err(format!(
                        "piecewise-linear times must increase, got {} after {}",
                        w[1][0], w[0][0]
                    ));
                }
            }
            if points.iter().flatten().any(|v| !v.is_finite()) {
                return Err("piecewise-linear points must be finite".to_string());
            }
            TimeFunction::PiecewiseLinear {
                points: points.iter().map(|p| (p[0], p[1])).collect(),
            }
        }
        TimeFunctionInput::Sine {
            amplitude,
            frequency,
            phase,
            offset,
        } => TimeFunction::Sine {
            amplitude: finite(*amplitude, "amplitude")?,
            frequency: finite(*frequency, "frequency")?,
            phase: finite(*phase, "phase")?,
            offset: finite(*offset, "offset")?,
        },
    })
}

/// Checks and converts the `[dynamics]` table.
pub(super) fn dynamic_settings(
    d: &DynamicsInput,
) -> Result<DynamicSettings, (&'static str, String)> {
    if !(d.step > 0.0 && d.step.is_finite()) {
        return Err((
            "step",
            format!("time step must be positive, got {}", d.step),
        ));
    }
    if !(d.t_end > 0.0 && d.t_end.is_finite()) {
        return Err((
            "t_end",
            format!("end time must be after the start (0 s), got {}", d.t_end),
        ));
    }
    if d.method == "generalized-alpha" {
        let r = d.rho_inf.ok_or((
            "rho_inf",
            "generalized-alpha needs `rho_inf` in [0, 1]".to_string(),
        ))?;
        if !(0.0..=1.0).contains(&r) {
            return Err(("rho_inf", format!("must lie in [0, 1], got {r}")));
        }
        if d.alpha != 0.0 {
            return Err((
                "alpha",
                "generalized-alpha takes `rho_inf`, not `alpha`".to_string(),
            ));
        }
        // Chung & Hulbert (1993) in the Arnold–Brüls convention.
        let (alpha_m, alpha_f) = ((2.0 * r - 1.0) / (r + 1.0), r / (r + 1.0));
        return checked_common(d).map(|base| DynamicSettings {
            alpha: -alpha_f,
            alpha_m,
            ..base
        });
    } else if d.method != "hht" {
        return Err((
            "method",
            format!(
                "unknown method `{}` (expected hht or generalized-alpha)",
                d.method
            ),
        ));
    }
    let alpha = match d.rho_inf {
        Some(r) if !(0.5..=1.0).contains(&r) => {
            return Err(("rho_inf", format!("must lie in [0.5, 1], got {r}")))
        }
        Some(_) if d.alpha != 0.0 => {
            return Err(("rho_inf", "give either alpha or rho_inf".to_string()))
        }
        Some(r) => (r - 1.0) / (r + 1.0),
        None => d.alpha,
    };
    if !(-1.0 / 3.0 - 1e-12..=0.0).contains(&alpha) {
        return Err((
            "alpha",
            format!("HHT α must lie in [-1/3, 0], got {}", d.alpha),
        ));
    }
    checked_common(d).map(|base| DynamicSettings { alpha, ..base })
}

/// Output interval and tolerance checks, and the settings shared by both methods.
pub(super) fn checked_common(d: &DynamicsInput) -> Result<DynamicSettings, (&'static str, String)> {
    if let Some(o) = d.output_interval {
        if !(o > 0.0 && o.is_finite()) {
            return Err(("output_interval", format!("must be positive, got {o}")));
        }
    }
    if !(d.tolerance > 0.0 && d.tolerance < 1.0) {
        return Err((
            "tolerance",
            format!("must lie in (0, 1), got {}", d.tolerance),
        ));
    }
    let defaults = DynamicSettings::default();
    let constraint_tolerance = match d.constraint_tolerance {
        None => defaults.constraint_tolerance,
        Some(c) if c > 0.0 && c < 1.0 => c,
        Some(c) => {
            return Err((
                "constraint_tolerance",
                format!("must lie in (0, 1) (m, rad), got {c}"),
            ))
        }
    };
    let anderson_depth = match d.anderson_depth {
        None => defaults.anderson_depth,
        Some(m) if (0..=MAX_ANDERSON_DEPTH).contains(&m) => m as usize,
        Some(m) => {
            return Err((
                "anderson_depth",
                format!("must be an integer from 0 to {MAX_ANDERSON_DEPTH}, got {m}"),
            ))
        }
    };
    Ok(DynamicSettings {
        t_end: d.t_end,
        step: d.step,
        output_interval: d.output_interval,
        tolerance: d.tolerance,
        constraint_tolerance,
        project_velocities: d.project_velocities,
        step_control: step_control(d)?,
        anderson_depth,
        ..defaults
    })
}

/// `local_error` and `max_step`: error-controlled steps between the first step and
/// `max_step` (default the output interval, or t_end/100 when every step is recorded).
fn step_control(d: &DynamicsInput) -> Result<Option<StepControl>, (&'static str, String)> {
    let Some(local_error) = d.local_error else {
        return match d.max_step {
            Some(_) => Err((
                "max_step",
                "applies to error-controlled steps: give local_error too".to_string(),
            )),
            None => Ok(None),
        };
    };
    if !(local_error > 0.0 && local_error.is_finite()) {
        return Err((
            "local_error",
            format!("must be a positive length (m), got {local_error}"),
        ));
    }
    let max_step = d
        .max_step
        .unwrap_or_else(|| d.output_interval.unwrap_or(d.t_end / 100.0));
    if !(max_step.is_finite() && max_step >= d.step) {
        return Err((
            "max_step",
            format!(
                "must be at least the first step {} s, got {max_step}",
                d.step
            ),
        ));
    }
    Ok(Some(StepControl {
        local_error,
        max_step,
    }))
}
