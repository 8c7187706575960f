//! `[[spring]]` → linear spring-dampers between points and torsional spring-dampers about
//! an axis, between bodies, FFR mesh nodes, ANCF nodes and the ground.

use super::bodies::BodyNames;
use super::joints::{endpoint_world_position, flexible_body, flexible_endpoint};
use super::selection::mesh_nodes;
use super::*;
use crate::frames::frame_with_axis;
use icada_formats::model_file::JointEnd;
use icada_solver::multibody::forces::{ForceElement, ForceKind};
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
        let end = |key: &str,
                   e: &JointEnd,
                   point: Option<[f64; 3]>,
                   frame: &Matrix3<f64>|
         -> Result<(Endpoint, Vector3<f64>), InputError> {
            match e {
                JointEnd::Named(n) if n == "ground" => {
                    let p = point
                        .map(Vector3::from)
                        .ok_or_else(|| err(at(key), "a ground end needs its point".to_string()))?;
                    Ok((
                        Endpoint::Ground {
                            point: p,
                            axes: *frame,
                        },
                        p,
                    ))
                }
                JointEnd::Named(n) => {
                    let b = *names.get(n).ok_or_else(|| {
                        err(at(key), format!("no body named `{n}` (or use \"ground\")"))
                    })?;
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
                    let b = flexible_body(names, system, body, *node)
                        .map_err(|msg| err(at(key), msg))?;
                    let p = point
                        .map(Vector3::from)
                        .unwrap_or_else(|| endpoint_world_position(system, b, *node));
                    Ok((flexible_endpoint(system, b, *node, p, frame), p))
                }
                JointEnd::Node { mesh, node } => {
                    let nodes =
                        mesh_nodes(structure, mesh, node).map_err(|msg| err(at(key), msg))?;
                    if nodes.len() != 1 {
                        return Err(err(
                            at(key),
                            "a spring needs a single ANCF node".to_string(),
                        ));
                    }
                    let first = system.structural.nodes[nodes[0]].first_coordinate;
                    let p =
                        Vector3::from_column_slice(&system.structural.reference[first..first + 3]);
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
        };
        let (kind, i_end, j_end) = match sp.kind.as_str() {
            "linear" => {
                let id = Matrix3::identity();
                let (ie, pi) = end("parent", &sp.parent, sp.parent_point, &id)?;
                let (je, pj) = end("child", &sp.child, sp.child_point, &id)?;
                let free_length = sp.free_length.unwrap_or((pj - pi).norm());
                (
                    ForceKind::Linear {
                        stiffness: sp.stiffness,
                        damping: sp.damping,
                        free_length,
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
        system.force_elements.push(ForceElement {
            name: sp.name.clone(),
            kind,
            i: i_end,
            j: j_end,
        });
    }
    Ok(())
}
