//! Gauss–Legendre quadrature on an interval, and tensor-product rules as plain data.
//!
//! Nodes are the roots of the Legendre polynomial P_n, found by Newton iteration from the
//! Chebyshev estimate cos(π(i − ¼)/(n + ½)); weights w_i = 2 / ((1 − x_i²) P_n'(x_i)²).
//! Exact for polynomials of degree ≤ 2n − 1. Written here because it is twenty lines and
//! keeps the rule reproducible to the last bit.

/// Rules on [−1, 1] computed once per point count (up to this many points).
const CACHED_RULES: usize = 64;

/// Gauss–Legendre points and weights on `[a, b]` with `n ≥ 1` points.
pub fn gauss_legendre(n: usize, a: f64, b: f64) -> Vec<(f64, f64)> {
    assert!(n >= 1, "a Gauss rule needs at least one point");
    static RULES: [std::sync::OnceLock<Vec<(f64, f64)>>; CACHED_RULES + 1] =
        [const { std::sync::OnceLock::new() }; CACHED_RULES + 1];
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let map = |reference: &[(f64, f64)]| {
        let mut rule: Vec<(f64, f64)> = reference
            .iter()
            .map(|&(x, w)| (mid - half * x, half * w))
            .collect();
        rule.sort_by(|p, q| p.0.total_cmp(&q.0));
        rule
    };
    match RULES.get(n) {
        Some(cell) => map(cell.get_or_init(|| reference_rule(n))),
        None => map(&reference_rule(n)),
    }
}

/// Nodes x_i (roots of P_n, by Newton from the Chebyshev estimate) and weights on [−1, 1].
fn reference_rule(n: usize) -> Vec<(f64, f64)> {
    let mut rule = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        if d != 0.0 {
            dp = d;
        }
        rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    rule
}

/// P_n(x) and P_n'(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=10 {
            let rule = gauss_legendre(n, 0.0, 2.0);
            for deg in 0..(2 * n) {
                let num: f64 = rule.iter().map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = 2f64.powi(deg as i32 + 1) / (deg as f64 + 1.0);
                assert!((num - exact).abs() <= 1e-13 * exact, "n={n} deg={deg}");
            }
        }
    }
}
