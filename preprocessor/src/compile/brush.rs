//! `[[brush_tire]]` → brush-type rigid tires on wheel bodies ([`icada_solver::brush`],
//! thesis §5.4.2): centre and spin axis given in the world at the initial pose (defaults:
//! the body's position and the axis of its joint), stored in the body frame.

use super::bodies::BodyNames;
use super::*;
use icada_formats::model_file::JointEnd;
use icada_solver::brush::BrushTire;
use icada_solver::multibody::body::BodyKind;
use nalgebra::Vector3;

/// Adds every `[[brush_tire]]` against the grounds named `grounds`.
pub(super) fn add_brush_tires(
    loaded: &LoadedModel,
    names: &BodyNames,
    grounds: &[String],
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    for (i, t) in m.brush_tires.iter().enumerate() {
        let at = |k: &str| root("brush_tire").index(i).key(k);
        let body = *names
            .get(&t.body)
            .ok_or_else(|| err(at("body"), format!("no rigid body named `{}`", t.body)))?;
        let owner = &system.bodies[body];
        if !matches!(owner.kind, BodyKind::Rigid(_)) {
            return Err(err(
                at("body"),
                format!(
                    "`{}` is an FFR body; brush tires go on rigid wheel bodies",
                    t.body
                ),
            ));
        }
        let ground = grounds.iter().position(|g| *g == t.ground).ok_or_else(|| {
            err(
                at("ground"),
                format!(
                    "no [[ground]] named `{}` (known: {})",
                    t.ground,
                    grounds.join(", ")
                ),
            )
        })?;
        for (key, value, positive) in [
            ("radius", t.radius, true),
            ("radial_stiffness", t.radial_stiffness, true),
            ("radial_damping", t.radial_damping, false),
            ("friction", t.friction, false),
            ("slip_stiffness", t.slip_stiffness, false),
        ] {
            let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if !ok {
                let need = if positive { "positive" } else { "non-negative" };
                return Err(err(at(key), format!("must be {need}, got {value}")));
            }
        }
        let positive_or = |key: &str, value: Option<f64>, default: f64| match value {
            None => Ok(default),
            Some(v) if v > 0.0 && v.is_finite() => Ok(v),
            Some(v) => Err(err(at(key), format!("must be positive, got {v}"))),
        };
        let low_speed = positive_or("low_speed", t.low_speed, 0.05)?;
        let stick_length = positive_or(
            "stick_length",
            t.stick_length,
            icada_solver::contact::DEFAULT_STICK_LENGTH,
        )?;
        let axis = match t.axis {
            Some(a) => Vector3::from(a),
            None => {
                let axes: Vec<[f64; 3]> = m
                    .joints
                    .iter()
                    .filter(|j| {
                        [&j.parent, &j.child]
                            .iter()
                            .any(|e| matches!(e, JointEnd::Named(n) if *n == t.body))
                    })
                    .filter_map(|j| j.axis)
                    .collect();
                match axes.as_slice() {
                    [a] => Vector3::from(*a),
                    _ => {
                        return Err(err(
                            at("axis"),
                            format!(
                                "`{}` has {} joints with an axis; give the spin axis",
                                t.body,
                                axes.len()
                            ),
                        ))
                    }
                }
            }
        };
        if !(axis.iter().all(|x| x.is_finite()) && axis.norm() > 1e-12) {
            return Err(err(
                at("axis"),
                "must be a finite, non-zero vector".to_string(),
            ));
        }
        let centre = match t.center {
            Some(c) if c.iter().all(|x| x.is_finite()) => Vector3::from(c),
            Some(_) => return Err(err(at("center"), "must be finite".to_string())),
            None => owner.position,
        };
        let to_body = owner.orientation.transpose();
        system.brush_tires.push(BrushTire {
            name: t.name.clone(),
            body,
            ground,
            centre: to_body * (centre - owner.position),
            axis: to_body * axis.normalize(),
            radius: t.radius,
            radial_stiffness: t.radial_stiffness,
            radial_damping: t.radial_damping,
            friction: t.friction,
            slip_stiffness: t.slip_stiffness,
            low_speed,
            stick_length,
        });
    }
    Ok(())
}
