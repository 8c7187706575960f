//! A real vehicle on the ground: the Clearpath Jackal URDF on four flexible ANCF tires
//! (`jackal_bump_track.toml`) standing on a bump track, solved by `icada static` with
//! contact, and a run started from that equilibrium.

mod common;

use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::system::{Loading, StartState};
use icada_solver::statics::solve_static;
use icada_solver::terms::contact::summaries_under;

/// At equilibrium the four tires carry the robot's weight: Σ f_n = m g (19.446 kg,
/// 190.765 N) within 1e-3 (measured 2.8e-15), every tire loaded, the front axle more than the
/// rear (the chassis centre of mass is 12 mm ahead of the axles' midpoint), and the friction
/// forces negligible (no tangential load: below 1e-3 N per tire). Started there, a run stays
/// at rest (kinetic energy below 1e-8 J over 10 steps) on one Jacobian.
#[test]
fn jackal_stands_on_its_four_tires_and_stays_at_rest() {
    let b = common::build_sample("jackal_bump_track.toml");
    let system = &b.model.system;
    let sol = solve_static(system, &b.model.statics).expect("static equilibrium");
    let at_rest = vec![0.0; sol.q.len()];
    let contacts = summaries_under(system, &sol.q, &at_rest, Loading::Static(1.0));
    let weight = system.total_mass() * 9.81;
    let total: f64 = contacts.iter().map(|c| c.normal_force).sum();
    eprintln!(
        "jackal: Σ f_n {total:.6} N vs m g {weight:.6} N ({:.2e}); {:?}",
        (total - weight).abs() / weight,
        contacts
            .iter()
            .map(|c| (c.name.as_str(), c.points_in_contact, c.normal_force))
            .collect::<Vec<_>>()
    );
    assert!(
        (total - weight).abs() <= 1e-3 * weight,
        "{total} vs {weight}"
    );
    assert_eq!(contacts.len(), 4);
    for c in &contacts {
        assert!(
            c.normal_force > 0.15 * weight,
            "{}: {}",
            c.name,
            c.normal_force
        );
        assert!(c.friction_force < 1e-3, "{}: {}", c.name, c.friction_force);
    }
    let axle = |prefix: &str| -> f64 {
        contacts
            .iter()
            .filter(|c| c.name.starts_with(prefix))
            .map(|c| c.normal_force)
            .sum()
    };
    assert!(axle("front") > axle("rear"));
    // The broad phase tests only the elements near the track (bump-track mesh, parry BVH)
    // and drops no touching point: measured 128 of 576 elements tested (448 skipped).
    let bp = icada_solver::terms::contact::broad_phase(system, &sol.q, &at_rest);
    eprintln!("jackal broad phase: {bp:?}");
    assert_eq!(bp.groups, 576);
    assert_eq!(bp.missed, 0, "{bp:?}");
    assert!(bp.skipped >= 3 * bp.groups / 4, "{bp:?}");

    let mut started = system.clone();
    started.start = Some(StartState {
        q: sol.q.clone(),
        lambda: sol.lambda.clone(),
    });
    let mut settings = b.model.dynamics.clone().unwrap();
    settings.t_end = 10.0 * settings.step;
    let run = solve_system(&started, &settings).expect("run from rest");
    let ke = run
        .samples
        .iter()
        .map(|s| s.kinetic_energy)
        .fold(0.0, f64::max);
    eprintln!(
        "jackal from rest: {} steps, {} iterations, {} Jacobians, max KE {ke:.2e} J",
        run.steps, run.newton_iterations, run.jacobian_evaluations
    );
    assert!(ke < 1e-8, "{ke}");
    assert_eq!(run.step_halvings, 0);
}
