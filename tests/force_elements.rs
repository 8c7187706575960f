//! Spring–dampers in the Newton matrix: a stiff bushing between two bodies.

use icada_solver::multibody::integrator::solve_system;
use nalgebra::{Matrix2, SymmetricEigen, Vector2};

/// `bushing.toml`: blocks a, b (1 kg) on slides, ground–a k₁ = 1e4 N/m, a–b k₂ = 1e8 N/m,
/// released with the bushing stretched δ = 1 mm, h = 1 ms, α = 0 (trapezoidal). Reference:
/// the trapezoidal rule's exact discrete solution of M ẍ + K x = 0 from rest,
/// x_n = Σ_i φ_i (φ_iᵀ x₀) cos(n θ_i), tan(θ_i/2) = ω_i h/2 (it maps each mode's
/// (ω x, ẋ) by a rotation). Measured: the nominal 200 steps, 3 iterations per step, and the
/// positions equal to the reference to 4.4e-15 m (asserted 1e-12 m, the Newton tolerance 1e-10
/// on forces of ~1e5 N). Without the springs' own tangent the
/// coupling a–b (k₂βh² = 25 against the 1 kg mass) was missing from the Newton matrix: the
/// step was halved to h/16 and took 35,236 iterations.
#[test]
fn stiff_bushing_takes_the_nominal_step_and_matches_the_discrete_solution() {
    let path = icada_samples::cases_dir().join("bushing.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let loaded = icada_formats::model_file::parse_model(&path, text).unwrap();
    let b = icada_preprocessor::package::Package::compile(&loaded).unwrap();
    let settings = b.model.dynamics.as_ref().unwrap();
    let sol = solve_system(&b.model.system, settings).unwrap();
    let h = settings.step;
    assert_eq!((sol.steps, sol.step_halvings), (200, 0));
    assert!(
        sol.newton_iterations <= 4 * sol.steps,
        "{} iterations",
        sol.newton_iterations
    );
    let (k1, k2, delta): (f64, f64, f64) = (1.0e4, 1.0e8, 1.0e-3);
    let eig = SymmetricEigen::new(Matrix2::<f64>::new(k1 + k2, -k2, -k2, k2));
    let x0 = Vector2::new(0.0, delta);
    let discrete = |n: usize| -> Vector2<f64> {
        (0..2)
            .map(|i| {
                let phi = eig.eigenvectors.column(i).into_owned();
                let theta = 2.0 * (eig.eigenvalues[i].sqrt() * h / 2.0).atan();
                phi * phi.dot(&x0) * (n as f64 * theta).cos()
            })
            .sum()
    };
    let mut worst: f64 = 0.0;
    for s in &sol.samples {
        let n = (s.t / h).round() as usize;
        let x = Vector2::new(s.bodies[0][0] - 1.0, s.bodies[1][0] - 2.0);
        worst = worst.max((x - discrete(n)).amax());
    }
    eprintln!(
        "bushing: {} steps, {} iterations, {} Jacobians, max |x − x_discrete| {worst:.2e} m",
        sol.steps, sol.newton_iterations, sol.jacobian_evaluations
    );
    assert!(worst < 1e-9 * delta, "{worst}");
}
