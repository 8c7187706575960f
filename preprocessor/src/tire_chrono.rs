//! Chrono `ANCFTire` JSON files (profile points, rim radius, elements around, and the bead,
//! sidewall and tread layups of orthotropic plies) read into icada's tire input. Chrono's
//! data files are read, never its code. The project's own.

use crate::nurbs::select_columns;
use icada_solver::elements::{Layer, Orthotropic};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// A Chrono `ANCFTire` JSON file's geometry and layup.
pub(crate) struct ChronoTire {
    pub rim_radius: f64,
    pub around: usize,
    /// (name, elements, layers).
    pub sections: Vec<(String, usize, Vec<Layer>)>,
    pub profile: Vec<Vector3<f64>>,
}

pub(crate) fn read_chrono(path: &Path) -> Result<ChronoTire, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("not JSON: {e}"))?;
    let num = |v: &serde_json::Value, key: &str| -> Result<f64, String> {
        v.get(key)
            .and_then(|x| x.as_f64())
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("missing number `{key}`"))
    };
    let list = |v: &serde_json::Value, key: &str| -> Result<Vec<f64>, String> {
        v.get(key)
            .and_then(|x| x.as_array())
            .ok_or_else(|| format!("missing list `{key}`"))?
            .iter()
            .map(|x| {
                x.as_f64()
                    .ok_or_else(|| format!("`{key}` holds a non-number"))
            })
            .collect()
    };
    if v.get("Template").and_then(|t| t.as_str()) != Some("ANCFTire") {
        return Err("not a Chrono ANCFTire file (`Template` is not \"ANCFTire\")".into());
    }
    let mut materials = Vec::new();
    for (k, m) in v
        .get("Materials")
        .and_then(|m| m.as_array())
        .ok_or("missing list `Materials`")?
        .iter()
        .enumerate()
    {
        let three = |key: &str| -> Result<[f64; 3], String> {
            let l = list(m, key).map_err(|e| format!("Materials[{k}]: {e}"))?;
            l.try_into()
                .map_err(|_| format!("Materials[{k}]: `{key}` needs 3 values"))
        };
        materials.push(Orthotropic {
            youngs_moduli: three("E")?,
            poisson_ratios: three("nu")?,
            shear_moduli: three("G")?,
            density: num(m, "Density").map_err(|e| format!("Materials[{k}]: {e}"))?,
        });
    }
    let mut layup = HashMap::new();
    for key in ["Bead Section", "Sidewall Section", "Tread Section"] {
        let s = v.get(key).ok_or_else(|| format!("missing `{key}`"))?;
        let at = |e: String| format!("{key}: {e}");
        let thickness = list(s, "Layer Thickness").map_err(at)?;
        let angle = list(s, "Ply Angle").map_err(at)?;
        let ids = list(s, "Material ID").map_err(at)?;
        if thickness.len() != angle.len() || thickness.len() != ids.len() || thickness.is_empty() {
            return Err(format!(
                "{key}: `Layer Thickness`, `Ply Angle` and `Material ID` differ in length"
            ));
        }
        let mut layers = Vec::new();
        for ((t, a), id) in thickness.iter().zip(&angle).zip(&ids) {
            let material = materials
                .get(*id as usize)
                .filter(|_| *id >= 0.0 && id.fract() == 0.0)
                .ok_or_else(|| format!("{key}: no material {id}"))?;
            if t.is_nan() || *t <= 0.0 {
                return Err(format!("{key}: layer thickness {t} is not positive"));
            }
            layers.push(Layer {
                thickness: *t,
                material: *material,
                angle_deg: *a,
            });
        }
        let count = num(s, "Number Elements").map_err(at)?;
        if !(count >= 1.0 && count.fract() == 0.0) {
            return Err(format!(
                "{key}: `Number Elements` must be a positive integer"
            ));
        }
        layup.insert(key, (count as usize, layers));
    }
    let rows: Vec<Vec<f64>> = v
        .get("Profile")
        .and_then(|p| p.as_array())
        .ok_or("missing list `Profile`")?
        .iter()
        .map(|r| {
            r.as_array()
                .map(|r| r.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default()
        })
        .collect();
    let profile = select_columns("Profile", &rows, &[1, 2]).map_err(|e| e.to_string())?;
    let around = num(&v, "Number Elements Circumference")?;
    let mut sections = Vec::new();
    for (name, key) in [
        ("bead-1", "Bead Section"),
        ("sidewall-1", "Sidewall Section"),
        ("tread", "Tread Section"),
        ("sidewall-2", "Sidewall Section"),
        ("bead-2", "Bead Section"),
    ] {
        let (n, layers) = layup[key].clone();
        sections.push((name.to_string(), n, layers));
    }
    Ok(ChronoTire {
        rim_radius: num(&v, "Rim Radius")?,
        around: around as usize,
        sections,
        profile,
    })
}
