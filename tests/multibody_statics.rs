//! Static equilibrium of multibody systems (rigid and FFR bodies, joints, springs) against
//! closed-form solutions.

use icada_solver::multibody::statics::solve_static_system;
use icada_solver::statics::StaticSettings;

type Built = icada_preprocessor::multibody_build::BuiltSystem;

fn build(name: &str, text: &str) -> Built {
    let path = std::env::temp_dir().join(format!("icada-statics-{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let loaded = icada_formats::model_file::parse_model(&path, text.to_string()).unwrap();
    let built = icada_preprocessor::multibody_build::build_system(
        &loaded,
        &icada_preprocessor::structural::Overrides::default(),
    )
    .unwrap();
    let _ = std::fs::remove_file(&path);
    built
}

const BLOCK: &str = r#"name = "hanging-block"
gravity = [0.0, -9.81, 0.0]

[[body]]
name = "block"
mass = 3.0
inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]
position = [0.0, 1.0, 0.0]

[[joint]]
name = "slide"
kind = "prismatic"
parent = "ground"
child = "block"
position = [0.0, 1.0, 0.0]
axis = [0.0, 1.0, 0.0]

[[spring]]
name = "k"
kind = "linear"
parent = "ground"
child = "block"
parent_point = [0.0, 2.0, 0.0]
stiffness = 500.0
free_length = 1.0
"#;

/// A 3 kg block on a vertical slide hanging from a 500 N/m spring at its free length:
/// it settles mg/k lower (linear: exact), and the slide carries no vertical force.
#[test]
fn hanging_block_settles_by_mg_over_k() {
    let b = build("block", BLOCK);
    let sol = solve_static_system(&b.system, &StaticSettings::default()).unwrap();
    let y = sol.q[1];
    let expected = 1.0 - 3.0 * 9.81 / 500.0;
    eprintln!(
        "hanging block: y = {y:.15} vs {expected:.15}, {} iterations",
        sol.iterations
    );
    assert!((y - expected).abs() < 1e-12, "{y} vs {expected}");
}

/// A 2 kg, 1 m rod pinned at one end about z, with a torsional spring k = 30 N m/rad
/// (free at the horizontal start), sags under gravity to k φ + m g (L/2) cos φ = 0.
#[test]
fn rod_on_torsional_spring_sags_to_the_moment_balance() {
    let text = r#"name = "sprung-rod"
gravity = [0.0, -9.81, 0.0]

[[body]]
name = "rod"
mass = 2.0
inertia = [0.001, 0.16666666666666666, 0.16666666666666666, 0.0, 0.0, 0.0]
position = [0.5, 0.0, 0.0]

[[joint]]
name = "pin"
kind = "revolute"
parent = "ground"
child = "rod"
position = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]

[[spring]]
name = "kt"
kind = "torsional"
parent = "ground"
child = "rod"
position = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
stiffness = 30.0
"#;
    let b = build("rod", text);
    let sol = solve_static_system(&b.system, &StaticSettings::default()).unwrap();
    let phi = 2.0 * sol.q[6].atan2(sol.q[3]);
    // The moment balance, solved by Newton in φ.
    let (k, mgl) = (30.0, 2.0 * 9.81 * 0.5);
    let mut expected: f64 = 0.0;
    for _ in 0..50 {
        expected -= (k * expected + mgl * expected.cos()) / (k - mgl * expected.sin());
    }
    eprintln!(
        "sprung rod: φ = {phi:.15} vs {expected:.15}, {} iterations, centre {:?}",
        sol.iterations,
        &sol.q[..3]
    );
    assert!((phi - expected).abs() < 1e-10, "{phi} vs {expected}");
    let centre = [0.5 * expected.cos(), 0.5 * expected.sin()];
    assert!((sol.q[0] - centre[0]).abs() < 1e-10 && (sol.q[1] - centre[1]).abs() < 1e-10);
}

/// A 2 m steel cantilever (20 × 20 mm) as an FFR body (cantilever modes, clamped node 0)
/// welded to the ground, under gravity: its tip sags by w L⁴/(8 E I) (Euler–Bernoulli).
/// The cubic beam elements are exact at the nodes for this load only with every mode, so
/// the error is the modal truncation: measured −9.1e-4 with 4 modes, −6.1e-6 with 12 (the
/// load is linear, so Newton takes one step).
#[test]
fn ffr_cantilever_sags_as_euler_bernoulli() {
    let text = |modes: usize| {
        format!(
            r#"name = "ffr-cantilever"
gravity = [0.0, -9.81, 0.0]

[[material]]
name = "steel"
youngs_modulus = 2.1e11
poisson_ratio = 0.3
density = 7850.0

[[ffr_body]]
name = "beam"
material = "steel"
modes = {modes}

[[ffr_body.member]]
name = "beam"
points = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
section = {{ kind = "rectangle", width = 0.02, height = 0.02 }}
elements = 16

[[ffr_body.reference]]
node = 0
components = ["all"]

[[joint]]
name = "weld"
kind = "fixed"
parent = "ground"
child = {{ body = "beam", node = 0 }}
"#
        )
    };
    let (e, a, l) = (2.1e11, 0.02_f64, 2.0_f64);
    let w = 7850.0 * a * a * 9.81;
    let sag = w * l.powi(4) / (8.0 * e * a.powi(4) / 12.0);
    let mut errors = Vec::new();
    for modes in [4, 12] {
        let b = build(&format!("ffr-{modes}"), &text(modes));
        let sol = solve_static_system(&b.system, &StaticSettings::default()).unwrap();
        let body = &b.system.bodies[0];
        let flex = body.flexible.as_ref().unwrap();
        let tip = flex.nodes.len() - 1;
        assert!((flex.nodes[tip].position.x - 2.0).abs() < 1e-12);
        let n = body.coordinate_count();
        let p = flex.node_position(tip, &sol.q[..n]);
        let rel = (-p.y - sag) / sag;
        eprintln!(
            "FFR cantilever, {modes} modes: tip sag {:.6e} m vs {sag:.6e} (rel {rel:.2e}), {} iterations",
            -p.y, sol.iterations
        );
        errors.push(rel.abs());
    }
    assert!(errors[0] < 2e-3 && errors[1] < 1e-5, "{errors:?}");
}

/// Statics refuses, in one line naming them, bodies that nothing ties to the ground.
#[test]
fn floating_bodies_are_named() {
    let text = BLOCK.replace(
        "parent = \"ground\"\nchild = \"block\"\nposition",
        "parent = \"block\"\nchild = \"other\"\nposition",
    ) + r#"
[[body]]
name = "other"
mass = 1.0
inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]
position = [0.0, 0.5, 0.0]
"#;
    let text = text.replace(
        "parent = \"ground\"\nchild = \"block\"\nparent_point",
        "parent = \"other\"\nchild = \"block\"\nparent_point",
    );
    let b = build("floating", &text);
    let err = solve_static_system(&b.system, &StaticSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(
            "body `block`, body `other`: no chain of joints, springs or clamps reaches the ground"
        ),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
}
