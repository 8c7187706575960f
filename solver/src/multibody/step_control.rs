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
//!
//! The controller is the project's own.

/// ε below which the next step doubles: 0.9·ε^(−1/3) ≥ 2.
pub(super) const GROW_BELOW: f64 = 0.091_125;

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
