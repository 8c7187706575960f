//! Joint rows, Jacobians, γ and Hessians against finite differences.

use super::fixtures::*;
use super::*;

/// Every row's Jacobian against central differences in q, Φ_t in t, and γ against
/// −d/dt(Φ_q q̇ + Φ_t) along the flow (q + s q̇, t + s).
fn check_rows_by_differences(joint: &Joint, q: &[f64], v: &[f64], t: f64) {
    let rows = joint.rows(q, v, t);
    let name = joint.kind.name();
    check_hessians_by_differences(joint, q, v, t);
    for (r, row) in rows.iter().enumerate() {
        let mut dense = vec![0.0; q.len()];
        for &(c, x) in &row.jacobian {
            dense[c] += x;
        }
        for c in 0..q.len() {
            let h = 1e-7;
            let (mut qa, mut qb) = (q.to_vec(), q.to_vec());
            qa[c] += h;
            qb[c] -= h;
            let fd = (joint.rows(&qa, v, t)[r].value - joint.rows(&qb, v, t)[r].value) / (2.0 * h);
            assert!(
                (fd - dense[c]).abs() < 1e-7,
                "{name} row {r} col {c}: {} vs {fd}",
                dense[c]
            );
        }
        let h = 1e-6;
        let ft = (joint.rows(q, v, t + h)[r].value - joint.rows(q, v, t - h)[r].value) / (2.0 * h);
        assert!((ft - row.time_rate).abs() < 1e-7, "{name} row {r}: Φ_t");
        let rate = |s: f64| {
            let qs: Vec<f64> = q.iter().zip(v).map(|(a, b)| a + s * b).collect();
            let row = &joint.rows(&qs, v, t + s)[r];
            row.jacobian.iter().map(|&(c, x)| x * v[c]).sum::<f64>() + row.time_rate
        };
        let fd = -(rate(h) - rate(-h)) / (2.0 * h);
        assert!(
            (fd - row.gamma).abs() < 1e-6,
            "{name} row {r}: γ {} vs {fd}",
            row.gamma
        );
    }
}

/// Every row's Hessian against central differences of its Jacobian; the rows with
/// Hessians are the same rows. Tolerance: h = 1e-6 gives truncation ~h² and round-off
/// ~1e-16/h, both below 1e-8 on entries of order 1.
fn check_hessians_by_differences(joint: &Joint, q: &[f64], v: &[f64], t: f64) {
    let n = q.len();
    let dense_jacobians = |q: &[f64]| -> Vec<Vec<f64>> {
        joint
            .rows(q, v, t)
            .iter()
            .map(|row| {
                let mut d = vec![0.0; n];
                for &(c, x) in &row.jacobian {
                    d[c] += x;
                }
                d
            })
            .collect()
    };
    let with = joint.rows_with_hessians(q, v, t);
    let plain = joint.rows(q, v, t);
    let mut nonzero = 0;
    for (r, (a, b)) in with.iter().zip(&plain).enumerate() {
        assert_eq!(
            (a.value, &a.jacobian, a.gamma),
            (b.value, &b.jacobian, b.gamma)
        );
        let mut hess = vec![0.0; n * n];
        for &(i, j, x) in &a.hessian {
            hess[i * n + j] += x;
        }
        for c in 0..n {
            let h = 1e-6;
            let (mut qa, mut qb) = (q.to_vec(), q.to_vec());
            qa[c] += h;
            qb[c] -= h;
            let (ja, jb) = (dense_jacobians(&qa), dense_jacobians(&qb));
            for i in 0..n {
                let fd = (ja[r][i] - jb[r][i]) / (2.0 * h);
                let an = hess[i * n + c];
                nonzero += usize::from(an.abs() > 1e-3);
                assert!(
                    (fd - an).abs() < 1e-8,
                    "{} row {r}: ∂²Φ/∂q{i}∂q{c} {an} vs {fd}",
                    joint.kind.name()
                );
            }
        }
    }
    assert!(
        nonzero > 0,
        "{}: the Hessians are all zero",
        joint.kind.name()
    );
}

/// A rigid body (7) and an FFR body (7 + 3 modes) joined at an FFR mesh node: every row's
/// Jacobian (including the modal columns) and γ match finite differences.
#[test]
fn flexible_node_rows_match_finite_differences() {
    let nm = 3;
    let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
    assert_eq!(q.len(), 14 + nm);
    let (body, flexible) = body_and_flexible_ends(nm);
    for kind in [JointKind::Fixed, JointKind::Revolute, JointKind::Motor] {
        let joint = Joint {
            name: "j".into(),
            kind,
            i: body.clone(),
            j: flexible.clone(),
            node_gradients: Matrix3::identity(),
            motor: Some(SpinProfile {
                rate: 1.1,
                duration: 0.5,
            }),
            coupling: None,
        };
        check_rows_by_differences(&joint, &q, &v, 0.2);
    }
}

/// A point and tilted axes on the second body of [`two_body_state`].
fn second_body() -> Endpoint {
    let axes = nalgebra::Rotation3::from_euler_angles(0.2, -0.4, 0.9).into_inner();
    Endpoint::Body {
        body: 1,
        first: 7,
        point: Vector3::new(-0.3, 0.2, 0.1),
        axes: axes.transpose(),
    }
}

/// Two bodies (7 coordinates each) in random states: every row's Jacobian matches
/// finite differences and γ matches −d/dt(Φ_q) q̇ by finite differences along q̇.
#[test]
fn jacobians_and_gamma_match_finite_differences() {
    let (q, v) = two_body_state(&[], &[]);
    let (b1, _) = body_and_flexible_ends(0);
    let b2 = second_body();
    for kind in [
        JointKind::Motor,
        JointKind::Spherical,
        JointKind::Revolute,
        JointKind::Cylindrical,
        JointKind::Prismatic,
        JointKind::Universal,
        JointKind::Fixed,
    ] {
        let joint = Joint {
            name: "j".into(),
            kind,
            i: b1.clone(),
            j: b2.clone(),
            node_gradients: Matrix3::identity(),
            motor: Some(SpinProfile {
                rate: 1.7,
                duration: 0.8,
            }),
            coupling: None,
        };
        assert_eq!(joint.rows(&q, &v, 0.3).len(), kind.equations());
        check_rows_by_differences(&joint, &q, &v, 0.3);
    }
}

/// An ANCF reference node (r, r_x, r_y, r_z from coordinate 14) on a body, with its
/// gradients tied, and a revolute joint between the node's frame and a body: rows and
/// Hessians against finite differences.
#[test]
fn node_joints_match_finite_differences() {
    let (mut q, mut v) = two_body_state(&[], &[]);
    let node: Vec<f64> = (0..12).map(|k| ((k as f64) * 0.37).sin()).collect();
    q.extend(&node);
    v.extend(node.iter().map(|x| 0.3 * x.cos()));
    let (b1, _) = body_and_flexible_ends(0);
    let plain = Endpoint::Node {
        node: 0,
        first: 14,
        frame: None,
    };
    let framed = Endpoint::Node {
        node: 0,
        first: 14,
        frame: Some(NodeFrame {
            point: Vector3::new(0.1, 0.2, -0.1),
            axes: nalgebra::Rotation3::from_euler_angles(0.3, 0.1, -0.2).into_inner(),
        }),
    };
    let gradients = nalgebra::Rotation3::from_euler_angles(-0.1, 0.5, 0.2).into_inner();
    for (kind, i) in [
        (JointKind::NodeToBody { gradients: true }, plain),
        (JointKind::Revolute, framed),
    ] {
        let joint = Joint {
            name: "j".into(),
            kind,
            i,
            j: b1.clone(),
            node_gradients: gradients,
            motor: None,
            coupling: None,
        };
        check_rows_by_differences(&joint, &q, &v, 0.1);
    }
}

/// A mimic row between a follower joint (body 1 to body 2, revolute or prismatic) and a
/// leader (ground to body 1, revolute): value, Jacobian, γ and Hessian against finite
/// differences, for a negative non-integer multiplier.
#[test]
fn mimic_rows_match_finite_differences() {
    let (q, v) = two_body_state(&[], &[]);
    let (b1, _) = body_and_flexible_ends(0);
    let b2 = second_body();
    let ground = Endpoint::Ground {
        point: Vector3::new(0.1, 0.0, -0.2),
        axes: nalgebra::Rotation3::from_euler_angles(-0.3, 0.2, 0.4).into_inner(),
    };
    for follower_rotational in [true, false] {
        let start = |i: &Endpoint, j: &Endpoint, rotational: bool| {
            joint_coordinate(i, j, &q, &v, rotational).value - 0.1
        };
        let joint = Joint {
            name: "m".into(),
            kind: JointKind::Mimic,
            i: b1.clone(),
            j: b2.clone(),
            node_gradients: Matrix3::identity(),
            motor: None,
            coupling: Some(Box::new(Coupling {
                leader: "l".into(),
                leader_i: ground.clone(),
                leader_j: b1.clone(),
                multiplier: -1.7,
                follower_rotational,
                leader_rotational: true,
                follower_start: start(&b1, &b2, follower_rotational),
                leader_start: start(&ground, &b1, true),
            })),
        };
        let rows = joint.rows(&q, &v, 0.0);
        assert_eq!(rows.len(), 1);
        assert!((rows[0].value - (0.1 + 1.7 * 0.1)).abs() < 1e-12);
        check_rows_by_differences(&joint, &q, &v, 0.0);
    }
}

#[test]
fn angles_wrap_to_the_half_open_interval() {
    use std::f64::consts::PI;
    assert_eq!(wrap(PI), PI);
    assert!((wrap(-PI) - PI).abs() < 1e-15);
    assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
    assert!((wrap(0.3 - 4.0 * PI) - 0.3).abs() < 1e-14);
}
