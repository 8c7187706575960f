//! Every analytic element tangent K = ∂Q/∂e against central differences of Q, at a
//! configuration with a large rigid rotation plus a deformation (so geometric terms count).

use icada_solver::elements::{
    BeamSpec, Element, ElementKind, Formulation, Layer, Orthotropic, PlateMaterial,
    PlateQuadrature, PlateSpec, QuadratureOrder,
};
use icada_solver::material::{LinearElastic, Plane};

fn steel() -> LinearElastic {
    LinearElastic {
        youngs_modulus: 2e11,
        poisson_ratio: 0.3,
        density: 7800.0,
    }
}

/// Straight reference e₀ of a beam kind from x = 0 to l with unit gradients.
fn beam_reference(kind: ElementKind, l: f64) -> Vec<f64> {
    let d = kind.dimension();
    let mut e0 = Vec::new();
    for node in 0..2 {
        for (v, name) in kind.vector_names().iter().enumerate() {
            for c in 0..d {
                let value = match (*name, c) {
                    ("r", 0) => node as f64 * l,
                    ("r_x", 0) => 1.0,
                    ("r_y", 1) => 1.0,
                    ("r_z", 2) => 1.0,
                    _ => 0.0,
                };
                let _ = v;
                e0.push(value);
            }
        }
    }
    e0
}

/// Rotates every nodal vector of e (dimension d) by angle θ about z and adds a smooth
/// perturbation.
fn moved(e0: &[f64], d: usize, theta: f64, scale: f64) -> Vec<f64> {
    let (c, s) = (theta.cos(), theta.sin());
    let mut e = e0.to_vec();
    for k in 0..e.len() / d {
        let (x, y) = (e0[k * d], e0[k * d + 1]);
        e[k * d] = c * x - s * y;
        e[k * d + 1] = s * x + c * y;
    }
    for (i, v) in e.iter_mut().enumerate() {
        *v += scale * ((i as f64 * 0.7).sin() * 0.02);
    }
    e
}

fn check(element: &Element, e: &[f64], label: &str) {
    let n = element.ndof();
    let mut q = vec![0.0; n];
    let mut k = vec![0.0; n * n];
    element.add_elastic(e, &mut q, Some(&mut k));
    let kmax = k.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut worst: f64 = 0.0;
    for j in 0..n {
        let h = 1e-6;
        let (mut ep, mut em) = (e.to_vec(), e.to_vec());
        ep[j] += h;
        em[j] -= h;
        let (mut qp, mut qm) = (vec![0.0; n], vec![0.0; n]);
        element.add_elastic(&ep, &mut qp, None);
        element.add_elastic(&em, &mut qm, None);
        for i in 0..n {
            let fd = (qp[i] - qm[i]) / (2.0 * h);
            worst = worst.max((fd - k[i * n + j]).abs());
        }
    }
    assert!(
        worst <= 1e-6 * kmax,
        "{label}: tangent differs from central differences by {:.3e} (max |K| {kmax:.3e})",
        worst
    );
}

#[test]
fn beam_tangents_match_finite_differences() {
    for kind in [
        ElementKind::Beam2dOmarShabana,
        ElementKind::Beam2dHigherOrder,
        ElementKind::Beam3dYakoubShabana,
        ElementKind::Cable2d,
    ] {
        for &formulation in kind.formulations() {
            let spec = BeamSpec {
                kind,
                formulation,
                plane: Plane::Stress,
                material: steel(),
                shear_correction: 0.85,
                length: 0.5,
                height: 0.05,
                width: 0.04,
                quadrature: QuadratureOrder::default(),
            };
            let e0 = beam_reference(kind, 0.5);
            let element = Element::beam(&spec, &e0).unwrap();
            let e = moved(&e0, kind.dimension(), 1.1, 1.0);
            check(
                &element,
                &e,
                &format!("{} {}", kind.name(), formulation.name()),
            );
        }
    }
}

#[test]
fn plate_tangents_match_finite_differences() {
    let (l, w) = (0.4, 0.3);
    let mut e0 = Vec::new();
    for (x, y) in [(0.0, 0.0), (l, 0.0), (l, w), (0.0, w)] {
        e0.extend([x, y, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    }
    let materials = [
        ("isotropic", PlateMaterial::Isotropic(steel())),
        (
            "layered",
            PlateMaterial::Layered(vec![
                Layer {
                    thickness: 0.01,
                    material: Orthotropic::isotropic(&steel()),
                    angle_deg: 0.0,
                },
                Layer {
                    thickness: 0.01,
                    material: Orthotropic {
                        youngs_moduli: [1.5e11, 1e10, 1e10],
                        poisson_ratios: [0.3, 0.3, 0.4],
                        shear_moduli: [5e9, 5e9, 3e9],
                        density: 1600.0,
                    },
                    angle_deg: 30.0,
                },
            ]),
        ),
        (
            "mooney-rivlin",
            PlateMaterial::MooneyRivlin {
                mu10: 8e5,
                mu01: 2e5,
                k: 5e7,
                density: 1100.0,
            },
        ),
    ];
    for (name, material) in materials {
        for formulation in [Formulation::Gcm, Formulation::Ecm, Formulation::Ssm] {
            let spec = PlateSpec {
                formulation,
                material: material.clone(),
                length: l,
                width: w,
                thickness: 0.02,
                shear_correction: 1.0,
                quadrature: PlateQuadrature {
                    in_plane: [3, 3],
                    thickness: 2,
                    reduced_thickness: 1,
                },
                rule: None,
            };
            let Ok(element) = Element::plate(&spec, &e0) else {
                continue;
            };
            let e = moved(&e0, 3, 0.9, 1.0);
            check(
                &element,
                &e,
                &format!("plate {name} {}", formulation.name()),
            );
        }
    }
}
