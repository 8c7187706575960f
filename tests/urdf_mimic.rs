//! URDF `<mimic>` (issue 18): the Leo rover's right rocker follows the left one
//! (`rocker_R_joint` mimics `rocker_L_joint`, multiplier 1), as a mimic row
//! Δφ_R = Δφ_L from the start; without it the rockers turn independently.

mod common;

use icada_preprocessor::package::Package;
use icada_solver::dynamics::DynamicSettings;
use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::joints::{joint_coordinate, JointKind};

/// The Leo rover from its URDF with a torque on the left rocker and `extra` assembly text.
fn leo(extra: &str) -> Package {
    let path = common::shared_data("leo_rover/assembly.toml");
    let text = format!(
        "name = \"leo\"\nurdf = \"leo_sim.urdf\"\n\n[[drive]]\nname = \"tilt\"\njoint = \"rocker_L_joint\"\ntorque = 0.5\ntime = {{ kind = \"step\", time = 0.0 }}\n{extra}"
    );
    common::build_text(&path, &text)
}

/// (Δφ_L, Δφ_R): each rocker's turn relative to the base after 0.1 s.
fn rocker_turns(pkg: &Package) -> (f64, f64) {
    let system = &pkg.model.system;
    let settings = DynamicSettings {
        t_end: 0.1,
        step: 1e-3,
        ..DynamicSettings::default()
    };
    let run = solve_system(system, &settings).expect("the rover runs");
    let (q0, v0) = system.initial_state();
    let turn = |name: &str| {
        let j = system.joints.iter().find(|j| j.name == name).unwrap();
        joint_coordinate(&j.i, &j.j, &run.q, &v0, true).value
            - joint_coordinate(&j.i, &j.j, &q0, &v0, true).value
    };
    (turn("rocker_L_joint"), turn("rocker_R_joint"))
}

#[test]
fn the_right_rocker_mimics_the_left_one() {
    let pkg = leo("");
    let mimic = pkg
        .model
        .system
        .joints
        .iter()
        .find(|j| j.kind == JointKind::Mimic)
        .expect("a mimic row");
    assert_eq!(mimic.name, "rocker_R_joint-mimic");
    let c = mimic.coupling.as_deref().unwrap();
    assert_eq!((c.leader.as_str(), c.multiplier), ("rocker_L_joint", 1.0));
    let (left, right) = rocker_turns(&pkg);
    eprintln!("with mimic: Δφ_L = {left:.6e} rad, Δφ_R = {right:.6e} rad");
    assert!(left.abs() > 1e-3, "the driven rocker turns: {left}");
    assert!(
        (right - left).abs() < 1e-9 * left.abs().max(1.0),
        "Δφ_R {right} vs Δφ_L {left}"
    );
    // The same rover with the right rocker's joint redefined without `mimic`: the
    // reaction of the torque on the base turns the right rocker the other way.
    let free = leo("\n[[joint]]\nname = \"rocker_R_joint\"\nkind = \"revolute\"\nparent = \"base_footprint\"\nchild = \"rocker_R_link\"\n");
    assert!(free
        .model
        .system
        .joints
        .iter()
        .all(|j| j.kind != JointKind::Mimic));
    let (left, right) = rocker_turns(&free);
    eprintln!("without: Δφ_L = {left:.6e} rad, Δφ_R = {right:.6e} rad");
    assert!(left.abs() > 1e-3, "{left}");
    assert!(
        (right - left).abs() > 0.1 * left.abs(),
        "Δφ_R {right} vs Δφ_L {left}"
    );
}

/// A mimic naming a missing joint, or a cycle of mimics, is one line with its position.
#[test]
fn bad_mimics_are_refused_with_the_line() {
    let text = std::fs::read_to_string(common::shared_data("leo_rover/leo_sim.urdf")).unwrap();
    for (from, to, expected) in [
        (
            "<mimic joint=\"rocker_L_joint\"/>",
            "<mimic joint=\"rocker_X_joint\"/>",
            "joint `rocker_R_joint` mimics a missing joint `rocker_X_joint`",
        ),
        (
            "<dynamics damping=\"0.1\" friction=\"1.0\"/>\n  </joint>\n  <joint name=\"rocker_R_joint\"",
            "<dynamics damping=\"0.1\" friction=\"1.0\"/>\n    <mimic joint=\"rocker_R_joint\"/>\n  </joint>\n  <joint name=\"rocker_R_joint\"",
            "the mimic joints form a cycle",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let file = common::temp_file("leo.urdf", &text.replace(from, to));
        let (code, _, err) = common::icada(&["inspect", file.to_str().unwrap()]);
        assert_ne!(code, 0, "{expected}");
        assert!(err.contains(expected), "{err}");
        assert!(err.contains("leo.urdf:"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// Issue 18: urdfdom's control case `pr2_desc.urdf` was refused for a `${` inside a comment.
/// It builds: its six gripper `<mimic>`s become mimic rows, its two top-level xacro macro
/// calls (Gazebo blocks) are warnings with their lines.
#[test]
fn the_pr2_control_case_is_accepted_with_its_mimics() {
    let path = common::shared_data("bad_inputs_urdfdom_2012/pr2_desc.urdf");
    let (code, out, err) = common::icada(&["inspect", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mimics: Vec<&str> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| j["kind"] == "mimic")
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(mimics.len(), 6, "{mimics:?}");
    assert!(mimics.contains(&"r_gripper_r_finger_joint-mimic"));
    assert!(
        err.contains("pr2_desc.urdf:816:3: unexpanded xacro element `<xacro:pr2_head_pan_gazebo_v0>` outside every link and joint: ignored"),
        "{err}"
    );
    assert!(!err.contains("error"), "{err}");
}
