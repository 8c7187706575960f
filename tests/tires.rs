//! Validation of the I-CAD-A front end: tread-groove quadrature (thesis §3.4.2, Fig. 22),
//! the HMMWV tire geometry from Chrono's profile, the Table 4 pneumatic tire under pressure
//! (Nanson follower load, §2.2.1), an analytic pressurized cylinder and the airless tire
//! (§5.4.2.2).

mod common;

use icada_formats::model_file::{parse_model, read_model};
use icada_preprocessor::nurbs::Curve;
use icada_preprocessor::package::Package;
use icada_preprocessor::tread::{element_rule, Feature, Integration, Method, Shape, Side};
use icada_solver::elements::{Element, Formulation, PlateMaterial, PlateQuadrature, PlateSpec};
use icada_solver::material::LinearElastic;
use icada_solver::pressure::add_plate_pressure;
use icada_solver::statics::solve_structure;
use std::path::{Path, PathBuf};

fn sample(name: &str) -> PathBuf {
    icada_samples::cases_dir().join(name)
}

/// The Fig. 22 element: 1 × 1 × 0.05 m, ρ = 1500 kg/m³, flat; a groove on its lower surface
/// over η ∈ [0.4, 0.6] whose section is a cubic NURBS (g, d): d rises from 0 at the edges
/// to 0.9 at the centre, times an amplitude of half the thickness.
fn groove_feature() -> Feature {
    let shape = Shape {
        curve: Curve::new(
            "groove",
            3,
            vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
            &[
                vec![0.0, 0.0],
                vec![0.25, 1.2],
                vec![0.75, 1.2],
                vec![1.0, 0.0],
            ],
            None,
        )
        .unwrap(),
    };
    Feature {
        shape,
        side: Side::Bottom,
        method: Method::Trim,
        amplitude: 0.5,
        eta: (0.4, 0.6),
        g: (0.0, 1.0),
    }
}

/// ‖M‖_F of the grooved element (48 × 48, M = m ⊗ I₃) under an integration choice.
fn mass_norm(integration: Integration) -> f64 {
    let rule = element_rule(&[groove_feature()], integration, 4, 2);
    let spec = PlateSpec {
        formulation: Formulation::Gcm,
        material: PlateMaterial::Isotropic(LinearElastic {
            youngs_modulus: 1e7,
            poisson_ratio: 0.3,
            density: 1500.0,
        }),
        length: 1.0,
        width: 1.0,
        thickness: 0.05,
        shear_correction: 1.0,
        quadrature: PlateQuadrature::default(),
        rule: Some(rule),
    };
    let mut e0 = Vec::new();
    for (x, y) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        e0.extend_from_slice(&[x, y, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    }
    let el = Element::plate(&spec, &e0).unwrap();
    (3.0 * el.scalar_mass().iter().map(|v| v * v).sum::<f64>()).sqrt()
}

/// Thesis §3.4.2 / Fig. 22: the subdomain method converges with ≥ 3 points per subdomain;
/// the global-domain method does not with 40 points. Reference: the subdomain method at
/// 24 points per subdomain (the integrand is smooth on every subdomain).
#[test]
fn tread_mass_convergence_subdomain_beats_global() {
    let reference = mass_norm(Integration::Subdomain {
        points: 24,
        subdomains: 3,
    });
    let rel = |v: f64| ((v - reference) / reference).abs();
    eprintln!("tread-mass-convergence: reference ‖M‖ = {reference:.12} (kg)");
    eprintln!("points | global rel. error | subdomain (5 subdomains) rel. error");
    let mut sub_errors = Vec::new();
    for n in [1, 2, 3, 4, 5, 6, 8] {
        let s = rel(mass_norm(Integration::Subdomain {
            points: n,
            subdomains: 3,
        }));
        let g = rel(mass_norm(Integration::Global { points: 5 * n }));
        eprintln!("{:>3} / {:>3} | {g:.3e} | {s:.3e}", 5 * n, n);
        sub_errors.push((n, s));
    }
    let mut global_errors = Vec::new();
    for n in [10, 20, 30, 40, 60] {
        let g = rel(mass_norm(Integration::Global { points: n }));
        eprintln!("global {n:>3} points: {g:.3e}");
        global_errors.push((n, g));
    }
    let sub3 = sub_errors.iter().find(|e| e.0 == 3).unwrap().1;
    let global40 = global_errors.iter().find(|e| e.0 == 40).unwrap().1;
    // Measured: 3 points per subdomain (15 in all) give 1.1e-5 and 4 give 1.4e-7, while the
    // global rule at 40 points is still at 1.0e-3 (a slope jump at each groove edge).
    let sub4 = sub_errors.iter().find(|e| e.0 == 4).unwrap().1;
    assert!(sub3 < 2e-5, "subdomain, 3 points: {sub3:.3e}");
    assert!(sub4 < 1e-6, "subdomain, 4 points: {sub4:.3e}");
    assert!(
        global40 > 50.0 * sub3,
        "global 40 {global40:.3e} vs subdomain 3 {sub3:.3e}"
    );
    assert!(
        global40 > 1e-4,
        "the global rule should not have converged: {global40:.3e}"
    );
    // And the subdomain error keeps falling with points.
    for w in sub_errors.windows(2).filter(|w| w[1].1 > 1e-13) {
        assert!(w[1].1 < w[0].1, "{w:?}");
    }
}

/// `hmmwv-tire-geometry`: Chrono's 71-point HMMWV profile, fitted, meshed at several
/// resolutions; the geometric and volume errors fall with refinement.
#[test]
fn hmmwv_tire_geometry_errors_fall_with_refinement() {
    let text = std::fs::read_to_string(sample("hmmwv_tire.toml")).unwrap();
    let mut last: Option<(f64, f64)> = None;
    eprintln!("around x across | fit max (m) | surface max (m) | mean (m) | volume error");
    for [n, m] in [[24, 6], [45, 12], [90, 24], [180, 48]] {
        let t = text
            .replace("mesh = [90, 24]", &format!("mesh = [{n}, {m}]"))
            .replace("node = [0, 12]", &format!("node = [0, {}]", m / 2));
        let loaded = parse_model(&sample("hmmwv_tire.toml"), t).unwrap();
        let built = Package::compile(&loaded).unwrap();
        let r = &built.record.tires[0];
        eprintln!(
            "{n:>4} x {m:<3} | {:.3e} | {:.3e} | {:.3e} | {:+.3e}",
            r.fit_max_error.unwrap(),
            r.max_surface_distance,
            r.mean_surface_distance,
            r.volume_error
        );
        assert_eq!(r.elements, n * m);
        if let Some((d, v)) = last {
            assert!(r.max_surface_distance < 0.5 * d, "{r:?}");
            assert!(r.volume_error.abs() < 0.6 * v, "{r:?}");
        }
        last = Some((r.max_surface_distance, r.volume_error.abs()));
    }
}

/// Crown radial growth of the Table 4 tire at 400 kPa for a mesh n × n.
fn table4_growth(n: usize) -> f64 {
    let text = std::fs::read_to_string(sample("pneumatic_tire_table4.toml"))
        .unwrap()
        .replace("mesh = [6, 6]", &format!("mesh = [{n}, {n}]"))
        .replace("node = [0, 3]", &format!("node = [0, {}]", n / 2));
    let loaded = parse_model(&sample("pneumatic_tire_table4.toml"), text).unwrap();
    let built = Package::compile(&loaded).unwrap();
    let sol = solve_structure(built.structure(), &built.model.statics).unwrap();
    let probe = &built.structure().probes[0];
    let p = built.structure().probe_position(probe, &sol.q);
    let p0 = built
        .structure()
        .probe_position(probe, &built.structure().reference);
    p[2] - p0[2]
}

/// `pneumatic-tire-static`: radial growth converges with mesh refinement (36 elements is
/// Table 4's mesh).
#[test]
fn pneumatic_tire_static_growth_converges() {
    let g: Vec<f64> = [6, 12, 24].iter().map(|&n| table4_growth(n)).collect();
    eprintln!(
        "Table 4 tire at 400 kPa, crown radial growth: 6x6 {:.4e} m, 12x12 {:.4e} m, 24x24 {:.4e} m",
        g[0], g[1], g[2]
    );
    assert!(g.iter().all(|v| *v > 0.0));
    let (d1, d2) = ((g[1] - g[0]).abs(), (g[2] - g[1]).abs());
    assert!(d2 < 0.25 * d1, "differences {d1:.3e}, {d2:.3e}");
}

/// Total pressure force on the closed half θ ∈ [0, π] of the Table 4 tire in its reference
/// configuration equals p × projected area, 2p∫ρ dy over the loaded (inner) surface.
#[test]
fn pressure_force_on_half_tire_equals_p_times_projected_area() {
    let mut errors = Vec::new();
    for n in [12, 24, 48] {
        let text = std::fs::read_to_string(sample("pneumatic_tire_table4.toml"))
            .unwrap()
            .replace("mesh = [6, 6]", &format!("mesh = [{n}, {n}]"));
        let loaded = parse_model(&sample("pneumatic_tire_table4.toml"), text).unwrap();
        let built = Package::compile(&loaded).unwrap();
        let model = &built.structure();
        let load = &model.pressures[0];
        let mut force = [0.0; 3];
        for &e in &load.elements {
            let rec = &model.elements[e];
            // Elements i < n/2 cover θ ∈ [0, π] (the +x half of the wheel frame).
            let i: usize = rec.name.split(['[', ',']).nth(1).unwrap().parse().unwrap();
            if i >= n / 2 {
                continue;
            }
            let e0: Vec<f64> = rec
                .coordinates
                .iter()
                .map(|&c| model.reference[c])
                .collect();
            let mut q = vec![0.0; 48];
            let z = load.surface.z(rec.element.thickness());
            add_plate_pressure(&rec.element, &e0, load.pressure, z, 10, &mut q, None);
            // The position shape functions sum to one: the r entries carry ∫ f.
            for node in 0..4 {
                for a in 0..3 {
                    force[a] += q[12 * node + a];
                }
            }
        }
        let loaded_geom = read_model(&sample("pneumatic_tire_table4.toml")).unwrap();
        let profile = match icada_preprocessor::nurbs::Geometry::read(&sample(
            "geometry/table4_profile.json",
        ))
        .unwrap()
        {
            icada_preprocessor::nurbs::Geometry::Curve(c) => c,
            _ => unreachable!(),
        };
        drop(loaded_geom);
        let geometry = icada_preprocessor::tire_mesh::RevolvedProfile {
            profile,
            origin: nalgebra::Vector3::zeros(),
            rotation: nalgebra::Matrix3::identity(),
        };
        let exact = 4.0e5 * geometry.half_projected_area((0.0, 1.0), -0.05);
        let rel = (force[0] - exact).abs() / exact;
        eprintln!(
            "{n}x{n}: F_x = {:.6e} N, p x projected area = {exact:.6e} N, rel {rel:.2e}; F_y {:.2e}, F_z {:.2e}",
            force[0], force[1], force[2]
        );
        assert!(force[1].abs() < 1e-9 * exact && force[2].abs() < 1e-9 * exact);
        errors.push(rel);
    }
    assert!(
        errors[2] < 0.3 * errors[1] && errors[1] < 0.3 * errors[0],
        "{errors:?}"
    );
    assert!(errors[2] < 2e-3, "{errors:?}");
}

/// Thin open-ended cylinder under internal pressure: w = p R² / (E t) (membrane theory,
/// ν = 0, N_x = 0), the follower pressure acting on the mid-surface. The 3443 element's r_z
/// is bilinear between unit nodal normals, so on a curved mesh the mean thickness is short
/// by ≈ Δθ²/12 (0.57 % at 24 elements around): the error falls at second order.
fn cylinder_growth_error(around: usize) -> f64 {
    let (r, t, e, p) = (0.5, 0.005, 2.0e11, 1.0e5);
    let text = format!(
        r#"
name = "pressurized-cylinder"
[[material]]
name = "steel"
youngs_modulus = {e}
poisson_ratio = 0.0
density = 7800.0
[[plate]]
name = "shell"
formulation = "GCM"
material = "steel"
thickness = {t}
mesh = [{around}, 2]
cylinder = {{ radius = {r}, length = 0.4, sweep_deg = 360.0 }}
[[pressure]]
mesh = "shell"
pressure = {p}
[[clamp]]
plate = "shell"
node = "v0"
coordinates = ["r[2]"]
[[clamp]]
plate = "shell"
node = [0, 0]
coordinates = ["r[1]"]
[[clamp]]
plate = "shell"
node = [{q}, 0]
coordinates = ["r[0]"]
[[clamp]]
plate = "shell"
node = [{h}, 0]
coordinates = ["r[1]"]
[[probe]]
name = "wall"
plate = "shell"
node = [3, 1]
"#,
        q = around / 4,
        h = around / 2
    );
    let loaded = parse_model(Path::new("cylinder.toml"), text).unwrap();
    let built = Package::compile(&loaded).unwrap();
    let sol = solve_structure(built.structure(), &built.model.statics).unwrap();
    let probe = &built.structure().probes[0];
    let q = built.structure().probe_position(probe, &sol.q);
    let q0 = built
        .structure()
        .probe_position(probe, &built.structure().reference);
    let radial = (q[0] * q[0] + q[1] * q[1]).sqrt() - (q0[0] * q0[0] + q0[1] * q0[1]).sqrt();
    let expected = p * r * r / (e * t);
    let rel = (radial - expected) / expected;
    eprintln!("cylinder, {around} around: w = {radial:.6e} m, p R²/(E t) = {expected:.6e} m, rel {rel:+.3e}");
    rel
}

#[test]
fn pressurized_cylinder_matches_membrane_theory() {
    let coarse = cylinder_growth_error(24);
    let fine = cylinder_growth_error(48);
    let dtheta = 2.0 * std::f64::consts::PI / 24.0;
    assert!(
        (coarse - dtheta * dtheta / 12.0).abs() < 0.05 * coarse,
        "{coarse:.3e}"
    );
    assert!(
        (coarse / fine - 4.0).abs() < 0.2,
        "order: {coarse:.3e} / {fine:.3e}"
    );
    assert!(fine.abs() < 2e-3);
}

/// `airless-tire`: 25 elements (§5.4.2.2) from a spoke-and-ring description; the 20 nodes
/// where 5 spokes meet the rings are slope discontinuities, eliminated at preprocessing.
#[test]
fn airless_tire_lists_its_discontinuities() {
    let loaded = read_model(&sample("airless_tire.toml")).unwrap();
    let built = Package::compile(&loaded).unwrap();
    assert_eq!(built.structure().elements.len(), 25 + 1);
    assert_eq!(built.record.tires[0].elements, 25);
    let junctions: Vec<_> = built
        .record
        .discontinuities
        .iter()
        .filter(|d| (d.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9)
        .collect();
    assert_eq!(junctions.len(), 20, "{:?}", built.record.discontinuities);
    assert!(built.record.elimination.eliminated && built.record.elimination.redundant.is_empty());
    eprintln!(
        "airless tire: {} discontinuities, {} rows eliminated, volume error {:+.3e}",
        built.record.discontinuities.len(),
        built.record.elimination.rank,
        built.record.tires[0].volume_error
    );
}

/// A real URDF vehicle with flexible tires: the Jackal's four wheel links become reference
/// nodes on the URDF's revolute joints, each carrying a 24 × 6 tire tied rigidly (eq. 7,
/// eliminated). Mass = the URDF's inertial masses + the tires'.
#[test]
fn jackal_urdf_with_flexible_tires_builds() {
    let loaded = read_model(&sample("jackal_flexible_tires.toml")).unwrap();
    let built = icada_preprocessor::package::Package::compile(&loaded).unwrap();
    let (s, record) = (built.structure(), &built.record);
    assert_eq!(record.tires.len(), 4);
    let tire_mass: f64 = record.tires.iter().map(|t| t.mass).sum();
    let urdf_mass = 16.524 + 4.0 * 0.477; // jackal.urdf <mass> values
    let total = s.mass()
        + built
            .model
            .system
            .bodies
            .iter()
            .map(|b| b.mass())
            .sum::<f64>();
    assert!(
        (total - urdf_mass - tire_mass).abs() < 1e-9,
        "{total} vs {urdf_mass} + {tire_mass}"
    );
    assert_eq!(s.rigidity.len(), 4);
    assert_eq!(built.model.system.joints.len(), 4);
    assert_eq!(record.elimination.rank, 4 * 2 * 24 * 12);
    assert!(record.elimination.max_cb < 1e-12);
    // Each tire is centred on its wheel link about the joint axis (+Y).
    let node = s
        .nodes
        .iter()
        .find(|n| n.name == "front_left_wheel_link")
        .expect("the wheel link is a node");
    let r = &s.reference[node.first_coordinate..node.first_coordinate + 3];
    let expected = [0.131, 0.187795, 0.0345];
    assert!(
        r.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9),
        "{r:?}"
    );
}

/// A tire on a link the URDF does not have is refused at the `wheel` key's line.
#[test]
fn tire_on_a_missing_wheel_link_names_the_line() {
    let text = std::fs::read_to_string(sample("jackal_flexible_tires.toml"))
        .unwrap()
        .replacen("front_left_wheel_link", "front_left_wheel", 1);
    let loaded = parse_model(&sample("jackal_flexible_tires.toml"), text).unwrap();
    let err = icada_preprocessor::package::Package::compile(&loaded)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("jackal_flexible_tires.toml:22") && err.contains("front_left_wheel"),
        "{err}"
    );
}

/// The rigid pendulum carried by an ANCF reference node on a revolute joint (axes from the
/// node's gradients) follows the rigid-body pendulum.
#[test]
fn reference_node_pendulum_follows_the_rigid_body_pendulum() {
    let run = |name: &str| {
        let loaded = read_model(&sample(name)).unwrap();
        let built = icada_preprocessor::package::Package::compile(&loaded).unwrap();
        let settings = built.model.dynamics.clone().unwrap();
        let sol = icada_solver::multibody::integrator::solve_system(&built.model.system, &settings)
            .unwrap();
        let last = sol.samples.last().unwrap();
        (built, last.clone())
    };
    let (_, rigid) = run("rigid_pendulum.toml");
    let (node_built, node) = run("rigid_pendulum_reference_node.toml");
    drop(node_built);
    let p = &node.probes[0];
    let c = &rigid.bodies[0];
    let d = ((p[0] - c[0]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
    eprintln!("reference-node vs rigid pendulum at t = 2 s: {d:.3e} m");
    assert!(d < 2e-6, "{d:.3e}");
}

/// Trimmed tread grooves remove the mass of their volume: four grooves of the default shape
/// (∫d dg = area fraction), 6 cm wide and 4 cm deep, on the Table 4 tire; removed mass vs
/// ρ · 2π ρ_g · width (1 − κz) · depth · ∫d dg (Pappus at the groove's mid-depth z).
#[test]
fn tread_grooves_remove_their_volume() {
    let with = read_model(&sample("tire_tread_grooves.toml")).unwrap();
    let grooved = Package::compile(&with).unwrap();
    let text = std::fs::read_to_string(sample("tire_tread_grooves.toml")).unwrap();
    let plain_text: String = text
        .split("[[tire.groove]]")
        .enumerate()
        .map(|(k, part)| {
            if k == 0 {
                part.to_string()
            } else {
                // Drop the groove table, keep what follows it.
                part.split_once("\n\n").map_or("", |x| x.1).to_string()
            }
        })
        .collect();
    let plain =
        Package::compile(&parse_model(&sample("tire_tread_grooves.toml"), plain_text).unwrap())
            .unwrap();
    assert_eq!(plain.record.tires[0].grooved_elements, 0);
    assert!(grooved.record.tires[0].grooved_elements > 0);
    let removed = plain.structure().mass() - grooved.structure().mass();
    // ∫₀¹ d(g) dg of the default shape, by dense sampling of its mapping.
    let shape = icada_preprocessor::compile::default_groove_shape();
    let n = 4000;
    let fill: f64 = (0..n)
        .map(|k| shape.depth_at((k as f64 + 0.5) / n as f64))
        .sum::<f64>()
        / n as f64;
    // Groove centres at arc lengths 0.62, 0.84, 1.06, 1.28 m of the half-ellipse profile:
    // ρ of the outer surface there, less half the depth.
    let profile =
        match icada_preprocessor::nurbs::Geometry::read(&sample("geometry/table4_profile.json"))
            .unwrap()
        {
            icada_preprocessor::nurbs::Geometry::Curve(c) => c,
            _ => unreachable!(),
        };
    let length = profile.length();
    let mut expected = 0.0;
    for s in [0.62, 0.84, 1.06, 1.28] {
        let u = profile.parameters_at_length_fractions(&[s / length])[0];
        let [c, d, dd] = profile.derivatives(u);
        let tau = d / d.norm();
        let normal = nalgebra::Vector3::new(tau.y, -tau.x, 0.0);
        let kappa = dd.dot(&normal) / d.norm_squared();
        let z = 0.05 - 0.02;
        let rho = c.x + normal.x * z;
        // The groove's width is arc length on the mid-surface; at height z it is (1 − κz)×.
        let width = 0.06 * (1.0 - kappa * z);
        expected += 1500.0 * 2.0 * std::f64::consts::PI * rho * width * 0.04 * fill;
    }
    let rel = (removed - expected).abs() / expected;
    eprintln!("grooves remove {removed:.4} kg; Pappus estimate {expected:.4} kg (rel {rel:.2e})");
    assert!(rel < 0.02, "{rel:.3e}");
}

/// `[[plate]] nurbs = "…"`: a quarter-cylinder panel given as an exact rational NURBS
/// surface meshes to the same mass accuracy as the analytic `cylinder` mesher (second order
/// in the element angle, from the bilinear r_z of the 3443 element).
#[test]
fn nurbs_surface_plate_matches_the_analytic_cylinder() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let json = format!(
        r#"{{"type": "surface", "degree": [2, 1],
            "knots": [[0, 0, 0, 1, 1, 1], [0, 0, 1, 1]],
            "control_points": [[[1, 0, 0], [1, 0, 0.5]], [[1, 1, 0], [1, 1, 0.5]], [[0, 1, 0], [0, 1, 0.5]]],
            "weights": [[1, 1], [{w}, {w}], [1, 1]]}}"#
    );
    std::fs::write(dir.join("panel.json"), json).unwrap();
    let (t, rho) = (0.01, 1000.0);
    let exact = rho * t * std::f64::consts::FRAC_PI_2 * 0.5;
    let mass = |surface: &str, n: usize| {
        let text = format!(
            r#"
name = "panel"
[[material]]
name = "m"
youngs_modulus = 1.0e9
poisson_ratio = 0.3
density = {rho}
[[plate]]
name = "panel"
formulation = "GCM"
material = "m"
thickness = {t}
mesh = [{n}, 2]
{surface}
"#
        );
        let loaded = parse_model(&dir.join("panel.toml"), text).unwrap();
        let built = Package::compile(&loaded).unwrap();
        (built.structure().mass() - exact) / exact
    };
    let analytic = "cylinder = { radius = 1.0, length = 0.5, sweep_deg = 90.0 }";
    let nurbs = r#"nurbs = "panel.json""#;
    let (a8, n8, n16) = (mass(analytic, 8), mass(nurbs, 8), mass(nurbs, 16));
    eprintln!(
        "quarter panel mass error: analytic 8 {a8:+.3e}, NURBS 8 {n8:+.3e}, NURBS 16 {n16:+.3e}"
    );
    assert!(n8.abs() < 2.0 * a8.abs(), "{n8:.3e} vs {a8:.3e}");
    assert!((n8 / n16 - 4.0).abs() < 0.5, "order: {n8:.3e} / {n16:.3e}");
}
