//! Structural (Kelvin–Voigt) damping of the ANCF elements, σ = D(ε + α ε̇)
//! ([`crate::elements::Element::add_damping`]): the force −Q_d(e, ė) of every element with
//! α > 0 and its tangent c_K ∂Q_d/∂e + c_D ∂Q_d/∂ė through one block per element. Elements
//! are evaluated in parallel chunks and summed in element order (deterministic).

use super::{Block, Context, ForceTerm, State};
use crate::model::ElementRecord;
use crate::multibody::system::MultibodySystem;
use rayon::prelude::*;

fn damped(system: &MultibodySystem) -> impl Iterator<Item = &ElementRecord> {
    system
        .structural
        .elements
        .iter()
        .filter(|r| r.element.structural_damping() > 0.0)
}

/// Q_d of one element and, with `tangent = (c_K, c_D)`, its Newton-matrix block.
fn element_terms(
    rec: &ElementRecord,
    s: &State,
    tangent: Option<(f64, f64)>,
) -> (Vec<f64>, Vec<f64>) {
    let e: Vec<f64> = rec.coordinates.iter().map(|&i| s.q[i]).collect();
    let v: Vec<f64> = rec.coordinates.iter().map(|&i| s.v[i]).collect();
    let n = e.len();
    let mut q = vec![0.0; n];
    let mut k = if tangent.is_some() {
        vec![0.0; n * n]
    } else {
        Vec::new()
    };
    let t = tangent.map(|(c_k, c_d)| (c_k, c_d, k.as_mut_slice()));
    rec.element.add_damping(&e, &v, &mut q, t);
    (q, k)
}

/// Elements evaluated together on the thread pool (their matrices are held until added).
const CHUNK: usize = 64;

/// Calls `each(record, Q_d, block matrix)` for every damped element in element order, the
/// elements evaluated in parallel chunks (small meshes on one thread).
fn for_each_damped(
    system: &MultibodySystem,
    s: &State,
    tangent: Option<(f64, f64)>,
    mut each: impl FnMut(usize, &ElementRecord, Vec<f64>, Vec<f64>),
) {
    let records: Vec<&ElementRecord> = damped(system).collect();
    for (c, chunk) in records.chunks(CHUNK).enumerate() {
        let terms: Vec<(Vec<f64>, Vec<f64>)> = if records.len() > CHUNK / 4 {
            chunk
                .par_iter()
                .map(|r| element_terms(r, s, tangent))
                .collect()
        } else {
            chunk.iter().map(|r| element_terms(r, s, tangent)).collect()
        };
        for (i, (rec, (q, k))) in chunk.iter().zip(terms).enumerate() {
            each(c * CHUNK + i, rec, q, k);
        }
    }
}

/// The structurally damped elements.
#[derive(Debug)]
pub struct StructuralDamping;

impl ForceTerm for StructuralDamping {
    fn name(&self) -> &'static str {
        "structural-damping"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        damped(system).map(|r| r.coordinates.clone()).collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        for_each_damped(cx.system, s, None, |_, rec, q, _| {
            for (&c, f) in rec.coordinates.iter().zip(q) {
                cx.add_force(c, -f, out);
            }
        });
    }

    fn add_tangent(
        &self,
        cx: &Context,
        s: &State,
        blocks: &[Block],
        c_k: f64,
        c_d: f64,
        values: &mut [f64],
    ) {
        if blocks.is_empty() {
            return;
        }
        for_each_damped(cx.system, s, Some((c_k, c_d)), |i, _, _, k| {
            blocks[i].add(&k, &k, 1.0, 0.0, values);
        });
    }
}
