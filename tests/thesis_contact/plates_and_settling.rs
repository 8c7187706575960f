//! The thesis's contact studies: the grooved plate dropped on the ground (§3.6.1,
//! `plate_contact.toml`, one element; `plate_contact_2x2.toml`, 2 × 2 elements with two
//! grooves) and the bulldozer settling on its four tires (§2.5.2, `bulldozer.toml` and
//! `bulldozer_composite.toml`; its rolling run is `bulldozer_rolling.rs` beside this file). The thesis
//! publishes figures for these, not numbers, besides the bulldozer's counts: its claims are
//! checked here, that the contact point's position at t = 1 s converges as the points per
//! subdomain (Fig. 24) and the subdomains (Fig. 25) grow, that the contact force under the
//! grooves is zero (Fig. 26), and that the composite tires deform less (Fig. 13).

use crate::common;

use icada_solver::multibody::integrator::solve_system;
use icada_solver::multibody::system::Loading;
use icada_solver::terms::contact::summaries_under;

/// The probe named `name` of a built model, by index.
fn probe(b: &icada_preprocessor::package::Package, name: &str) -> usize {
    let probes = &b.model.system.structural.probes;
    probes
        .iter()
        .position(|p| p.name == name)
        .expect("the sample has the probe")
}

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

/// §2.5.2: "9 ANCF-RNs …, 144 ANCF fully parameterized plate elements, 408 constraint
/// equations describing the tire-rim-vehicle assembly that are eliminated at a preprocessing
/// stage, 26 gradient vector constraints … and a total of 2412 nodal coordinates", for both
/// tire variants (exact counts). icada eliminates 1224 scalar rows, 3 × 408: the thesis counts
/// vector equations (each bead node tied rigidly to its rim: 4 vectors of 3; 96 bead nodes,
/// 384; axle ends rigid on the chassis, 4 × 4 = 16; rims revolute on the axles, position and
/// r_y, 4 × 2 = 8).
#[test]
fn the_bulldozer_has_the_thesis_counts() {
    for sample in ["bulldozer.toml", "bulldozer_composite.toml"] {
        let b = common::build_sample(sample);
        let structure = &b.model.system.structural;
        let plates = structure
            .elements
            .iter()
            .filter(|r| r.element.plate_spec().is_some())
            .count();
        assert_eq!(plates, 144, "{sample}");
        assert_eq!(
            structure.elements.len() - plates,
            9,
            "{sample}: reference nodes"
        );
        assert_eq!(structure.coordinate_count(), 2412, "{sample}");
        let rigidity: usize = structure.rigidity.iter().map(|r| r.pairs.len()).sum();
        assert_eq!(rigidity, 26, "{sample}");
        let e = &b.record.elimination;
        assert_eq!((e.equations, e.rank), (1224, 1224), "{sample}");
        assert!(e.redundant.is_empty() && e.eliminated, "{sample}: {e:?}");
        assert_eq!(e.equations, 3 * 408);
    }
}

/// Settled on the ground (0.45 s from the Table 3 pose; the ANCF tread lies up to 28 mm
/// inside the exact 1.314 m radius, so the vehicle first drops onto its tires), the four
/// tires share the weight: the mean Σ f_n over 0.3-0.45 s (the chassis still heaves by
/// 0.1 mm) equals m g within 1 % (measured 1.8e-3, composite 2.5e-3), left and right equal
/// to 1e-6. Fig. 13's claim holds for the tires: the composite tires flatten less under the
/// load. Flattening is the radial distance of the top tread node from the rim minus that of
/// the bottom one: measured 0.332 mm non-composite, 0.128 mm composite, a ratio of 0.386.
/// Bound from the walls' stiffnesses (both ν = 0): the composite wall (50 mm at 2.05 GPa,
/// 30 mm at 11.3, 20 mm at 4.18) has 2.63 × the membrane stiffness Σ E t and 1.55 × the
/// bending stiffness Σ E ∫(z − z_n)² of the plain 0.1 m wall at 2 GPa, so the ratio lies
/// between 1/2.63 = 0.381 (membrane-dominated) and 1/1.55 = 0.645 (bending-dominated);
/// tolerance 5 % below the lower end. (The chassis itself sits 0.08 mm lower on the
/// composite tires, because these grow 0.35 mm less under the 400 kPa; both effects are two
/// orders below the 28 mm drop.)
#[test]
fn the_bulldozer_settles_and_its_composite_tires_flatten_less() {
    let flattening = |sample: &str| -> f64 {
        let b = common::build_sample(sample);
        let system = &b.model.system;
        let mut settings = b.model.dynamics.clone().unwrap();
        settings.t_end = 0.45;
        let run = solve_system(system, &settings).expect("the bulldozer settles");
        let last = run.samples.last().unwrap();
        let weight = system.total_mass() * 9.81;
        let forces: Vec<f64> = last.contacts.iter().map(|c| c.normal_force).collect();
        let settled: Vec<f64> = run
            .samples
            .iter()
            .filter(|s| s.t >= 0.3 - 1e-9)
            .map(|s| s.contacts.iter().map(|c| c.normal_force).sum())
            .collect();
        let total = settled.iter().sum::<f64>() / settled.len() as f64;
        eprintln!("{sample}: mean Σ f_n {total:.1} N over 0.3-0.45 s, weight {weight:.1} N, per tire at 0.45 s {forces:?}");
        assert!(
            (total - weight).abs() < 1e-2 * weight,
            "{total} vs {weight}"
        );
        assert!((forces[0] - forces[1]).abs() < 1e-6 * weight);
        assert!((forces[2] - forces[3]).abs() < 1e-6 * weight);
        let at = |name: &str| &last.probes[probe(&b, name)];
        let (rim, top, bottom) = (at("rim-fr"), at("crown-fr"), at("bottom-fr"));
        let radius = |p: &Vec<f64>| (p[0] - rim[0]).hypot(p[2] - rim[2]);
        let f = radius(top) - radius(bottom);
        eprintln!("{sample}: flattening {f:.4e} m");
        f
    };
    let plain = flattening("bulldozer.toml");
    let composite = flattening("bulldozer_composite.toml");
    assert!(plain > 0.0 && composite > 0.0);
    let ratio = composite / plain;
    assert!(
        (0.95 * 0.381..0.645).contains(&ratio),
        "{composite} vs {plain}: ratio {ratio}"
    );
}
