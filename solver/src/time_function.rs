//! Scalar time functions that scale loads: constant, ramp, step, piecewise linear, sine.

use serde::{Deserialize, Serialize};

/// f(t), dimensionless.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum TimeFunction {
    /// f = 1.
    #[default]
    Constant,
    /// f = t/T for t < T, then 1.
    Ramp { duration: f64 },
    /// f = 0 before `time`, 1 after.
    Step { time: f64 },
    /// Linear between (t, f) points sorted by t, constant outside.
    PiecewiseLinear { points: Vec<(f64, f64)> },
    /// f = offset + amplitude · sin(2π·frequency·t + phase).
    Sine {
        amplitude: f64,
        frequency: f64,
        phase: f64,
        offset: f64,
    },
}

impl TimeFunction {
    pub fn value(&self, t: f64) -> f64 {
        match self {
            TimeFunction::Constant => 1.0,
            TimeFunction::Ramp { duration } => (t / duration).clamp(0.0, 1.0),
            TimeFunction::Step { time } => f64::from(u8::from(t >= *time)),
            TimeFunction::PiecewiseLinear { points } => {
                let Some(first) = points.first() else {
                    return 0.0;
                };
                if t <= first.0 {
                    return first.1;
                }
                for w in points.windows(2) {
                    let ((t0, f0), (t1, f1)) = (w[0], w[1]);
                    if t <= t1 {
                        return if t1 > t0 {
                            f0 + (f1 - f0) * (t - t0) / (t1 - t0)
                        } else {
                            f1
                        };
                    }
                }
                points.last().map_or(0.0, |p| p.1)
            }
            TimeFunction::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => offset + amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values() {
        assert_eq!(TimeFunction::Ramp { duration: 2.0 }.value(0.5), 0.25);
        assert_eq!(TimeFunction::Ramp { duration: 2.0 }.value(3.0), 1.0);
        assert_eq!(TimeFunction::Step { time: 1.0 }.value(0.99), 0.0);
        let p = TimeFunction::PiecewiseLinear {
            points: vec![(0.0, 0.0), (1.0, 2.0), (2.0, 0.0)],
        };
        assert_eq!(p.value(0.5), 1.0);
        assert_eq!(p.value(1.5), 1.0);
        assert_eq!(p.value(5.0), 0.0);
        let s = TimeFunction::Sine {
            amplitude: 2.0,
            frequency: 0.25,
            phase: 0.0,
            offset: 1.0,
        };
        assert!((s.value(1.0) - 3.0).abs() < 1e-15);
    }
}
