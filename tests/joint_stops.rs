//! Joint limits as stops (issue 18): a URDF pendulum released horizontally falls onto its
//! `<limit upper>` and comes to rest against it where the stop's moment balances gravity's,
//! k (φ − φ_u) = m g L cos φ; a block on a prismatic joint rests on its lower limit at
//! δ = m g / k. Both stops are the default one (50 Hz, critically damped on the end's
//! inertia: k = I ω²).

mod common;

use icada_preprocessor::package::{open, Package};
use icada_solver::dynamics::DynamicSettings;
use icada_solver::multibody::forces::ForceKind;
use icada_solver::multibody::integrator::solve_system;

const G: f64 = 9.81;
const OMEGA: f64 = 2.0 * std::f64::consts::PI * 50.0;

/// A 1 kg point-like bob at L = 0.5 m on a hinge about y at the world origin, horizontal at
/// the start; `limit` is the `<limit>` element (or nothing).
fn pendulum_urdf(limit: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="pendulum">
  <link name="world"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="world"/>
    <child link="arm"/>
    <axis xyz="0 1 0"/>
    {limit}
  </joint>
</robot>
"#
    )
}

/// The pendulum's angle φ = atan2(−z, x) of its centre of mass at every sample of a
/// `t_end` run at h = 1 ms.
fn swing(pkg: &Package, t_end: f64) -> Vec<f64> {
    let settings = DynamicSettings {
        t_end,
        step: 1e-3,
        output_interval: Some(1e-3),
        ..DynamicSettings::default()
    };
    let run = solve_system(&pkg.model.system, &settings).expect("the pendulum runs");
    run.samples
        .iter()
        .map(|s| (-s.bodies[0][2]).atan2(s.bodies[0][0]))
        .collect()
}

/// The rest angle against the upper limit u: k (φ − u) = m g L cos φ by Newton's method.
fn rest_angle(k: f64, upper: f64) -> f64 {
    let (m, l) = (1.0, 0.5);
    let mut phi = upper;
    for _ in 0..50 {
        let r = k * (phi - upper) - m * G * l * phi.cos();
        phi -= r / (k + m * G * l * phi.sin());
    }
    phi
}

#[test]
fn a_urdf_pendulum_comes_to_rest_on_its_upper_limit() {
    let urdf = common::temp_file(
        "pendulum.urdf",
        &pendulum_urdf(r#"<limit lower="-0.3" upper="0.4" effort="10" velocity="5"/>"#),
    );
    let pkg = open(&urdf).expect("the pendulum builds");
    let stop = pkg
        .model
        .system
        .force_elements
        .iter()
        .find_map(|f| match &f.kind {
            ForceKind::Stop(law) if f.name == "hinge-limits" => Some(*law),
            _ => None,
        })
        .expect("a stop for the hinge's limits");
    assert_eq!((stop.lower, stop.upper), (-0.3, 0.4));
    // I = m L² + I_yy about the hinge.
    let inertia = 0.25 + 1e-4;
    assert!((stop.stiffness - inertia * OMEGA * OMEGA).abs() < 1e-9 * stop.stiffness);
    let angles = swing(&pkg, 1.0);
    let peak = angles.iter().cloned().fold(f64::MIN, f64::max);
    let last = *angles.last().unwrap();
    let expected = rest_angle(stop.stiffness, 0.4);
    eprintln!(
        "peak {peak:.5} rad, rest {last:.8} rad, expected {expected:.8} rad (k = {:.1} N m/rad)",
        stop.stiffness
    );
    // Free, it would swing to π/2 and back; the stop holds it within a few hundredths.
    assert!(peak > 0.4 && peak < 0.45, "peak {peak}");
    assert!(angles.iter().all(|a| *a > -0.3), "below the lower limit");
    assert!((last - expected).abs() < 1e-6, "{last} vs {expected}");
}

#[test]
fn limits_urdf_leaves_empty_are_a_warning_and_the_joint_moves_freely() {
    // No lower or upper: URDF's default [0, 0].
    let urdf = common::temp_file(
        "pendulum.urdf",
        &pendulum_urdf(r#"<limit effort="10" velocity="5"/>"#),
    );
    let pkg = open(&urdf).expect("the pendulum builds");
    let warning = pkg
        .record
        .warnings
        .iter()
        .find(|w| w.contains("joint `hinge`"))
        .expect("a warning for the empty limits");
    assert!(
        warning.contains(
            "pendulum.urdf:11: joint `hinge`: limits [0, 0] not enforced: an empty range"
        ),
        "{warning}"
    );
    assert!(pkg
        .model
        .system
        .force_elements
        .iter()
        .all(|f| !matches!(f.kind, ForceKind::Stop(_))));
    let peak = swing(&pkg, 0.5).into_iter().fold(f64::MIN, f64::max);
    assert!(peak > 1.5, "the free pendulum swings to π/2: {peak}");
}

/// A 2 kg block under gravity on a `kind` joint to the ground with limits [−0.2, 0.1].
fn block(kind: &str, axis: &str) -> String {
    format!(
        r#"name = "block-on-a-stop"
gravity = [0.0, 0.0, -9.81]

[[body]]
name = "block"
mass = 2.0
inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]
position = [0.0, 0.0, 1.0]

[[joint]]
name = "slide"
kind = "{kind}"
parent = "ground"
child = "block"
position = [0.0, 0.0, 1.0]
{axis}limits = {{ lower = -0.2, upper = 0.1 }}
"#
    )
}

#[test]
fn a_block_rests_on_its_prismatic_joints_lower_limit() {
    let text = block("prismatic", "axis = [0.0, 0.0, 1.0]\n");
    let file = common::temp_file("block.toml", &text);
    let pkg = common::build_text(&file, &text);
    let settings = DynamicSettings {
        t_end: 0.6,
        step: 1e-3,
        ..DynamicSettings::default()
    };
    let run = solve_system(&pkg.model.system, &settings).expect("the block runs");
    let z = run.q[2];
    // Falls 0.2 m (0.2 s), then rests δ = m g / k = g / ω² below the limit.
    let expected = 1.0 - 0.2 - G / (OMEGA * OMEGA);
    eprintln!("rest z {z:.9} m, expected {expected:.9} m");
    assert!((z - expected).abs() < 1e-8, "{z} vs {expected}");
}

#[test]
fn bad_limits_name_the_key() {
    let text = block("spherical", "");
    let file = common::temp_file("bad.toml", &text);
    let message = common::refusal(&file, text);
    assert!(
        message.contains("joint[0].limits")
            && message.contains("only revolute and prismatic joints take limits"),
        "{message}"
    );
}
