//! FFR bodies in the implicit solver (thesis eq. 46, §5.4.2.2): `ffr-pendulum` (a stiff FFR
//! beam pendulum against the rigid pendulum; energy conservation with α = 0) and
//! `ffr-spinning-beam` (a hub-driven beam against a fine ANCF beam of the same problem).

mod common;

use icada_preprocessor::ffr_frame::{mesh_frame, Frame, Member, ReferenceCondition};
use icada_solver::dynamics::DynamicSettings;
use icada_solver::ffr_beam::{BeamMaterial, Section};
use icada_solver::multibody::body::{Body, BodyKind};
use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::joints::{Endpoint, Joint, JointKind, ModalAttachment};
use icada_solver::multibody::rigid::RigidInertia;
use icada_solver::multibody::rotation::rotation;
use icada_solver::multibody::system::MultibodySystem;
use nalgebra::{Matrix3, Vector3, Vector4};

const PENDULUM_LENGTH: f64 = 1.0;
const SIDE: f64 = 0.02;

fn steel(scale: f64) -> BeamMaterial {
    BeamMaterial {
        youngs_modulus: 2.1e11 * scale,
        shear_modulus: 8.0e10 * scale,
        density: 7850.0,
    }
}

/// A straight beam along x from the origin, square section.
fn straight_beam(length: f64, elements: usize, material: BeamMaterial) -> Frame {
    let member = Member {
        name: "beam".into(),
        points: vec![Vector3::zeros(), Vector3::new(length, 0.0, 0.0)],
        section: Section::rectangle(SIDE, SIDE).unwrap(),
        elements_per_segment: elements,
        up: None,
    };
    mesh_frame(vec![member], material, 1e-9).unwrap()
}

/// Node 0 clamped in the body frame (cantilever modes).
fn clamped_at_first_node() -> Vec<ReferenceCondition> {
    (0..6)
        .map(|component| ReferenceCondition { node: 0, component })
        .collect()
}

/// An FFR body from a frame reduced to `modes` modes, frame origin at the world origin.
fn ffr_body(frame: &Frame, modes: usize, damped: bool) -> Body {
    let mut reduced = frame.reduce(&clamped_at_first_node(), modes).unwrap();
    if !damped {
        reduced.damping.iter_mut().for_each(|z| *z = 0.0);
    }
    let modal = frame.modal_body(&reduced);
    Body {
        name: "ffr".into(),
        position: Vector3::zeros(),
        orientation: Matrix3::identity(),
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        kind: BodyKind::Ffr(Box::new(modal)),
    }
}

fn attachment(body: &Body, node: usize, axes: Matrix3<f64>) -> Box<ModalAttachment> {
    let n = &body.modal().unwrap().nodes[node];
    Box::new(ModalAttachment {
        point: n.position,
        translation: n.translation.clone(),
        rotation: n.rotation.clone(),
        axes,
    })
}

fn ground_revolute(name: &str, j: Endpoint) -> Joint {
    Joint {
        name: name.into(),
        kind: JointKind::Revolute,
        i: Endpoint::Ground {
            point: Vector3::zeros(),
            axes: Matrix3::identity(),
        },
        j,
        node_gradients: Matrix3::identity(),
        motor: None,
        coupling: None,
    }
}

fn system_of(body: Body, joint: Joint) -> MultibodySystem {
    let mut s =
        MultibodySystem::structural_only(icada_preprocessor::beam_mesh::empty_model("pendulum", 3));
    s.bodies.push(body);
    s.joints.push(joint);
    s.gravity = Vector3::new(0.0, -9.81, 0.0);
    s
}

/// The FFR pendulum: beam along x pinned at node 0 about z, released horizontally.
fn ffr_pendulum(scale: f64, damped: bool) -> (MultibodySystem, usize) {
    let frame = straight_beam(PENDULUM_LENGTH, 8, steel(scale));
    let tip = frame
        .nodes
        .iter()
        .position(|p| (p - Vector3::new(PENDULUM_LENGTH, 0.0, 0.0)).norm() < 1e-9)
        .unwrap();
    let body = ffr_body(&frame, 4, damped);
    let a = attachment(&body, 0, Matrix3::identity());
    let system = system_of(
        body,
        ground_revolute(
            "pin",
            Endpoint::FlexibleNode {
                body: 0,
                node: 0,
                first: 0,
                attachment: a,
            },
        ),
    );
    (system, tip)
}

fn tip_of_ffr(system: &MultibodySystem, tip: usize, q: &[f64]) -> Vector3<f64> {
    system.bodies[0].modal().unwrap().node_position(tip, q)
}

/// The rigid pendulum of the same beam (thin rod plus section inertia).
fn rigid_pendulum() -> MultibodySystem {
    let m = 7850.0 * SIDE * SIDE * PENDULUM_LENGTH;
    let l = PENDULUM_LENGTH;
    let ix = m * SIDE * SIDE / 6.0;
    let it = m * (l * l / 12.0 + SIDE * SIDE / 12.0);
    let body = Body {
        name: "rigid".into(),
        position: Vector3::new(0.5 * l, 0.0, 0.0),
        orientation: Matrix3::identity(),
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        kind: BodyKind::Rigid(RigidInertia {
            mass: m,
            inertia: Matrix3::from_diagonal(&Vector3::new(ix, it, it)),
        }),
    };
    system_of(
        body,
        ground_revolute(
            "pin",
            Endpoint::Body {
                body: 0,
                first: 0,
                point: Vector3::new(-0.5 * l, 0.0, 0.0),
                axes: Matrix3::identity(),
            },
        ),
    )
}

fn settings(t_end: f64, step: f64, alpha: f64) -> DynamicSettings {
    DynamicSettings {
        t_end,
        step,
        alpha,
        tolerance: 1e-10,
        constraint_tolerance: 1e-11,
        ..DynamicSettings::default()
    }
}

/// ffr-pendulum, E → large: with E ×10⁴ the tip follows the rigid pendulum.
#[test]
fn ffr_pendulum_stiff_matches_rigid() {
    let (ffr, tip) = ffr_pendulum(1e4, true);
    let rigid = rigid_pendulum();
    let set = settings(1.0, 2.5e-4, -0.1);
    let a = solve_system(&ffr, &set).unwrap();
    let b = solve_system(&rigid, &set).unwrap();
    let mut worst: f64 = 0.0;
    for (sa, sb) in a.samples.iter().zip(&b.samples) {
        assert!((sa.t - sb.t).abs() < 1e-12);
        let ta = tip_of_ffr(&ffr, tip, &sa.bodies[0]);
        let qb = &sb.bodies[0];
        let th = Vector4::from_column_slice(&qb[3..7]);
        let tb = Vector3::from_column_slice(&qb[..3])
            + rotation(&th) * Vector3::new(0.5 * PENDULUM_LENGTH, 0.0, 0.0);
        worst = worst.max((ta - tb).norm());
    }
    eprintln!("ffr-pendulum E×1e4: max tip distance to the rigid pendulum {worst:.3e} m over 1 s");
    // Measured 9.3e-6 m at h = 1e-3 and 5.8e-7 m at h = 2.5e-4: the difference is the
    // O(h²) integration error of the two coordinate choices (frame at the pin against the
    // centre of mass); the stiff beam's own sag, ρAgL⁴/(8EI), is 1.4e-7 m.
    assert!(worst < 1e-6, "{worst}");
}

/// ffr-pendulum, moderate E (steel), α = 0 and no modal damping: energy is conserved.
#[test]
fn ffr_pendulum_conserves_energy() {
    let (ffr, tip) = ffr_pendulum(1.0, false);
    let set = settings(0.5, 2.5e-4, 0.0);
    let sol = solve_system(&ffr, &set).unwrap();
    let energy = |s: &icada_solver::dynamics::Sample| {
        s.kinetic_energy + s.potential_energy + s.strain_energy.unwrap_or(0.0)
    };
    let e0 = energy(&sol.samples[0]);
    // Scale: the potential-energy drop of the rigid pendulum, mgL/2.
    let scale = 7850.0 * SIDE * SIDE * PENDULUM_LENGTH * 9.81 * 0.5 * PENDULUM_LENGTH;
    let drift = sol
        .samples
        .iter()
        .map(|s| (energy(s) - e0).abs())
        .fold(0.0, f64::max)
        / scale;
    let strain = sol
        .samples
        .iter()
        .map(|s| s.strain_energy.unwrap_or(0.0))
        .fold(0.0, f64::max);
    let last = sol.samples.last().unwrap();
    let t = tip_of_ffr(&ffr, tip, &last.bodies[0]);
    eprintln!(
        "ffr-pendulum steel, α = 0: energy drift {drift:.3e} of mgL/2 over 0.5 s, max strain energy {strain:.3e} J, tip at {t:?}"
    );
    assert!(strain > 1e-9 * scale, "the beam deforms");
    assert!(drift < 1e-6, "{drift}");
}

type Built = icada_preprocessor::package::Package;

/// Builds an assembly from its text (as if read from `path`).
fn build_text(path: &std::path::Path, text: String) -> Result<Built, String> {
    let loaded = icada_formats::model_file::parse_model(path, text).map_err(|e| e.to_string())?;
    icada_preprocessor::package::Package::compile(&loaded).map_err(|e| e.to_string())
}

fn sample_path(sample: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples/cases")
        .join(sample)
}

fn built(sample: &str) -> Built {
    let path = sample_path(sample);
    build_text(&path, std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The spinning beam's FFR tip deflection across the beam in its body (hub) frame.
fn ffr_tip_deflection(b: &Built, sol: &icada_solver::dynamics::DynamicSolution) -> Vec<f64> {
    let modal = b.model.system.bodies[0].modal().unwrap();
    let tip = modal
        .nodes
        .iter()
        .position(|n| (n.position - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-9)
        .unwrap();
    sol.samples
        .iter()
        .map(|s| modal.node_deformation(tip, &s.bodies[0])[1])
        .collect()
}

/// Tip deflection across the beam in the hub frame, v(t) = (r_tip − r_axis)·y_hub, from the
/// FFR model (its body frame is the hub frame) and the ANCF model (tip probe, y_hub from the
/// prescribed angle), for a spin-up to `rate`.
fn spinning_beam_histories(rate: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let set_rate = |b: &mut Built| {
        for j in &mut b.model.system.joints {
            if let Some(m) = &mut j.motor {
                m.rate = rate;
            }
        }
    };
    let mut ffr = built("ffr_spinning_beam.toml");
    let mut ancf = built("ffr_spinning_beam_ancf.toml");
    set_rate(&mut ffr);
    set_rate(&mut ancf);
    let profile = ancf.model.system.joints[0].motor.unwrap();
    let fa = solve_system(&ffr.model.system, ffr.model.dynamics.as_ref().unwrap()).unwrap();
    let fb = solve_system(&ancf.model.system, ancf.model.dynamics.as_ref().unwrap()).unwrap();
    let v_ffr = ffr_tip_deflection(&ffr, &fa);
    let t = fb.samples.iter().map(|s| s.t).collect();
    let v_ancf = fb
        .samples
        .iter()
        .map(|s| {
            let (phi, _, _) = profile.angle(s.t);
            let p = &s.probes[0];
            -phi.sin() * p[0] + phi.cos() * p[1]
        })
        .collect();
    (t, v_ffr, v_ancf)
}

/// ffr-spinning-beam: spin-up over 2 s to Ω, FFR (4 cantilever modes) against the fine ANCF
/// beam (16 SSM elements). At 2 rad/s (first bending 26.2 rad/s) the tip deflection
/// histories agree; the linear FFR model lacks the geometric (centrifugal) stiffening the
/// ANCF beam keeps, so the two separate as Ω grows. Measured: 4.4e-3 of the peak at
/// 2 rad/s, 3.3e-2 at 6, 0.14 at 12, 0.55 at 20.
#[test]
fn ffr_spinning_beam_against_ancf() {
    let mut last = 0.0;
    for rate in [2.0, 6.0, 12.0, 20.0] {
        let (_, a, b) = spinning_beam_histories(rate);
        let peak = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let diff = a
            .iter()
            .zip(&b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        let end = (a.last().unwrap(), b.last().unwrap());
        eprintln!(
            "ffr-spinning-beam Ω = {rate:>4} rad/s: ANCF peak {peak:.4e} m, max |FFR − ANCF| {diff:.3e} m ({:.3e} of the peak); final v FFR {:.4e}, ANCF {:.4e}",
            diff / peak,
            end.0,
            end.1
        );
        if rate == 2.0 {
            assert!(peak > 1e-3, "the spin-up bends the beam: {peak}");
            assert!(diff < 1e-2 * peak, "low rate: {diff} vs {peak}");
        }
        assert!(diff / peak > last, "the separation grows with the rate");
        last = diff / peak;
    }
}

/// A tight Newton tolerance on small net forces: the ANCF reference of the spinning beam
/// (a light 1 kg hub) early in its spin-up, where the net forces are ~1e-4 N and the
/// residual's round-off (axial EA/L = 6.7e8 N/m times the coordinates' resolution) sits
/// above 1e-10 of them. Newton stops at the arithmetic's floor instead of halving the
/// step to the minimum (which it did before: no convergence at t = 0.0088 s). Measured:
/// tip at t = 0.5 s within 2.2e-15 m at tolerances 1e-10 and 1e-12, 3.0e-10 m from 1e-6.
#[test]
fn tight_tolerance_stops_at_the_round_off_floor() {
    let tip_at = |tolerance: f64| {
        let mut b = built("ffr_spinning_beam_ancf.toml");
        let settings = b.model.dynamics.as_mut().unwrap();
        settings.t_end = 0.2;
        settings.tolerance = tolerance;
        let sol = solve_system(&b.model.system, settings).unwrap();
        assert_eq!(
            (sol.steps, sol.step_halvings),
            (100, 0),
            "tolerance {tolerance}"
        );
        Vector3::from_column_slice(&sol.samples.last().unwrap().probes[0])
    };
    let (tight, tighter) = (tip_at(1e-10), tip_at(1e-12));
    assert!(
        (tight - tighter).norm() < 1e-12,
        "{}",
        (tight - tighter).norm()
    );
}

/// `[[ffr_body]]` input errors: one line each, naming the file, line and entity.
#[test]
fn ffr_body_input_errors_name_the_entity() {
    let base = |member: &str, body: &str, extra: &str| {
        format!(
            r#"name = "ffr-errors"

[[material]]
name = "steel"
youngs_modulus = 2.1e11
poisson_ratio = 0.3
density = 7850.0

[[ffr_body]]
name = "arm"
material = "steel"
{body}

[[ffr_body.member]]
name = "beam"
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
{member}
{extra}"#
        )
    };
    let good_member = r#"section = { kind = "rectangle", width = 0.02, height = 0.02 }
elements = 1"#;
    let clamp = "\n[[ffr_body.reference]]\nnode = 0\ncomponents = [\"all\"]\n";
    let build = |text: String| -> String {
        let path = common::temp_file("icada-ffr-errors.toml", &text);
        build_text(&path, text).map_or_else(|e| e, |_| "built".to_string())
    };
    let cases = [
        (
            base(good_member, "modes = 7", clamp),
            "7 modes asked but the frame has 6 free coordinates",
        ),
        (
            base(
                good_member,
                "modes = 2",
                "\n[[ffr_body.reference]]\nnode = 0\ncomponents = [\"x\", \"y\", \"z\"]\n\n[[ffr_body.reference]]\nnode = 1\ncomponents = [\"y\", \"z\"]\n",
            ),
            "leave 1 rigid-body motion(s) of the frame free",
        ),
        (
            base(
                good_member,
                "modes = 2",
                "\n[[ffr_body.reference]]\nnode = 0\ncomponents = [\"all\"]\n\n[[ffr_body.reference]]\nnode = 1\ncomponents = [\"y\"]\n",
            ),
            "7 reference conditions over-constrain the frame",
        ),
        (
            base(
                "section = { kind = \"rectangle\", width = 0.0, height = 0.02 }",
                "modes = 2",
                clamp,
            ),
            "member `beam`",
        ),
        (
            base(
                good_member,
                "modes = 2",
                &format!("{clamp}\n[[ffr_body.member]]\nname = \"stray\"\npoints = [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]\nsection = {{ kind = \"tube\", outer_diameter = 0.02, wall = 0.002 }}\n"),
            ),
            "falls apart into 2 parts",
        ),
        (
            base(good_member, "modes = 2", &format!("{clamp}\n[[joint]]\nname = \"pin\"\nkind = \"spherical\"\nparent = \"ground\"\nchild = {{ body = \"arm\", node = 9 }}\n")),
            "FFR body `arm` has nodes 0..=1, not 9",
        ),
        (base(good_member, "modes = 2", ""), "needs reference conditions"),
        (
            base(good_member, "modes = 2\ninterface = [5]", clamp),
            "FFR body `arm` has nodes 0..=1, not 5",
        ),
        (
            base(good_member, "modes = 2\ndamping = [0.01]", clamp),
            "needs 2 ratios in [0, 1)",
        ),
        (
            base(
                good_member,
                "modes = 2",
                &format!("{clamp}\n[[ffr_body.probe]]\nname = \"tip\"\nnode = 4\n"),
            ),
            "probe `tip`: FFR body `arm` has nodes 0..=1",
        ),
        (
            base(
                good_member,
                "modes = 2",
                "\n[[ffr_body.reference]]\nnode = 3\ncomponents = [\"all\"]\n",
            ),
            "FFR body `arm` has nodes 0..=1, not 3",
        ),
        (
            base(good_member, "modes = 2", &format!("{clamp}\n[[spring]]\nname = \"pull\"\nkind = \"linear\"\nparent = \"ground\"\nchild = {{ body = \"arm\", node = 2 }}\nparent_point = [0.0, 1.0, 0.0]\nstiffness = 1.0\n")),
            "FFR body `arm` has nodes 0..=1, not 2",
        ),
    ];
    for (text, expected) in cases {
        let msg = build(text);
        eprintln!("{msg}");
        assert!(msg.contains(expected), "{msg:?} lacks {expected:?}");
        assert!(
            msg.contains("icada-ffr-errors") && msg.contains(".toml:"),
            "{msg}"
        );
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
}

/// Craig–Bampton from the assembly file (`interface = [tip]`): the spinning beam with 4
/// fixed-interface modes and 6 static tip modes follows the 4-normal-mode model.
#[test]
fn ffr_spinning_beam_craig_bampton_matches_normal_modes() {
    let path = sample_path("ffr_spinning_beam.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("modes = 4\n", "modes = 4\ninterface = [8]\n")
        .replace(
            "damping = [0.0, 0.0, 0.0, 0.0]\n",
            "damping = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
        );
    let cb = build_text(&path, text).unwrap();
    let tip_node = &cb.model.system.bodies[0].modal().unwrap().nodes[8];
    assert!(
        (tip_node.position - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-9,
        "interface is the tip"
    );
    let normal = built("ffr_spinning_beam.toml");
    let tip_history = |b: &Built| {
        let sol = solve_system(&b.model.system, b.model.dynamics.as_ref().unwrap()).unwrap();
        let modes = b.model.system.bodies[0].modal().unwrap().modes();
        (modes, ffr_tip_deflection(b, &sol))
    };
    let (n_cb, a) = tip_history(&cb);
    let (n_normal, b) = tip_history(&normal);
    assert_eq!((n_cb, n_normal), (10, 4));
    let peak = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!(
        "spinning beam, Craig–Bampton vs normal modes: max diff {:.2e} of the peak",
        diff / peak
    );
    assert!(diff < 5e-3 * peak, "{diff} vs {peak}");
}

/// FFR and ANCF bodies in one system (eq. 55): an FFR beam pinned to the ground carries an
/// ANCF beam on a spherical joint at its tip node. With α = 0 and no damping the total
/// energy (kinetic, potential, FFR and ANCF strain) is conserved and the joints hold.
#[test]
fn ffr_and_ancf_double_pendulum_conserves_energy() {
    let b = built("ffr_ancf_double_pendulum.toml");
    assert_eq!(b.model.system.bodies.len(), 1);
    assert!(!b.model.system.structural.elements.is_empty());
    let sol = solve_system(&b.model.system, b.model.dynamics.as_ref().unwrap()).unwrap();
    let e = icada::run_dynamic::energy_statistics(&sol).unwrap();
    let swing = sol
        .samples
        .iter()
        .map(|s| s.kinetic_energy)
        .fold(0.0, f64::max);
    let strain = sol
        .samples
        .iter()
        .map(|s| s.strain_energy.unwrap())
        .fold(0.0, f64::max);
    eprintln!(
        "FFR + ANCF double pendulum, 0.5 s: energy drift {:.2e}, max deviation {:.2e}, max kinetic {swing:.3} J, max strain {strain:.3e} J, |Φ| ≤ {:.1e}",
        e.drift, e.max_deviation, sol.max_position_violation
    );
    assert!(swing > 10.0 && strain > 1e-6);
    // Measured 2.2e-6 (h = 5e-4): the trapezoidal rule's O(h²) energy error.
    assert!(e.drift.abs() < 1e-5 && e.max_deviation < 1e-5, "{e:?}");
    assert!(sol.max_position_violation < 1e-10);
}

/// Spring–dampers on FFR mesh nodes: the upper beam of the double pendulum sample alone,
/// pinned at node 0, with a torsional spring (ground–node 0 about z) and a linear spring
/// from the ground to a point 5 cm off the tip node (riding on the node's small rotation).
/// With α = 0 and no damping the energy, springs included, is conserved, and the springs
/// store a real share of it.
#[test]
fn springs_on_ffr_nodes_conserve_energy() {
    let path = sample_path("ffr_ancf_double_pendulum.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let upper = &text[..text.find("[[beam]]").unwrap()];
    let text = format!(
        r#"{upper}
[[joint]]
name = "pin"
kind = "revolute"
parent = "ground"
child = {{ body = "upper", node = 0 }}
axis = [0.0, 0.0, 1.0]

[[spring]]
name = "twist"
kind = "torsional"
parent = "ground"
child = {{ body = "upper", node = 0 }}
position = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
stiffness = 40.0

[[spring]]
name = "pull"
kind = "linear"
parent = "ground"
child = {{ body = "upper", node = 8 }}
parent_point = [1.0, 1.0, 0.0]
child_point = [1.0, 0.05, 0.0]
stiffness = 300.0

[dynamics]
t_end = 0.5
step = 5.0e-4
alpha = 0.0
tolerance = 1e-10
"#
    );
    let b = build_text(&path, text).unwrap();
    assert_eq!(b.model.system.force_elements.len(), 2);
    let sol = solve_system(&b.model.system, b.model.dynamics.as_ref().unwrap()).unwrap();
    let e = icada::run_dynamic::energy_statistics(&sol).unwrap();
    let zeros = vec![0.0; b.model.system.bodies[0].coordinate_count()];
    let spring_energy = sol
        .samples
        .iter()
        .map(|s| {
            b.model
                .system
                .force_elements
                .iter()
                .map(|f| f.potential(&s.bodies[0], &zeros))
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    let swing = sol
        .samples
        .iter()
        .map(|s| s.kinetic_energy)
        .fold(0.0, f64::max);
    eprintln!(
        "springs on FFR nodes, 0.5 s: energy drift {:.2e}, max deviation {:.2e}, max spring energy {spring_energy:.3} J, max kinetic {swing:.3} J, |Φ| ≤ {:.1e}",
        e.drift, e.max_deviation, sol.max_position_violation
    );
    assert!(spring_energy > 0.1 * swing && swing > 0.1);
    assert!(e.drift.abs() < 1e-6 && e.max_deviation < 1e-6, "{e:?}");
    assert!(sol.max_position_violation < 1e-10);
}

/// Step halvings are reported by cause: why Newton stopped and where its worst equation
/// was. Two Newton iterations do not converge the spinning beam's first steps (at 8.5 ms no
/// step converges at all), so they are halved; the causes add up to the halvings and name
/// a body or mesh.
#[test]
fn step_halvings_are_reported_by_cause() {
    let mut b = built("ffr_spinning_beam_ancf.toml");
    let settings = b.model.dynamics.as_mut().unwrap();
    settings.t_end = 0.008;
    settings.max_iterations = 2;
    let sol = solve_system(&b.model.system, settings).unwrap();
    let causes = &sol.profile.halvings_by_cause;
    assert!(sol.step_halvings > 0);
    assert_eq!(
        causes.values().sum::<usize>(),
        sol.step_halvings,
        "{causes:?}"
    );
    for cause in causes.keys() {
        assert!(
            cause.starts_with("2 Newton iterations did not reach the tolerance; at ")
                && (cause.contains("mesh `")
                    || cause.contains("body `")
                    || cause.contains(") ")
                    || cause.ends_with(')')),
            "{cause}"
        );
    }
}
