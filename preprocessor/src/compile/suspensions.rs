//! `[[suspension]]` → the bodies, joints and spring–dampers of a double-wishbone suspension
//! on both sides of the vehicle, read from a Chrono Vehicle `DoubleWishbone` JSON file
//! (comments allowed: Chrono's files carry `//` notes, so they are read as JSON5).
//!
//! Per side (the right the mirror image y → −y of the file's left side, whose hardpoints
//! and centres of mass are in the suspension frame at `location`):
//! - bodies `NAME-SIDE/spindle`, `/upright`, `/upper-arm`, `/lower-arm` (principal axes
//!   along the world's) and `/tierod` (its axis z along the rod);
//! - revolute joints of each control arm on `chassis` about the line through its two chassis
//!   points; spherical joints of the arms on the upright; the tie rod on a universal joint
//!   (its twist held) on the `steering` body (a locked rack) and spherical on the upright;
//!   the spindle revolute on the upright about y at its centre of mass;
//! - the coil spring (its tabulated tension over the stretch, free length) and the shock
//!   (linear damping) between `chassis` and the lower arm.
//!
//! Also here: a brush tire's own `mass` and `inertia` added to its `[[body]]`.

use super::root;
use icada_formats::model_file::{
    AxisAngleInput, BodyInput, ComponentInput, JointEnd, JointInput, LoadedModel, SpringInput,
    SuspensionInput,
};
use icada_formats::InputError;
use nalgebra::Vector3;
use serde_json::Value;
use std::path::Path;

/// The components a suspension entry may give mass properties for.
const COMPONENTS: [&str; 5] = ["spindle", "upright", "upper_arm", "lower_arm", "tierod"];

/// The model with every `[[suspension]]` generated into bodies, joints and springs and every
/// brush tire's mass on its body; None when there is nothing to expand.
pub(super) fn expand(loaded: &LoadedModel) -> Result<Option<LoadedModel>, InputError> {
    let m = &loaded.model;
    if m.suspensions.is_empty() && m.brush_tires.iter().all(|b| b.mass == 0.0) {
        return Ok(None);
    }
    let mut out = loaded.clone();
    for (i, s) in m.suspensions.iter().enumerate() {
        let at = |k: &str| root("suspension").index(i).key(k);
        if s.kind != "double-wishbone" {
            return Err(loaded.error(
                &at("kind"),
                format!("unknown suspension kind `{}` (double-wishbone)", s.kind),
            ));
        }
        if let Some(k) = s.body.keys().find(|k| !COMPONENTS.contains(&k.as_str())) {
            return Err(loaded.error(
                &at("body").key(k),
                format!("unknown component `{k}` ({})", COMPONENTS.join(", ")),
            ));
        }
        let path = crate::input::relative_to(&loaded.path, &s.data);
        let data = DoubleWishbone::read(&path, s).map_err(|m| loaded.error(&at("data"), m))?;
        for (side, sign) in [("left", 1.0), ("right", -1.0)] {
            data.add_side(s, side, sign, &mut out.model);
        }
    }
    add_brush_tire_masses(loaded, &mut out.model)?;
    Ok(Some(out))
}

/// A brush tire's own mass and inertia on its `[[body]]`.
fn add_brush_tire_masses(
    loaded: &LoadedModel,
    model: &mut icada_formats::model_file::ModelFile,
) -> Result<(), InputError> {
    for (i, t) in loaded.model.brush_tires.iter().enumerate() {
        if t.mass == 0.0 && t.inertia == [0.0; 3] {
            continue;
        }
        let at = |k: &str| root("brush_tire").index(i).key(k);
        if !(t.mass >= 0.0 && t.mass.is_finite() && t.inertia.iter().all(|x| *x >= 0.0)) {
            return Err(loaded.error(
                &at("mass"),
                "mass and inertia must be non-negative".to_string(),
            ));
        }
        let body = model
            .bodies
            .iter_mut()
            .find(|b| b.name == t.body)
            .ok_or_else(|| {
                loaded.error(
                    &at("body"),
                    format!(
                        "a brush tire with a mass needs a [[body]] (or suspension spindle) named `{}`",
                        t.body
                    ),
                )
            })?;
        body.mass += t.mass;
        for k in 0..3 {
            body.inertia[k] += t.inertia[k];
        }
    }
    Ok(())
}

/// One component's mass, centre of mass (suspension frame) and principal moments.
#[derive(Debug, Clone, Copy)]
struct Component {
    mass: f64,
    center: Vector3<f64>,
    inertia: [f64; 3],
}

/// The data of a Chrono DoubleWishbone file (left side, suspension frame).
#[derive(Debug, Clone)]
struct DoubleWishbone {
    spindle: Component,
    upright: Component,
    upper_arm: Component,
    lower_arm: Component,
    tierod: Component,
    upper_front: Vector3<f64>,
    upper_back: Vector3<f64>,
    upper_upright: Vector3<f64>,
    lower_front: Vector3<f64>,
    lower_back: Vector3<f64>,
    lower_upright: Vector3<f64>,
    tierod_chassis: Vector3<f64>,
    tierod_upright: Vector3<f64>,
    spring_chassis: Vector3<f64>,
    spring_arm: Vector3<f64>,
    spring_curve: Vec<[f64; 2]>,
    spring_free_length: f64,
    shock_chassis: Vector3<f64>,
    shock_arm: Vector3<f64>,
    shock_damping: f64,
}

/// Reads values from a parsed data file, naming the file and the key in every error.
struct Data<'a> {
    file: &'a Path,
    root: Value,
}

impl Data<'_> {
    fn get(&self, keys: &[&str]) -> Result<&Value, String> {
        let mut v = &self.root;
        for (n, k) in keys.iter().enumerate() {
            v = v.get(k).ok_or_else(|| {
                format!(
                    "{}: missing `{}`",
                    self.file.display(),
                    keys[..=n].join(".")
                )
            })?;
        }
        Ok(v)
    }

    fn bad(&self, keys: &[&str], what: &str) -> String {
        format!(
            "{}: `{}` must be {what}",
            self.file.display(),
            keys.join(".")
        )
    }

    fn number(&self, keys: &[&str]) -> Result<f64, String> {
        self.get(keys)?
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.bad(keys, "a number"))
    }

    fn positive(&self, keys: &[&str]) -> Result<f64, String> {
        let x = self.number(keys)?;
        (x > 0.0)
            .then_some(x)
            .ok_or_else(|| self.bad(keys, "positive"))
    }

    fn triple(&self, keys: &[&str]) -> Result<[f64; 3], String> {
        let v = self.get(keys)?;
        let a = v
            .as_array()
            .filter(|a| a.len() == 3)
            .ok_or_else(|| self.bad(keys, "three numbers"))?;
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(a) {
            *o = x
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.bad(keys, "three numbers"))?;
        }
        Ok(out)
    }

    fn point(&self, keys: &[&str]) -> Result<Vector3<f64>, String> {
        self.triple(keys).map(Vector3::from)
    }

    fn component(&self, name: &str, moments: &str) -> Result<Component, String> {
        let inertia = self.triple(&[name, moments])?;
        if !inertia.iter().all(|x| *x > 0.0) {
            return Err(self.bad(&[name, moments], "three positive moments"));
        }
        Ok(Component {
            mass: self.positive(&[name, "Mass"])?,
            center: self.point(&[name, "COM"])?,
            inertia,
        })
    }

    fn curve(&self, keys: &[&str]) -> Result<Vec<[f64; 2]>, String> {
        let rows = self
            .get(keys)?
            .as_array()
            .ok_or_else(|| self.bad(keys, "a list of [stretch, force] pairs"))?;
        let mut out = Vec::with_capacity(rows.len());
        for r in rows {
            let pair = r
                .as_array()
                .filter(|p| p.len() == 2)
                .and_then(|p| Some([p[0].as_f64()?, p[1].as_f64()?]))
                .ok_or_else(|| self.bad(keys, "a list of [stretch, force] pairs"))?;
            out.push(pair);
        }
        super::springs::spring_curve(&out)
            .map_err(|m| format!("{}: `{}`: {m}", self.file.display(), keys.join(".")))?;
        Ok(out)
    }
}

impl DoubleWishbone {
    /// Reads and checks `file`, with the entry's mass properties in place of the file's.
    fn read(file: &Path, s: &SuspensionInput) -> Result<DoubleWishbone, String> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let root: Value = json5::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
        let d = Data { file, root };
        let template = d.get(&["Template"])?.as_str().unwrap_or_default();
        if template != "DoubleWishbone" {
            return Err(format!(
                "{}: `Template` is `{template}`, not DoubleWishbone",
                file.display()
            ));
        }
        let spindle_inertia = d.triple(&["Spindle", "Inertia"])?;
        let mut spindle = Component {
            mass: d.positive(&["Spindle", "Mass"])?,
            center: d.point(&["Spindle", "COM"])?,
            inertia: spindle_inertia,
        };
        let mut upright = d.component("Upright", "Moments of Inertia")?;
        let mut upper_arm = d.component("Upper Control Arm", "Moments of Inertia")?;
        let mut lower_arm = d.component("Lower Control Arm", "Moments of Inertia")?;
        let tierod_chassis = d.point(&["Tierod", "Location Chassis"])?;
        let tierod_upright = d.point(&["Tierod", "Location Upright"])?;
        let given = |k: &str| s.body.get(k).copied();
        for (key, c) in [
            ("spindle", &mut spindle),
            ("upright", &mut upright),
            ("upper_arm", &mut upper_arm),
            ("lower_arm", &mut lower_arm),
        ] {
            if let Some(ComponentInput { mass, inertia }) = given(key) {
                c.mass = mass;
                c.inertia = inertia;
            }
        }
        let tierod = match given("tierod") {
            Some(ComponentInput { mass, inertia }) => Component {
                mass,
                center: 0.5 * (tierod_chassis + tierod_upright),
                inertia,
            },
            None => {
                return Err(format!(
                "suspension `{}`: {} has no tie-rod body; give body.tierod = {{ mass, inertia }}",
                s.name,
                file.display()
            ))
            }
        };
        for (key, c) in [
            ("spindle", &spindle),
            ("upright", &upright),
            ("upper_arm", &upper_arm),
            ("lower_arm", &lower_arm),
            ("tierod", &tierod),
        ] {
            if !(c.mass > 0.0 && c.inertia.iter().all(|x| *x > 0.0 && x.is_finite())) {
                return Err(format!(
                    "suspension `{}`: {key} needs a positive mass and moments",
                    s.name
                ));
            }
            let [a, b, m] = c.inertia;
            if a + b < m || b + m < a || m + a < b {
                let source = match (given(key), key) {
                    (Some(_), _) => format!("suspension `{}`: body.{key}.inertia", s.name),
                    (None, "upright") => {
                        format!("{}: `Upright.Moments of Inertia`", file.display())
                    }
                    (None, "upper_arm") => {
                        format!("{}: `Upper Control Arm.Moments of Inertia`", file.display())
                    }
                    (None, "lower_arm") => {
                        format!("{}: `Lower Control Arm.Moments of Inertia`", file.display())
                    }
                    (None, _) => format!("{}: `Spindle.Inertia`", file.display()),
                };
                return Err(format!(
                    "{source} {:?} is not a physical inertia (each moment must be at most the sum of the other two); give body.{key} = {{ mass, inertia }}",
                    c.inertia
                ));
            }
        }
        Ok(DoubleWishbone {
            spindle,
            upright,
            upper_arm,
            lower_arm,
            tierod,
            upper_front: d.point(&["Upper Control Arm", "Location Chassis Front"])?,
            upper_back: d.point(&["Upper Control Arm", "Location Chassis Back"])?,
            upper_upright: d.point(&["Upper Control Arm", "Location Upright"])?,
            lower_front: d.point(&["Lower Control Arm", "Location Chassis Front"])?,
            lower_back: d.point(&["Lower Control Arm", "Location Chassis Back"])?,
            lower_upright: d.point(&["Lower Control Arm", "Location Upright"])?,
            tierod_chassis,
            tierod_upright,
            spring_chassis: d.point(&["Spring", "Location Chassis"])?,
            spring_arm: d.point(&["Spring", "Location Arm"])?,
            spring_curve: d.curve(&["Spring", "Spring Curve Data"])?,
            spring_free_length: match s.spring_free_length {
                Some(l) if l > 0.0 && l.is_finite() => l,
                Some(l) => {
                    return Err(format!(
                        "suspension `{}`: spring_free_length must be positive, got {l}",
                        s.name
                    ))
                }
                None => d.positive(&["Spring", "Free Length"])?,
            },
            shock_chassis: d.point(&["Shock", "Location Chassis"])?,
            shock_arm: d.point(&["Shock", "Location Arm"])?,
            shock_damping: d.positive(&["Shock", "Damping Coefficient"])?,
        })
    }

    /// Appends one side's bodies, joints and springs (`sign` −1 mirrors y).
    fn add_side(
        &self,
        s: &SuspensionInput,
        side: &str,
        sign: f64,
        model: &mut icada_formats::model_file::ModelFile,
    ) {
        let origin = Vector3::from(s.location);
        let place = |p: &Vector3<f64>| origin + Vector3::new(p.x, sign * p.y, p.z);
        let world = |p: &Vector3<f64>| -> [f64; 3] { place(p).into() };
        let prefix = format!("{}-{side}", s.name);
        let name = |part: &str| format!("{prefix}/{part}");
        let body = |part: &str, c: &Component, orientation: Option<AxisAngleInput>| BodyInput {
            name: name(part),
            mass: c.mass,
            inertia: [c.inertia[0], c.inertia[1], c.inertia[2], 0.0, 0.0, 0.0],
            position: world(&c.center),
            orientation,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            visual: Vec::new(),
        };
        let rod = place(&self.tierod_upright) - place(&self.tierod_chassis);
        model.bodies.extend([
            body("spindle", &self.spindle, None),
            body("upright", &self.upright, None),
            body("upper-arm", &self.upper_arm, None),
            body("lower-arm", &self.lower_arm, None),
            body("tierod", &self.tierod, z_along(&rod)),
        ]);
        let named = |n: &str| JointEnd::Named(n.to_string());
        let chassis = named(&s.chassis);
        let steering = s.steering.as_deref().unwrap_or(&s.chassis).to_string();
        let pivot = |front: &Vector3<f64>, back: &Vector3<f64>| {
            (
                0.5 * (place(front) + place(back)),
                place(back) - place(front),
            )
        };
        let (upper_at, upper_axis) = pivot(&self.upper_front, &self.upper_back);
        let (lower_at, lower_axis) = pivot(&self.lower_front, &self.lower_back);
        let (upper, lower, upright, tierod, spindle) = (
            name("upper-arm"),
            name("lower-arm"),
            name("upright"),
            name("tierod"),
            name("spindle"),
        );
        // (joint, kind, parent, child, location, axis)
        let joints = [
            (
                "upper-arm-pivot",
                "revolute",
                &s.chassis,
                &upper,
                upper_at,
                Some(upper_axis),
            ),
            (
                "lower-arm-pivot",
                "revolute",
                &s.chassis,
                &lower,
                lower_at,
                Some(lower_axis),
            ),
            (
                "upper-ball",
                "spherical",
                &upper,
                &upright,
                place(&self.upper_upright),
                None,
            ),
            (
                "lower-ball",
                "spherical",
                &lower,
                &upright,
                place(&self.lower_upright),
                None,
            ),
            // A Hooke joint at the rack: a rod on two ball joints would spin freely about
            // its own axis (no stiffness there, and statics singular).
            (
                "tierod-inner",
                "universal",
                &steering,
                &tierod,
                place(&self.tierod_chassis),
                Some(rod),
            ),
            (
                "tierod-outer",
                "spherical",
                &tierod,
                &upright,
                place(&self.tierod_upright),
                None,
            ),
            (
                "axle",
                "revolute",
                &upright,
                &spindle,
                place(&self.spindle.center),
                Some(Vector3::y()),
            ),
        ];
        model.joints.extend(
            joints
                .into_iter()
                .map(|(label, kind, parent, child, at, axis)| JointInput {
                    name: name(label),
                    kind: kind.to_string(),
                    parent: named(parent),
                    child: named(child),
                    position: Some(at.into()),
                    axis: axis.map(Into::into),
                    gradients: false,
                    motor: None,
                    mimic: None,
                    limits: None,
                }),
        );
        let spring = |label: &str,
                      chassis_point: &Vector3<f64>,
                      arm_point: &Vector3<f64>,
                      curve: Option<Vec<[f64; 2]>>,
                      free_length: Option<f64>,
                      damping: f64| SpringInput {
            name: name(label),
            kind: "linear".to_string(),
            parent: chassis.clone(),
            child: named(&name("lower-arm")),
            parent_point: Some(world(chassis_point)),
            child_point: Some(world(arm_point)),
            position: None,
            axis: None,
            stiffness: 0.0,
            curve,
            damping,
            free_length,
            free_angle: 0.0,
        };
        model.springs.extend([
            spring(
                "spring",
                &self.spring_chassis,
                &self.spring_arm,
                Some(self.spring_curve.clone()),
                Some(self.spring_free_length),
                0.0,
            ),
            spring(
                "shock",
                &self.shock_chassis,
                &self.shock_arm,
                None,
                None,
                self.shock_damping,
            ),
        ]);
    }
}

/// The rotation taking the z axis onto `d` (None when already along it).
fn z_along(d: &Vector3<f64>) -> Option<AxisAngleInput> {
    let d = d.try_normalize(1e-12)?;
    let axis = Vector3::z().cross(&d);
    let angle = Vector3::z().dot(&d).clamp(-1.0, 1.0).acos();
    if axis.norm() < 1e-12 {
        return (angle > 1.0).then_some(AxisAngleInput {
            axis: [1.0, 0.0, 0.0],
            angle_deg: 180.0,
        });
    }
    Some(AxisAngleInput {
        axis: axis.into(),
        angle_deg: angle.to_degrees(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_along_turns_z_onto_the_direction() {
        for d in [
            Vector3::new(0.3, -0.8, 0.1),
            Vector3::new(0.0, 0.0, -2.0),
            Vector3::new(0.0, 0.0, 1.0),
        ] {
            let r = crate::frames::orientation_of(z_along(&d)).unwrap();
            assert!((r * Vector3::z() - d.normalize()).norm() < 1e-12, "{d}");
        }
    }
}
