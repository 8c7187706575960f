//! Error-controlled step size for the generalized-α integrator (opt-in: `[dynamics]
//! local_error`).
//!
//! The local error of the Newmark position update is estimated from the change of the
//! algorithmic acceleration over the step (Zienkiewicz & Xie 1991):
//!
//!   e_j = |β − 1/6| h² |a₁,j − a₀,j|,
//!
//! scaled to metres by the coordinate's length scale (gradient coordinates by their
//! element's size), and measured as a root mean square over the free coordinates relative to
//! the tolerance: ε = ‖e‖_rms / tol (the weighted norm of DASSL and IDA).
//!
//! - A step with ε > 1 is taken again at half the size.
//! - After a step with ε ≤ (0.9/2)³, where the usual controller h·0.9·ε^(−1/3) would at least
//!   double it, the next step doubles, up to `max_step`.
//! - Steps change by factors of two only, so a Newton matrix stays valid over every run of
//!   equal steps, and a run is reproducible bit for bit.
//! - Steps stay on a ladder Δ/2^k, Δ the output interval: the first step is the largest
//!   rung not above `step`, and a step doubles only from a time that is a whole multiple of
//!   the doubled step (otherwise one more equal step first). Every step then ends on the
//!   output times without the short landing steps (each a new Newton matrix, and one more
//!   after it) that an unaligned sequence of doublings needs. `max_step` caps the ladder.
//!
//! The controller is the project's own.

/// ε below which the next step doubles: 0.9·ε^(−1/3) ≥ 2.
pub(super) const GROW_BELOW: f64 = 0.091_125;

/// The first step: the largest Δ/2^k (k ≥ 0) not above `step`, Δ the output interval; `step`
/// itself without one.
pub(super) fn ladder_start(step: f64, output_interval: Option<f64>) -> f64 {
    let Some(mut h) = output_interval.filter(|&d| d > 0.0 && d.is_finite()) else {
        return step;
    };
    while h > step * (1.0 + 1e-12) {
        h *= 0.5;
    }
    h
}

/// Whether `t` is a whole multiple of `step` (to round-off): steps of that size from `t`
/// stay on the ladder.
pub(super) fn on_ladder(t: f64, step: f64) -> bool {
    let r = t / step;
    (r - r.round()).abs() <= 1e-9 * r.max(1.0)
}

/// ε = ‖e‖_rms / tol of one step: `scale(j)` converts coordinate j to metres.
pub(super) fn error_ratio(
    beta: f64,
    h: f64,
    a0: &[f64],
    a1: &[f64],
    scale: impl Fn(usize) -> f64,
    tolerance: f64,
) -> f64 {
    if a0.is_empty() {
        return 0.0;
    }
    let c = (beta - 1.0 / 6.0).abs() * h * h;
    let sum: f64 = a0
        .iter()
        .zip(a1)
        .enumerate()
        .map(|(j, (x0, x1))| {
            let e = c * (x1 - x0) * scale(j);
            e * e
        })
        .sum();
    (sum / a0.len() as f64).sqrt() / tolerance
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_start_on_the_ladder_of_the_output_interval() {
        // 5 ms / 2^6 = 78.125 µs is the largest rung not above 0.1 ms.
        assert_eq!(ladder_start(1e-4, Some(5e-3)), 5e-3 / 64.0);
        assert_eq!(ladder_start(0.3, Some(0.25)), 0.25);
        assert_eq!(ladder_start(1e-4, None), 1e-4);
        // From t = 3h only h itself stays aligned; from t = 4h, 2h and 4h do as well.
        let h = 5e-3 / 64.0;
        assert!(on_ladder(3.0 * h, h) && !on_ladder(3.0 * h, 2.0 * h));
        assert!(on_ladder(4.0 * h, 2.0 * h) && on_ladder(4.0 * h, 4.0 * h));
    }

    #[test]
    fn the_estimate_is_the_newmark_truncation_term() {
        // One coordinate, a₁ − a₀ = 2 m/s², h = 0.1 s, β = ¼: e = (¼ − ⅙)·0.01·2 = 1/600 m.
        let eps = error_ratio(0.25, 0.1, &[1.0], &[3.0], |_| 1.0, 1e-3);
        assert!((eps - (1.0 / 600.0) / 1e-3).abs() < 1e-12, "{eps}");
        // Root mean square over coordinates, scaled per coordinate.
        let eps = error_ratio(0.25, 0.1, &[0.0, 0.0], &[2.0, 0.0], |j| [1.0, 5.0][j], 1.0);
        let e: f64 = (0.25 - 1.0 / 6.0) * 0.01 * 2.0;
        assert!((eps - (e * e / 2.0).sqrt()).abs() < 1e-15);
        // Constant acceleration (a free fall): no error, the step may grow.
        assert_eq!(
            error_ratio(0.3, 0.1, &[-9.81], &[-9.81], |_| 1.0, 1e-9),
            0.0
        );
        assert!(GROW_BELOW > 0.0 && 0.9 * GROW_BELOW.powf(-1.0 / 3.0) >= 2.0 - 1e-12);
    }
}
