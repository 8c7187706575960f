//! The thesis's bulldozer run (§2.5.3, Figs. 12, 14-17), `bulldozer.toml` end to end: it
//! settles, a 150 kN forward force on the chassis node from 0.3 s to 1.5 s sets it rolling,
//! and it coasts to 3 s. A long validation run (about 4 minutes on 2 cores).
//! The thesis shows figures, not numbers; what they show is checked, with analytic bounds
//! where mechanics gives them.

use crate::common;

use icada_solver::multibody::integrator::solve_system;
use std::time::Instant;

#[test]
fn the_bulldozer_rolls_under_the_forward_force_and_coasts() {
    let b = common::build_sample("bulldozer.toml");
    let system = &b.model.system;
    let settings = b.model.dynamics.clone().unwrap();
    let start = Instant::now();
    let run = solve_system(system, &settings).expect("the bulldozer runs to 3 s");
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "bulldozer: {} steps, {} Newton iterations, {} halvings, {wall:.1} s wall",
        run.steps, run.newton_iterations, run.step_halvings
    );
    let probes = &system.structural.probes;
    let index = |name: &str| probes.iter().position(|p| p.name == name).unwrap();
    let (chassis, rim, rim_rx) = (index("chassis"), index("rim-fr"), index("rim-fr-rx"));
    let at = |t: f64| {
        run.samples
            .iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .unwrap()
    };
    let speed = |t: f64| at(t).probe_velocities[chassis][0];

    // Fig. 12: it moves forward only under the force (x0 = 3.28298145 m, Table 3); measured
    // 0.011 m at 0.4 s (the tires still settling) and 5.96 m at 3 s.
    let x = |t: f64| at(t).probes[chassis][0] - 3.28298145;
    assert!(x(0.3).abs() < 1e-6, "{}", x(0.3));
    assert!(x(3.0) > 4.0, "{}", x(3.0));

    // Fig. 15: pushed, it gains F Δt / (m + Σ I_y / r²): 3.278 m/s for the bare mass, less by
    // the wheels' spin inertia (rims 350 kg m², each 1578.6 kg tire between all of it at the
    // 0.5715 m bead and all at the 1.314 m tread: 2.89 to 3.16 m/s). Measured 2.914 m/s at
    // 1.5 s. Coasting, the contact damping slows it: measured 2.649 m/s at 3 s.
    let v_peak = speed(1.5);
    assert!((2.85..3.16).contains(&v_peak), "{v_peak}");
    assert!(speed(2.0) < v_peak && speed(3.0) < speed(2.0) && speed(3.0) > 0.5 * v_peak);

    // Fig. 14: the front-right rim's r_x[0] (probe r + r_x minus r) swings from 1 down to
    // about −1 as it rolls: measured min −0.98 (the rim turns 4.6 rad in the run).
    let rx0: Vec<f64> = run
        .samples
        .iter()
        .map(|s| s.probes[rim_rx][0] - s.probes[rim][0])
        .collect();
    let min = rx0.iter().copied().fold(f64::MAX, f64::min);
    assert!((rx0[0] - 1.0).abs() < 1e-12 && min < -0.95, "{min}");

    // Figs. 16-17: the normal-force centre of the front-right patch sits under the axle at
    // rest (measured 1e-13 m) and moves forward when rolling, as Blundell and Harty's rolling
    // tire (Fig. 18): measured mean +11 mm accelerating (0.5-1.5 s) and +23 mm coasting.
    let set = system
        .contacts
        .iter()
        .position(|c| c.name == "tread-fr")
        .unwrap();
    let shift = |a: f64, b: f64| {
        let v: Vec<f64> = run
            .samples
            .iter()
            .filter(|s| s.t >= a && s.t <= b)
            .filter_map(|s| {
                s.contacts[set]
                    .patch_centre
                    .map(|c| c[0] - s.probes[rim][0])
            })
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (rest, pushed, coasting) = (shift(0.2, 0.3), shift(0.5, 1.5), shift(1.6, 3.0));
    eprintln!("patch centre ahead of the axle: rest {rest:.2e}, pushed {pushed:.4}, coasting {coasting:.4} m");
    assert!(rest.abs() < 1e-3, "{rest}");
    assert!(pushed > 5e-3 && coasting > 5e-3, "{pushed} {coasting}");
}
