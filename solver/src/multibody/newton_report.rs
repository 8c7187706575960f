//! Names the worst equation of a Newton residual for reports: the node or body coordinate
//! of a force equation, or the joint (or other owner) of a constraint row; the coarse form
//! (mesh, body, constraint) keys the step halvings by cause.

use super::system::MultibodySystem;

/// The largest entry of a Newton residual: a force equation (unknown, relative value) or a
/// constraint row (row, |Φ|).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Worst {
    Unknown(usize, f64),
    Constraint(usize, f64),
}

/// The worst equation of residual `r` (forces, relative to `scale`) and of the rows' Φ.
pub(super) fn worst_equation(r: &[f64], rows: &[super::joints::Row], scale: f64) -> Worst {
    // The largest magnitude, a non-finite value counting as the largest.
    let largest = |values: &mut dyn Iterator<Item = f64>| {
        values
            .map(|x| {
                if x.is_finite() {
                    x.abs()
                } else {
                    f64::INFINITY
                }
            })
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0))
    };
    let (j, x) = largest(&mut r.iter().copied());
    let (k, phi) = largest(&mut rows.iter().map(|row| row.value));
    if phi > x / scale {
        Worst::Constraint(k, phi)
    } else {
        Worst::Unknown(j, x / scale)
    }
}

/// Names the entity of the worst equation: the node or body coordinate of a force
/// equation, or the joint (or other owner) of a constraint row.
pub(super) fn describe_worst(
    system: &MultibodySystem,
    pat: &super::pattern::SystemPattern,
    worst: &Worst,
) -> String {
    match *worst {
        Worst::Unknown(j, x) => {
            let entity = unknown_entity(system, pat, j, false);
            format!("worst equation: the force on {entity} (relative residual {x:.3e})")
        }
        Worst::Constraint(k, phi) => {
            let owner = constraint_entity(system, k, false);
            format!("worst equation: {owner} (|Φ| = {phi:.3e})")
        }
    }
}

/// The mesh, body or constraint of the worst equation, without its component: the key of
/// [`crate::dynamics::RunProfile::halvings_by_cause`].
pub(super) fn worst_owner(
    system: &MultibodySystem,
    pat: &super::pattern::SystemPattern,
    worst: &Worst,
) -> String {
    match *worst {
        Worst::Unknown(j, _) => unknown_entity(system, pat, j, true),
        Worst::Constraint(k, _) => constraint_entity(system, k, true),
    }
}

/// The node coordinate or body coordinate of unknown `j`; with `coarse`, only the node's
/// mesh (its name up to the last `/`) or the body.
fn unknown_entity(
    system: &MultibodySystem,
    pat: &super::pattern::SystemPattern,
    j: usize,
    coarse: bool,
) -> String {
    let c = pat.coordinate_of[j];
    let s = &system.structural;
    let ns = system.structural_count();
    if c < ns {
        let d = s.dimension;
        s.nodes
            .iter()
            .find(|n| (n.first_coordinate..n.first_coordinate + d * n.vectors.len()).contains(&c))
            .map(|n| {
                if coarse {
                    let mesh = n.name.rsplit_once('/').map_or(n.name.as_str(), |(m, _)| m);
                    return format!("mesh `{mesh}`");
                }
                let local = c - n.first_coordinate;
                let vector = n.vectors.get(local / d).map_or("?", String::as_str);
                format!("node `{}` {vector}[{}]", n.name, local % d)
            })
            .unwrap_or_else(|| format!("structural coordinate {c}"))
    } else {
        (0..system.bodies.len())
            .find(|&b| {
                let f = system.body_first(b);
                (f..f + system.bodies[b].coordinate_count()).contains(&c)
            })
            .map(|b| {
                let name = &system.bodies[b].name;
                if coarse {
                    return format!("body `{name}`");
                }
                let local = c - system.body_first(b);
                let part = match local {
                    0..=2 => format!("R[{local}]"),
                    3..=6 => format!("θ[{}]", local - 3),
                    k => format!("q_f[{}]", k - 7),
                };
                format!("body `{name}` {part}")
            })
            .unwrap_or_else(|| format!("coordinate {c}"))
    }
}

/// The constraint that owns row `k`; with `coarse`, without the row.
fn constraint_entity(system: &MultibodySystem, k: usize, coarse: bool) -> String {
    system
        .constraint_owners()
        .into_iter()
        .find(|(_, _, range)| range.contains(&k))
        .map(|(name, kind, range)| {
            if coarse {
                format!("`{name}` ({kind})")
            } else {
                format!("`{name}` ({kind}) row {}", k - range.start)
            }
        })
        .unwrap_or_else(|| format!("constraint row {k}"))
}
