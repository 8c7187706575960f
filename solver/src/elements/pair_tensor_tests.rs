//! The pair-tensor tangent against the pointwise one it replaces.

use super::super::continuum::Law;
use super::super::plate::{self, PlateMaterial, PlateQuadrature, PlateSpec};
use super::super::Formulation;
use crate::material::LinearElastic;

/// A plate whose reference is a skewed, slightly curved patch far from the origin (so the
/// positions' offsets matter), and a deformed state with large rotations and strains.
fn plate_law(
    formulation: Formulation,
    material: PlateMaterial,
) -> (Law<3, 16, 6>, Vec<f64>, Vec<f64>) {
    let spec = PlateSpec {
        formulation,
        material,
        length: 0.3,
        width: 0.2,
        thickness: 0.02,
        shear_correction: 1.0,
        quadrature: PlateQuadrature {
            in_plane: [4, 4],
            thickness: 2,
            reduced_thickness: 1,
            reduced_in_plane: None,
        },
        rule: None,
    };
    let origin = [120.0, -40.0, 35.0];
    let mut e0 = Vec::new();
    for (x, y) in [(0.0, 0.0), (0.3, 0.0), (0.3, 0.2), (0.0, 0.2)] {
        let z = 0.05 * x * x - 0.03 * y;
        e0.extend_from_slice(&[
            origin[0] + x + 0.02 * y,
            origin[1] + y,
            origin[2] + z,
            1.0,
            0.0,
            0.1 * x,
            0.02,
            1.0,
            -0.03,
            -0.1 * x,
            0.03,
            1.0,
        ]);
    }
    let (law, _) = plate::build(&spec, &e0).expect("valid plate");
    // A rotation of 0.7 rad about z plus a strain field.
    let (c, s) = (0.7f64.cos(), 0.7f64.sin());
    let mut e = e0.clone();
    for node in 0..4 {
        for vector in 0..4 {
            let at = node * 12 + vector * 3;
            let mut x = [e0[at], e0[at + 1], e0[at + 2]];
            if vector == 0 {
                for (i, o) in x.iter_mut().enumerate() {
                    *o -= origin[i];
                }
            }
            let mut r = [c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]];
            if vector == 0 {
                for (i, o) in r.iter_mut().enumerate() {
                    *o += origin[i];
                }
            }
            for i in 0..3 {
                e[at + i] = r[i] + 2e-3 * (((at + i) * 7 % 5) as f64 - 2.0);
            }
        }
    }
    let u: Vec<f64> = e.iter().zip(&e0).map(|(a, b)| a - b).collect();
    (law, e, u)
}

fn layered() -> PlateMaterial {
    PlateMaterial::tread_laminate_sample(0.008, 0.002)
}

fn isotropic() -> PlateMaterial {
    PlateMaterial::Isotropic(LinearElastic {
        youngs_modulus: 2.0e9,
        poisson_ratio: 0.3,
        density: 1000.0,
    })
}

/// max |a − b| / max |b|.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    let gap = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    gap / b.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// The force is the pointwise pass in both; the tangents agree to round-off.
fn assert_same(pair: (Vec<f64>, Vec<f64>), point: (Vec<f64>, Vec<f64>), what: &str) {
    assert_eq!(pair.0, point.0, "{what}: force");
    let gap = relative_gap(&pair.1, &point.1);
    assert!(gap <= 1e-11, "{what}: tangent gap {gap:.2e}");
}

/// Takes the pointwise tangents a run takes before the tensor's.
fn form(law: &Law<3, 16, 6>) {
    for _ in 1..super::PAIR_AFTER {
        assert!(
            law.pair_tensor().is_none(),
            "formed before the PAIR_AFTER-th tangent"
        );
    }
}

fn elastic(law: &Law<3, 16, 6>, e: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut q, mut k) = (vec![0.0; 48], vec![0.0; 48 * 48]);
    law.add_elastic(e, u, &mut q, Some(&mut k));
    (q, k)
}

#[test]
fn layered_and_isotropic_plates_take_the_pair_tangent_equal_to_the_pointwise_one() {
    for (name, formulation, material) in [
        ("layered GCM", Formulation::Gcm, layered()),
        ("isotropic GCM", Formulation::Gcm, isotropic()),
        ("isotropic ECM", Formulation::Ecm, isotropic()),
    ] {
        let (law, e, u) = plate_law(formulation, material);
        let pointwise = law.pointwise();
        form(&law);
        let (q_pair, k_pair) = elastic(&law, &e, &u);
        assert!(
            law.pair_tensor().is_some(),
            "{name}: the pair tensor is formed"
        );
        let point = elastic(&pointwise, &e, &u);
        assert!(pointwise.pair_tensor().is_none());
        assert_same((q_pair, k_pair), point, name);
    }
}

#[test]
fn damped_pair_tangent_equals_the_pointwise_one() {
    let (law, e, u) = plate_law(Formulation::Gcm, layered());
    let pointwise = law.pointwise();
    form(&law);
    let v: Vec<f64> = (0..48).map(|i| 0.3 * ((i * 5 % 7) as f64 - 3.0)).collect();
    let (alpha, c_k, c_d) = (0.02, 0.7, 35.0);
    for elastic in [true, false] {
        let run = |law: &Law<3, 16, 6>| {
            let (mut q, mut k) = (vec![0.0; 48], vec![0.0; 48 * 48]);
            law.add_viscoelastic(alpha, &e, &u, &v, &mut q, Some((c_k, c_d, &mut k)), elastic);
            (q, k)
        };
        assert_same(run(&law), run(&pointwise), &format!("elastic: {elastic}"));
    }
}

/// Translating the whole element by 1 km leaves the tangent unchanged to round-off of the
/// element's own size, not of its distance from the origin.
#[test]
fn pair_tangent_does_not_see_where_the_element_is() {
    let (law, e, u) = plate_law(Formulation::Gcm, layered());
    form(&law);
    let (_, k_here) = elastic(&law, &e, &u);
    assert!(law.pair_tensor().is_some());
    // e and u move together: the same strain, 1.3 km further out.
    let shifted = |x: &[f64]| {
        let mut out = x.to_vec();
        for node in 0..4 {
            for (i, shift) in [1000.0, -700.0, 400.0].into_iter().enumerate() {
                out[node * 12 + i] += shift;
            }
        }
        out
    };
    let (far, u_far) = (shifted(&e), shifted(&u));
    let (_, k_far) = elastic(&law, &far, &u_far);
    let gap = relative_gap(&k_far, &k_here);
    assert!(
        gap <= 1e-11,
        "tangent moved by {gap:.2e} with the translation"
    );
}

/// A restarted run takes its first tangents pointwise again though the tensor is formed.
#[test]
fn a_restarted_run_takes_the_same_path() {
    let (law, ..) = plate_law(Formulation::Gcm, layered());
    form(&law);
    assert!(law.pair_tensor().is_some());
    law.restart_tangent_count();
    form(&law);
    assert!(law.pair_tensor().is_some());
}

/// An element of 12 shape functions (P = 78 pairs, D·N = 36): neither size is a multiple
/// of the tangent's register tiles, so the short tiles of both products are taken.
#[test]
fn short_tiles_give_the_pointwise_tangent() {
    use super::super::continuum::{Constitutive, Point, Term};
    use nalgebra::SVector;
    let wave = |i: usize| ((i * 37 % 23) as f64 - 11.0) / 11.0;
    // The reference: vectors 9, 10, 11 are the unit axes, and their gradients make the
    // reference gradient Σ e₀_k g_kᵀ the identity at every point (as the kernels assume).
    let e0: Vec<f64> = (0..36)
        .map(|i| match i {
            27.. if (i - 27) % 4 == 0 => 1.0,
            27.. => 0.0,
            _ => 0.5 * wave(i),
        })
        .collect();
    let points: Vec<Point<3, 12>> = (0..27)
        .map(|p| {
            let mut g: [SVector<f64, 3>; 12] = std::array::from_fn(|k| {
                SVector::<f64, 3>::new(wave(p * 36 + k), wave(p * 36 + k + 12), wave(p + k))
            });
            for i in 0..3 {
                let mut row = SVector::<f64, 3>::zeros();
                row[i] = 1.0;
                for k in 0..9 {
                    row -= e0[3 * k + i] * g[k];
                }
                g[9 + i] = row;
            }
            Point {
                g,
                w: 1e-3 * (1.0 + 0.1 * wave(p)),
            }
        })
        .collect();
    let term = Term::Plain {
        points: points.into(),
        law: Constitutive::Isotropic {
            lambda: 1.2e9,
            mu: 0.8e9,
        },
    };
    let law = Law::<3, 12, 6>::new(vec![term], 4);
    let pointwise = law.pointwise();
    let u: Vec<f64> = (0..36).map(|i| 0.01 * wave(i + 5)).collect();
    let e: Vec<f64> = (0..36).map(|i| e0[i] + u[i]).collect();
    let v: Vec<f64> = (0..36).map(|i| 0.3 * wave(i + 9)).collect();
    for _ in 1..super::PAIR_AFTER {
        assert!(law.pair_tensor().is_none());
    }
    let elastic = |law: &Law<3, 12, 6>| {
        let (mut q, mut k) = (vec![0.0; 36], vec![0.0; 36 * 36]);
        law.add_elastic(&e, &u, &mut q, Some(&mut k));
        (q, k)
    };
    let pair = elastic(&law);
    assert!(law.pair_tensor().is_some(), "the pair tensor is formed");
    assert_same(pair, elastic(&pointwise), "12 shape functions");
    let damped = |law: &Law<3, 12, 6>| {
        let (mut q, mut k) = (vec![0.0; 36], vec![0.0; 36 * 36]);
        law.add_viscoelastic(0.02, &e, &u, &v, &mut q, Some((0.7, 35.0, &mut k)), true);
        (q, k)
    };
    assert_same(
        damped(&law),
        damped(&pointwise),
        "12 shape functions, damped",
    );
}
