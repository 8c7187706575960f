//! Wheel drives: a torque about a joint axis against the closed form, drives and motors on
//! the joints of a real URDF (the Clearpath Jackal's continuous wheel joints, replaced by
//! name), bad drive input, and a run started from `icada static -o`.

mod common;

use icada_samples::cases;
use icada_solver::multibody::joints::{Endpoint, JointKind};
use icada_validation::run_one;

/// The wheel of `wheel_drive.toml` under a torque ramped to 0.1 N m over 0.5 s: θ(1 s) =
/// (τ₀/J)(T²/6 + T(t − T)/2 + (t − T)²/2) = 0.7291667 rad (tolerance 1e-6, measured 3.2e-9).
#[test]
fn driven_wheel_turns_as_the_closed_form() {
    let case = cases()
        .into_iter()
        .find(|c| c.name == "wheel-drive")
        .unwrap();
    let run = &case.runs[0];
    let r = run_one(&case, run);
    let value = r.value.unwrap_or_else(|| panic!("{:?}", r.error));
    let reference = run.reference.unwrap();
    let rel = ((value - reference) / reference).abs();
    assert!(
        rel <= run.tolerance.unwrap(),
        "{value} vs {reference}: {rel:.2e}"
    );
}

fn jackal_with(extra: &str) -> Result<icada_preprocessor::package::Package, String> {
    let path = common::sample("jackal_flexible_tires.toml");
    let text = std::fs::read_to_string(&path).unwrap() + extra;
    let loaded = icada_formats::model_file::parse_model(&path, text).map_err(|e| e.to_string())?;
    icada_preprocessor::package::Package::compile(&loaded).map_err(|e| e.to_string())
}

/// A drive on a URDF wheel joint acts between the chassis and the wheel's reference node; an
/// assembly `[[joint]]` named like the URDF joint replaces it (a motor in place of the
/// continuous joint: no redundant rows), taking the URDF joint's position and axis.
#[test]
fn urdf_wheel_joints_take_drives_and_are_replaced_by_name() {
    let plain = jackal_with("").unwrap();
    let driven = jackal_with(
        "[[drive]]\nname = \"fl\"\njoint = \"front_left_wheel\"\ntorque = 1.5\ntime = { kind = \"step\", time = 0.5 }\n",
    )
    .unwrap();
    let system = &driven.model.system;
    assert_eq!(system.drives.len(), 1);
    let d = &system.drives[0];
    assert!(matches!(d.i, Endpoint::Body { .. }), "{:?}", d.i);
    assert!(
        matches!(d.j, Endpoint::Node { frame: Some(_), .. }),
        "{:?}",
        d.j
    );
    let motor = jackal_with(
        "[[joint]]\nname = \"front_left_wheel\"\nkind = \"motor\"\nparent = \"base_link\"\nchild = \"front_left_wheel_link\"\nmotor = { rate = 2.0, duration = 0.5 }\n",
    )
    .unwrap();
    let (a, b) = (&plain.model.system.joints, &motor.model.system.joints);
    assert_eq!(a.len(), b.len());
    let replaced = b.iter().find(|j| j.name == "front_left_wheel").unwrap();
    let original = a.iter().find(|j| j.name == "front_left_wheel").unwrap();
    assert_eq!(replaced.kind, JointKind::Motor);
    assert_eq!(original.kind, JointKind::Revolute);
    assert_eq!(replaced.i, original.i);
    assert_eq!(replaced.j, original.j);
}

/// Bad drive input is one error naming the key.
#[test]
fn bad_drive_input_names_the_key() {
    let base = std::fs::read_to_string(common::sample("wheel_drive.toml")).unwrap();
    for (from, to, expected) in [
        ("joint = \"axle\"", "joint = \"hub\"", "drive[0].joint"),
        ("torque = 0.1", "torque = nan", "drive[0].torque"),
        (
            "kind = \"revolute\"",
            "kind = \"motor\"\nmotor = { rate = 1.0 }",
            "is a motor",
        ),
        (
            "kind = \"revolute\"",
            "kind = \"spherical\"",
            "a drive turns a revolute or cylindrical joint",
        ),
        (
            "time = { kind = \"ramp\", duration = 0.5 }",
            "time = { kind = \"ramp\", duration = 0.5 }\nspeed = 3.0",
            "speed",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let path = common::sample("wheel_drive.toml");
        let message = match icada_formats::model_file::parse_model(&path, base.replace(from, to)) {
            Err(e) => e.to_string(),
            Ok(loaded) => icada_preprocessor::package::Package::compile(&loaded)
                .expect_err("refused")
                .to_string(),
        };
        assert!(message.contains(expected), "{expected}: {message}");
        assert!(message.contains("wheel_drive.toml"), "{message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// `icada static -o STATE --contact-png P` writes the box's equilibrium and the patch map
/// `P-corners.png`, and `icada run --initial STATE --contact-png E` starts there at rest and
/// draws `E-corners.png` at its end: it stays (kinetic energy below 1e-20 J over 0.1 s, penetration
/// m g / (4 k_p) to 1e-9); a state of another model is refused in one line.
#[test]
fn run_starts_from_a_static_state() {
    let dir = common::temp_dir();
    let state = dir.path().join("rest.json");
    let model = common::sample("contact_rest.toml");
    let patch = dir.path().join("patch.png");
    let (code, out, err) = common::icada(&[
        "static",
        model.to_str().unwrap(),
        "-o",
        state.to_str().unwrap(),
        "--contact-png",
        patch.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("contact corners"), "{out}");
    let png = std::fs::read(dir.path().join("patch-corners.png")).expect("patch map written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (code, out, err) = common::icada(&[
        "run",
        model.to_str().unwrap(),
        "--initial",
        state.to_str().unwrap(),
        "--t-end",
        "0.1",
        "--json",
        "--contact-png",
        dir.path().join("end.png").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The run's patch map is drawn from the last sample's points (all four corners).
    let png = std::fs::read(dir.path().join("end-corners.png")).expect("end patch map written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ke = report["max_kinetic_energy"].as_f64().unwrap();
    assert!(ke < 1e-20, "{ke}");
    let z = report["final_bodies"][0]["position"][2].as_f64().unwrap();
    let expected = 0.1 - icada_samples::contact_theory::rest_penetration(100.0, 9.81, 1e6, 4);
    assert!((z - expected).abs() < 1e-9 * 0.1, "{z} vs {expected}");
    let other = common::sample("wheel_drive.toml");
    let (code, _, err) = common::icada(&[
        "run",
        other.to_str().unwrap(),
        "--initial",
        state.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("rest.json") && err.contains("contact-rest"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
