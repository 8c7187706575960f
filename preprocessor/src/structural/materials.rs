//! Material tables of an assembly: isotropic `[[material]]` (E with ν or G), `[[orthotropic]]`
//! plies, `[[laminate]]` stacks and `[[mooney_rivlin]]` rubbers, each checked with its key.

use super::*;

/// The materials by name.
#[derive(Debug)]
pub(super) struct MaterialTables {
    pub isotropic: HashMap<String, LinearElastic>,
    pub laminates: HashMap<String, Vec<Layer>>,
    pub rubbers: HashMap<String, PlateMaterial>,
}

/// Reads and checks the material tables.
pub(super) fn read_materials(loaded: &LoadedModel) -> Result<MaterialTables, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut materials = HashMap::new();
    for (i, mat) in m.materials.iter().enumerate() {
        let at = |k: &str| root("material").index(i).key(k);
        if !(mat.youngs_modulus > 0.0 && mat.youngs_modulus.is_finite()) {
            return Err(err(
                at("youngs_modulus"),
                format!("must be positive, got {}", mat.youngs_modulus),
            ));
        }
        let poisson_ratio = match (mat.poisson_ratio, mat.shear_modulus) {
            (Some(nu), None) => {
                if !(nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("poisson_ratio"),
                        format!("must lie in (-1, 0.5), got {nu}"),
                    ));
                }
                nu
            }
            (None, Some(g)) => {
                let nu = mat.youngs_modulus / (2.0 * g) - 1.0;
                if !(g > 0.0 && nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("shear_modulus"),
                        format!("G = {g} gives ν = E/(2G) − 1 = {nu}, outside (-1, 0.5)"),
                    ));
                }
                nu
            }
            _ => {
                return Err(err(
                    root("material").index(i),
                    "give exactly one of `poisson_ratio` or `shear_modulus`".to_string(),
                ))
            }
        };
        if !(mat.density >= 0.0 && mat.density.is_finite()) {
            return Err(err(
                at("density"),
                format!("must be non-negative, got {}", mat.density),
            ));
        }
        let value = LinearElastic {
            youngs_modulus: mat.youngs_modulus,
            poisson_ratio,
            density: mat.density,
        };
        if materials.insert(mat.name.clone(), value).is_some() {
            return Err(err(
                at("name"),
                format!("duplicate material name `{}`", mat.name),
            ));
        }
    }
    let mut orthotropics = HashMap::new();
    for (i, o) in m.orthotropics.iter().enumerate() {
        let value = Orthotropic {
            youngs_moduli: o.youngs_moduli,
            poisson_ratios: o.poisson_ratios,
            shear_moduli: o.shear_moduli,
            density: o.density,
        };
        if orthotropics.insert(o.name.clone(), value).is_some() || materials.contains_key(&o.name) {
            return Err(err(
                root("orthotropic").index(i).key("name"),
                format!("duplicate material name `{}`", o.name),
            ));
        }
    }
    let mut laminates = HashMap::new();
    for (i, lam) in m.laminates.iter().enumerate() {
        let mut layers = Vec::new();
        if lam.layers.is_empty() {
            return Err(err(
                root("laminate").index(i).key("layers"),
                "needs at least one layer".to_string(),
            ));
        }
        for (j, ly) in lam.layers.iter().enumerate() {
            let at = |k: &str| root("laminate").index(i).key("layers").index(j).key(k);
            let material = match (orthotropics.get(&ly.material), materials.get(&ly.material)) {
                (Some(o), _) => *o,
                (None, Some(iso)) => Orthotropic::isotropic(iso),
                _ => {
                    return Err(err(
                        at("material"),
                        format!("no material named `{}`", ly.material),
                    ))
                }
            };
            if !(ly.thickness > 0.0 && ly.thickness.is_finite()) {
                return Err(err(
                    at("thickness"),
                    format!("must be positive, got {}", ly.thickness),
                ));
            }
            layers.push(Layer {
                thickness: ly.thickness,
                material,
                angle_deg: ly.angle_deg,
            });
        }
        laminates.insert(lam.name.clone(), layers);
    }
    let mut rubbers = HashMap::new();
    for (i, r) in m.mooney_rivlins.iter().enumerate() {
        let at = |k: &str| root("mooney_rivlin").index(i).key(k);
        for (key, v, strict) in [
            ("mu10", r.mu10, true),
            ("mu01", r.mu01, false),
            ("k", r.k, true),
        ] {
            if !(v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 }) {
                let need = if strict { "positive" } else { "non-negative" };
                return Err(err(
                    at(key),
                    format!("Mooney–Rivlin coefficient must be {need}, got {v}"),
                ));
            }
        }
        rubbers.insert(
            r.name.clone(),
            PlateMaterial::MooneyRivlin {
                mu10: r.mu10,
                mu01: r.mu01,
                k: r.k,
                density: r.density,
            },
        );
    }
    Ok(MaterialTables {
        isotropic: materials,
        laminates,
        rubbers,
    })
}
