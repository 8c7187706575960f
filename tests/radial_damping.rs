//! Radial damping of a tire against its rim (thesis §5.4.2.2) on the tire–rim ring of
//! `tire_rim_ring.toml` (12 × 2 plates, radius 0.3 m, width 0.2 m, beads tied to a
//! reference-node rim): rigid motion is not damped, a uniform radial expansion rate v
//! dissipates c v² A (A = 2π R W), and damping takes the breathing vibration out of the
//! spinning ring. The tangent against finite differences is in `force_terms.rs`.

mod common;

use icada_solver::multibody::system::MultibodySystem;
use nalgebra::{Matrix3, Vector3};

const RADIUS: f64 = 0.3;
const WIDTH: f64 = 0.2;
const DAMPING: f64 = 2.0e4;

fn ring(damping: Option<f64>) -> icada_preprocessor::package::Package {
    let path = common::sample("tire_rim_ring.toml");
    let mut text = std::fs::read_to_string(&path).unwrap();
    if let Some(c) = damping {
        text.push_str(&format!(
            "\n[[radial_damping]]\ntire = \"ring\"\ndamping = {c}\npoints = 4\n"
        ));
    }
    common::build_text(&path, &text)
}

/// The damping power Σ Q_d·ė over every damped element at coordinates q and rates v.
fn damping_power(system: &MultibodySystem, q: &[f64], v: &[f64]) -> (f64, f64) {
    let damper = &system.radial_dampers[0];
    let elements = &system.structural.elements;
    let pick = |c: &[usize], x: &[f64]| c.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    let rim = &elements[damper.rim].coordinates;
    let (mut power, mut largest) = (0.0, 0.0f64);
    for &e in &damper.elements {
        let c = &elements[e].coordinates;
        let d = damper.element(
            &system.structural,
            e,
            &pick(c, q),
            &pick(c, v),
            &pick(rim, v),
            false,
        );
        let rates: Vec<f64> = pick(c, v).into_iter().chain(pick(rim, v)).collect();
        power += d.force.iter().zip(&rates).map(|(f, r)| f * r).sum::<f64>();
        largest = largest.max(d.force.amax());
    }
    (power, largest)
}

/// Rates of the linear velocity field ṙ = V + L r on every nodal vector (positions take
/// V + L r, gradients L r_α).
fn linear_field(
    system: &MultibodySystem,
    q: &[f64],
    lin: Matrix3<f64>,
    vel: Vector3<f64>,
) -> Vec<f64> {
    let mut v = vec![0.0; q.len()];
    for node in &system.structural.nodes {
        for (k, _) in node.vectors.iter().enumerate() {
            let c = node.first_coordinate + 3 * k;
            let x = Vector3::new(q[c], q[c + 1], q[c + 2]);
            let mut r = lin * x;
            if k == 0 {
                r += vel;
            }
            v[c..c + 3].copy_from_slice(r.as_slice());
        }
    }
    v
}

#[test]
fn rigid_motion_of_tire_and_rim_is_not_damped() {
    let b = ring(Some(DAMPING));
    let system = &b.model.system;
    let (q, _) = system.initial_state();
    let omega = Vector3::new(3.0, -7.0, 50.0);
    let v = linear_field(
        system,
        &q,
        omega.cross_matrix(),
        Vector3::new(1.0, 2.0, -0.5),
    );
    let (power, largest) = damping_power(system, &q, &v);
    // Scale: c A |v| with |v| ~ 50 rad/s × 0.3 m.
    let scale = DAMPING * 2.0 * std::f64::consts::PI * RADIUS * WIDTH * 15.0;
    eprintln!("rigid motion: largest force entry {largest:.3e} N of scale {scale:.3e}, power {power:.3e} W");
    assert!(largest < 1e-12 * scale, "{largest:.3e}");
}

/// A uniform radial expansion at rate v about the ring's axis (ṙ = (v/R)(I − a aᵀ)(r − c))
/// with the rim at rest has n·v_r = v on the exact cylinder, so the damping power is
/// −c v² A, A = 2π R W = 0.37699 m². The ANCF ring (12 cubic Hermite arcs of 30°) is not
/// the cylinder: its radius departs from R by δ, measured here on a 9 × 9 grid per element,
/// and the power (∝ r² per unit area, the area ∝ r) by up to 3 δ/R from the analytic value
/// (measured: δ/R = 1.9e-4, power 3.1e-4 below −c v² A).
#[test]
fn radial_expansion_dissipates_c_v2_times_area() {
    let b = ring(Some(DAMPING));
    let system = &b.model.system;
    let (q, _) = system.initial_state();
    let rate = 0.1;
    let axis = Vector3::z();
    let centre = Vector3::new(0.0, 0.0, 0.1);
    let lin = (Matrix3::identity() - axis * axis.transpose()) * (rate / RADIUS);
    let mut v = linear_field(system, &q, lin, -lin * centre);
    let rim = &system.structural.elements[system.radial_dampers[0].rim].coordinates;
    for &c in rim {
        v[c] = 0.0;
    }
    let mut deviation = 0.0f64;
    for &e in &system.radial_dampers[0].elements {
        let rec = &system.structural.elements[e];
        let (l, w) = rec.element.extents();
        for i in 0..=8 {
            for j in 0..=8 {
                let (s, _) = rec
                    .element
                    .shape_at([l * i as f64 / 8.0, w * j as f64 / 8.0, 0.0]);
                let mut r = Vector3::<f64>::zeros();
                for (k, sk) in s.iter().enumerate() {
                    for a in 0..3 {
                        r[a] += sk * q[rec.coordinates[3 * k + a]];
                    }
                }
                deviation = deviation.max((r.xy().norm() - RADIUS).abs());
            }
        }
    }
    let (power, _) = damping_power(system, &q, &v);
    let expected = -DAMPING * rate * rate * 2.0 * std::f64::consts::PI * RADIUS * WIDTH;
    let rel = (power / expected - 1.0).abs();
    eprintln!(
        "radial expansion: power {power:.9e} W, analytic −c v² 2πRW = {expected:.9e} W, rel {rel:.2e}; ring radius off by {deviation:.3e} m"
    );
    assert!(deviation < 1e-3 * RADIUS, "{deviation:.3e}");
    assert!(
        rel < 3.0 * deviation / RADIUS,
        "{rel:.3e} against δ/R = {:.3e}",
        deviation / RADIUS
    );
}

/// The ring spinning at 50 rad/s about its rim starts with the rigid spin, expands under the
/// centrifugal load and breathes about the expanded shape; radial damping takes the
/// breathing out. Measured over 0.1–0.2 s, the tread probe's radius swings 3.0e-4 m
/// undamped and 2.0e-6 m with c = 2e4 N s/m³ (4 × 4 points per element).
#[test]
fn damping_takes_the_breathing_out_of_the_spinning_ring() {
    let swing = |damping: Option<f64>| {
        let b = ring(damping);
        let mut settings = b.model.dynamics.clone().unwrap();
        settings.t_end = 0.2;
        let sol =
            icada_solver::multibody::integrator::solve_system(&b.model.system, &settings).unwrap();
        let radii: Vec<f64> = sol
            .samples
            .iter()
            .filter(|s| s.t >= 0.1)
            .map(|s| {
                let p = &s.probes[0];
                (p[0] * p[0] + p[1] * p[1]).sqrt()
            })
            .collect();
        let max = radii.iter().cloned().fold(f64::MIN, f64::max);
        let min = radii.iter().cloned().fold(f64::MAX, f64::min);
        max - min
    };
    let (free, damped) = (swing(None), swing(Some(DAMPING)));
    eprintln!("breathing swing over 0.1-0.2 s: undamped {free:.3e} m, damped {damped:.3e} m");
    assert!(free > 1e-5, "the undamped ring should breathe: {free:.3e}");
    assert!(
        damped < 0.1 * free,
        "damped {damped:.3e} against {free:.3e}"
    );
}

/// Bad radial-damping input is one error naming the key.
#[test]
fn bad_radial_damping_input_names_the_key() {
    let path = common::sample("tire_rim_ring.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    for (block, expected) in [
        (
            "tire = \"ring\"\ndamping = -1.0",
            "radial_damping[0].damping",
        ),
        (
            "tire = \"tyre\"\ndamping = 1.0",
            "no tire or plate mesh named `tyre`",
        ),
        (
            "tire = \"ring\"\nrim = \"hub\"\ndamping = 1.0",
            "no reference node named `hub`",
        ),
        (
            "tire = \"ring\"\ndamping = 1.0\npoints = 0",
            "radial_damping[0].points",
        ),
    ] {
        let text = format!("{base}\n[[radial_damping]]\n{block}\n");
        let message = common::refusal(&path, text);
        assert!(message.contains(expected), "{expected}: {message}");
    }
}
