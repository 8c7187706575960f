//! The one material table of an assembly: isotropic `[[material]]` (E with ν or G),
//! `[[orthotropic]]` plies, `[[laminate]]` stacks and `[[mooney_rivlin]]` rubbers, each
//! checked with its key once; beams, plates, tires and FFR frames look their materials up
//! here. An isotropic material keeps the shear modulus as given (G = E/2(1+ν) otherwise).

use super::*;
use icada_solver::elements::{Layer, Orthotropic, PlateMaterial};
use icada_solver::ffr_beam::BeamMaterial;
use icada_solver::material::LinearElastic;

/// The materials by name.
#[derive(Debug)]
pub(crate) struct MaterialTables {
    pub isotropic: HashMap<String, LinearElastic>,
    /// Shear modulus of each isotropic material.
    shear_moduli: HashMap<String, f64>,
    pub laminates: HashMap<String, Vec<Layer>>,
    pub rubbers: HashMap<String, PlateMaterial>,
}

impl MaterialTables {
    /// A plate's `material` / `laminate` / `mooney_rivlin` choice (exactly one), laminates
    /// checked to add up to `thickness`. Errors carry the key they concern ("" for the entry).
    pub(crate) fn plate_material(
        &self,
        material: &Option<String>,
        laminate: &Option<String>,
        mooney_rivlin: &Option<String>,
        thickness: f64,
    ) -> Result<PlateMaterial, (&'static str, String)> {
        match (material, laminate, mooney_rivlin) {
            (Some(n), None, None) => self
                .isotropic
                .get(n)
                .map(|m| PlateMaterial::Isotropic(*m))
                .ok_or_else(|| ("material", format!("no isotropic material named `{n}`"))),
            (None, Some(n), None) => {
                let layers = self
                    .laminates
                    .get(n)
                    .ok_or_else(|| ("laminate", format!("no laminate named `{n}`")))?;
                let total: f64 = layers.iter().map(|l| l.thickness).sum();
                if (total - thickness).abs() > 1e-9 * thickness {
                    return Err((
                        "thickness",
                        format!(
                            "is {thickness} m but the layers of laminate `{n}` add up to {total} m"
                        ),
                    ));
                }
                Ok(PlateMaterial::Layered(layers.clone()))
            }
            (None, None, Some(n)) => self.rubbers.get(n).cloned().ok_or_else(|| {
                (
                    "mooney_rivlin",
                    format!("no Mooney–Rivlin material named `{n}`"),
                )
            }),
            _ => Err((
                "",
                "give exactly one of `material`, `laminate` or `mooney_rivlin`".to_string(),
            )),
        }
    }

    /// The beam material of an FFR frame: isotropic `name` with positive E, G and density.
    pub(crate) fn beam_material(&self, name: &str) -> Result<BeamMaterial, String> {
        let mat = self
            .isotropic
            .get(name)
            .ok_or_else(|| format!("no material named `{name}`"))?;
        let shear_modulus = self.shear_moduli[name];
        if !(mat.youngs_modulus > 0.0 && shear_modulus > 0.0 && mat.density > 0.0) {
            return Err(format!(
                "material `{name}` needs positive E, G and density for an FFR frame"
            ));
        }
        Ok(BeamMaterial {
            youngs_modulus: mat.youngs_modulus,
            shear_modulus,
            density: mat.density,
        })
    }
}

/// Reads and checks the material tables.
pub(super) fn read_materials(loaded: &LoadedModel) -> Result<MaterialTables, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut materials = HashMap::new();
    let mut shear_moduli = HashMap::new();
    for (i, mat) in m.materials.iter().enumerate() {
        let at = |k: &str| root("material").index(i).key(k);
        if !(mat.youngs_modulus > 0.0 && mat.youngs_modulus.is_finite()) {
            return Err(err(
                at("youngs_modulus"),
                format!("must be positive, got {}", mat.youngs_modulus),
            ));
        }
        let (poisson_ratio, shear_modulus) = match (mat.poisson_ratio, mat.shear_modulus) {
            (Some(nu), None) => {
                if !(nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("poisson_ratio"),
                        format!("must lie in (-1, 0.5), got {nu}"),
                    ));
                }
                (nu, mat.youngs_modulus / (2.0 * (1.0 + nu)))
            }
            (None, Some(g)) => {
                let nu = mat.youngs_modulus / (2.0 * g) - 1.0;
                if !(g > 0.0 && nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("shear_modulus"),
                        format!("G = {g} gives ν = E/(2G) − 1 = {nu}, outside (-1, 0.5)"),
                    ));
                }
                (nu, g)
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
        shear_moduli.insert(mat.name.clone(), shear_modulus);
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
        shear_moduli,
        laminates,
        rubbers,
    })
}
