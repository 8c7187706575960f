//! Brush tires ([`crate::brush`], thesis §5.4.2) as a force term: one 7 × 7 block per tire
//! over its wheel body's coordinates, with the exact dual-number tangent. In statics the
//! slip is the stick law from the wheel's start coordinates.

use super::{Block, Context, ForceTerm, State};
use crate::brush::{BrushContact, BrushRegime, BrushTire};
use crate::contact::ContactSummary;
use crate::multibody::system::{Loading, MultibodySystem};

fn wheel(system: &MultibodySystem, tire: &BrushTire) -> std::ops::Range<usize> {
    let first = system.body_first(tire.body);
    first..first + 7
}

/// Every tire's wheel start coordinates in statics (None in time), from one evaluation of
/// the system's initial state.
fn starts(system: &MultibodySystem, loading: Loading) -> Option<Vec<[f64; 7]>> {
    matches!(loading, Loading::Static(_)).then(|| {
        let q0 = system.initial_state().0;
        system
            .brush_tires
            .iter()
            .map(|tire| {
                let mut s = [0.0; 7];
                s.copy_from_slice(&q0[wheel(system, tire)]);
                s
            })
            .collect()
    })
}

fn regime(starts: &Option<Vec<[f64; 7]>>, k: usize) -> BrushRegime<'_> {
    match starts {
        None => BrushRegime::Dynamic,
        Some(s) => BrushRegime::Static { start: &s[k] },
    }
}

/// The contact of tire `k` at (q, q̇) with the statics starts `starts`.
fn contact_of(
    system: &MultibodySystem,
    k: usize,
    q: &[f64],
    v: &[f64],
    starts: &Option<Vec<[f64; 7]>>,
) -> Option<BrushContact> {
    let tire = &system.brush_tires[k];
    let range = wheel(system, tire);
    tire.contact(
        &system.grounds[tire.ground],
        &q[range.clone()],
        &v[range],
        regime(starts, k),
    )
}

/// The contact of tire `k` at (q, q̇) under `loading`.
pub fn tire_contact(
    system: &MultibodySystem,
    k: usize,
    q: &[f64],
    v: &[f64],
    loading: Loading,
) -> Option<BrushContact> {
    contact_of(system, k, q, v, &starts(system, loading))
}

/// What each brush tire carries, as a one-point contact set.
pub fn summaries(
    system: &MultibodySystem,
    q: &[f64],
    v: &[f64],
    loading: Loading,
) -> Vec<ContactSummary> {
    let starts = starts(system, loading);
    (0..system.brush_tires.len())
        .map(|k| {
            let contact = contact_of(system, k, q, v, &starts);
            let mut out = ContactSummary {
                name: system.brush_tires[k].name.clone(),
                points_in_contact: 0,
                normal_force: 0.0,
                friction_force: 0.0,
                total_force: [0.0; 3],
                patch_centre: None,
                max_point_force: 0.0,
                max_penetration: 0.0,
                points: Vec::new(),
            };
            if let Some(c) = contact {
                let ground = &system.grounds[system.brush_tires[k].ground];
                let normal = ground.closest(&c.point).normal;
                let p = [c.point[0], c.point[1], c.point[2]];
                out.points_in_contact = 1;
                out.normal_force = c.normal_force;
                out.friction_force = (c.world_force - c.normal_force * normal).norm();
                out.total_force = [c.world_force[0], c.world_force[1], c.world_force[2]];
                out.patch_centre = Some(p);
                out.max_point_force = c.normal_force;
                out.max_penetration = c.deflection;
                out.points.push((p, c.normal_force));
            }
            out
        })
        .collect()
}

/// The brush tires.
#[derive(Debug)]
pub struct BrushTires;

impl ForceTerm for BrushTires {
    fn name(&self) -> &'static str {
        "brush-tires"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        system
            .brush_tires
            .iter()
            .map(|t| wheel(system, t).collect())
            .collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        let starts = starts(cx.system, s.loading);
        for (k, tire) in cx.system.brush_tires.iter().enumerate() {
            if let Some(c) = contact_of(cx.system, k, s.q, s.v, &starts) {
                for (coord, f) in wheel(cx.system, tire).zip(c.force) {
                    cx.add_force(coord, f, out);
                }
            }
        }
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
        let system = cx.system;
        let starts = starts(system, s.loading);
        for (k, (tire, block)) in system.brush_tires.iter().zip(blocks).enumerate() {
            let range = wheel(system, tire);
            let t = tire.tangent(
                &system.grounds[tire.ground],
                &s.q[range.clone()],
                &s.v[range],
                regime(&starts, k),
            );
            block.add(&t.stiffness, &t.damping, c_k, c_d, values);
        }
    }
}
