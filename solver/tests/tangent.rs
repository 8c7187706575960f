//! Analytic element tangents against central finite differences of the internal force at
//! random deformed states, for every element kind × formulation (one macro per pair), on a
//! straight and on a curved reference configuration.

use icada_solver::elements::{
    BeamSpec, Element, ElementKind, Formulation, Layer, Orthotropic, PlateMaterial,
    PlateQuadrature, PlateSpec, QuadratureOrder,
};
use icada_solver::material::{LinearElastic, Plane};

/// Deterministic pseudo-random numbers in [−1, 1] (64-bit LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// e₀ of one element on a gently curved arc (radius 3 m) or a straight line, length 0.5 m.
fn reference(kind: ElementKind, curved: bool) -> Vec<f64> {
    let l = 0.5;
    let dim = kind.dimension();
    let mut e0 = Vec::new();
    for node in 0..2 {
        let s = node as f64 * l;
        let (r, t, n) = if curved {
            let rad = 3.0;
            let th = s / rad;
            (
                [rad * th.sin(), rad * (1.0 - th.cos())],
                [th.cos(), th.sin()],
                [-th.sin(), th.cos()],
            )
        } else {
            ([s, 0.0], [1.0, 0.0], [0.0, 1.0])
        };
        for v in kind.vector_names() {
            let vec2 = match *v {
                "r" => r,
                "r_x" => t,
                "r_y" => n,
                _ => [0.0, 0.0],
            };
            if dim == 2 {
                e0.extend_from_slice(&vec2);
            } else {
                let v3 = match *v {
                    "r_z" => [0.0, 0.0, 1.0],
                    _ => [vec2[0], vec2[1], 0.0],
                };
                e0.extend_from_slice(&v3);
            }
        }
    }
    e0
}

fn beam_element(kind: ElementKind, formulation: Formulation, curved: bool) -> (Element, Vec<f64>) {
    let material = LinearElastic {
        youngs_modulus: 2.0e11,
        poisson_ratio: 0.3,
        density: 7800.0,
    };
    let spec = BeamSpec {
        kind,
        formulation,
        plane: Plane::Stress,
        material,
        shear_correction: kind.default_shear_correction(&material),
        length: 0.5,
        height: 0.05,
        width: 0.04,
        quadrature: QuadratureOrder::default(),
    };
    let e0 = reference(kind, curved);
    (Element::beam(&spec, &e0).expect("valid element"), e0)
}

/// e₀ of one 0.5 × 0.4 plate element, flat or on a cylinder of radius 2 m about y.
fn plate_reference(curved: bool) -> Vec<f64> {
    let (l, w, rad) = (0.5, 0.4, 2.0);
    let corners = [(0.0, 0.0), (l, 0.0), (l, w), (0.0, w)];
    let mut e0 = Vec::new();
    for (x, y) in corners {
        let th: f64 = if curved { x / rad } else { 0.0 };
        let pos = if curved {
            [rad * th.sin(), y, rad * (1.0 - th.cos())]
        } else {
            [x, y, 0.0]
        };
        e0.extend_from_slice(&pos);
        e0.extend_from_slice(&[th.cos(), 0.0, th.sin()]);
        e0.extend_from_slice(&[0.0, 1.0, 0.0]);
        e0.extend_from_slice(&[-th.sin(), 0.0, th.cos()]);
    }
    e0
}

fn plate_materials() -> Vec<(&'static str, PlateMaterial)> {
    let iso = icada_solver::material::LinearElastic {
        youngs_modulus: 2.0e9,
        poisson_ratio: 0.3,
        density: 1100.0,
    };
    let ply = Orthotropic {
        youngs_moduli: [1.2e10, 3.0e9, 3.0e9],
        poisson_ratios: [0.28, 0.28, 0.4],
        shear_moduli: [1.1e9, 2.0e9, 2.0e9],
        density: 1500.0,
    };
    vec![
        ("isotropic", PlateMaterial::Isotropic(iso)),
        (
            "layered",
            PlateMaterial::Layered(vec![
                Layer {
                    thickness: 0.02,
                    material: ply,
                    angle_deg: 30.0,
                },
                Layer {
                    thickness: 0.03,
                    material: ply,
                    angle_deg: -60.0,
                },
            ]),
        ),
        (
            "mooney-rivlin",
            PlateMaterial::MooneyRivlin {
                mu10: 2.5e6,
                mu01: 2.0e6,
                k: 1.33e8,
                density: 1500.0,
            },
        ),
    ]
}

fn plate_element(
    formulation: Formulation,
    material: &PlateMaterial,
    curved: bool,
) -> Option<(Element, Vec<f64>)> {
    let spec = PlateSpec {
        formulation,
        material: material.clone(),
        length: 0.5,
        width: 0.4,
        thickness: 0.05,
        shear_correction: 1.0,
        quadrature: PlateQuadrature {
            in_plane: [4, 4],
            thickness: 2,
            reduced_thickness: 1,
            reduced_in_plane: None,
        },
        rule: None,
    };
    let e0 = plate_reference(curved);
    Element::plate(&spec, &e0).ok().map(|el| (el, e0))
}

fn check(kind: ElementKind, formulation: Formulation, curved: bool) {
    if kind == ElementKind::Plate3443 {
        for (name, material) in plate_materials() {
            if let Some((el, e0)) = plate_element(formulation, &material, curved) {
                check_element(&el, &e0, &format!("plate {name}"), curved);
            } else {
                assert!(
                    matches!(material, PlateMaterial::MooneyRivlin { .. })
                        && formulation != Formulation::Gcm
                );
            }
        }
        return;
    }
    let (el, e0) = beam_element(kind, formulation, curved);
    check_element(&el, &e0, kind.name(), curved);
}

fn check_element(el: &Element, e0: &[f64], label: &str, curved: bool) {
    let kind = el.kind();
    let formulation = el.formulation();
    let n = el.ndof();
    let mut rng = Lcg(0x5eed + n as u64 + formulation as u64 * 31 + u64::from(curved));
    for state in 0..3 {
        // A large rigid rotation (0.7 rad about z) of a randomly strained state.
        let dim = kind.dimension();
        let mut e: Vec<f64> = e0.iter().map(|x| x + 0.01 * rng.next()).collect();
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        for v in e.chunks_mut(dim) {
            let (x, y) = (v[0], v[1]);
            v[0] = c * x - s * y;
            v[1] = s * x + c * y;
        }
        let mut q = vec![0.0; n];
        let mut k = vec![0.0; n * n];
        if state == 1 {
            // Five more tangents: from here on the plates and spatial beams take theirs from
            // the pair tensor (after a run's fifth), so both paths meet the differences.
            for _ in 0..5 {
                el.add_elastic(&e, &mut vec![0.0; n], Some(&mut vec![0.0; n * n]));
            }
        }
        el.add_elastic(&e, &mut q, Some(&mut k));
        let k_scale = k.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for j in 0..n {
            let h = 1e-6;
            let (mut ep, mut em) = (e.clone(), e.clone());
            ep[j] += h;
            em[j] -= h;
            let (mut qp, mut qm) = (vec![0.0; n], vec![0.0; n]);
            el.add_elastic(&ep, &mut qp, None);
            el.add_elastic(&em, &mut qm, None);
            for i in 0..n {
                let fd = (qp[i] - qm[i]) / (2.0 * h);
                let an = k[i * n + j];
                assert!(
                    (fd - an).abs() <= 1e-6 * k_scale,
                    "{label} {} curved={curved} state {state}: K[{i},{j}] analytic {an:.9e} vs FD {fd:.9e} (scale {k_scale:.3e})",
                    formulation.name(),
                );
            }
        }
    }
}

macro_rules! tangent_checks {
    ($($name:ident: $kind:ident, $form:ident;)*) => {
        $(
            #[test]
            fn $name() {
                check(ElementKind::$kind, Formulation::$form, false);
                check(ElementKind::$kind, Formulation::$form, true);
            }
        )*
    };
}

tangent_checks! {
    tangent_omar_shabana_gcm: Beam2dOmarShabana, Gcm;
    tangent_omar_shabana_ecm: Beam2dOmarShabana, Ecm;
    tangent_omar_shabana_ssm: Beam2dOmarShabana, Ssm;
    tangent_omar_shabana_ecm_local: Beam2dOmarShabana, EcmLocal;
    tangent_omar_shabana_ssm_local: Beam2dOmarShabana, SsmLocal;
    tangent_omar_shabana_eas1: Beam2dOmarShabana, Eas1;
    tangent_omar_shabana_eas2: Beam2dOmarShabana, Eas2;
    tangent_hoel_gcm: Beam2dHigherOrder, Gcm;
    tangent_yakoub_shabana_gcm: Beam3dYakoubShabana, Gcm;
    tangent_yakoub_shabana_ecm: Beam3dYakoubShabana, Ecm;
    tangent_yakoub_shabana_ssm: Beam3dYakoubShabana, Ssm;
    tangent_plate_gcm: Plate3443, Gcm;
    tangent_plate_ecm: Plate3443, Ecm;
    tangent_plate_ssm: Plate3443, Ssm;
    tangent_cable_elastic_line: Cable2d, Gcm;
}

/// Every (kind, formulation) pair the library offers is covered above.
#[test]
fn tangent_checks_cover_every_supported_pair() {
    let covered = 7 + 1 + 3 + 3 + 1;
    let offered: usize = ElementKind::ALL
        .iter()
        .map(|k| k.formulations().len())
        .sum();
    assert_eq!(offered, covered);
}

/// A rigid rotation and translation of the reference produces no elastic force.
#[test]
fn rigid_motion_gives_zero_force_for_every_pair() {
    for kind in ElementKind::ALL
        .into_iter()
        .filter(|k| *k != ElementKind::Plate3443)
    {
        for &formulation in kind.formulations() {
            let material = LinearElastic {
                youngs_modulus: 2.0e11,
                poisson_ratio: 0.3,
                density: 7800.0,
            };
            let spec = BeamSpec {
                kind,
                formulation,
                plane: Plane::Stress,
                material,
                shear_correction: 1.0,
                length: 0.5,
                height: 0.05,
                width: 0.04,
                quadrature: QuadratureOrder::default(),
            };
            let e0 = reference(kind, true);
            let el = Element::beam(&spec, &e0).unwrap();
            let dim = kind.dimension();
            let (c, s) = (1.1f64.cos(), 1.1f64.sin());
            let per_node = kind.vector_names().len();
            let mut e = e0.clone();
            for (vi, chunk) in e.chunks_mut(dim).enumerate() {
                let (x, y) = (chunk[0], chunk[1]);
                chunk[0] = c * x - s * y;
                chunk[1] = s * x + c * y;
                if vi % per_node == 0 {
                    chunk[0] += 3.0;
                    chunk[1] -= 1.0;
                }
            }
            let mut q = vec![0.0; el.ndof()];
            el.add_elastic(&e, &mut q, None);
            // Unit-strain force scale: E · A.
            let scale = 2.0e11 * 0.05 * 0.04;
            let qmax = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(
                qmax <= 1e-10 * scale,
                "{} {}: |Q| = {qmax:e}",
                kind.name(),
                formulation.name()
            );
        }
    }
}

/// Plates: a large rigid rotation about a skew axis plus a translation gives no strain and
/// no force, for every formulation and material, flat and curved (≤ 1e-10 of E·t·l).
#[test]
fn plate_rigid_motion_gives_zero_force() {
    let rot = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(0.3, -0.5, 0.8)),
        2.1,
    );
    for curved in [false, true] {
        for (name, material) in plate_materials() {
            for formulation in [Formulation::Gcm, Formulation::Ecm, Formulation::Ssm] {
                let Some((el, e0)) = plate_element(formulation, &material, curved) else {
                    continue;
                };
                let mut e = e0.clone();
                for (vi, v) in e.chunks_mut(3).enumerate() {
                    let r = rot * nalgebra::Vector3::new(v[0], v[1], v[2]);
                    v.copy_from_slice(r.as_slice());
                    if vi % 4 == 0 {
                        v[0] += 1.5;
                        v[2] -= 4.0;
                    }
                }
                let mut q = vec![0.0; el.ndof()];
                el.add_elastic(&e, &mut q, None);
                let scale = 1.2e10 * 0.05 * 0.5;
                let qmax = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert!(
                    qmax <= 1e-10 * scale,
                    "{name} {} curved={curved}: |Q| = {qmax:e}",
                    formulation.name()
                );
                let j = el.volume_ratios(&e);
                assert!(
                    j.iter().all(|j| (j - 1.0).abs() < 1e-12),
                    "{name}: J = {j:?}"
                );
            }
        }
    }
}
