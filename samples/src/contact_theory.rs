//! Closed-form references for the contact cases (the penalty law of thesis eq. 3).

/// Static penetration of a body of mass `mass` resting on `points` equal penalty springs of
/// stiffness `stiffness` under gravity `g`: m g / (n k_p) (m).
pub fn rest_penetration(mass: f64, g: f64, stiffness: f64, points: usize) -> f64 {
    mass * g / (points as f64 * stiffness)
}

/// Acceleration of a block sliding down a plane inclined at `angle_deg` with Coulomb
/// friction μ: g (sin α − μ cos α) (m/s²).
pub fn slide_acceleration(g: f64, angle_deg: f64, mu: f64) -> f64 {
    let a = angle_deg.to_radians();
    g * (a.sin() - mu * a.cos())
}

/// Steady creep speed of a block held on a plane inclined at `angle_deg` by the smoothed
/// friction of eq. 3 (μ > tan α): μ f_n sin(π v / (2 v_s)) = f_n tan α, so
/// v = v_s (2/π) asin(tan α / μ) (m/s).
pub fn creep_speed(angle_deg: f64, mu: f64, slip_velocity: f64) -> f64 {
    let a = angle_deg.to_radians();
    slip_velocity * std::f64::consts::FRAC_2_PI * (a.tan() / mu).asin()
}
