//! Brush tires (thesis §5.4.2) on a real vehicle: the Clearpath Jackal URDF on four brush
//! tires (`jackal_brush_bump_track.toml`) standing on the bump track and driven over it.
//! The brush law against the published formula and its tangent against finite differences
//! are unit tests in `solver/src/brush.rs`; the term's tangent in the system is here.

mod common;

use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::system::{Loading, StartState};
use icada_solver::statics::solve_static;
use icada_solver::terms::contact::summaries_under;
use icada_solver::terms::{check_tangent, compile_pattern, Context, TERMS};

/// At equilibrium the four brush tires carry the robot's weight (18.432 kg without the
/// tires' masses of the flexible sample: 180.818 N): Σ F_z = m g within 1e-6 (measured
/// 2e-15), front more than rear, and no net tangential load.
#[test]
fn jackal_on_brush_tires_carries_its_weight() {
    let b = common::build_sample("jackal_brush_bump_track.toml");
    let system = &b.model.system;
    assert_eq!(system.brush_tires.len(), 4);
    let sol = solve_static(system, &b.model.statics).expect("static equilibrium");
    let at_rest = vec![0.0; sol.q.len()];
    let tires = summaries_under(system, &sol.q, &at_rest, Loading::Static(1.0));
    let weight = system.total_mass() * 9.81;
    let total: f64 = tires.iter().map(|c| c.normal_force).sum();
    eprintln!(
        "brush jackal: Σ F_z {total:.6} N vs m g {weight:.6} N ({:.2e}); {:?}",
        (total - weight).abs() / weight,
        tires
            .iter()
            .map(|c| (c.name.as_str(), c.normal_force))
            .collect::<Vec<_>>()
    );
    assert!(
        (total - weight).abs() <= 1e-6 * weight,
        "{total} vs {weight}"
    );
    let mut net = [0.0; 2];
    for c in &tires {
        assert_eq!(c.points_in_contact, 1, "{}", c.name);
        assert!(
            c.normal_force > 0.15 * weight,
            "{}: {}",
            c.name,
            c.normal_force
        );
        // A parked vehicle on four sticking tires is statically indeterminate in the ground
        // plane: the axles' different sinkage leaves a small fore-aft pair (measured 0.031 to
        // 0.034 N, 7e-4 of the tire loads) that sums to zero.
        assert!(
            c.friction_force < 1e-3 * c.normal_force,
            "{}: {}",
            c.name,
            c.friction_force
        );
        net[0] += c.total_force[0];
        net[1] += c.total_force[1];
    }
    assert!(net[0].abs().max(net[1].abs()) < 1e-9 * weight, "{net:?}");
    assert!(tires[0].normal_force > tires[2].normal_force);
}

/// Started from that equilibrium and driven by 0.6 N m on each wheel (ramped over
/// 0.05–0.15 s), the Jackal rolls over the first two curbs (12 mm, at x = 0.231 and 0.831 m)
/// within 2 s. Measured: the chassis advances 1.264 m, rises up to 20.6 mm as an axle climbs a
/// curb, and each tire's friction force is then 5.7–6.0 N against the drive's τ/r = 6.12 N.
#[test]
fn jackal_on_brush_tires_drives_over_the_bumps() {
    let b = common::build_sample("jackal_brush_bump_track.toml");
    let system = &b.model.system;
    let sol = solve_static(system, &b.model.statics).expect("static equilibrium");
    let mut started = system.clone();
    started.start = Some(StartState {
        q: sol.q.clone(),
        lambda: sol.lambda.clone(),
    });
    let settings = b.model.dynamics.clone().unwrap();
    let run = solve_system(&started, &settings).expect("drive");
    let chassis = |s: &icada_solver::dynamics::Sample| (s.bodies[0][0], s.bodies[0][2]);
    let (x0, z0) = chassis(&run.samples[0]);
    let last = run.samples.last().unwrap();
    let (x1, _) = chassis(last);
    let rise = run
        .samples
        .iter()
        .map(|s| chassis(s).1 - z0)
        .fold(f64::MIN, f64::max);
    let friction: Vec<f64> = last.contacts.iter().map(|c| c.friction_force).collect();
    eprintln!(
        "brush jackal drive: advanced {:.4} m, chassis rise {:.4e} m, friction {friction:?} N, {} steps, {} Jacobians",
        x1 - x0,
        rise,
        run.steps,
        run.jacobian_evaluations
    );
    // The rear axle (0.131 m behind the chassis origin) is past the second curb's top.
    assert!(x1 - 0.131 > 0.831 + 0.04, "advanced only to {x1}");
    assert!(rise > 0.006 && rise < 0.05, "{rise}");
    let drive_force = 0.6 / 0.098;
    for f in friction {
        assert!(
            (f - drive_force).abs() < 0.1 * drive_force,
            "{f} vs τ/r {drive_force}"
        );
    }
}

/// The brush tires' tangent (dual numbers) against central differences of the system
/// residual, at a moving, perturbed state of the Jackal.
#[test]
fn brush_tire_tangent_in_the_system_matches_finite_differences() {
    let b = common::build_sample("jackal_brush_bump_track.toml");
    let system = &b.model.system;
    let sol = solve_static(system, &b.model.statics).expect("static equilibrium");
    let pat = compile_pattern(system);
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let mut q = sol.q.clone();
    let mut v = vec![0.0; q.len()];
    for (j, &c) in pat.coordinate_of.iter().enumerate() {
        q[c] += 1e-4 * (1.3 * j as f64 + 0.4).sin();
        v[c] += 0.5 * (0.7 * j as f64 + 1.1).cos();
    }
    let term = TERMS.iter().find(|t| t.name() == "brush-tires").unwrap();
    let deviation = check_tangent(&cx, *term, &q, &v, Loading::At(0.3));
    eprintln!("brush tires in time: deviation {deviation:.2e}");
    assert!(deviation < 1e-7, "{deviation:.3e}");
    // Statics: central differences of the stick law with u_s = 1 mm carry an O(h² F‴)
    // error of ~2e-5 of the stiffness (F‴ ~ 6 μ F_z θ³/u_s³), so its tangent is checked on
    // the same model with u_s = 50 mm, the wheels 5 mm (σ ≈ 0.1, clear of the kink of |σ|σ at
    // σ = 0) from where they started, and a small perturbation on every unknown.
    let path = common::sample("jackal_brush_bump_track.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "slip_stiffness = 500.0",
        "slip_stiffness = 500.0\nstick_length = 0.05",
    );
    let b = common::build_text(&path, &text);
    let system = &b.model.system;
    let pat = compile_pattern(system);
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let mut q = sol.q.clone();
    for (j, &c) in pat.coordinate_of.iter().enumerate() {
        q[c] += 1e-6 * (1.3 * j as f64 + 0.4).sin();
    }
    for body in 0..system.bodies.len() {
        q[system.body_first(body)] += 5e-3;
    }
    let deviation = check_tangent(&cx, *term, &q, &v, Loading::Static(1.0));
    eprintln!("brush tires in statics: deviation {deviation:.2e}");
    assert!(deviation < 1e-7, "{deviation:.3e}");
}

/// Bad brush-tire input is one error naming the key.
#[test]
fn bad_brush_tire_input_names_the_key() {
    let path = common::sample("jackal_brush_bump_track.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    for (from, to, expected) in [
        (
            "radial_stiffness = 2.0e4",
            "radial_stiffness = -2.0e4",
            "brush_tire[0].radial_stiffness",
        ),
        (
            "friction = 0.5",
            "friction = -0.5",
            "brush_tire[0].friction",
        ),
        ("radius = 0.098", "radius = 0.0", "brush_tire[0].radius"),
        (
            "body = \"front_left_wheel_link\"",
            "body = \"front_left_wheel\"",
            "no rigid body named `front_left_wheel`",
        ),
        (
            "ground = \"track\"\nradius",
            "ground = \"road\"\nradius",
            "no [[ground]] named `road`",
        ),
        (
            "slip_stiffness = 500.0",
            "slip_stiffness = 500.0\nlow_speed = 0.0",
            "brush_tire[0].low_speed",
        ),
        (
            "body = \"front_left_wheel_link\"",
            "body = \"base_link\"",
            "brush_tire[0].axis",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let message = common::refusal(&path, text);
        assert!(message.contains(expected), "{expected}: {message}");
    }
}
