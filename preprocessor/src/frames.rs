//! Frames and rotations of the input: the rotation of an `orientation = { axis, angle_deg }`
//! and the orthonormal frame that has a given axis as one of its columns (joints about an
//! axis, a wheel's spin axis).

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// The rotation of an `orientation = { axis, angle_deg }` (identity when absent); None for
/// a zero or non-finite axis.
pub(crate) fn orientation_of(
    o: Option<icada_formats::model_file::AxisAngleInput>,
) -> Option<Matrix3<f64>> {
    let Some(o) = o else {
        return Some(Matrix3::identity());
    };
    let axis = Vector3::from(o.axis);
    if axis.norm() == 0.0 || !axis.norm().is_finite() {
        return None;
    }
    Some(
        Rotation3::from_axis_angle(&Unit::new_normalize(axis), o.angle_deg.to_radians())
            .into_inner(),
    )
}

/// The right-handed orthonormal frame whose column `k` is `axis` (normalized): column k + 1
/// (cyclically) is e_{k+1} made orthogonal to it, or e_{k+2} when the axis is within 26° of
/// e_{k+1}; column k + 2 completes the frame. None for a zero axis.
pub fn frame_with_axis(axis: &Vector3<f64>, k: usize) -> Option<Matrix3<f64>> {
    let a = axis.try_normalize(1e-300)?;
    let (next, last) = ((k + 1) % 3, (k + 2) % 3);
    let seed = if a[next].abs() < 0.9 {
        Vector3::ith(next, 1.0)
    } else {
        Vector3::ith(last, 1.0)
    };
    let b = (seed - a * a.dot(&seed)).normalize();
    let c = a.cross(&b);
    let mut frame = Matrix3::zeros();
    frame.set_column(k, &a);
    frame.set_column(next, &b);
    frame.set_column(last, &c);
    Some(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_right_handed_with_the_axis_in_place() {
        for k in 0..3 {
            for axis in [
                Vector3::new(0.3, -1.2, 0.5),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.0, 0.0, 2.0),
            ] {
                let f = frame_with_axis(&axis, k).unwrap();
                assert!((f.transpose() * f - Matrix3::identity()).amax() < 1e-15);
                assert!((f.determinant() - 1.0).abs() < 1e-15);
                assert!((f.column(k) - axis.normalize()).amax() < 1e-15);
            }
        }
        assert!(frame_with_axis(&Vector3::zeros(), 1).is_none());
    }
}
