//! The thesis's contact studies (§3.6.1): the grooved plate dropped on the ground
//! (`plate_contact.toml`, one element; `plate_contact_2x2.toml`, 2 × 2 elements with two
//! grooves). The thesis publishes figures, not numbers: its claims are checked here, that
//! the contact point's position at t = 1 s converges as the points per subdomain (Fig. 24)
//! and the subdomains (Fig. 25) grow, and that the contact force under the grooves is zero
//! (Fig. 26).

mod common;

use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::system::Loading;
use icada_solver::terms::contact::summaries_under;

/// Runs the one-element plate with the groove's `points` per subdomain and `subdomains`
/// per groove; returns the probe's height at t = 1 s (m).
fn contact_point_height(points: usize, subdomains: usize) -> f64 {
    let path = common::sample("plate_contact.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("points = 3\n", &format!("points = {points}\n"))
        .replace("subdomains = 1\n", &format!("subdomains = {subdomains}\n"));
    let b = common::build_text(&path, &text);
    let settings = b.model.dynamics.clone().unwrap();
    let run = solve_system(&b.model.system, &settings).expect("the plate settles");
    let last = run.samples.last().unwrap();
    assert!((last.t - 1.0).abs() < 1e-9);
    last.probes[0][2]
}

/// Fig. 24: 2, 3, 4 and 5 points in each of the element's 3 lateral subdomains ([0, 0.4],
/// the groove, [0.6, 1]). Measured heights −13.412, −13.976, −14.003, −14.017 mm: the
/// changes 5.6e-4, 2.7e-5, 1.4e-5 m shrink, and 3 points are within 0.3 % of 5 (the thesis:
/// "3 integration points per subdomain are sufficient"). Tolerances: each change smaller than
/// the one before; the last below 5e-5 m.
#[test]
fn plate_contact_converges_with_points_per_subdomain() {
    let z: Vec<f64> = (2..=5).map(|p| contact_point_height(p, 1)).collect();
    eprintln!("plate contact, points 2..5: {z:?}");
    let steps: Vec<f64> = z.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    assert!(steps.windows(2).all(|s| s[1] < s[0]), "{steps:?}");
    assert!(steps[2] < 5e-5, "{steps:?}");
    assert!(((z[1] - z[3]) / z[3]).abs() < 3e-3, "{z:?}");
}

/// Fig. 25: 3 points per subdomain with the groove split into 1, 2 and 3 subdomains (3, 4
/// and 5 per element; the thesis varies 2 to 4 per element, and a split that does not fall
/// on the groove edges would straddle them). Measured −13.976, −14.010, −14.017 mm: changes
/// 3.4e-5 and 7.1e-6 m. Tolerances: the second change smaller than the first and below 2e-5 m.
#[test]
fn plate_contact_converges_with_subdomains() {
    let z: Vec<f64> = (1..=3).map(|s| contact_point_height(3, s)).collect();
    eprintln!("plate contact, subdomains 1..3: {z:?}");
    let (a, b) = ((z[1] - z[0]).abs(), (z[2] - z[1]).abs());
    assert!(b < a && b < 2e-5, "{z:?}");
}

/// Fig. 26: the 2 × 2 mesh with two grooves (y ∈ [0.2, 0.3] and [0.7, 0.8] m) at t = 1 s.
/// No point under a groove touches the ground (measured: none of the 80 groove points, 296
/// of 400 points in contact elsewhere), the ribs carry the plate (Σ f_n within 10 % of its
/// weight, measured 3584.0 N against 3496.5 N while it still rings), and the centre of the lower
/// surface rests within a penetration of the ground.
#[test]
fn plate_contact_2x2_carries_nothing_under_the_grooves() {
    let b = common::build_sample("plate_contact_2x2.toml");
    let system = &b.model.system;
    let settings = b.model.dynamics.clone().unwrap();
    let run = solve_system(system, &settings).expect("the plate settles");
    let contact = &summaries_under(system, &run.q, &run.v, Loading::At(1.0))[0];
    let in_groove = |y: f64| (0.2..=0.3).contains(&y) || (0.7..=0.8).contains(&y);
    let groove_points: Vec<_> = contact
        .points
        .iter()
        .filter(|(p, _)| in_groove(p[1]))
        .collect();
    let weight = system.total_mass() * 9.81;
    eprintln!(
        "plate 2x2: {} points in contact, Σ f_n {:.1} N, weight {weight:.1} N, in grooves {}",
        contact.points_in_contact,
        contact.normal_force,
        groove_points.len()
    );
    assert!(groove_points.is_empty(), "{groove_points:?}");
    assert!(contact.points_in_contact > 200);
    assert!((contact.normal_force - weight).abs() < 0.1 * weight);
    let centre = run.samples.last().unwrap().probes[0][2];
    assert!(centre.abs() <= contact.max_penetration, "{centre}");
}

/// A plate groove outside the plate, or through it, is refused with its key and line.
#[test]
fn bad_plate_grooves_are_refused_with_their_key() {
    let path = common::sample("plate_contact.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let outside = common::refusal(&path, text.replace("center = 0.5\n", "center = 0.95\n"));
    assert!(
        outside.contains("plate[0].groove[0].center") && outside.contains("leaves the mesh"),
        "{outside}"
    );
    let through = common::refusal(&path, text.replace("depth = 0.03\n", "depth = 0.06\n"));
    assert!(
        through.contains("groove[0].depth") && through.contains("cuts through"),
        "{through}"
    );
}
