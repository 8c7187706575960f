//! The speed work of issue 17 must not cost reproducibility: the LDLᵀ-preconditioned
//! solves ([`icada_solver::linear`]), kept Newton matrices and reused factor storage give
//! bit-identical results for identical input, and the HMMWV-profile tire runs without the
//! LU fallback.

mod common;

use icada_solver::dynamics::DynamicSettings;
use icada_solver::multibody::integrator::solve_system;

/// `hmmwv_tire.toml` on a u × v mesh, its crown probe at node (0, v/2).
fn hmmwv_tire_at(u: usize, v: usize) -> icada_preprocessor::package::Package {
    let path = common::sample("hmmwv_tire.toml");
    let text = std::fs::read_to_string(&path)
        .expect("the bundled tire")
        .replace("mesh = [90, 24]", &format!("mesh = [{u}, {v}]"))
        .replace("node = [0, 12]", &format!("node = [0, {}]", v / 2));
    common::build_text(&path, &text)
}

#[test]
fn the_hmmwv_profile_tire_runs_bit_identically_twice() {
    let built = hmmwv_tire_at(24, 6);
    let settings = DynamicSettings {
        t_end: 6e-4,
        step: 1e-4,
        alpha: -0.1,
        output_interval: Some(1e-4),
        record_coordinates: true,
        ..DynamicSettings::default()
    };
    let first = solve_system(&built.model.system, &settings).expect("the tire inflates");
    let second = solve_system(&built.model.system, &settings).expect("the tire inflates");
    assert_eq!(first.steps, 6);
    assert_eq!(
        first.q, second.q,
        "final coordinates differ between identical runs"
    );
    for (a, b) in first.samples.iter().zip(&second.samples) {
        assert_eq!(
            a.coordinates, b.coordinates,
            "sample at t = {} differs",
            a.t
        );
        assert_eq!(a.probes, b.probes);
    }
    let p = &first.profile;
    assert_eq!(p.lu_fallbacks, 0, "{p:?}");
    // Modified Newton keeps its matrices: fewer factorizations than solves.
    assert!(p.factorizations < p.solves, "{p:?}");
    // The crown moves outwards under the 200 kPa ramp.
    let z0 = first.samples[0].probes[0][2];
    let z1 = first.samples.last().unwrap().probes[0][2];
    assert!(z1 > z0, "crown {z0} -> {z1}");
}

/// The damped, error-controlled settle (`hmmwv_tire_settle.toml` on a 24 × 6 mesh, 20 ms):
/// the one-pass viscoelastic kernel in parallel element chunks, the step ladder and the
/// Newton increment test give the same steps and bit-identical coordinates twice.
#[test]
fn the_damped_error_controlled_tire_runs_bit_identically_twice() {
    let path = common::sample("hmmwv_tire_settle.toml");
    let text = std::fs::read_to_string(&path).expect("the bundled settle case")
        + "\n[[probe]]\nname = \"crown\"\nplate = \"tire\"\nnode = [0, 3]\n";
    let built = common::build_text_with(&path, &text, &common::mesh(24, 6));
    let settings = DynamicSettings {
        t_end: 0.02,
        record_coordinates: true,
        ..built.model.dynamics.clone().expect("dynamics")
    };
    assert!(settings.step_control.is_some());
    let first = solve_system(&built.model.system, &settings).expect("the tire settles");
    let second = solve_system(&built.model.system, &settings).expect("the tire settles");
    assert_eq!(
        (
            first.steps,
            first.newton_iterations,
            first.jacobian_evaluations
        ),
        (
            second.steps,
            second.newton_iterations,
            second.jacobian_evaluations
        )
    );
    assert_eq!(first.q, second.q, "final coordinates differ");
    for (a, b) in first.samples.iter().zip(&second.samples) {
        assert_eq!((a.t, &a.coordinates), (b.t, &b.coordinates));
    }
    // Steps grew past the first rung (5 ms / 64) and every output time was hit.
    assert!(
        first.profile.largest_step_s >= 4.0 * 5e-3 / 64.0,
        "{:?}",
        first.profile
    );
    let times: Vec<f64> = first.samples.iter().map(|s| s.t).collect();
    for k in 1..=4 {
        let out = k as f64 * 5e-3;
        assert!(
            times.iter().any(|t| (t - out).abs() < 1e-12),
            "no sample at {out}: {times:?}"
        );
    }
}

/// The four-tire Jackal's saddle-point Newton matrix (rigid chassis and wheels, ANCF tires,
/// 45 constraint rows): with the Euler parameters' massless directions left out of the
/// equilibration and the stronger regularization where chains of replaced pivots overflow
/// L, its LDLᵀ preconditions every solve (before: L overflowed and every solve of the run
/// went through the sparse LU; 0.01 s took 2.2 s of solves against 0.5 s now).
#[test]
fn the_four_tire_jackal_solves_without_the_lu() {
    let built = common::build_sample("jackal_flexible_tires.toml");
    let settings = DynamicSettings {
        t_end: 2e-3,
        step: 2e-4,
        output_interval: Some(1e-3),
        ..DynamicSettings::default()
    };
    let solution = solve_system(&built.model.system, &settings).expect("the Jackal settles");
    let p = &solution.profile;
    assert_eq!(p.lu_fallbacks, 0, "{p:?}");
    assert!(p.solves > 0, "{p:?}");
}

/// Newton ends a fixed step without the residual at the last iterate when the kept matrix's
/// contraction predicts it below half the tolerance (`integrator.rs`): the 30-element cable
/// cantilever (0.2 s of its fall, h = 1e-3 s) skips that check on part of its steps, and its
/// tip stays within 5e-11 m of the same run at a tolerance 100× tighter at every output.
/// (Checking every last iterate, the two runs' tips differed by up to 2.9e-11 m: the 1e-6
/// tolerance's position error, ~1e-12 m per step per the sample's note, over 200 steps.)
#[test]
fn predicted_newton_convergence_skips_the_last_residual_without_losing_accuracy() {
    let built = common::build_sample("cable_cantilever.toml");
    let base = built.model.dynamics.clone().expect("dynamics");
    let run = |tolerance: f64| {
        let settings = DynamicSettings {
            t_end: 0.2,
            tolerance,
            output_interval: Some(0.01),
            ..base.clone()
        };
        solve_system(&built.model.system, &settings).expect("the cable falls")
    };
    let (loose, tight) = (run(1e-6), run(1e-8));
    let p = &loose.profile;
    // Each step that verified its last iterate evaluated one residual more than it solved.
    let evaluations = p.residuals + p.tangents;
    assert!(
        evaluations < p.solves + loose.steps,
        "no step was accepted on its predicted residual: {p:?}"
    );
    for (a, b) in loose.samples.iter().zip(&tight.samples) {
        for (pa, pb) in a.probes.iter().zip(&b.probes) {
            let gap = (0..pa.len())
                .map(|i| (pa[i] - pb[i]).abs())
                .fold(0.0, f64::max);
            assert!(gap <= 5e-11, "tip at t = {}: {pa:?} vs {pb:?}", a.t);
        }
    }
}

/// Anderson acceleration of modified Newton (`anderson_depth`, the integrator's module doc):
/// on 2 ms of the HMMWV-profile tire at 45 × 12 elements (the 200 kPa ramp, kept Newton
/// matrices) it takes fewer Newton iterations than the plain updates (measured: 123
/// against 146), and at every output both runs' crowns lie within 1e-11 m of a run at a
/// 100× tighter tolerance, 2e-8 of the crown's 0.5 mm motion (measured: up to 1.1e-12 m
/// accelerated, 3.3e-13 m plain).
#[test]
fn anderson_acceleration_saves_newton_iterations_at_the_same_accuracy() {
    let built = hmmwv_tire_at(45, 12);
    let base = built.model.dynamics.clone().expect("dynamics");
    let run = |depth: usize, tolerance: f64| {
        let settings = DynamicSettings {
            tolerance,
            anderson_depth: depth,
            ..base.clone()
        };
        solve_system(&built.model.system, &settings).expect("the tire inflates")
    };
    let (plain, accelerated) = (run(0, base.tolerance), run(5, base.tolerance));
    let tight = run(0, 1e-2 * base.tolerance);
    assert!(
        accelerated.newton_iterations < plain.newton_iterations,
        "accelerated {} against plain {} Newton iterations",
        accelerated.newton_iterations,
        plain.newton_iterations
    );
    assert_eq!(accelerated.samples.len(), tight.samples.len());
    for (run, name) in [(&plain, "plain"), (&accelerated, "accelerated")] {
        for (a, b) in run.samples.iter().zip(&tight.samples) {
            let gap = (0..3)
                .map(|i| (a.probes[0][i] - b.probes[0][i]).abs())
                .fold(0.0, f64::max);
            assert!(gap <= 1e-11, "{name} crown at t = {}: {gap:e} m off", a.t);
        }
    }
}

/// `anderson_depth` is checked on input: an integer from 0 to 20, named with its file.
#[test]
fn anderson_depth_is_checked_on_input() {
    let base = "name = \"flight\"\n[[body]]\nname = \"b\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.0]\n[dynamics]\nt_end = 1.0\nstep = 1.0e-2\n";
    for depth in ["-1", "21"] {
        let file = common::temp_file("m.toml", &format!("{base}anderson_depth = {depth}\n"));
        let loaded = icada_formats::model_file::read_model(&file).expect("parses");
        let Err(err) = icada_preprocessor::package::Package::compile(&loaded) else {
            panic!("anderson_depth = {depth} was accepted");
        };
        let err = err.to_string();
        assert!(
            err.contains("anderson_depth")
                && err.contains("from 0 to 20")
                && err.contains("m.toml"),
            "{err}"
        );
    }
    let file = common::temp_file("m.toml", &format!("{base}anderson_depth = 0\n"));
    let loaded = icada_formats::model_file::read_model(&file).expect("parses");
    let package = icada_preprocessor::package::Package::compile(&loaded).expect("depth 0 is valid");
    assert_eq!(package.model.dynamics.expect("dynamics").anderson_depth, 0);
}
