//! Property tests (proptest, issue 18): every element kind and formulation is
//! frame-indifferent (its strain energy unchanged and its internal force turned by R under a
//! rigid motion r → R r + c of a deformed state), its tangent is the derivative of its force,
//! and symmetric except for SSM; the reduced mass matrix Bᵀ M B of random
//! plate meshes is symmetric positive definite; the elimination p = B q of random
//! tire–rim rings satisfies C_p B = 0.

mod common;

use icada_preprocessor::overrides::Overrides;
use icada_solver::elements::{Element, Formulation};
use nalgebra::{DMatrix, Rotation3};
use proptest::prelude::*;

/// The first element of a sample built with `formulation` (None: the sample's own).
fn element_of(sample: &str, formulation: Option<Formulation>) -> Element {
    let overrides = Overrides {
        formulation,
        ..Overrides::default()
    };
    common::build_sample_with(sample, &overrides)
        .structure()
        .elements[0]
        .element
        .clone()
}

/// The elements the property runs over: every kind with each of its formulations, and each
/// material law (built once).
fn elements() -> &'static [(String, Element)] {
    static ELEMENTS: std::sync::OnceLock<Vec<(String, Element)>> = std::sync::OnceLock::new();
    ELEMENTS.get_or_init(all_elements)
}

fn all_elements() -> Vec<(String, Element)> {
    let mut out = Vec::new();
    for sample in [
        "slender_cantilever.toml",
        "beam3d_cantilever.toml",
        "plate_strip.toml",
    ] {
        let kind = element_of(sample, None).kind();
        for &f in kind.formulations() {
            out.push((
                format!("{sample} {}", f.name()),
                element_of(sample, Some(f)),
            ));
        }
    }
    for sample in [
        "plate_strip_laminate.toml",
        "plate_ring_rubber.toml",
        "cable_cantilever.toml",
    ] {
        out.push((sample.to_string(), element_of(sample, None)));
    }
    out
}

/// e mapped by the rigid motion: each nodal vector turned by R, positions also moved by c.
fn moved(element: &Element, e: &[f64], r: &DMatrix<f64>, c: &[f64]) -> Vec<f64> {
    let d = element.kind().dimension();
    let per_node = element.kind().vector_names().len();
    let mut out = e.to_vec();
    for (k, block) in e.chunks(d).enumerate() {
        let turned = r * nalgebra::DVector::from_column_slice(block);
        for a in 0..d {
            out[k * d + a] = turned[a] + if k % per_node == 0 { c[a] } else { 0.0 };
        }
    }
    out
}

/// Internal force and tangent (row-major) at e.
fn force_and_tangent(element: &Element, e: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = element.ndof();
    let (mut q, mut k) = (vec![0.0; n], vec![0.0; n * n]);
    element.add_elastic(e, &mut q, Some(&mut k));
    (q, k)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn elements_are_frame_indifferent_with_symmetric_tangents(
        angles in prop::array::uniform3(-3.1f64..3.1),
        shift in prop::array::uniform3(-2.0f64..2.0),
        seed in 0u64..1_000_000,
    ) {
        for (sample, element) in elements() {
            let d = element.kind().dimension();
            let r3 = Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
            let r = if d == 3 {
                DMatrix::from_fn(3, 3, |i, j| r3[(i, j)])
            } else {
                let (s, c) = angles[2].sin_cos();
                DMatrix::from_row_slice(2, 2, &[c, -s, s, c])
            };
            // A deformed state: the reference plus a smooth pseudo-random 1 % perturbation.
            let e0 = element.reference();
            let size = norm(e0) / (e0.len() as f64).sqrt();
            let e: Vec<f64> = e0
                .iter()
                .enumerate()
                .map(|(i, x)| x + 0.01 * size * ((i as f64 + 1.0) * (seed as f64 * 1e-3 + 0.37)).sin())
                .collect();
            let em = moved(element, &e, &r, &shift);
            if let (Some(u), Some(um)) = (element.strain_energy(&e), element.strain_energy(&em)) {
                prop_assert!((u - um).abs() <= 1e-8 * u.abs().max(1e-12), "{sample}: U {u} vs {um}");
            }
            let (q, k) = force_and_tangent(element, &e);
            let (qm, _) = force_and_tangent(element, &em);
            let turned = moved(element, &q, &r, &vec![0.0; d]);
            let diff: Vec<f64> = turned.iter().zip(&qm).map(|(a, b)| a - b).collect();
            prop_assert!(norm(&diff) <= 1e-7 * norm(&q).max(1e-12), "{sample}: |R Q − Q(Re + c)| {} of {}", norm(&diff), norm(&q));
            let n = element.ndof();
            let mut asym: f64 = 0.0;
            let mut kmax: f64 = 0.0;
            for i in 0..n {
                for j in 0..n {
                    asym = asym.max((k[i * n + j] - k[j * n + i]).abs());
                    kmax = kmax.max(k[i * n + j].abs());
                }
            }
            // The tangent is the derivative of the force (central differences).
            let mut worst: f64 = 0.0;
            for j in 0..n {
                let h = 1e-6 * size.max(1e-3);
                let (mut ep, mut en) = (e.clone(), e.clone());
                ep[j] += h;
                en[j] -= h;
                let (qp, _) = force_and_tangent(element, &ep);
                let (qn, _) = force_and_tangent(element, &en);
                for i in 0..n {
                    let fd = (qp[i] - qn[i]) / (2.0 * h);
                    worst = worst.max((fd - k[i * n + j]).abs());
                }
            }
            prop_assert!(worst <= 1e-7 * kmax, "{sample}: tangent vs differences {worst} of {kmax}");
            // Symmetric (the force is the gradient of the strain energy) for every
            // formulation but SSM, whose tangent is the exact derivative of its force (above)
            // and yet not symmetric: its force is not the gradient of one potential
            // (asymmetry up to 2.6e-6 of the largest entry measured at 1 % deformation).
            if !matches!(element.formulation(), Formulation::Ssm | Formulation::SsmLocal) {
                prop_assert!(asym <= 1e-12 * kmax, "{sample}: tangent asymmetry {asym} of {kmax}");
            }
        }
    }

    #[test]
    fn reduced_mass_of_random_plate_meshes_is_symmetric_positive_definite(
        n in 1i64..6,
        m in 1i64..5,
    ) {
        let path = common::sample("plate_flat.toml");
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("mesh = [5, 3]", &format!("mesh = [{n}, {m}]"));
        let built = common::build_text(&path, &text);
        let s = built.structure();
        let asm = icada_solver::assembly::Assembler::new(s);
        let values = asm.mass_values(s);
        let f = asm.free_count();
        let mut mass = DMatrix::<f64>::zeros(f, f);
        for (&(i, j), v) in asm.slots().iter().zip(&values) {
            mass[(i, j)] += v;
        }
        let asym = (&mass - mass.transpose()).amax();
        prop_assert!(asym <= 1e-12 * mass.amax(), "asymmetry {asym}");
        prop_assert!(mass.cholesky().is_some(), "not positive definite at [{n}, {m}]");
    }

    #[test]
    fn elimination_of_random_tire_rim_rings_satisfies_cp_b_zero(
        around in 3i64..16,
        across in 1i64..4,
    ) {
        let path = common::sample("tire_rim_ring.toml");
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("mesh = [12, 2]", &format!("mesh = [{around}, {across}]"));
        let built = common::build_text(&path, &text);
        let s = built.structure();
        prop_assert!(!s.linear_rows.is_empty());
        let worst = icada_preprocessor::elimination::max_cb(&s.linear_rows, &s.reduction, &s.fixed);
        prop_assert!(worst <= 1e-12, "|C_p B| = {worst} at [{around}, {across}]");
    }
}
