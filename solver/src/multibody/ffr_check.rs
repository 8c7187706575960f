//! A reduced FFR body read from a package is checked before it is used: every invariant,
//! modal matrix, node shape and stress recovery has the size its N modes give (N from
//! K_ff), every index into the body's nodes and stress recoveries is in range, and every
//! number is finite. An edited package that breaks one of these is refused at decoding with
//! what is wrong, instead of failing inside the solver.

use super::ffr::{ElementStress, ModalBody, ModalNode, ModalProbe};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Deserialize;

/// Why a reduced FFR body is inconsistent.
#[derive(Debug, thiserror::Error)]
pub enum ModalBodyError {
    #[error("FFR body: {what} is {got}; its {modes} modes need {expected}")]
    Size {
        what: String,
        modes: usize,
        expected: String,
        got: String,
    },
    #[error("FFR body: {what} refers to {kind} {index} of {count}")]
    Index {
        what: String,
        kind: &'static str,
        index: usize,
        count: usize,
    },
    #[error("FFR body: {what} is not a finite number")]
    NotFinite { what: String },
    #[error("FFR body: mass {0} is not positive")]
    Mass(f64),
}

/// [`ModalBody`] as it is stored, before it is checked.
#[derive(Debug, Deserialize)]
pub struct ModalBodyData {
    mass: f64,
    first_moment: Vector3<f64>,
    second_moment: Matrix3<f64>,
    #[serde(with = "crate::dense_serde::matrix")]
    s_bar: DMatrix<f64>,
    #[serde(with = "crate::dense_serde::matrices")]
    s_kl: Vec<DMatrix<f64>>,
    i_kl: Vec<DVector<f64>>,
    #[serde(with = "crate::dense_serde::matrix")]
    stiffness: DMatrix<f64>,
    #[serde(with = "crate::dense_serde::matrix")]
    damping: DMatrix<f64>,
    frequencies: Vec<f64>,
    nodes: Vec<ModalNode>,
    stresses: Vec<ElementStress>,
    #[serde(default)]
    probes: Vec<ModalProbe>,
}

fn shape(rows: usize, cols: usize) -> String {
    format!("{rows} × {cols}")
}

struct Checker {
    modes: usize,
}

impl Checker {
    fn matrix(&self, what: &str, m: &DMatrix<f64>, rows: usize) -> Result<(), ModalBodyError> {
        if m.nrows() != rows || m.ncols() != self.modes {
            return Err(ModalBodyError::Size {
                what: what.to_string(),
                modes: self.modes,
                expected: shape(rows, self.modes),
                got: shape(m.nrows(), m.ncols()),
            });
        }
        finite(what, m.as_slice())
    }

    fn vector(&self, what: &str, v: &DVector<f64>) -> Result<(), ModalBodyError> {
        if v.len() != self.modes {
            return Err(ModalBodyError::Size {
                what: what.to_string(),
                modes: self.modes,
                expected: format!("length {}", self.modes),
                got: format!("length {}", v.len()),
            });
        }
        finite(what, v.as_slice())
    }

    fn count<T>(&self, what: &str, items: &[T], expected: usize) -> Result<(), ModalBodyError> {
        if items.len() == expected {
            return Ok(());
        }
        Err(ModalBodyError::Size {
            what: what.to_string(),
            modes: self.modes,
            expected: format!("{expected} of them"),
            got: items.len().to_string(),
        })
    }
}

fn finite(what: &str, values: &[f64]) -> Result<(), ModalBodyError> {
    match values.iter().all(|v| v.is_finite()) {
        true => Ok(()),
        false => Err(ModalBodyError::NotFinite {
            what: what.to_string(),
        }),
    }
}

fn index(
    what: impl FnOnce() -> String,
    kind: &'static str,
    index: usize,
    count: usize,
) -> Result<(), ModalBodyError> {
    match index < count {
        true => Ok(()),
        false => Err(ModalBodyError::Index {
            what: what(),
            kind,
            index,
            count,
        }),
    }
}

impl TryFrom<ModalBodyData> for ModalBody {
    type Error = ModalBodyError;

    fn try_from(d: ModalBodyData) -> Result<Self, ModalBodyError> {
        let c = Checker {
            modes: d.stiffness.ncols(),
        };
        if !(d.mass.is_finite() && d.mass > 0.0) {
            return Err(ModalBodyError::Mass(d.mass));
        }
        finite("first moment", d.first_moment.as_slice())?;
        finite("second moment", d.second_moment.as_slice())?;
        c.matrix("K_ff", &d.stiffness, c.modes)?;
        c.matrix("D_ff", &d.damping, c.modes)?;
        c.matrix("S̄", &d.s_bar, 3)?;
        c.count("S̄_kl", &d.s_kl, 9)?;
        c.count("Ī_kl", &d.i_kl, 9)?;
        for (k, (s, i)) in d.s_kl.iter().zip(&d.i_kl).enumerate() {
            c.matrix(&format!("S̄_kl[{k}]"), s, c.modes)?;
            c.vector(&format!("Ī_kl[{k}]"), i)?;
        }
        c.count("the frequency list", &d.frequencies, c.modes)?;
        for n in &d.nodes {
            finite(
                &format!("node `{}` position", n.name),
                n.position.as_slice(),
            )?;
            c.matrix(&format!("node `{}` Φ_t", n.name), &n.translation, 3)?;
            c.matrix(&format!("node `{}` Φ_r", n.name), &n.rotation, 3)?;
        }
        for e in &d.stresses {
            for node in e.nodes {
                index(
                    || format!("element `{}`", e.name),
                    "node",
                    node,
                    d.nodes.len(),
                )?;
            }
            c.vector(&format!("element `{}` axial stress", e.name), &e.axial)?;
            for m in e.moments.iter().flatten() {
                c.vector(&format!("element `{}` bending moment", e.name), m)?;
            }
        }
        for p in &d.probes {
            index(
                || format!("probe `{}`", p.name),
                "node",
                p.node,
                d.nodes.len(),
            )?;
            for &e in &p.elements {
                index(
                    || format!("probe `{}`", p.name),
                    "element",
                    e,
                    d.stresses.len(),
                )?;
            }
        }
        Ok(ModalBody {
            mass: d.mass,
            first_moment: d.first_moment,
            second_moment: d.second_moment,
            s_bar: d.s_bar,
            s_kl: d.s_kl,
            i_kl: d.i_kl,
            stiffness: d.stiffness,
            damping: d.damping,
            frequencies: d.frequencies,
            nodes: d.nodes,
            stresses: d.stresses,
            probes: d.probes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::ffr::tests::point_cloud;

    fn round_trip(b: &ModalBody) -> Result<ModalBody, String> {
        let (bytes, _) = icada_formats::package::encode(b).map_err(|e| e.to_string())?;
        let path = std::path::Path::new("edited.icpkg");
        icada_formats::package::decode::<ModalBody>(path, &bytes)
            .map(|(b, _)| b)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn a_consistent_body_reads_back_equal() {
        let (b, _) = point_cloud(3);
        assert_eq!(round_trip(&b).unwrap(), b);
    }

    #[test]
    fn sizes_that_disagree_with_the_mode_count_are_refused() {
        let (mut b, _) = point_cloud(3);
        b.s_bar = DMatrix::zeros(3, 4);
        let err = round_trip(&b).unwrap_err();
        assert!(err.contains("S̄ is 3 × 4; its 3 modes need 3 × 3"), "{err}");
        let (mut b, _) = point_cloud(3);
        b.i_kl.pop();
        let err = round_trip(&b).unwrap_err();
        assert!(
            err.contains("Ī_kl is 8; its 3 modes need 9 of them"),
            "{err}"
        );
    }

    #[test]
    fn indices_out_of_range_and_non_finite_numbers_are_refused() {
        let (mut b, _) = point_cloud(2);
        b.probes.push(ModalProbe {
            name: "P".into(),
            node: 0,
            elements: vec![],
        });
        let err = round_trip(&b).unwrap_err();
        assert!(err.contains("probe `P` refers to node 0 of 0"), "{err}");
        let (mut b, _) = point_cloud(2);
        b.damping[(1, 0)] = f64::NAN;
        let err = round_trip(&b).unwrap_err();
        assert!(err.contains("D_ff is not a finite number"), "{err}");
    }
}
