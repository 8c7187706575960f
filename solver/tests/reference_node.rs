//! The eq. 8 mass of an ANCF reference node reproduces a rigid body's kinetic energy and
//! gravity force, and bad inertia is refused.

use icada_solver::elements::Element;
use nalgebra::{Matrix3, Rotation3, Vector3};

#[test]
fn reference_node_mass_gives_rigid_body_kinetic_energy() {
    let (m, c) = (3.0, Vector3::new(0.1, -0.2, 0.05));
    let i_c = Matrix3::new(0.4, 0.02, -0.01, 0.02, 0.5, 0.03, -0.01, 0.03, 0.6);
    let axes = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    let mut e0 = vec![1.0, 2.0, 3.0];
    for k in 0..3 {
        e0.extend(axes.column(k).iter());
    }
    let inertia = [
        [i_c[(0, 0)], i_c[(0, 1)], i_c[(0, 2)]],
        [i_c[(1, 0)], i_c[(1, 1)], i_c[(1, 2)]],
        [i_c[(2, 0)], i_c[(2, 1)], i_c[(2, 2)]],
    ];
    let el = Element::reference_node(m, [c[0], c[1], c[2]], inertia, &e0).unwrap();
    assert!((el.mass() - m).abs() < 1e-15);
    // Rigid motion: node velocity v, angular velocity ω (world): ṙ_a = ω × r_a.
    let (v, w) = (Vector3::new(0.3, -1.0, 2.0), Vector3::new(4.0, -2.0, 1.5));
    let mut ed = v.as_slice().to_vec();
    for k in 0..3 {
        ed.extend(w.cross(&axes.column(k).into_owned()).iter());
    }
    let s = el.scalar_mass();
    let mut t = 0.0;
    for a in 0..4 {
        for b in 0..4 {
            for comp in 0..3 {
                t += 0.5 * s[a * 4 + b] * ed[a * 3 + comp] * ed[b * 3 + comp];
            }
        }
    }
    // ½ m |v_c|² + ½ ω'ᵀ I_c ω' with v_c = v + ω × (A c), ω' = Aᵀω.
    let vc = v + w.cross(&(axes * c));
    let wb = axes.transpose() * w;
    let expected = 0.5 * m * vc.norm_squared() + 0.5 * wb.dot(&(i_c * wb));
    assert!((t - expected).abs() < 1e-12 * expected, "{t} vs {expected}");
    // Gravity: the position block gets m g, the gradient blocks m c_a g.
    let mut q = vec![0.0; 12];
    el.add_body_force(&[0.0, 0.0, -9.81], &mut q);
    assert!((q[2] + m * 9.81).abs() < 1e-12);
    for a in 0..3 {
        assert!((q[3 + 3 * a + 2] + m * c[a] * 9.81).abs() < 1e-12);
    }
}

#[test]
fn degenerate_reference_node_inertia_is_refused() {
    let e0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let flat = [[0.15, 0.0, 0.0], [0.0, 0.15, 0.0], [0.0, 0.0, 0.3]];
    assert!(Element::reference_node(1.0, [0.0; 3], flat, &e0).is_err());
    let ok = [[0.2, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]];
    assert!(Element::reference_node(0.0, [0.0; 3], ok, &e0).is_err());
    assert!(Element::reference_node(1.0, [0.0; 3], ok, &e0).is_ok());
}
