//! `[[spring]]` → linear spring-dampers between points and torsional spring-dampers about
//! an axis, between bodies, FFR mesh nodes, ANCF nodes and the ground.

use super::bodies::BodyNames;
use super::joints::{endpoint_world_position, flexible_body, flexible_endpoint};
use super::selection::mesh_nodes;
use super::*;
use crate::frames::frame_with_axis;
use icada_formats::model_file::JointEnd;
use icada_solver::multibody::forces::{ForceElement, ForceKind, SpringCurve};
use icada_solver::multibody::joints::Endpoint;
use nalgebra::{Matrix3, Vector3};

/// Adds every `[[spring]]`.
pub(super) fn add_springs(
    loaded: &LoadedModel,
    structure: &Structure,
    names: &BodyNames,
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    for (i, sp) in m.springs.iter().enumerate() {
        let at = |k: &str| root("spring").index(i).key(k);
        if !(sp.stiffness >= 0.0
            && sp.stiffness.is_finite()
            && sp.damping >= 0.0
            && sp.damping.is_finite())
        {
            return Err(err(
                root("spring").index(i),
                "stiffness and damping must be non-negative".to_string(),
            ));
        }
        let ends = Ends {
            loaded,
            structure,
            names,
            system,
        };
        let end = |key: &str, e: &JointEnd, point: Option<[f64; 3]>, frame: &Matrix3<f64>| {
            force_end(&ends, at(key), e, point, frame)
        };
        let (kind, i_end, j_end) = match sp.kind.as_str() {
            "linear" => {
                let id = Matrix3::identity();
                let (ie, pi) = end("parent", &sp.parent, sp.parent_point, &id)?;
                let (je, pj) = end("child", &sp.child, sp.child_point, &id)?;
                let free_length = sp.free_length.unwrap_or((pj - pi).norm());
                let curve = match &sp.curve {
                    None => None,
                    Some(points) => {
                        if sp.stiffness != 0.0 {
                            return Err(err(
                                at("stiffness"),
                                "give a stiffness or a curve, not both".to_string(),
                            ));
                        }
                        Some(spring_curve(points).map_err(|m| err(at("curve"), m))?)
                    }
                };
                (
                    ForceKind::Linear {
                        stiffness: sp.stiffness,
                        damping: sp.damping,
                        free_length,
                        curve,
                    },
                    ie,
                    je,
                )
            }
            "torsional" => {
                let axis = sp.axis.map(Vector3::from).ok_or_else(|| {
                    err(at("axis"), "a torsional spring needs an axis".to_string())
                })?;
                let frame = frame_with_axis(&axis, 2)
                    .ok_or_else(|| err(at("axis"), "must be a non-zero vector".to_string()))?;
                let position = sp.position.ok_or_else(|| {
                    err(
                        at("position"),
                        "a torsional spring needs its position".to_string(),
                    )
                })?;
                if matches!(sp.parent, JointEnd::Node { .. })
                    || matches!(sp.child, JointEnd::Node { .. })
                {
                    return Err(err(
                        at("kind"),
                        "torsional springs connect bodies, FFR mesh nodes or the ground"
                            .to_string(),
                    ));
                }
                let (ie, _) = end("parent", &sp.parent, Some(position), &frame)?;
                let (je, _) = end("child", &sp.child, Some(position), &frame)?;
                (
                    ForceKind::Torsional {
                        stiffness: sp.stiffness,
                        damping: sp.damping,
                        angle0: sp.free_angle,
                    },
                    ie,
                    je,
                )
            }
            other => {
                return Err(err(
                    at("kind"),
                    format!("unknown spring kind `{other}` (linear, torsional)"),
                ))
            }
        };
        system
            .force_elements
            .push(ForceElement::new(sp.name.clone(), kind, i_end, j_end));
    }
    Ok(())
}

/// A checked spring curve: at least two finite points, stretches strictly increasing and
/// tensions non-decreasing (a spring that does not push back harder when compressed more
/// has no unique equilibrium).
pub(crate) fn spring_curve(points: &[[f64; 2]]) -> Result<SpringCurve, String> {
    if points.len() < 2 {
        return Err(format!(
            "needs at least two [stretch, tension] points, got {}",
            points.len()
        ));
    }
    if let Some(k) = points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(format!("point {k} is not finite"));
    }
    for (k, w) in points.windows(2).enumerate() {
        if w[1][0] <= w[0][0] {
            return Err(format!(
                "stretches must increase: point {} ({}) follows {} ({})",
                k + 1,
                w[1][0],
                k,
                w[0][0]
            ));
        }
        if w[1][1] < w[0][1] {
            return Err(format!(
                "the curve is not monotonic: tension falls from {} to {} between points {k} and {}",
                w[0][1],
                w[1][1],
                k + 1
            ));
        }
    }
    Ok(SpringCurve {
        points: points.to_vec(),
    })
}

/// Adds every `[[bushing]]`: the frame at `position` (default the child's point) with the
/// `orientation`'s axes on both ends.
pub(super) fn add_bushings(
    loaded: &LoadedModel,
    structure: &Structure,
    names: &BodyNames,
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    for (i, b) in loaded.model.bushings.iter().enumerate() {
        let at = |k: &str| root("bushing").index(i).key(k);
        let values = [
            b.stiffness,
            b.rotational_stiffness,
            b.damping,
            b.rotational_damping,
        ];
        if values
            .iter()
            .flatten()
            .any(|x| !(x.is_finite() && *x >= 0.0))
        {
            return Err(loaded.error(
                &root("bushing").index(i),
                format!(
                    "bushing `{}`: stiffness and damping must be non-negative",
                    b.name
                ),
            ));
        }
        let frame = crate::frames::orientation_of(b.orientation).ok_or_else(|| {
            loaded.error(
                &at("orientation").key("axis"),
                "must be a non-zero vector".to_string(),
            )
        })?;
        let ends = Ends {
            loaded,
            structure,
            names,
            system,
        };
        for (key, e) in [("parent", &b.parent), ("child", &b.child)] {
            if matches!(e, JointEnd::Node { .. }) {
                return Err(loaded.error(
                    &at(key),
                    "a bushing joins bodies, FFR mesh nodes or the ground (ANCF nodes have no frame)".to_string(),
                ));
            }
        }
        let position = match b.position {
            Some(p) => p,
            None => force_end(&ends, at("child"), &b.child, None, &frame)?
                .1
                .into(),
        };
        let (i_end, _) = force_end(&ends, at("parent"), &b.parent, Some(position), &frame)?;
        let (j_end, _) = force_end(&ends, at("child"), &b.child, Some(position), &frame)?;
        let six = |a: [f64; 3], r: [f64; 3]| [a[0], a[1], a[2], r[0], r[1], r[2]];
        system.force_elements.push(ForceElement::new(
            b.name.clone(),
            ForceKind::Bushing {
                stiffness: six(b.stiffness, b.rotational_stiffness),
                damping: six(b.damping, b.rotational_damping),
            },
            i_end,
            j_end,
        ));
    }
    Ok(())
}

/// What force-element ends are resolved against.
struct Ends<'a> {
    loaded: &'a LoadedModel,
    structure: &'a Structure,
    names: &'a BodyNames,
    system: &'a MultibodySystem,
}

/// A spring's or bushing's end `e` (input at `path`) at `point` (world, initial; default
/// the body centre or node) with world axes `frame`: the endpoint and its world position.
fn force_end(
    ends: &Ends,
    path: KeyPath,
    e: &JointEnd,
    point: Option<[f64; 3]>,
    frame: &Matrix3<f64>,
) -> Result<(Endpoint, Vector3<f64>), InputError> {
    let Ends {
        loaded,
        structure,
        names,
        system,
    } = ends;
    let err = |msg: String| loaded.error(&path, msg);
    match e {
        JointEnd::Named(n) if n == "ground" => {
            let p = point
                .map(Vector3::from)
                .ok_or_else(|| err("a ground end needs its point".to_string()))?;
            Ok((
                Endpoint::Ground {
                    point: p,
                    axes: *frame,
                },
                p,
            ))
        }
        JointEnd::Named(n) => {
            let b = *names
                .get(n)
                .ok_or_else(|| err(format!("no body named `{n}` (or use \"ground\")")))?;
            let body = &system.bodies[b];
            let p = point.map(Vector3::from).unwrap_or(body.position);
            let a = body.orientation.transpose();
            Ok((
                Endpoint::Body {
                    body: b,
                    first: system.body_first(b),
                    point: a * (p - body.position),
                    axes: a * frame,
                },
                p,
            ))
        }
        JointEnd::FlexibleNode { body, node } => {
            let (b, node) = flexible_body(names, system, body, node).map_err(&err)?;
            let p = point
                .map(Vector3::from)
                .unwrap_or_else(|| endpoint_world_position(system, b, node));
            Ok((flexible_endpoint(system, b, node, p, frame), p))
        }
        JointEnd::Node { mesh, node } => {
            let nodes = mesh_nodes(structure, mesh, node).map_err(&err)?;
            if nodes.len() != 1 {
                return Err(err("a spring needs a single ANCF node".to_string()));
            }
            let first = system.structural.nodes[nodes[0]].first_coordinate;
            let p = Vector3::from_column_slice(&system.structural.reference[first..first + 3]);
            Ok((
                Endpoint::Node {
                    node: nodes[0],
                    first,
                    frame: None,
                },
                p,
            ))
        }
    }
}
