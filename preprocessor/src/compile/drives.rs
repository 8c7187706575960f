//! `[[drive]]` → driving torques about the axes of revolute and cylindrical joints (the
//! assembly's own or its URDF's), with their time histories.

use super::*;
use icada_solver::multibody::drives::Drive;
use icada_solver::multibody::joints::JointKind;
use icada_solver::time_function::TimeFunction;

/// Adds every `[[drive]]` on the joints compiled before it.
pub(super) fn add_drives(
    loaded: &LoadedModel,
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    for (i, d) in m.drives.iter().enumerate() {
        let at = |k: &str| root("drive").index(i).key(k);
        if m.drives[..i].iter().any(|o| o.name == d.name) {
            return Err(err(
                at("name"),
                format!("duplicate drive name `{}`", d.name),
            ));
        }
        if !d.torque.is_finite() {
            return Err(err(
                at("torque"),
                format!("must be finite, got {}", d.torque),
            ));
        }
        let Some(joint) = system.joints.iter().find(|j| j.name == d.joint) else {
            let mut known: Vec<&str> = system
                .joints
                .iter()
                .filter(|j| matches!(j.kind, JointKind::Revolute | JointKind::Cylindrical))
                .map(|j| j.name.as_str())
                .collect();
            known.truncate(8);
            return Err(err(
                at("joint"),
                format!(
                    "no joint named `{}` (revolute and cylindrical joints: {})",
                    d.joint,
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            ));
        };
        match joint.kind {
            JointKind::Revolute | JointKind::Cylindrical => {}
            JointKind::Motor => {
                return Err(err(
                    at("joint"),
                    format!("joint `{}` is a motor: it prescribes its angle, so a torque on it does nothing; make it revolute", d.joint),
                ))
            }
            other => {
                return Err(err(
                    at("joint"),
                    format!(
                        "joint `{}` is {}: a drive turns a revolute or cylindrical joint",
                        d.joint,
                        other.name()
                    ),
                ))
            }
        }
        let function = match &d.time {
            None => TimeFunction::Constant,
            Some(t) => time_function_of(t).map_err(|msg| err(at("time"), msg))?,
        };
        let drive = Drive {
            name: d.name.clone(),
            joint: d.joint.clone(),
            torque: d.torque,
            function,
            i: joint.i.clone(),
            j: joint.j.clone(),
        };
        system.drives.push(drive);
    }
    Ok(())
}
