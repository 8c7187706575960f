//! Validation against the thesis tables (chapter 4) and beam theory, through the same
//! runner as `icada validate`.

mod common;

use icada_samples::{cases, Case};
use icada_validation::run_one;

fn case(name: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name == name)
        .expect("case exists")
}

/// Every run of `source` reproduces its published value within the run's tolerance.
fn assert_table(case_name: &str, source: &str) {
    let c = case(case_name);
    let runs: Vec<_> = c.runs.iter().filter(|r| r.source == source).collect();
    assert!(!runs.is_empty(), "no runs cite {source}");
    for run in runs {
        let r = run_one(&c, run);
        let value = r.value.unwrap_or_else(|| {
            panic!(
                "{:?} {} {:?} failed: {:?}",
                r.formulation, r.element, r.elements, r.error
            )
        });
        let reference = run.reference.expect("tabulated");
        let tol = run.tolerance.expect("tabulated runs carry a tolerance");
        let rel = ((value - reference) / reference).abs();
        assert!(
            rel <= tol,
            "{source}: {:?} {} plane {:?}, {:?} elements: {value:.10} vs {reference} (rel {rel:.2e} > {tol:.0e})",
            r.formulation,
            r.element,
            r.plane,
            r.elements
        );
    }
}

#[test]
fn tip_deflection_matches_table13_plane_stress_and_strain() {
    assert_table("slender-cantilever", "thesis Table 13");
}

#[test]
fn tip_deflection_matches_table15_every_formulation() {
    assert_table("slender-cantilever", "thesis Table 15");
}

/// Table 16/17 values are held out: every formulation and element count must run; EAS-2 may
/// break down in the thick beam past ~25 elements (§4.6.2) and must then report an error.
#[test]
fn held_out_cases_run_for_every_formulation_and_mesh() {
    for name in ["thick-cantilever", "curved-cantilever"] {
        let c = case(name);
        for run in &c.runs {
            let r = run_one(&c, run);
            let eas2_breakdown =
                name == "thick-cantilever" && run.formulation == "EAS-2" && run.elements > Some(25);
            match (r.value, &r.error) {
                (Some(v), None) => assert!(v.is_finite()),
                (None, Some(e)) if eas2_breakdown => assert!(e.contains("no convergence"), "{e}"),
                other => panic!(
                    "{name} {:?} {:?} elements: {other:?}",
                    r.formulation, r.elements
                ),
            }
            assert!(run.reference.is_none(), "held-out values must stay null");
        }
    }
}

/// Relative error of a 3-D run against beam theory.
fn beam3d_error(
    case_name: &str,
    formulation: &str,
    elements: usize,
    quantity: Option<&str>,
) -> f64 {
    let c = case(case_name);
    let run = c
        .runs
        .iter()
        .find(|r| {
            r.formulation == formulation && r.elements == Some(elements) && r.quantity == quantity
        })
        .expect("run exists");
    let r = run_one(&c, run);
    r.relative_error.expect("converged with a reference")
}

/// SSM (eq. 26–29) removes the Poisson locking of GCM in the spatial beam: with 50 elements
/// SSM is within 2e-4 of Timoshenko theory (discretization + shear-correction modelling),
/// GCM stays more than 20 % too stiff.
#[test]
fn beam3d_tip_load_ssm_matches_beam_theory_and_gcm_locks() {
    for q in ["tip u_y", "tip u_z"] {
        let ssm = beam3d_error("beam3d-cantilever", "SSM", 50, Some(q));
        let ecm = beam3d_error("beam3d-cantilever", "ECM", 50, Some(q));
        let gcm = beam3d_error("beam3d-cantilever", "GCM", 50, Some(q));
        assert!(ssm <= 2e-4, "{q}: SSM rel. error {ssm:e}");
        assert!(ecm <= 2e-4, "{q}: ECM rel. error {ecm:e}");
        assert!(gcm >= 0.2, "{q}: GCM should lock, rel. error {gcm:e}");
        let coarse = beam3d_error("beam3d-cantilever", "SSM", 5, Some(q));
        assert!(coarse > ssm, "{q}: SSM must converge with refinement");
    }
}

/// Gravity sag: SSM within 5e-4 of Timoshenko at 50 elements, converging; GCM locked.
#[test]
fn beam3d_gravity_sag_matches_beam_theory() {
    let ssm = beam3d_error("beam3d-gravity", "SSM", 50, None);
    assert!(ssm <= 5e-4, "SSM rel. error {ssm:e}");
    assert!(beam3d_error("beam3d-gravity", "SSM", 10, None) > ssm);
    assert!(beam3d_error("beam3d-gravity", "GCM", 50, None) >= 0.2);
}

/// Axial bar: the clamped section cannot contract, so the ANCF bar is slightly stiff near
/// the clamp; the error shrinks with refinement and is below 0.5 % at 50 elements.
#[test]
fn beam3d_axial_elongation_converges_to_bar_theory() {
    let fine = beam3d_error("beam3d-axial", "SSM", 50, None);
    let coarse = beam3d_error("beam3d-axial", "SSM", 5, None);
    assert!(fine <= 5e-3, "rel. error {fine:e}");
    assert!(coarse > fine);
}

fn run_values(
    case_name: &str,
    pick: impl Fn(&icada_samples::Run) -> bool,
) -> Vec<(icada_samples::Run, f64)> {
    let c = case(case_name);
    c.runs
        .iter()
        .filter(|r| pick(r))
        .map(|run| {
            let r = run_one(&c, run);
            let v = r
                .value
                .unwrap_or_else(|| panic!("{case_name} {:?}: {:?}", run.mesh, r.error));
            (run.clone(), v)
        })
        .collect()
}

/// Flat meshes carry the exact mass; curved meshes (r_z interpolated bilinearly between
/// unit normals) converge at second order: each halving of h cuts the error ≥ 3.5×.
#[test]
fn plate_mass_is_exact_flat_and_second_order_curved() {
    let flat = run_values("plate-mass", |r| r.quantity == Some("flat"));
    assert!(flat[0].1.abs() <= 1e-10, "flat mass error {}", flat[0].1);
    for q in ["cylinder 90°", "torus ring"] {
        let errs: Vec<f64> = run_values("plate-mass", |r| r.quantity == Some(q))
            .iter()
            .map(|(_, v)| v.abs())
            .collect();
        for w in errs.windows(2) {
            assert!(w[0] / w[1] >= 3.5, "{q}: errors {errs:?}");
        }
    }
}

#[test]
fn plate_rigid_motion_gives_no_force_for_every_formulation_and_material() {
    for (run, v) in run_values("plate-rigid-motion", |_| true) {
        assert!(v <= 1e-10, "{:?} {}: {v:e}", run.quantity, run.formulation);
    }
}

/// Plate strip (ν = 0.3, t/L = 0.01): GCM locks (> 15 % stiff); SSM and ECM converge to the
/// plate-strip solution within 0.3 %. The remaining +0.22 % at 32 elements is a clamp
/// boundary layer of order t/L: it vanishes for ν = 0 and shrinks with t (checked by hand:
/// ν = 0 gives 0.99976 of F L³/(3EI)).
#[test]
fn plate_bending_ssm_removes_poisson_locking() {
    for (run, v) in run_values("plate-bending", |r| r.mesh.map(|m| m[0]) >= Some(16)) {
        let rel = ((v - run.reference.unwrap()) / run.reference.unwrap()).abs();
        match run.formulation {
            "GCM" => assert!(rel > 0.15, "GCM should lock: {rel}"),
            _ => assert!(rel < 3e-3, "{} {:?}: rel {rel}", run.formulation, run.mesh),
        }
    }
}

/// [0/90/90/0] strip: SSM matches classical lamination theory within 1e-3 at 16 and 32
/// elements and converges; GCM (Poisson coupling to ε33) stays more than 1 % stiff.
#[test]
fn composite_laminate_matches_classical_lamination_theory() {
    let ssm = run_values("composite-layers", |r| r.formulation == "SSM");
    let rel: Vec<f64> = ssm
        .iter()
        .map(|(r, v)| ((v - r.reference.unwrap()) / r.reference.unwrap()).abs())
        .collect();
    assert!(rel[2] < 1e-3 && rel[3] < 1e-3 && rel[3] < rel[0], "{rel:?}");
    for (run, v) in run_values("composite-layers", |r| {
        r.formulation == "GCM" && r.mesh == Some([32, 1])
    }) {
        assert!(((v - run.reference.unwrap()) / run.reference.unwrap()).abs() > 0.01);
    }
}

/// The compressed Mooney–Rivlin block reproduces the homogeneous uniaxial solution at every
/// integration point: max |J − 1| equals 1 − 0.8λ² (S22 = 0) to 1e-6.
#[test]
fn mooney_rivlin_block_volume_ratio_matches_homogeneous_solution() {
    for (run, v) in run_values("mooney-rivlin-block", |_| true) {
        let reference = run.reference.unwrap();
        assert!(
            ((v - reference) / reference).abs() <= 1e-6,
            "{:?}: {v} vs {reference}",
            run.mesh
        );
    }
}

/// Trapezoidal rule (HHT α = 0) on an undamped cantilever under a step load: the energy
/// balance T + U − W_ext stays within 1e-4 of the peak strain energy over 0.1 s
/// (≈ 6 periods of the first mode); HHT α = −0.3 at h = 1e-3 s dissipates (balance < 0).
#[test]
fn dynamics_energy_balance_of_step_loaded_cantilever() {
    use icada_preprocessor::overrides::Overrides;
    let path = icada_samples::cases_dir().join("beam3d_step.toml");
    let (_, _, sol, _) = icada::run_dynamic::run_file(
        &path,
        &Overrides::default(),
        &icada::run_dynamic::RunOptions::default(),
    )
    .unwrap();
    let peak = sol
        .samples
        .iter()
        .filter_map(|s| s.strain_energy)
        .fold(0.0, f64::max);
    assert!(peak > 0.0);
    let worst = sol
        .samples
        .iter()
        .map(|s| (s.kinetic_energy + s.strain_energy.unwrap() - s.external_work).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= 1e-4 * peak,
        "energy balance error {worst:e} vs peak U {peak:e}"
    );
    // The tip oscillates about the static deflection: the peak is close to twice it.
    let tip_min = sol
        .samples
        .iter()
        .map(|s| s.probes[0][1])
        .fold(f64::INFINITY, f64::min);
    let (built, stat) = icada::run_static::solve_file(&path, &Overrides::default()).unwrap();
    let static_tip = icada::run_static::probes(&built, &stat)[0].displacement[1];
    let amplification = tip_min / static_tip;
    assert!(
        (1.9..=2.05).contains(&amplification),
        "dynamic amplification {amplification}"
    );

    let (_, _, damped, _) = {
        let loaded = icada_formats::model_file::read_model(&path).unwrap();
        let built = icada_preprocessor::package::Package::compile(&loaded).unwrap();
        let mut settings = built.model.dynamics.clone().unwrap();
        settings.alpha = -0.3;
        settings.step = 1e-3;
        let sol = icada_solver::multibody::integrator::solve_system(
            &icada_solver::multibody::system::MultibodySystem::structural_only(
                built.structure().clone(),
            ),
            &settings,
        )
        .unwrap();
        (built, settings, sol, 0.0)
    };
    let last = damped.samples.last().unwrap();
    assert!(last.kinetic_energy + last.strain_energy.unwrap() - last.external_work < -1e-3 * peak);
}

/// Table 10 (without local geometry) is held out: every mesh runs; the 8 × 8 result is
/// converged in the step size (h = 0.01, 0.005, 0.0025 s agree within 1e-4 relative) and the
/// meshes converge (successive differences shrink).
#[test]
fn plate_cantilever_runs_every_mesh_and_is_step_converged() {
    let all = run_values("plate-cantilever", |_| true);
    let by = |mesh: usize, q: Option<&str>| {
        all.iter()
            .find(|(r, _)| r.mesh == Some([mesh, mesh]) && r.quantity == q)
            .map(|(_, v)| *v)
            .unwrap()
    };
    for (run, v) in &all {
        assert!(
            run.reference.is_none() && v.is_finite() && *v < 0.0,
            "{:?}: {v}",
            run.mesh
        );
    }
    let base = by(8, None);
    for q in ["step 0.01 s", "step 0.0025 s"] {
        assert!(((by(8, Some(q)) - base) / base).abs() < 1e-4, "{q}");
    }
    let d1 = (by(8, None) - by(4, None)).abs();
    let d2 = (by(16, None) - by(8, None)).abs();
    assert!(d2 < d1, "mesh convergence {d1} then {d2}");
}

/// Rigid pendulum (revolute joint, Euler parameters, index-3 HHT α = 0 with velocity
/// projection, h = 1e-3 s): the angle below the horizontal at t = 0.5, 1, 1.5, 2 s matches
/// the RK4 solution of θ'' = (3g/2L) cos θ within 5e-5 rad. Energy over 10 s (issue 4):
/// secular drift below 1e-6 at h = 1e-3 s; the bounded oscillation the trapezoidal rule
/// leaves is second order in h (1.0e-5 at 1e-3 s, 6.3e-7 at 2.5e-4 s measured; the same
/// rule on the minimal-coordinate ODE gives 1.2e-6 at 1e-3 s).
#[test]
fn rigid_pendulum_matches_ode_reference_and_conserves_energy() {
    let runs = run_values("rigid-pendulum", |_| true);
    for (run, v) in &runs {
        let r = run.reference.unwrap();
        match run.quantity {
            Some("angle below horizontal") => {
                assert!((v - r).abs() < 5e-5, "t = {:?}: {v} vs {r}", run.time)
            }
            Some("energy drift h = 1e-3 s") => assert!(*v < 1e-6, "drift {v}"),
            Some(q) if q.contains("amplitude h = 1e-3") => assert!(*v < 2e-5, "{q}: {v}"),
            Some(q) if q.contains("amplitude h = 2.5e-4") => assert!(*v < 1e-6, "{q}: {v}"),
            _ => {}
        }
    }
    let amplitude = |q: &str| runs.iter().find(|(r, _)| r.quantity == Some(q)).unwrap().1;
    let ratio = amplitude("energy error amplitude h = 1e-3 s")
        / amplitude("energy error amplitude h = 5e-4 s");
    assert!(
        (3.5..4.5).contains(&ratio),
        "energy error should be second order, ratio {ratio}"
    );
}

/// Torque-free asymmetric body at h = 1e-4 s: angular momentum conserved to 1e-8 relative
/// and the body angular velocity at 5 s within 1e-7 of Euler's equations (RK4).
#[test]
fn free_body_conserves_angular_momentum_and_follows_euler_equations() {
    for (run, v) in run_values("free-body-precession", |_| true) {
        match run.quantity {
            Some("angular momentum drift") => assert!(v <= 1e-8, "H drift {v}"),
            _ => assert!(v <= 1e-7, "ω error {v}"),
        }
    }
}

/// Spatial double pendulum on spherical joints: index-3 position constraints at round-off,
/// projected velocity constraints at round-off, energy drift below 1e-3 over 2 s (h = 1e-3).
#[test]
fn double_pendulum_keeps_constraints_and_energy() {
    for (run, v) in run_values("double-pendulum-spherical", |_| true) {
        match run.quantity {
            Some("energy error amplitude") => assert!(v < 1e-3, "energy error {v}"),
            _ => assert!(v < 1e-10, "{:?}: {v}", run.quantity),
        }
    }
}

/// ANCF pendulum (§4.6.4) and spatial cantilever (§4.6.5) histories run for every
/// formulation (values in the closing note; the thesis gives curves only). The spatial GCM
/// beam locks: its tip moves less than with SSM (Fig. 42).
#[test]
fn ancf_dynamic_histories_run_and_gcm_locks_in_3d() {
    for (run, v) in run_values("ancf-pendulum", |_| true) {
        assert!(
            v.is_finite() && v.abs() < 1.5,
            "{} t={:?}: {v}",
            run.formulation,
            run.time
        );
    }
    let cantilever = run_values("ancf-cantilever-3d", |r| r.time == Some(0.3));
    let tip = |f: &str| {
        cantilever
            .iter()
            .find(|(r, _)| r.formulation == f)
            .unwrap()
            .1
    };
    assert!(
        tip("GCM") > tip("SSM") + 0.01,
        "GCM {} vs SSM {}",
        tip("GCM"),
        tip("SSM")
    );
}

/// ANCF cable cantilever: the static tip deflection under −10 N is within 1e-3 of the
/// linear F L³/(3EI) = −0.02 m and slightly smaller in magnitude (geometric stiffening);
/// the gravity run oscillates about the static sag q L⁴/(8EI) = −5.74e-3 m, never beyond
/// twice it.
#[test]
fn cable_cantilever_matches_beam_theory() {
    let runs = run_values("cable-cantilever", |_| true);
    let (run, stat) = runs
        .iter()
        .find(|(r, _)| r.quantity == Some("static tip deflection"))
        .unwrap();
    assert!(
        ((stat - run.reference.unwrap()) / run.reference.unwrap()).abs() < 1e-3
            && stat.abs() < 0.02,
        "{stat}"
    );
    let sag = -7800.0 * 1e-4 * 9.81 / (8.0 * 2.0e11 * 1e-8 / 12.0);
    for (_, v) in runs
        .iter()
        .filter(|(r, _)| r.quantity == Some("tip vertical position"))
    {
        assert!(*v <= 1e-9 && *v >= 2.05 * sag, "{v} vs static sag {sag}");
    }
}

/// Linear and torsional spring–dampers reproduce the harmonic oscillators within 1e-5
/// (absolute, m and rad) at h = 1e-3 s with the trapezoidal rule.
#[test]
fn spring_dampers_match_harmonic_oscillators() {
    for (run, v) in run_values("spring-dampers", |_| true) {
        let r = run.reference.unwrap();
        assert!(
            (v - r).abs() <= 1e-5,
            "{:?} t={:?}: {v} vs {r}",
            run.quantity,
            run.time
        );
    }
}

/// L-shaped beam pendulum (§5.4.1, Fig. 47–48). The stiff model follows the rigid L within
/// 2e-5 m over 1 s (measured 5.6e-6 m at h = 1e-3 s: the two models converge to each other
/// at second order in h down to ≈3e-6 m of elastic deflection), and at the discontinuity node
/// of the soft model r_x1ᵀr_x2 − r_x1ᵀr_z1 stays zero to round-off while the shear
/// r_x1ᵀr_z1 itself does not (it reaches 1e-2).
#[test]
fn l_pendulum_follows_the_rigid_body_and_keeps_the_discontinuity() {
    for (run, v) in run_values("l-pendulum", |_| true) {
        match run.quantity {
            Some("tip_deviation_vs_rigid_max") => assert!(v < 2e-5, "stiff L deviates {v} m"),
            Some("invariant_difference_max") => assert!(v <= 1e-12, "invariant {v}"),
            Some("shear_at_discontinuity_max") => assert!(v > 1e-3, "soft L barely shears: {v}"),
            _ => {}
        }
    }
}

/// Y-shaped plate pendulum (§5.4.1, Fig. 50): three plates meeting at two discontinuity
/// nodes each; the stiff model follows the rigid Y within 1e-5 m over 1 s (measured 1.5e-6).
#[test]
fn y_pendulum_follows_the_rigid_body() {
    let runs = run_values("y-pendulum", |_| true);
    assert!(runs[0].1 < 1e-5, "stiff Y deviates {} m", runs[0].1);
}

/// Ring on a reference-node rim spinning at 50 rad/s: it keeps its shape (max radial change
/// 1.1e-3 of the radius: centrifugal stretch between the tied edges), the energy oscillation
/// stays at the trapezoidal rule's O((ωh)²) level (9e-4 at 0.05 rad per step) and the rim
/// rigidity residuals stay below 1e-9.
#[test]
fn tire_rim_ring_spins_rigidly() {
    for (run, v) in run_values("tire-rim-ring", |_| true) {
        match run.quantity {
            Some("radial_deviation_max") => assert!(v < 2e-3, "ring shape {v}"),
            Some("energy_error_max") => assert!(v < 2e-3, "energy {v}"),
            Some("rigidity_residual_max") => assert!(v < 1e-9, "rigidity {v}"),
            _ => {}
        }
    }
}

/// ffr-beam-modes through `icada validate`: the reduced FFR tube's bending frequencies,
/// free–free (mean-axis) and cantilevered, within the issue's 0.5 % of Euler–Bernoulli
/// theory (the rotary inertia in the App. C.1 mass lowers them by up to 0.27 %).
#[test]
fn ffr_beam_modes_match_euler_bernoulli() {
    for (run, v) in run_values("ffr-beam-modes", |_| true) {
        let r = run.reference.unwrap();
        let rel = (v - r) / r;
        eprintln!("{:?}: {v:.4} Hz vs {r:.4} Hz ({rel:+.2e})", run.quantity);
        assert!(
            rel.abs() <= run.tolerance.unwrap(),
            "{:?}: {v} vs {r}",
            run.quantity
        );
    }
}

/// A copy of sample `name` with extra TOML appended and `[dynamics]` keys replaced.
fn variant(name: &str, edits: &[(&str, &str)], extra: &str) -> common::TempFile {
    let src = icada_samples::cases_dir().join(name);
    let mut text = std::fs::read_to_string(&src).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} lacks `{from}`");
        text = text.replace(from, to);
    }
    text.push_str(extra);
    common::temp_file(name, &text)
}

/// The same models solved with the constant constraints eliminated and kept with Lagrange
/// multipliers give the same motion to 1e-8 relative (tight Newton tolerance in both).
#[test]
fn eliminated_and_multiplier_constraints_give_the_same_motion() {
    use icada::run_dynamic::{run_file, RunOptions};
    use icada_preprocessor::overrides::Overrides;
    for (name, t_end) in [("l_pendulum_soft.toml", 0.3), ("tire_rim_ring.toml", 0.05)] {
        let tight = [(
            "output_interval = 0.01",
            "output_interval = 0.01\ntolerance = 1e-12",
        )];
        let a = variant(name, &tight, "\n[connectivity]\neliminate = true\n");
        let b = variant(name, &tight, "\n[connectivity]\neliminate = false\n");
        let opts = RunOptions {
            t_end: Some(t_end),
            ..Default::default()
        };
        let (_, _, sa, _) = run_file(&a, &Overrides::default(), &opts).unwrap();
        let (_, _, sb, _) = run_file(&b, &Overrides::default(), &opts).unwrap();
        assert_eq!(sa.samples.len(), sb.samples.len());
        let mut worst: f64 = 0.0;
        let mut size: f64 = 0.0;
        for (x, y) in sa.samples.iter().zip(&sb.samples) {
            for (p, q) in x.probes.iter().zip(&y.probes) {
                for (u, w) in p.iter().zip(q) {
                    worst = worst.max((u - w).abs());
                    size = size.max(u.abs());
                }
            }
        }
        eprintln!(
            "{name}: eliminated vs multipliers max difference {worst:.3e} m (size {size:.3})"
        );
        assert!(
            worst <= 1e-8 * size,
            "{name}: eliminated vs multipliers differ by {worst:.3e} (size {size})"
        );
    }
}

/// HHT-α with α ≠ 0 stays second order with Euler-parameter bodies (Arnold–Brüls form):
/// the rigid pendulum at α = −0.1 against the RK4 reference, halving h cuts the error ≥ 3×.
#[test]
fn hht_with_damping_is_second_order_for_rigid_bodies() {
    let path = variant(
        "rigid_pendulum.toml",
        &[("alpha = 0.0", "alpha = -0.1")],
        "",
    );
    let reference = icada_samples::rigid_theory::pendulum_angle(2.0);
    let error = |h: f64| (pendulum_angle_at(&path, h) - reference).abs();
    let (e1, e2) = (error(2e-3), error(1e-3));
    assert!(
        e1 / e2 > 3.0,
        "error {e1:.3e} at 2e-3 s, {e2:.3e} at 1e-3 s"
    );
}

/// Natural frequencies of the clamped 30-element cable against Euler–Bernoulli theory
/// (β₁L = 1.8751, β₂L = 4.6941, β₃L = 7.8548): within 1e-5 (measured 1.0e-8, 4.2e-7, 3.3e-6).
#[test]
fn cantilever_frequencies_match_euler_bernoulli() {
    assert_table(
        "cantilever-modes",
        "Euler–Bernoulli cantilever: f = (β L)² / (2π L²) √(EI/(ρA))",
    );
}

/// The free tire–rim assembly (rim rigidity imposed through the constraint null space) has
/// exactly six rigid-body modes, then elastic ones.
#[test]
fn free_tire_rim_assembly_has_six_rigid_modes() {
    use icada_formats::model_file::read_model;
    use icada_preprocessor::package::Package;
    let path = icada_samples::cases_dir().join("tire_rim_ring.toml");
    let built = Package::compile(&read_model(&path).unwrap()).unwrap();
    let modes = icada_solver::modes::modes(built.structure(), 8).unwrap();
    for m in &modes[..6] {
        assert!(m.omega.abs() < 1e-2, "rigid mode ω = {}", m.omega);
    }
    assert!(
        modes[6].omega > 100.0,
        "first elastic ω = {}",
        modes[6].omega
    );
}

/// Chassis, axle and rim reference nodes (§2.5.2 pattern): the axle tied rigidly to the
/// chassis keeps no rigidity equation, the rim on a revolute connection about r_z keeps
/// five, the chassis six (11 in all); a torque on the rim spins it about the axle while the
/// chassis stays put and every rigidity residual stays below 1e-9.
#[test]
fn chassis_axle_rim_keep_the_minimal_rigidity_set() {
    use icada::run_dynamic::{run_file, RunOptions};
    use icada_preprocessor::overrides::Overrides;
    let text = r#"
name = "axle-rim"
[[material]]
name = "rubber"
youngs_modulus = 5.0e7
poisson_ratio = 0.3
density = 1100.0
[[plate]]
name = "tire"
formulation = "GCM"
material = "rubber"
thickness = 0.01
mesh = [8, 1]
cylinder = { radius = 0.3, length = 0.2, sweep_deg = 360.0 }
[[reference_node]]
name = "chassis"
position = [0.0, 0.0, 0.1]
mass = 50.0
inertia = [5.0, 5.0, 5.0, 0.0, 0.0, 0.0]
[[reference_node]]
name = "axle"
position = [0.0, 0.0, 0.1]
mass = 2.0
inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
[[reference_node]]
name = "rim"
position = [0.0, 0.0, 0.1]
mass = 5.0
inertia = [0.17, 0.17, 0.3, 0.0, 0.0, 0.0]
[[connection]]
name = "axle-mount"
kind = "rigid"
reference = "chassis"
child = "axle"
[[connection]]
name = "bearing"
kind = "revolute"
reference = "axle"
child = "rim"
axis = "r_z"
[[connection]]
name = "bead-0"
kind = "rigid"
reference = "rim"
mesh = "tire"
nodes = "v0"
[[connection]]
name = "bead-1"
kind = "rigid"
reference = "rim"
mesh = "tire"
nodes = "v1"
[[load]]
beam = "rim"
node = "all"
coordinate = "r_x"
force = [0.0, 1.0, 0.0]
[dynamics]
t_end = 0.2
step = 1.0e-3
alpha = -0.05
output_interval = 0.05
"#;
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let path = dir.join("axle.toml");
    std::fs::write(&path, text).unwrap();
    let (built, _, sol, _) = run_file(
        &path,
        &Overrides::default(),
        &RunOptions {
            record_coordinates: true,
            ..Default::default()
        },
    )
    .unwrap();
    let s = &built.model.system.structural;
    let counts: Vec<(String, usize)> = s
        .rigidity
        .iter()
        .map(|r| (s.nodes[r.node].name.clone(), r.pairs.len()))
        .collect();
    assert_eq!(
        counts,
        vec![("chassis".to_string(), 6), ("rim".to_string(), 5)]
    );
    let node = |name: &str| {
        s.nodes
            .iter()
            .find(|n| n.name == name)
            .unwrap()
            .first_coordinate
    };
    let p = &sol.samples.last().unwrap().coordinates;
    let (rim, chassis) = (node("rim"), node("chassis"));
    assert!(
        p[rim + 4] > 1e-3,
        "rim did not turn: r_x = {:?}",
        &p[rim + 3..rim + 6]
    );
    assert!(
        (p[chassis + 3] - 1.0).abs() < 1e-6 && p[chassis + 4].abs() < 1e-6,
        "chassis turned"
    );
    assert!(
        sol.max_position_violation < 1e-9,
        "rigidity residual {}",
        sol.max_position_violation
    );
}

/// T pendulum: beam 2 stands on an interior material point of beam 1 (eq. 53 with S(P));
/// the stiff model follows the rigid T within 2e-5 m over 1 s (measured 4.7e-6).
#[test]
fn t_pendulum_joined_at_an_interior_point_follows_the_rigid_body() {
    let runs = run_values("t-pendulum", |_| true);
    assert!(runs[0].1 < 2e-5, "stiff T deviates {} m", runs[0].1);
}

/// The rigid reference bodies of the L, T and Y pendulums carry the mass, centre of mass and
/// inertia of their ANCF geometry (bars m(L² + a²)/12, plates m(b² + t²)/12 …, rotated and
/// shifted with the parallel-axis theorem).
#[test]
fn rigid_reference_bodies_match_their_geometry() {
    use icada_formats::model_file::read_model;
    use nalgebra::{Matrix3, Vector3};
    // (mass, centroid, axes u v n, extents a b t)
    type Part = (f64, Vector3<f64>, [Vector3<f64>; 3], [f64; 3]);
    let bar_x = |c: [f64; 3]| -> Part {
        (
            10.0,
            Vector3::from(c),
            [Vector3::x(), Vector3::y(), Vector3::z()],
            [1.0, 0.1, 0.1],
        )
    };
    let bar_z = |c: [f64; 3]| -> Part {
        (
            10.0,
            Vector3::from(c),
            [Vector3::z(), Vector3::y(), -Vector3::x()],
            [1.0, 0.1, 0.1],
        )
    };
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let plate = |u: Vector3<f64>, c: Vector3<f64>| -> Part {
        let v = Vector3::y();
        (100.0, c, [u, v, u.cross(&v)], [1.0, 1.0, 0.1])
    };
    let cases: [(&str, Vec<Part>); 3] = [
        (
            "l_pendulum_rigid.toml",
            vec![bar_x([0.5, 0.0, 0.0]), bar_z([1.0, 0.0, 0.5])],
        ),
        (
            "t_pendulum_rigid.toml",
            vec![bar_x([0.5, 0.0, 0.0]), bar_z([0.5, 0.0, 0.5])],
        ),
        (
            "y_pendulum_rigid.toml",
            vec![
                plate(Vector3::x(), Vector3::new(-0.5, 0.5, 0.0)),
                plate(Vector3::new(s, 0.0, s), Vector3::new(0.5 * s, 0.5, 0.5 * s)),
                plate(
                    Vector3::new(s, 0.0, -s),
                    Vector3::new(0.5 * s, 0.5, -0.5 * s),
                ),
            ],
        ),
    ];
    for (name, parts) in cases {
        let mass: f64 = parts.iter().map(|p| p.0).sum();
        let com = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / mass;
        let mut inertia = Matrix3::zeros();
        for (m, c, axes, [a, b, t]) in &parts {
            let r = Matrix3::from_columns(axes);
            let local = Matrix3::from_diagonal(&Vector3::new(
                m * (b * b + t * t) / 12.0,
                m * (a * a + t * t) / 12.0,
                m * (a * a + b * b) / 12.0,
            ));
            let d = c - com;
            inertia += r * local * r.transpose()
                + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
        }
        let file = read_model(&icada_samples::cases_dir().join(name)).unwrap();
        let body = &file.model.bodies[0];
        let [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
        let given = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        assert!((body.mass - mass).abs() < 1e-12, "{name} mass");
        assert!(
            (Vector3::from(body.position) - com).norm() < 1e-12,
            "{name} centre of mass"
        );
        assert!(
            (given - inertia).norm() < 1e-10,
            "{name} inertia {given} vs {inertia}"
        );
    }
}

/// Generalized-α (Chung–Hulbert weights, Arnold–Brüls form): ρ∞ = 1 is the trapezoidal rule
/// (same angle as α = 0 to 1e-12), and ρ∞ = 0.8 is second order on the rigid pendulum.
#[test]
fn generalized_alpha_is_second_order_and_reduces_to_trapezoidal() {
    let reference = icada_samples::rigid_theory::pendulum_angle(2.0);
    let angle = pendulum_angle_at;
    let ga = |rho: &str| {
        variant(
            "rigid_pendulum.toml",
            &[(
                "alpha = 0.0",
                &format!("method = \"generalized-alpha\"\nrho_inf = {rho}"),
            )],
            "",
        )
    };
    let trapezoidal = icada_samples::cases_dir().join("rigid_pendulum.toml");
    let (a, b) = (angle(&ga("1.0"), 1e-3), angle(&trapezoidal, 1e-3));
    assert!((a - b).abs() < 1e-12, "ρ∞ = 1: {a} vs trapezoidal {b}");
    let damped = ga("0.8");
    let (e1, e2) = (
        (angle(&damped, 2e-3) - reference).abs(),
        (angle(&damped, 1e-3) - reference).abs(),
    );
    assert!(e1 / e2 > 3.0, "generalized-α errors {e1:.3e}, {e2:.3e}");
}

/// An unloaded model at rest with reference-node rigidity constraints steps without
/// trouble (the residual is round-off; increments at round-off end the iterations) and
/// stays where it is.
#[test]
fn unloaded_model_at_rest_stays_at_rest() {
    use icada::run_dynamic::{run_file, RunOptions};
    use icada_preprocessor::overrides::Overrides;
    let path = variant(
        "tire_rim_ring.toml",
        &[(
            "angular_velocity = [0.0, 0.0, 50.0]",
            "angular_velocity = [0.0, 0.0, 0.0]",
        )],
        "",
    );
    let (_, _, sol, _) = run_file(
        &path,
        &Overrides::default(),
        &RunOptions {
            t_end: Some(0.02),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(sol.step_halvings, 0);
    let (p0, p1) = (
        &sol.samples[0].probes[0],
        &sol.samples.last().unwrap().probes[0],
    );
    let moved: f64 = p0
        .iter()
        .zip(p1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-12, "moved {moved} m");
}

/// Rigid-pendulum angle below the horizontal at the sample's end time, step `h`.
fn pendulum_angle_at(path: &std::path::Path, h: f64) -> f64 {
    use icada::run_dynamic::{run_file, RunOptions};
    use icada_preprocessor::overrides::Overrides;
    let (_, _, sol, _) = run_file(
        path,
        &Overrides::default(),
        &RunOptions {
            dt: Some(h),
            ..Default::default()
        },
    )
    .unwrap();
    let q = &sol.samples.last().unwrap().bodies[0];
    2.0 * q[5].atan2(q[3])
}
