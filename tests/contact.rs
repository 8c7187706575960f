//! Ground contact (thesis §2.2.2, eq. 3): the three box cases against their closed forms
//! through the `icada validate` runner, the contact term's tangent against central
//! differences (rigid body and plate, with and without friction, sliding and sticking), and
//! bad contact input.

mod common;

use icada_samples::{cases, Case};
use icada_solver::contact::{ContactLaw, ContactPoint, ContactSet, Ground};
use icada_solver::multibody::system::{Loading, MultibodySystem};
use icada_solver::terms::{check_tangent, compile_pattern, Context, TERMS};
use icada_validation::run_one;
use nalgebra::Vector3;

fn case(name: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name == name)
        .expect("case exists")
}

/// Runs every run of `name` and checks it against its reference within its tolerance;
/// returns the values.
fn check_case(name: &str) -> Vec<f64> {
    let c = case(name);
    c.runs
        .iter()
        .map(|run| {
            let r = run_one(&c, run);
            let value = r.value.unwrap_or_else(|| panic!("{name}: {:?}", r.error));
            let (reference, tol) = (run.reference.unwrap(), run.tolerance.unwrap());
            let rel = ((value - reference) / reference).abs();
            assert!(
                rel <= tol,
                "{name}: {value} vs {reference} (rel {rel:.2e} > {tol:.0e})"
            );
            value
        })
        .collect()
}

/// m g / (4 k_p) = 2.4525e-4 m by `icada static` (tolerance 1e-9, measured 1e-14; the box
/// starts touching, so the relaxed Newton lets it down) and after a damped run (tolerance
/// 1e-6, measured 1e-14).
#[test]
fn box_at_rest_penetrates_m_g_over_4_k() {
    check_case("contact-rest");
}

/// g (sin 30° − 0.3 cos 30°) = 2.35629 m/s² (tolerance 1e-3, measured 1e-12).
#[test]
fn box_slides_down_a_30_degree_slope_with_coulomb_friction() {
    check_case("contact-slide");
}

/// μ = 0.7 > tan 30°: the box creeps at v_s (2/π) asin(tan 30°/μ) = 6.174e-4 m/s, at or
/// below the slip velocity v_s = 1e-3 m/s (tolerance 1e-3, measured 3e-11).
#[test]
fn box_sticks_on_the_slope_below_the_slip_velocity() {
    let speed = check_case("contact-stick")[0];
    assert!(speed > 0.0 && speed <= 1e-3, "creep speed {speed}");
}

/// The contact term's tangent deviation from central differences at state (q, v).
fn contact_deviation(system: &MultibodySystem, q: &[f64], v: &[f64], loading: Loading) -> f64 {
    let pat = compile_pattern(system);
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let term = TERMS.iter().find(|t| t.name() == "contacts").unwrap();
    let mut f = vec![0.0; pat.n_q];
    let s = icada_solver::terms::State { q, v, loading };
    term.add_residual(&cx, &s, &mut f, None);
    assert!(
        f.iter().any(|x| *x != 0.0),
        "no contact force at the test state"
    );
    let deviation = check_tangent(&cx, *term, q, v, loading);
    eprintln!(
        "{}: contact tangent deviation {deviation:.2e}",
        system.structural.name
    );
    deviation
}

fn law(friction: f64, slip_velocity: f64) -> ContactLaw {
    ContactLaw {
        stiffness: 1e4,
        damping: 30.0,
        friction,
        slip_velocity,
        stick_length: 1e-3,
        damping_ramp: 0.0,
    }
}

/// A tilted box pressed 3 mm into a tilted plane, tumbling and sliding (‖v_t‖ ≫ v_s), creeping
/// (‖v_t‖ < v_s) and without friction. Central differences with h = 1e-6 (1 + |x|):
/// measured deviations ≤ 1.2e-11 of the largest entry; tolerance 1e-7.
#[test]
fn rigid_body_contact_tangent_matches_finite_differences() {
    let mut b = common::build_sample("contact_rest.toml");
    let system = &mut b.model.system;
    system.grounds[0] = Ground::Plane {
        point: Vector3::new(0.0, 0.0, 0.003),
        normal: Vector3::new(0.1, -0.05, 1.0).normalize(),
    };
    let (mut q, _) = system.initial_state();
    let tilt = nalgebra::Vector4::new(1.0, 0.02, -0.03, 0.01).normalize();
    q[3..7].copy_from_slice(tilt.as_slice());
    for (friction, slip, speed) in [(0.5, 1e-3, 0.3), (0.5, 0.5, 0.05), (0.0, 1.0, 0.3)] {
        system.contacts[0].law = law(friction, slip);
        let v = [
            speed,
            -0.5 * speed,
            0.01,
            0.1 * speed,
            -0.2 * speed,
            0.05 * speed,
            0.3 * speed,
        ];
        let deviation = contact_deviation(system, &q, &v, Loading::At(0.0));
        assert!(deviation < 1e-7, "μ {friction}, v {speed}: {deviation:.2e}");
    }
}

/// The static stick law (friction from the displacement since the start) on the tilted,
/// shifted box against central differences, inside and beyond the stick length: measured
/// ≤ 1e-10; tolerance 1e-7.
#[test]
fn static_contact_tangent_matches_finite_differences() {
    let mut b = common::build_sample("contact_rest.toml");
    let system = &mut b.model.system;
    system.grounds[0] = Ground::Plane {
        point: Vector3::new(0.0, 0.0, 0.003),
        normal: Vector3::new(0.1, -0.05, 1.0).normalize(),
    };
    let (q0, v) = system.initial_state();
    for (shift, stick) in [(2e-4, 1e-3), (5e-3, 1e-3)] {
        system.contacts[0].law = ContactLaw {
            stick_length: stick,
            ..law(0.5, 1e-3)
        };
        let mut q = q0.clone();
        q[0] += shift;
        q[1] -= 0.5 * shift;
        let tilt = nalgebra::Vector4::new(1.0, 0.002, -0.003, 0.01).normalize();
        q[3..7].copy_from_slice(tilt.as_slice());
        let deviation = contact_deviation(system, &q, &v, Loading::Static(1.0));
        assert!(deviation < 1e-7, "shift {shift}: {deviation:.2e}");
    }
}

/// The cantilever plate's outer surface (3 × 3 points per element) pressed against a tilted
/// ceiling, moving: the same three regimes. Measured ≤ 3.8e-10 of the largest entry;
/// tolerance 1e-7.
#[test]
fn plate_contact_tangent_matches_finite_differences() {
    let mut b = common::build_sample("plate_cantilever.toml");
    let system = &mut b.model.system;
    system.grounds.push(Ground::Plane {
        point: Vector3::new(0.0, 0.0, -0.05),
        normal: Vector3::new(0.05, 0.1, -1.0).normalize(),
    });
    let elements: Vec<usize> = (0..system.structural.elements.len()).collect();
    let mut points = Vec::new();
    for &e in &elements {
        let el = &system.structural.elements[e].element;
        let (l, w) = el.extents();
        for (x, y) in [(0.2, 0.3), (0.7, 0.6), (0.5, 0.9)] {
            points.push(ContactPoint::Element {
                element: e,
                local: [x * l, y * w, 0.5 * el.thickness()],
            });
        }
    }
    system.contacts.push(ContactSet {
        name: "ceiling".into(),
        ground: 0,
        law: law(0.5, 1e-3),
        points,
        derived: Default::default(),
    });
    let (q, v0) = system.initial_state();
    for (friction, slip, speed) in [(0.5, 1e-3, 0.3), (0.5, 0.5, 0.02), (0.0, 1.0, 0.3)] {
        system.contacts[0].law = law(friction, slip);
        let mut v = v0.clone();
        for (i, x) in v.iter_mut().enumerate() {
            *x = speed * ((0.37 * i as f64).sin());
        }
        system.structural.reduction.fill_dependent_rates(&mut v);
        let deviation = contact_deviation(system, &q, &v, Loading::At(0.0));
        assert!(deviation < 1e-7, "μ {friction}, v {speed}: {deviation:.2e}");
    }
}

/// Bad contact input is one error naming the key.
#[test]
fn bad_contact_input_names_the_key() {
    let base = std::fs::read_to_string(common::sample("contact_rest.toml")).unwrap();
    for (from, to, expected) in [
        (
            "stiffness = 1.0e6",
            "stiffness = -1.0e6",
            "contact[0].stiffness",
        ),
        ("friction = 0.5", "friction = -0.5", "contact[0].friction"),
        (
            "ground = \"floor\"",
            "ground = \"road\"",
            "no [[ground]] named `road`",
        ),
        (
            "normal = [0.0, 0.0, 1.0]",
            "normal = [0.0, 0.0, 0.0]",
            "ground[0].normal",
        ),
        ("slip_velocity = 1.0e-3\n", "", "needs its slip velocity"),
        (
            "output_interval = 0.05",
            "output_interval = 0.05\nconstraint_tolerance = 2.0",
            "`dynamics.constraint_tolerance`: must lie in (0, 1) (m, rad), got 2",
        ),
        (
            "slip_velocity = 1.0e-3\n",
            "slip_velocity = 1.0e-3\ndamping_ramp = -1.0e-3\n",
            "`contact[0].damping_ramp`: must be a non-negative penetration (m), got -0.001",
        ),
        (
            "body = \"box\"",
            "body = \"crate\"",
            "no rigid body or reference node named `crate`",
        ),
        (
            "body = \"box\"",
            "body = \"box\"\ncylinder = { radius = -0.1, axis = [0.0, 1.0, 0.0] }",
            "contact[0].cylinder.radius",
        ),
        (
            "body = \"box\"",
            "body = \"box\"\ncylinder = { radius = 0.1, axis = [0.0, 0.0, 0.0] }",
            "contact[0].cylinder.axis",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let text = base.replace(from, to);
        let path = common::sample("contact_rest.toml");
        let message = common::refusal(&path, text);
        assert!(message.contains(expected), "{expected}: {message}");
    }
}

/// The plate of `plate_drop.toml` (50 kg) dropped from 5 cm rests on its nine lower-face
/// points after 1 s: Σ f_n = m g = 490.5 N within 1e-6 (measured 1e-12), every point in
/// contact, and the results file carries the set's `/contact/lower-face` channel.
#[test]
fn dropped_plate_rests_on_its_contact_points() {
    use icada::run_dynamic::{run_file, write_mcap, RunOptions};
    let path = common::sample("plate_drop.toml");
    let overrides = icada_preprocessor::overrides::Overrides::default();
    let (built, settings, sol, _) = run_file(&path, &overrides, &RunOptions::default()).unwrap();
    let last = sol.samples.last().unwrap();
    let set = &last.contacts[0];
    let weight = built.model.system.total_mass() * 9.81;
    assert!((weight - 490.5).abs() < 1e-9, "mass {weight}");
    assert!(
        (set.normal_force - weight).abs() < 1e-6 * weight,
        "Σ f_n {} vs m g {weight}",
        set.normal_force
    );
    assert_eq!(set.points_in_contact, 9);
    assert!(set.friction_force < 1e-6 * weight);
    let dir = common::temp_dir();
    let out = dir.path().join("drop.mcap");
    write_mcap(&out, &built, &settings, &sol, &[]).unwrap();
    let bytes = std::fs::read(&out).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert!(topics.contains(&"/contact/lower-face"), "{topics:?}");
}

/// The rest and slide cases on mesh grounds: the floor as a 5 × 5 height map, the 30° slope
/// as a height map of the same plane, and the box resting on a bump top (height 0.1 m). Each
/// triangle is flat, so the mesh ground reproduces the plane's closed forms: rest
/// penetration m g/(4 k_p) within 1e-6 and the slope acceleration within 1e-3.
#[test]
fn mesh_grounds_reproduce_the_plane_cases() {
    use icada::run_dynamic::{run_file, RunOptions};
    let dir = common::temp_dir();
    let overrides = icada_preprocessor::overrides::Overrides::default();
    let plane = "[[ground]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
    let rest = std::fs::read_to_string(common::sample("contact_rest.toml")).unwrap();
    assert!(rest.contains(plane));
    let flat: String = (0..5).map(|_| "0, 0, 0, 0, 0\n").collect();
    std::fs::write(dir.path().join("flat.csv"), flat).unwrap();
    let penetration = |text: String, floor: f64| {
        let path = dir.path().join("case.toml");
        std::fs::write(&path, text).unwrap();
        let (_, _, sol, _) = run_file(&path, &overrides, &RunOptions::default()).unwrap();
        let z = sol.samples.last().unwrap().bodies[0][2];
        floor + 0.1 - z
    };
    let expected = icada_samples::contact_theory::rest_penetration(100.0, 9.81, 1e6, 4);
    let on_map = rest.replace(
        plane,
        "[[ground]]\nname = \"floor\"\nheight_map = { file = \"flat.csv\", origin = [-2.0, -2.0], spacing = [1.0, 1.0] }\n",
    );
    let d = penetration(on_map, 0.0);
    assert!(
        (d - expected).abs() < 1e-6 * expected,
        "height map: {d} vs {expected}"
    );
    let on_bump = rest
        .replace(
            plane,
            "[[ground]]\nname = \"floor\"\nbump_track = { count = 1, height = 0.1, width = 1.6, spacing = 3.0, rounding = 0.1, start = -0.9, half_width = 1.0 }\n",
        )
        .replace("position = [0.0, 0.0, 0.1]", "position = [0.0, 0.0, 0.2]")
        .replace(", 0.0], [", ", 0.1], [")
        .replace("[0.5, -0.5, 0.0]]", "[0.5, -0.5, 0.1]]");
    let d = penetration(on_bump, 0.1);
    assert!(
        (d - expected).abs() < 1e-6 * expected,
        "bump top: {d} vs {expected}"
    );
    // The floor as an OBJ file (a quad, triangulated on reading) and as an ASCII STL.
    std::fs::write(
        dir.path().join("floor.obj"),
        "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3 4\n",
    )
    .unwrap();
    let facet = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        format!(
            "facet normal 0 0 1\nouter loop\nvertex {} {} {}\nvertex {} {} {}\nvertex {} {} {}\nendloop\nendfacet\n",
            a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]
        )
    };
    let stl = format!(
        "solid floor\n{}{}endsolid floor\n",
        facet([-2.0, -2.0, 0.0], [2.0, -2.0, 0.0], [2.0, 2.0, 0.0]),
        facet([-2.0, -2.0, 0.0], [2.0, 2.0, 0.0], [-2.0, 2.0, 0.0])
    );
    std::fs::write(dir.path().join("floor.stl"), stl).unwrap();
    for file in ["floor.obj", "floor.stl"] {
        let on_file = rest.replace(
            plane,
            &format!("[[ground]]\nname = \"floor\"\nmesh = \"{file}\"\n"),
        );
        let d = penetration(on_file, 0.0);
        assert!(
            (d - expected).abs() < 1e-6 * expected,
            "{file}: {d} vs {expected}"
        );
    }

    // The 30° slope z = −x tan 30° as a height map over x, y ∈ [−2, 4] × [−2, 2].
    let slide = std::fs::read_to_string(common::sample("contact_slide.toml")).unwrap();
    let tan = 30f64.to_radians().tan();
    let rows: String = (0..5)
        .map(|_| {
            (0..7)
                .map(|i| format!("{}", -(-2.0 + i as f64) * tan))
                .collect::<Vec<_>>()
                .join(", ")
                + "\n"
        })
        .collect();
    std::fs::write(dir.path().join("slope.csv"), rows).unwrap();
    let start = slide.find("[[ground]]").unwrap();
    let end = slide.find("[[contact]]").unwrap();
    let text = format!(
        "{}[[ground]]\nname = \"slope\"\nheight_map = {{ file = \"slope.csv\", origin = [-2.0, -2.0], spacing = [1.0, 1.0] }}\n\n{}",
        &slide[..start],
        &slide[end..]
    );
    let path = dir.path().join("slope.toml");
    std::fs::write(&path, text).unwrap();
    let (_, _, sol, _) = run_file(&path, &overrides, &RunOptions::default()).unwrap();
    let along = |t: f64| {
        let s = sol.samples.iter().find(|s| (s.t - t).abs() < 1e-9).unwrap();
        let q = &s.bodies[0];
        q[0] * 30f64.to_radians().cos() - q[2] * 0.5
    };
    let a = (along(0.5) - 2.0 * along(0.75) + along(1.0)) / 0.0625;
    let expected = icada_samples::contact_theory::slide_acceleration(9.81, 30.0, 0.3);
    assert!(
        (a - expected).abs() < 1e-3 * expected,
        "slope mesh: {a} vs {expected}"
    );
}

/// Bad ground input is one error naming the key: a missing height-map file, a ragged map, and
/// a ground with two shapes.
#[test]
fn bad_ground_input_names_the_key_and_file() {
    let dir = common::temp_dir();
    let rest = std::fs::read_to_string(common::sample("contact_rest.toml")).unwrap();
    let plane = "point = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
    std::fs::write(dir.path().join("ragged.csv"), "0, 0, 0\n0, 0\n").unwrap();
    std::fs::write(dir.path().join("empty.obj"), "# nothing\n").unwrap();
    std::fs::write(
        dir.path().join("down.obj"),
        "v 0 0 0\nv 0 1 0\nv 1 0 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("broken.stl"),
        "solid x\nfacet normal 0 0 1\n",
    )
    .unwrap();
    for (ground, expected) in [
        ("height_map = { file = \"missing.csv\", spacing = [1.0, 1.0] }\n", "missing.csv"),
        ("height_map = { file = \"ragged.csv\", spacing = [1.0, 1.0] }\n", "ragged.csv:2: 2 heights, but the first row has 3"),
        ("height_map = { file = \"ragged.csv\", spacing = [1.0, 1.0] }\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n", "give exactly one of"),
        ("bump_track = { count = 0, height = 0.1, width = 0.3, spacing = 1.0, start = 0.0, half_width = 1.0 }\n", "ground[0].bump_track"),
        ("mesh = \"missing.obj\"\n", "missing.obj"),
        ("mesh = \"empty.obj\"\n", "empty.obj: cannot read the ground: the file has no triangles"),
        ("mesh = \"down.obj\"\n", "down.obj: its triangles face down"),
        ("mesh = \"broken.stl\"\n", "broken.stl"),
        ("mesh = \"road.ply\"\n", "unknown mesh format `.ply`"),
        ("mesh = \"down.obj\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n", "give exactly one of"),
    ] {
        let path = dir.path().join("case.toml");
        std::fs::write(&path, rest.replace(plane, ground)).unwrap();
        let loaded = icada_formats::model_file::read_model(&path).unwrap();
        let message = icada_preprocessor::package::Package::compile(&loaded)
            .expect_err("refused")
            .to_string();
        assert!(message.contains(expected), "{expected}: {message}");
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// The broad phase skips the elements whose box (nodal Bézier hull grown by a tenth of its
/// diagonal) cannot reach the ground and never a point that touches: the tire–rim ring of
/// `tire_rim_ring.toml` (24 plates, outer surface at r = 0.305 m) against a floor raised
/// through the tread from 1 cm clear to 2.5 cm deep.
#[test]
fn broad_phase_skips_far_elements_and_never_a_touching_point() {
    use icada_solver::terms::contact::broad_phase;
    let path = common::sample("tire_rim_ring.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let mut touched = 0;
    for depth in [-0.01, 0.0005, 0.002, 0.007, 0.025] {
        let text = format!(
            "{base}\n[[ground]]\nname = \"floor\"\npoint = [0.0, {}, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n[[contact]]\nname = \"tread\"\nground = \"floor\"\nstiffness = 1.0e5\nplate = \"ring\"\ngrid = 4\n",
            -0.305 + depth
        );
        let b = common::build_text(&path, &text);
        let system = &b.model.system;
        let (q, v) = system.initial_state();
        let v = vec![0.0; v.len()];
        let report = broad_phase(system, &q, &v);
        let touching = icada_solver::terms::contact::set_contacts(system, 0, &q, &v)
            .iter()
            .flatten()
            .count();
        eprintln!("depth {depth}: {report:?}, {touching} points touch");
        assert_eq!(report.groups, 24);
        assert_eq!(report.missed, 0, "depth {depth}: {report:?}");
        assert!(report.skipped >= 16, "depth {depth}: {report:?}");
        touched += touching;
    }
    assert!(touched > 0);
}

/// `rule = "quadrature"` puts a tire's contact points at its elements' own in-plane Gauss
/// points, and on grooved elements (`tire_tread_grooves.toml`: four trimmed grooves 40 mm
/// deep in a 100 mm carcass) at the subdomain rule's points on the material's surface: on
/// the outer face either the tread top z = t/2 or a groove floor down to t/2 − 40 mm, on the
/// inner face (intact under top grooves) z = −t/2 everywhere.
#[test]
fn quadrature_rule_points_follow_the_grooved_surface() {
    use icada_solver::contact::ContactPoint;
    let path = common::sample("tire_tread_grooves.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let points = |surface: &str| {
        let text = format!(
            "{base}\n[[ground]]\nname = \"floor\"\npoint = [0.0, 0.0, -2.0]\nnormal = [0.0, 0.0, 1.0]\n\n[[contact]]\nname = \"tread\"\nground = \"floor\"\nstiffness = 1.0e5\nplate = \"tire\"\nrule = \"quadrature\"\nsurface = \"{surface}\"\n"
        );
        let b = common::build_text(&path, &text);
        let system = b.model.system.clone();
        let set = system.contacts[0].points.clone();
        (system, set)
    };
    let (system, outer) = points("outer");
    let (t, depth) = (0.1, 0.04);
    let (mut plain, mut tread, mut floor) = (0, 0, 0);
    let mut per_element = std::collections::HashMap::new();
    for p in &outer {
        let ContactPoint::Element { element, local } = p else {
            panic!("plate points")
        };
        *per_element.entry(*element).or_insert(0usize) += 1;
        let grooved = system.structural.elements[*element]
            .element
            .plate_spec()
            .unwrap()
            .rule
            .is_some();
        let z = local[2];
        assert!(
            z <= 0.5 * t + 1e-12 && z >= 0.5 * t - depth - 1e-12,
            "z {z}"
        );
        match (grooved, (z - 0.5 * t).abs() < 1e-12) {
            (false, true) => plain += 1,
            (false, false) => panic!("an ungrooved element's point at z = {z}"),
            (true, true) => tread += 1,
            (true, false) => floor += 1,
        }
    }
    eprintln!("quadrature rule: {plain} plain points, {tread} on grooved treads, {floor} on groove floors");
    assert!(plain > 0 && tread > 0 && floor > 0);
    let plain_element = per_element
        .iter()
        .find(|(e, _)| {
            system.structural.elements[**e]
                .element
                .plate_spec()
                .unwrap()
                .rule
                .is_none()
        })
        .unwrap();
    let [nx, ny] = system.structural.elements[*plain_element.0]
        .element
        .plate_spec()
        .unwrap()
        .quadrature
        .in_plane;
    assert_eq!(*plain_element.1, nx * ny);
    for (tail, expected) in [
        ("rule = \"pressure\"", "contact[0].rule"),
        ("rule = \"quadrature\"\ngrid = 3", "contact[0].grid"),
    ] {
        let text = format!(
            "{base}\n[[ground]]\nname = \"floor\"\npoint = [0.0, 0.0, -2.0]\nnormal = [0.0, 0.0, 1.0]\n\n[[contact]]\nname = \"tread\"\nground = \"floor\"\nstiffness = 1.0e5\nplate = \"tire\"\n{tail}\n"
        );
        let message = common::refusal(&path, text);
        assert!(message.contains(expected), "{expected}: {message}");
    }
    let (_, inner) = points("inner");
    assert_eq!(inner.len(), outer.len());
    for p in &inner {
        let ContactPoint::Element { local, .. } = p else {
            unreachable!()
        };
        assert!((local[2] + 0.5 * t).abs() < 1e-12, "inner z {}", local[2]);
    }
}

/// A wheel cylinder of body-fixed contact points (`rolling_cylinder.toml`: 360 × 3 points on
/// a solid cylinder, 10 kg, r = 0.2 m) rolls down a 10° slope without slipping: the centre
/// accelerates at (2/3) g sin 10° = 1.13566 m/s² (J = m r²/2). The penalty contact's
/// damping is a rolling resistance that lowers it in proportion to c_p (module doc of the
/// sample): within 2e-3 at c_p = 20 N s/m (measured −8.8e-4), lower at c_p = 200.
#[test]
fn wheel_cylinder_rolls_down_a_slope_at_two_thirds_g_sin_alpha() {
    let path = common::sample("rolling_cylinder.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let acceleration = |text: &str| {
        let b = common::build_text(&path, text);
        let settings = b.model.dynamics.clone().unwrap();
        let sol =
            icada_solver::multibody::integrator::solve_system(&b.model.system, &settings).unwrap();
        let alpha = 10f64.to_radians();
        let along = |s: &icada_solver::dynamics::Sample| {
            s.bodies[0][0] * alpha.cos() - s.bodies[0][2] * alpha.sin()
        };
        let (first, last) = (&sol.samples[0], sol.samples.last().unwrap());
        2.0 * (along(last) - along(first)) / (last.t - first.t).powi(2)
    };
    let expected = 2.0 / 3.0 * 9.81 * 10f64.to_radians().sin();
    let light = acceleration(&text);
    let heavy = acceleration(&text.replace("damping = 20.0", "damping = 200.0"));
    eprintln!(
        "rolling cylinder: a {light:.6} m/s² (c_p 20), {heavy:.6} (c_p 200) vs (2/3) g sin α = {expected:.6}: {:.2e}, {:.2e}",
        light / expected - 1.0,
        heavy / expected - 1.0
    );
    assert!(
        (light / expected - 1.0).abs() < 2e-3,
        "{light} vs {expected}"
    );
    assert!(
        heavy < light,
        "rolling resistance grows with c_p: {heavy} vs {light}"
    );
}

/// Contact points on an ANCF reference node (its body frame: p = R + x R_x + y R_y + z R_z)
/// and a wheel cylinder on it: the pendulum rod of `rigid_pendulum_reference_node.toml`
/// carries a wheel (r = 0.1 m about its centre) pressed 2 cm into a floor; the tangent
/// against central differences, moving and in statics (with a 50 mm stick length: at 1 mm the
/// differences' own O(h² f‴) error is ~1e-6 of the stiffness).
#[test]
fn reference_node_contact_points_and_cylinder_tangent_matches_finite_differences() {
    let path = common::sample("rigid_pendulum_reference_node.toml");
    let text = std::fs::read_to_string(&path).unwrap()
        + "\n[[ground]]\nname = \"floor\"\npoint = [0.0, 0.0, -0.08]\nnormal = [0.0, 0.0, 1.0]\n\n[[contact]]\nname = \"wheel\"\nground = \"floor\"\nstiffness = 1.0e4\ndamping = 30.0\nfriction = 0.4\nslip_velocity = 0.05\nstick_length = 0.05\nbody = \"rod\"\npoints = [[1.0, 0.0, -0.1]]\ncylinder = { radius = 0.1, axis = [0.0, 1.0, 0.0], around = 36 }\n";
    let b = common::build_text(&path, &text);
    let system = &b.model.system;
    let set = &system.contacts[0];
    assert_eq!(set.points.len(), 37);
    assert!(set
        .points
        .iter()
        .all(|p| matches!(p, ContactPoint::Element { .. })));
    let (q, v0) = system.initial_state();
    let mut v = v0.clone();
    for (i, x) in v.iter_mut().enumerate() {
        *x = 0.3 * (0.37 * i as f64 + 0.2).sin();
    }
    for loading in [Loading::At(0.0), Loading::Static(1.0)] {
        let deviation = contact_deviation(system, &q, &v, loading);
        assert!(deviation < 1e-7, "{loading:?}: {deviation:.2e}");
    }
}
