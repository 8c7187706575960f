//! A joint's `limits` → a joint stop ([`icada_solver::multibody::stops`]) on the joint's own
//! frames. Without a given stiffness and damping the stop is a critically damped 50 Hz
//! oscillator on the two ends' reduced inertia about the axis (or mass along it):
//! k = I ω², c = 2 I ω with ω = 2π · 50 Hz and I = I_a I_b / (I_a + I_b) (the ground's is
//! infinite). A body's axial inertia through the joint point x along the unit axis a is
//! aᵀ J_c a + m |(x − c) × a|², J_c the world inertia about its centre of mass c (an FFR body
//! at its undeformed shape: J_O = tr(J₀) 1 − J₀ about its frame origin, moved to c).

use icada_formats::model_file::JointLimitsInput;
use icada_solver::multibody::body::{Body, BodyKind};
use icada_solver::multibody::joints::JointKind;
use icada_solver::multibody::stops::{StopLaw, StopMeasure};
use nalgebra::{Matrix3, Vector3};

/// The default stop's natural frequency (Hz).
const STOP_FREQUENCY: f64 = 50.0;

/// What a joint end is, for the stop's default inertia.
pub(super) enum StopEnd<'a> {
    Ground,
    Body(&'a Body),
    /// An ANCF node: no inertia of its own to scale a stop by.
    Node,
}

/// The stop of a `kind` joint at `position` about or along the unit `axis` between `ends`,
/// or a message for the `limits` key.
pub(super) fn joint_stop(
    limits: &JointLimitsInput,
    kind: JointKind,
    ends: [StopEnd; 2],
    position: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Result<StopLaw, String> {
    let measure = match kind {
        JointKind::Revolute => StopMeasure::Angle,
        JointKind::Prismatic => StopMeasure::Slide,
        other => {
            return Err(format!(
                "only revolute and prismatic joints take limits, not a {} joint",
                other.name()
            ))
        }
    };
    let (lower, upper) = (limits.lower, limits.upper);
    if !(lower.is_finite() && upper.is_finite() && lower < upper) {
        return Err(format!(
            "lower ({lower}) must be below upper ({upper}), both finite"
        ));
    }
    if !(lower <= 0.0 && 0.0 <= upper) {
        return Err(format!(
            "the assembled pose (0) is outside [{lower}, {upper}]: limits are measured from it"
        ));
    }
    if measure == StopMeasure::Angle
        && (lower <= -std::f64::consts::PI || upper >= std::f64::consts::PI)
    {
        return Err(format!(
            "[{lower}, {upper}] rad reaches past ±π: a stop measures the angle within half a turn of the assembled pose"
        ));
    }
    let checked = |value: Option<f64>, what: &str| match value {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            Err(format!("{what} must be finite and non-negative, not {x}"))
        }
        other => Ok(other),
    };
    let stiffness = checked(limits.stiffness, "stiffness")?;
    let damping = checked(limits.damping, "damping")?;
    let (stiffness, damping) = match (stiffness, damping) {
        (Some(k), Some(c)) => (k, c),
        (k, c) => {
            let inertia = reduced_inertia(&ends, measure, position, axis)?;
            let omega = 2.0 * std::f64::consts::PI * STOP_FREQUENCY;
            (
                k.unwrap_or(inertia * omega * omega),
                c.unwrap_or(2.0 * inertia * omega),
            )
        }
    };
    if stiffness == 0.0 {
        return Err("a stop needs a positive stiffness".to_string());
    }
    Ok(StopLaw {
        measure,
        lower,
        upper,
        stiffness,
        damping,
    })
}

/// I_a I_b / (I_a + I_b) of the ends (module doc).
fn reduced_inertia(
    ends: &[StopEnd; 2],
    measure: StopMeasure,
    position: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Result<f64, String> {
    let mut inverse = 0.0;
    for end in ends {
        match end {
            StopEnd::Ground => {}
            StopEnd::Body(body) => inverse += 1.0 / axial_inertia(body, measure, position, axis),
            StopEnd::Node => {
                return Err(
                    "an ANCF-node end has no inertia to scale the stop by: give its stiffness and damping"
                        .to_string(),
                )
            }
        }
    }
    if !(inverse > 0.0 && inverse.is_finite()) {
        return Err(
            "the ends have no inertia about the axis: give the stop's stiffness and damping"
                .to_string(),
        );
    }
    Ok(1.0 / inverse)
}

/// A body's inertia about the axis through `position` (rotation) or its mass (slide).
fn axial_inertia(
    body: &Body,
    measure: StopMeasure,
    position: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> f64 {
    let mass = body.mass();
    if measure == StopMeasure::Slide {
        return mass;
    }
    let a = body.orientation;
    let (centre, about_centre) = match &body.kind {
        BodyKind::Rigid(r) => (body.position, a * r.inertia * a.transpose()),
        BodyKind::Ffr(m) => {
            let c = m.first_moment / mass;
            let j0 = m.second_moment;
            let about_origin = Matrix3::identity() * j0.trace() - j0;
            let shift = Matrix3::identity() * c.norm_squared() - c * c.transpose();
            (
                body.position + a * c,
                a * (about_origin - mass * shift) * a.transpose(),
            )
        }
    };
    let arm = (position - centre).cross(axis);
    axis.dot(&(about_centre * axis)) + mass * arm.norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use icada_solver::multibody::rigid::RigidInertia;

    fn rod() -> Body {
        // 2 kg, 1 m rod along x, centred at (0.5, 0, 0): J_c = m L²/12 about y and z.
        Body {
            name: "rod".into(),
            position: Vector3::new(0.5, 0.0, 0.0),
            orientation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            kind: BodyKind::Rigid(RigidInertia {
                mass: 2.0,
                inertia: Matrix3::from_diagonal(&Vector3::new(1e-4, 2.0 / 12.0, 2.0 / 12.0)),
            }),
        }
    }

    /// A rod hinged at its end to the ground: I = m L²/3, k = I ω², c = 2 I ω.
    #[test]
    fn the_default_stop_is_50_hz_on_the_end_inertia() {
        let limits = JointLimitsInput {
            lower: -0.5,
            upper: 0.5,
            stiffness: None,
            damping: None,
        };
        let body = rod();
        let law = joint_stop(
            &limits,
            JointKind::Revolute,
            [StopEnd::Ground, StopEnd::Body(&body)],
            &Vector3::zeros(),
            &Vector3::y(),
        )
        .unwrap();
        let (inertia, omega) = (2.0 / 3.0, 2.0 * std::f64::consts::PI * 50.0);
        assert!((law.stiffness - inertia * omega * omega).abs() < 1e-9 * law.stiffness);
        assert!((law.damping - 2.0 * inertia * omega).abs() < 1e-9 * law.damping);
        // Two such rods: half the inertia.
        let two = joint_stop(
            &limits,
            JointKind::Revolute,
            [StopEnd::Body(&body), StopEnd::Body(&body)],
            &Vector3::zeros(),
            &Vector3::y(),
        )
        .unwrap();
        assert!((two.stiffness - 0.5 * law.stiffness).abs() < 1e-9 * law.stiffness);
    }

    #[test]
    fn bad_limits_say_why() {
        let body = rod();
        let stop = |lower, upper, kind| {
            let limits = JointLimitsInput {
                lower,
                upper,
                stiffness: None,
                damping: None,
            };
            joint_stop(
                &limits,
                kind,
                [StopEnd::Ground, StopEnd::Body(&body)],
                &Vector3::zeros(),
                &Vector3::y(),
            )
            .unwrap_err()
        };
        assert!(stop(0.5, -0.5, JointKind::Revolute).contains("must be below upper"));
        assert!(stop(0.1, 0.5, JointKind::Revolute).contains("outside [0.1, 0.5]"));
        assert!(stop(-0.5, 3.5, JointKind::Revolute).contains("past ±π"));
        assert!(stop(-0.5, 0.5, JointKind::Spherical).contains("not a spherical joint"));
    }
}
