//! Error-controlled steps (`[dynamics] local_error`, `max_step`): the step halves while the
//! local error estimate |β − 1/6| h² |a₁ − a₀| exceeds the tolerance and doubles while it is
//! far below (solver/src/multibody/step_control.rs).

mod common;

use icada_solver::dynamics::{DynamicSettings, DynamicSolution, StepControl};
use icada_solver::multibody::integrator::solve_system;

fn run(
    package: &icada_preprocessor::package::Package,
    settings: &DynamicSettings,
) -> DynamicSolution {
    let sol = solve_system(&package.model.system, settings).expect("a run");
    assert_eq!(sol.end, icada_solver::dynamics::RunEnd::Completed);
    sol
}

/// Free flight under gravity has a constant acceleration, so the estimate is zero: the steps
/// double from 1 ms up to `max_step`, and the Newmark update stays the exact parabola
/// x₀ + v₀t + ½gt² (analytic).
#[test]
fn free_flight_steps_grow_to_the_largest_step_and_stay_exact() {
    let file = common::temp_file(
        "flight.toml",
        r#"name = "flight"
gravity = [0.0, 0.0, -9.81]
[[body]]
name = "ball"
mass = 2.0
inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
position = [0.0, 0.0, 1.0]
velocity = [3.0, 0.0, 4.0]
[dynamics]
t_end = 2.0
step = 1.0e-3
output_interval = 0.25
local_error = 1.0e-9
"#,
    );
    let package = common::build_file(&file, &Default::default());
    let settings = package.model.dynamics.clone().expect("dynamics");
    assert_eq!(
        settings.step_control,
        Some(StepControl {
            local_error: 1e-9,
            max_step: 0.25
        }),
        "max_step defaults to the output interval"
    );
    let sol = run(&package, &settings);
    assert_eq!(sol.profile.largest_step_s, 0.25);
    assert_eq!(sol.step_halvings, 0);
    // 1, 2, 4, … 128 ms, then 250 ms steps to the output times: 18 steps, not 2,000.
    assert!(sol.steps <= 20, "{} steps", sol.steps);
    let t = 2.0;
    let exact = [3.0 * t, 0.0, 1.0 + 4.0 * t - 0.5 * 9.81 * t * t];
    let last = &sol.samples.last().unwrap().bodies[0];
    for (x, e) in last.iter().zip(exact) {
        assert!((x - e).abs() < 1e-9, "{x} vs {e}");
    }
}

/// A pendulum released from horizontal, started with a step far too large (0.2 s for a
/// 1.6 s period): the estimate rejects it and halves it until the local error is below
/// 1 µm, and the steps grow and shrink along the swing. The position at 2 s stays within
/// the sum of the local errors the steps allowed (√n · local_error per step for an RMS over
/// n coordinates) of a fixed-step reference at 1e-5 s.
#[test]
fn a_pendulum_started_with_a_large_step_is_held_to_its_local_error() {
    let package = common::build_sample("rigid_pendulum.toml");
    let fixed = DynamicSettings {
        step: 1e-5,
        output_interval: Some(0.5),
        ..package.model.dynamics.clone().expect("dynamics")
    };
    let reference = run(&package, &fixed);
    let local_error = 1e-6;
    let controlled = DynamicSettings {
        step: 0.2,
        step_control: Some(StepControl {
            local_error,
            max_step: 0.5,
        }),
        ..fixed.clone()
    };
    let sol = run(&package, &controlled);
    let rejected = sol
        .profile
        .halvings_by_cause
        .get("the local error estimate is above local_error")
        .copied()
        .unwrap_or(0);
    assert!(rejected >= 3, "{:?}", sol.profile.halvings_by_cause);
    assert!(sol.profile.smallest_step_s < 0.2 / 8.0);
    assert!(sol.profile.largest_step_s > 2.0 * sol.profile.smallest_step_s);
    let a = &sol.samples.last().unwrap().bodies[0];
    let b = &reference.samples.last().unwrap().bodies[0];
    let error = (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    let bound = (7.0f64).sqrt() * local_error * sol.steps as f64;
    eprintln!(
        "pendulum: {} steps ({} rejected, {:.2e}..{:.2e} s) against 200,000; position error {error:.2e} m, bound {bound:.2e} m",
        sol.steps, rejected, sol.profile.smallest_step_s, sol.profile.largest_step_s
    );
    assert!(error < bound, "{error:.3e} vs {bound:.3e}");
    assert!(sol.steps < 20_000, "{}", sol.steps);
}

/// `max_step` needs `local_error`, and both are checked on input.
#[test]
fn step_control_inputs_are_checked() {
    let base = "name = \"flight\"\n[[body]]\nname = \"b\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.0]\n[dynamics]\nt_end = 1.0\nstep = 1.0e-2\n";
    for (extra, expected) in [
        ("max_step = 0.1\n", "give local_error too"),
        ("local_error = -1.0\n", "must be a positive length"),
        (
            "local_error = 1e-6\nmax_step = 1e-3\n",
            "must be at least the first step",
        ),
    ] {
        let file = common::temp_file("m.toml", &format!("{base}{extra}"));
        let loaded = icada_formats::model_file::read_model(&file).expect("parses");
        let Err(err) = icada_preprocessor::package::Package::compile(&loaded) else {
            panic!("`{extra}` was accepted");
        };
        let err = err.to_string();
        assert!(err.contains(expected) && err.contains("m.toml"), "{err}");
    }
}

/// The HMMWV-profile tire with Chrono's structural damping (α = 0.15 s), inflated over 1 ms
/// and settling under gravity for 0.1 s (`hmmwv_tire_settle.toml` on a 16 × 4 mesh): the
/// error-controlled run (local error 10 µm, steps from 0.1 ms up to 5 ms) reaches the crown
/// growth of a fixed-step run at 50 µs to within 0.1 % (issue 17's accuracy criterion) in a
/// small fraction of its steps.
#[test]
fn the_damped_tire_settles_with_few_steps_to_the_fixed_step_growth() {
    let path = common::sample("hmmwv_tire_settle.toml");
    let text = std::fs::read_to_string(&path).unwrap()
        + "\n[[probe]]\nname = \"crown\"\nplate = \"tire\"\nnode = [0, 2]\n";
    let package = common::build_text_with(&path, &text, &common::mesh(16, 4));
    let controlled = package.model.dynamics.clone().expect("dynamics");
    assert!(controlled.step_control.is_some());
    let fixed = DynamicSettings {
        step: 5e-5,
        step_control: None,
        ..controlled.clone()
    };
    let growth = |sol: &DynamicSolution| {
        let z = |s: &icada_solver::dynamics::Sample| s.probes[0][2];
        z(sol.samples.last().unwrap()) - z(&sol.samples[0])
    };
    let (a, b) = (run(&package, &controlled), run(&package, &fixed));
    let (ga, gb) = (growth(&a), growth(&b));
    eprintln!(
        "damped 16 x 4 tire, crown growth at 0.1 s: {:.6e} m in {} steps (error-controlled), {:.6e} m in {} steps (fixed 50 us): {:.2e} relative",
        ga,
        a.steps,
        gb,
        b.steps,
        (ga - gb).abs() / gb.abs()
    );
    assert!(gb > 1e-4, "the crown grows: {gb:.3e} m");
    assert!((ga - gb).abs() <= 1e-3 * gb.abs(), "{ga:.6e} vs {gb:.6e}");
    assert!(a.steps * 20 < b.steps, "{} vs {}", a.steps, b.steps);
}
