//! Static equilibrium of multibody systems (rigid and FFR bodies, joints, springs) against
//! closed-form solutions.

mod common;

use icada_solver::statics::solve_static as solve_static_system;
use icada_solver::statics::StaticSettings;

type Built = icada_preprocessor::package::Package;

fn build(name: &str, text: &str) -> Built {
    common::build_text(
        &std::env::temp_dir().join(format!("icada-statics-{name}.toml")),
        text,
    )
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
    let sol = solve_static_system(&b.model.system, &StaticSettings::default()).unwrap();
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
    // Without the spring the horizontal rod has no stiffness against gravity: refused.
    let loose = build("loose-rod", &text[..text.find("[[spring]]").unwrap()]);
    let err = solve_static_system(&loose.model.system, &StaticSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("the Newton matrix is singular") && err.contains("pendulum"),
        "{err}"
    );
    let b = build("rod", text);
    let sol = solve_static_system(&b.model.system, &StaticSettings::default()).unwrap();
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
/// the error is the modal truncation: measured −9.1e-4 with 4 modes, −6.1e-6 with 12,
/// −1.8e-7 with 24 (the load is linear, so Newton takes one step). The root's bending stress
/// against w L²/2 · c/I: −3.0e-2, −3.6e-3, −1.2e-3.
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

[[ffr_body.probe]]
name = "root"
node = 0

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
    let mut stress_errors = Vec::new();
    for modes in [4, 12, 24] {
        let b = build(&format!("ffr-{modes}"), &text(modes));
        let sol = solve_static_system(&b.model.system, &StaticSettings::default()).unwrap();
        let body = &b.model.system.bodies[0];
        let flex = body.modal().unwrap();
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
        // Root bending stress σ = M c / I, M = w L²/2, c = a/2.
        let reading = flex.read_probe(0, &sol.q[..n]);
        let sigma = reading.bending_stress[0].1;
        let exact = w * l * l / 2.0 * (a / 2.0) / (a.powi(4) / 12.0);
        let rel_sigma = (sigma - exact) / exact;
        eprintln!(
            "  root bending stress {sigma:.6e} Pa vs {exact:.6e} (rel {rel_sigma:.2e}), axial {:.3e} Pa",
            reading.axial_stress[0].1
        );
        stress_errors.push(rel_sigma);
    }
    assert!(errors[0] < 2e-3 && errors[1] < 1e-5, "{errors:?}");
    // Moments converge more slowly in the modes than deflections, towards the limit of the
    // element end forces K_e u, which leave out the fixed-end moment w L_e²/12 of the load on
    // the root element: −(1/6)(L_e/L)² = −6.5e-4.
    assert!(
        stress_errors[2].abs() < 2e-3
            && stress_errors[2].abs() < stress_errors[1].abs()
            && stress_errors[1].abs() < stress_errors[0].abs(),
        "{stress_errors:?}"
    );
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
    let err = solve_static_system(&b.model.system, &StaticSettings::default())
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

/// `fsae_frame.toml` at rest under gravity on its four spherical supports (nodes 0, 1, 26,
/// 27): statically indeterminate, so the support reactions depend on the frame's
/// flexibility. Reference: the full beam model of the same mesh (2 beams per tube,
/// K u = f + r with the supports' translations fixed, f the consistent gravity load M g).
/// The 15 free-interface (NDRC) modes cannot deform the frame the way the supports impose,
/// and lock it: measured, the rear supports carry ±871 N sideways against ±10 N (worst
/// difference 2.0 × the weight). Craig–Bampton static modes at the four support nodes span
/// the support displacements and recover the reactions: worst difference 1.2e-6 of the
/// weight (the fixed-interface truncation for the distributed load), asserted below 1e-5.
/// Both carry the weight exactly (the sum is the equilibrium of the whole body).
#[test]
fn fsae_frame_support_reactions_match_the_full_beam_model() {
    let path = icada_samples::cases_dir().join("fsae_frame.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let dir = path
        .parent()
        .unwrap()
        .join("../../../shared/data/fe_chassis_frame_xangoer");
    let frame = icada_preprocessor::ffr_tables::read_frame_dir(&dir, 2).unwrap();
    let supports = [0usize, 1, 26, 27];
    // Full beam model: K u = M g + r, translations of the supports fixed.
    let (k, m) = frame.matrices();
    let n = k.nrows();
    let kd = nalgebra::DMatrix::from_fn(n, n, |i, j| k[(i, j)]);
    let md = nalgebra::DMatrix::from_fn(n, n, |i, j| m[(i, j)]);
    let g = nalgebra::DVector::from_fn(n, |i, _| if i % 6 == 2 { -9.81 } else { 0.0 });
    let f = &md * g;
    let fixed: Vec<usize> = supports
        .iter()
        .flat_map(|&s| (0..3).map(move |c| 6 * s + c))
        .collect();
    let free: Vec<usize> = (0..n).filter(|i| !fixed.contains(i)).collect();
    let kff = kd.select_rows(&free).select_columns(&free);
    let u_free = kff.lu().solve(&f.select_rows(&free)).unwrap();
    let mut u = nalgebra::DVector::zeros(n);
    for (k, &i) in free.iter().enumerate() {
        u[i] = u_free[k];
    }
    let r = &kd * &u - &f;
    let weight = frame.mass() * 9.81;
    let mut errors = Vec::new();
    for (label, edit) in [
        ("15 NDRC modes", text.clone()),
        (
            "Craig–Bampton, 15 fixed-interface + 19 static modes",
            text.replace("modes = 15\n", "modes = 15\ninterface = [0, 1, 26, 27]\n"),
        ),
    ] {
        let b = common::build_text(&path, &edit);
        let sol = solve_static_system(&b.model.system, &StaticSettings::default()).unwrap();
        let reactions =
            icada_solver::statics::joint_reactions(&b.model.system, &sol.q, &sol.lambda);
        let total: f64 = reactions.iter().map(|r| r[2]).sum();
        assert!(
            (total - weight).abs() < 1e-9 * weight,
            "{total} vs {weight}"
        );
        let worst = supports
            .iter()
            .zip(&reactions)
            .flat_map(|(&s, force)| {
                let r = &r;
                (0..3).map(move |c| (force[c] - r[6 * s + c]).abs())
            })
            .fold(0.0_f64, f64::max);
        eprintln!(
            "FSAE supports, {label}: reactions {:?} N vs full {:?} N; worst difference {:.3e} of the weight",
            reactions.iter().map(|f| [f[0].round(), f[1].round(), f[2].round()]).collect::<Vec<_>>(),
            supports.iter().map(|&s| [r[6 * s].round(), r[6 * s + 1].round(), r[6 * s + 2].round()]).collect::<Vec<_>>(),
            worst / weight
        );
        errors.push(worst / weight);
    }
    assert!(errors[1] < 1e-5, "{errors:?}");
}

/// `fsae_frame_on_springs.toml`: the frame on four spring-damper corners (vertical springs
/// and horizontal links at FFR mesh nodes, Craig–Bampton modes there). Released from the
/// springs' free lengths, the overdamped dynamics (ζ ≈ 1.06) settles onto the static
/// equilibrium: measured, after 0.6 s the pose differs from the statics by 4.0e-10 m
/// (against a 6.1 mm sag); the modal coordinates by 1.7e-5 of the largest, the frame's own
/// modes ringing down at their 1 % damping (§5.4.2.2). The vertical springs carry the weight
/// but for the links' share through their tilt: measured 99.1 %.
#[test]
fn frame_on_springs_settles_onto_its_static_equilibrium() {
    let path = icada_samples::cases_dir().join("fsae_frame_on_springs.toml");
    let b = common::build_text(&path, &std::fs::read_to_string(&path).unwrap());
    let statics = solve_static_system(&b.model.system, &StaticSettings::default()).unwrap();
    let mut settings = b.model.dynamics.clone().unwrap();
    settings.t_end = 0.6;
    let sol =
        icada_solver::multibody::integrator::solve_system(&b.model.system, &settings).unwrap();
    let last = &sol.samples.last().unwrap().bodies[0];
    let n = last.len();
    let fixed = &statics.q[..n];
    let pose = (0..3)
        .map(|k| (last[k] - fixed[k]).abs())
        .fold(0.0, f64::max);
    let modal_size = fixed[7..].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let modal = (7..n)
        .map(|k| (last[k] - fixed[k]).abs())
        .fold(0.0, f64::max)
        / modal_size;
    let sag = -fixed[2];
    eprintln!(
        "frame on springs: sag {sag:.4e} m, settled pose − static {pose:.2e} m, modal {modal:.2e}"
    );
    assert!(sag > 5e-3 && sag < 7e-3, "{sag}");
    assert!(pose < 1e-8 && modal < 1e-3, "{pose} {modal}");
    let weight = b.model.system.total_mass() * 9.81;
    let zeros = vec![0.0; statics.q.len()];
    let carried: f64 = b
        .model
        .system
        .force_elements
        .iter()
        .filter(|f| f.name.ends_with("-spring"))
        .map(|f| -f.load(&statics.q, &zeros))
        .sum();
    eprintln!(
        "vertical springs carry {:.4} of the weight",
        carried / weight
    );
    assert!(
        (carried / weight - 1.0).abs() < 0.02,
        "{carried} vs {weight}"
    );
}
