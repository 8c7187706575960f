//! The thesis's grooved rubber tire dropped on the ground (§3.6.3, `tire_drop.toml`): 240
//! fully parameterized Mooney–Rivlin plate elements with four rib grooves. The thesis shows
//! figures: the contact force is zero in the grooves (Fig. 32b), |J| stays near 1 at the
//! bottom of the tread (Fig. 33), and node 1's vertical position converges as the mesh is
//! refined (Fig. 34, against a commercial FE code whose numbers are not published). A long
//! validation run.

use crate::common;

use icada_solver::contact::ContactPoint;
use icada_solver::multibody::integrator::solve_system;
use icada_solver::terms::contact::touching_points;

/// Runs the tire meshed `around` × `across` (node 1 the top crown node [0, across/2]) to
/// `t_end`, recording the coordinates; returns the package and the run.
fn drop_tire(
    around: usize,
    across: usize,
    t_end: f64,
) -> (
    icada_preprocessor::package::Package,
    icada_solver::dynamics::DynamicSolution,
) {
    drop_tire_from(around, across, t_end, "1.414")
}

/// [`drop_tire`] with the tire's centre starting at `height` (m, as written in the file).
fn drop_tire_from(
    around: usize,
    across: usize,
    t_end: f64,
    height: &str,
) -> (
    icada_preprocessor::package::Package,
    icada_solver::dynamics::DynamicSolution,
) {
    let path = common::sample("tire_drop.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("mesh = [40, 6]", &format!("mesh = [{around}, {across}]"))
        .replace("node = [0, 3]", &format!("node = [0, {}]", across / 2))
        .replace(
            "center = [0.0, 0.0, 1.414]",
            &format!("center = [0.0, 0.0, {height}]"),
        );
    let b = common::build_text(&path, &text);
    let mut settings = b.model.dynamics.clone().unwrap();
    settings.t_end = t_end;
    settings.record_coordinates = true;
    let run = solve_system(&b.model.system, &settings).expect("the tire drops and settles");
    (b, run)
}

/// The point at the bottom of the tread's centre line at the start, on the tread surface:
/// of the local points (ξ l, 0, t/2), ξ ∈ {0, ½, 1}, on the crown line y = 0 the lowest.
fn bottom_centre(b: &icada_preprocessor::package::Package) -> (usize, [f64; 3]) {
    let structure = &b.model.system.structural;
    let p0 = &structure.reference;
    let mut best = (f64::MAX, usize::MAX, [0.0; 3]);
    for (k, r) in structure.elements.iter().enumerate() {
        let (l, _) = r.element.extents();
        let e: Vec<f64> = r.coordinates.iter().map(|&c| p0[c]).collect();
        for xi in [0.0, 0.5, 1.0] {
            let local = [xi * l, 0.0, 0.5 * r.element.thickness()];
            let x = r.element.position(&e, local);
            if x[1].abs() < 1e-9 && x[2] < best.0 {
                best = (x[2], k, local);
            }
        }
    }
    (best.1, best.2)
}

/// J = det(∂r/∂x) / det(∂r₀/∂x) at local point `x` of plate element `record` (coordinates
/// `p` of the whole structure, reference `p0`).
fn volume_ratio(
    record: &icada_solver::model::ElementRecord,
    p: &[f64],
    p0: &[f64],
    x: [f64; 3],
) -> f64 {
    let (_, grad) = record.element.shape_at(x);
    let jacobian = |q: &[f64]| {
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        for (k, g) in grad.iter().enumerate() {
            for a in 0..3 {
                let v = q[record.coordinates[3 * k + a]];
                for (d, gd) in g.iter().enumerate() {
                    m[(a, d)] += gd * v;
                }
            }
        }
        m
    };
    jacobian(p).determinant() / jacobian(p0).determinant()
}

/// Node 1's lowest height (m) over a run and when.
fn lowest(run: &icada_solver::dynamics::DynamicSolution) -> (f64, f64) {
    run.samples
        .iter()
        .map(|s| (s.probes[0][2], s.t))
        .fold((f64::MAX, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// Fig. 32b: at the deepest instant of the 40 × 6 drop from 0.1 m (t = 0.24 s) no contact
/// point on a groove floor (recessed by more than half the 3 cm depth) touches, while the
/// patch spans the grooves: measured 152 points touching over ±0.313 m along and ±0.097 m
/// across, and 64 groove-floor points inside that extent, none touching.
/// Fig. 33: J at the bottom of the tread's centre line over the drop. At the mid-surface,
/// where the one-point-through-the-thickness volumetric rule acts, it stays within 2e-2 of 1
/// (the penalty allows |J − 1| ≈ p/k, about 1e-2 for mean stresses near 1.3 MPa with
/// k = 1.33e8 Pa; measured 1.68e-2). At the tread surface bending changes J linearly
/// through the thickness, which that rule leaves free: measured 6.3e-2, reported only.
#[test]
fn the_dropped_tire_touches_with_its_ribs_and_stays_nearly_incompressible() {
    let (b, run) = drop_tire(40, 6, 0.3);
    let system = &b.model.system;
    let structure = &system.structural;
    let (bottom, local) = bottom_centre(&b);
    let record = &structure.elements[bottom];
    let mid = [local[0], local[1], 0.0];
    let history: Vec<(f64, f64, f64)> = run
        .samples
        .iter()
        .map(|s| {
            let j = |x| volume_ratio(record, &s.coordinates, &structure.reference, x);
            (s.t, j(local), j(mid))
        })
        .collect();
    let worst = |pick: fn(&(f64, f64, f64)) -> f64| {
        history
            .iter()
            .map(|h| (pick(h) - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let (surface, middle) = (worst(|h| h.1), worst(|h| h.2));
    eprintln!("tire drop |J| at the bottom of the tread centre (t, tread surface, mid-surface): {history:?}");
    eprintln!("tire drop max |J - 1|: tread surface {surface:.3e}, mid-surface {middle:.3e}");
    // Where the penalty acts (one point through the thickness) J stays within p/k of 1;
    // at the tread surface bending changes J linearly through the thickness, which that rule
    // leaves free: reported, not bounded.
    assert!(middle < 2e-2, "{middle}");

    let (_, t_low) = lowest(&run);
    let deepest = run.samples.iter().find(|s| s.t == t_low).unwrap();
    assert_eq!(
        run.q.len(),
        deepest.coordinates.len(),
        "no eliminated coordinates"
    );
    let p = &deepest.coordinates;
    let at_rest = vec![0.0; p.len()];
    let touching = touching_points(system, 0, p, &at_rest);
    let set = &system.contacts[0];
    let recess = |i: usize| match set.points[i] {
        ContactPoint::Element { element, local } => {
            0.5 * structure.elements[element].element.thickness() - local[2]
        }
        ContactPoint::Body { .. } => unreachable!("a tire contact"),
    };
    let world = |i: usize| match set.points[i] {
        ContactPoint::Element { element, local } => {
            let r = &structure.elements[element];
            let e: Vec<f64> = r.coordinates.iter().map(|&c| p[c]).collect();
            r.element.position(&e, local)
        }
        ContactPoint::Body { .. } => unreachable!("a tire contact"),
    };
    let on_floor: Vec<usize> = touching
        .iter()
        .map(|t| t.0)
        .filter(|&i| recess(i) > 0.015)
        .collect();
    assert!(
        on_floor.is_empty(),
        "groove-floor points touch: {on_floor:?}"
    );
    let patch: Vec<Vec<f64>> = touching.iter().map(|t| world(t.0)).collect();
    let bound = |k: usize| {
        patch
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x[k]), b.max(x[k])))
    };
    let ((x0, x1), (y0, y1)) = (bound(0), bound(1));
    let floors_under_patch = (0..set.points.len())
        .filter(|&i| recess(i) > 0.015)
        .filter(|&i| {
            let x = world(i);
            x[0] > x0 && x[0] < x1 && x[1] > y0 && x[1] < y1 && x[2] < 0.1
        })
        .count();
    eprintln!(
        "tire drop at t = {t_low}: {} points touch, x {x0:.3}..{x1:.3}, y {y0:.3}..{y1:.3} m; {floors_under_patch} groove-floor points inside the patch, none touching",
        touching.len()
    );
    assert!(floors_under_patch > 0);
}

/// Fig. 34: node 1 (the top crown node) converges as the mesh is refined across, where the
/// tire's curvature and the grooves are (40 × 8, 40 × 12, 40 × 16; 320 to 640 elements).
/// Started touching the ground (centre at 1.314 m) and compared at t = 0.15 s, near the
/// deepest compression: measured 2.514018, 2.510450, 2.509286 m, changes 3.57 and 1.16 mm
/// (ratio 0.33; a 60 × 16 mesh gives 2.509878, so refining around moves it 0.6 mm).
/// Tolerances: each mesh lower than the coarser, the second change below half the first.
#[test]
fn node_1_converges_as_the_tire_mesh_is_refined() {
    let heights: Vec<f64> = [8, 12, 16]
        .iter()
        .map(|&across| {
            let (_, run) = drop_tire_from(40, across, 0.15, "1.314");
            let last = run.samples.last().unwrap();
            assert!((last.t - 0.15).abs() < 1e-9);
            last.probes[0][2]
        })
        .collect();
    eprintln!("tire drop node 1 at 0.15 s, 40 x 8, 12, 16: {heights:?}");
    let (d1, d2) = (heights[0] - heights[1], heights[1] - heights[2]);
    assert!(d1 > 0.0 && d2 > 0.0, "{heights:?}");
    assert!(d2 < 0.5 * d1, "{heights:?}");
}
