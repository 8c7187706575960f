//! Tread grooves and ribs across a structured plate mesh (`[[tire.groove]]`,
//! `[[plate.groove]]`, thesis ch. 3): each groove is a band [c − w/2, c + w/2] of the
//! distance across the mesh (the profile's arc length on a tire, the distance from the
//! `v0` edge on a plate), cut into the columns of elements it crosses by
//! [`crate::tread::band_on_column`], and integrated by the global-domain (eq. 16) or
//! subdomain (eq. 17) rule of [`crate::tread::element_rule`].

use crate::nurbs::Geometry;
use crate::tread::{band_on_column, element_rule, Band, Integration, Method, Shape, Side};
use icada_formats::model_file::{GrooveInput, LoadedModel};
use icada_formats::{InputError, KeyPath};
use icada_solver::elements::{PlateMaterial, PlateSpec, RulePoint};

/// Sampled thickness interval (η, ζ_lo, ζ_hi) of a grooved column.
pub(super) type ColumnProfile = Option<Vec<[f64; 3]>>;
/// Explicit quadrature rule of a grooved column.
pub(super) type ColumnRule = Option<Vec<RulePoint>>;

/// Per column across a mesh: the quadrature rule of the grooves crossing it and its sampled
/// thickness interval (both `None` where no groove crosses; empty without grooves).
pub(super) struct GrooveColumns {
    pub rules: Vec<ColumnRule>,
    pub profiles: Vec<ColumnProfile>,
}

/// Checks `grooves` (under the key `at`) and builds the column rules of a mesh `length`
/// across in `m` equal columns; `column(j)` gives column j's element spec and section name.
pub(super) fn groove_columns<'a>(
    loaded: &LoadedModel,
    at: &KeyPath,
    grooves: &[GrooveInput],
    length: f64,
    m: usize,
    column: impl Fn(usize) -> (&'a PlateSpec, &'a str),
) -> Result<GrooveColumns, InputError> {
    if grooves.is_empty() {
        return Ok(GrooveColumns {
            rules: Vec::new(),
            profiles: Vec::new(),
        });
    }
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let w = length / m as f64;
    let mut bands = Vec::new();
    for (k, g) in grooves.iter().enumerate() {
        let gat = |key: &str| at.clone().key("groove").index(k).key(key);
        let (band, integration) = groove_band(loaded, g, length, &gat)?;
        bands.push((k, band, integration));
    }
    let mut rules = vec![None; m];
    let mut profiles = vec![None; m];
    for j in 0..m {
        let (spec, section) = column(j);
        let mut features = Vec::new();
        let mut integration = None;
        for (k, band, integ) in &bands {
            if let Some(f) = band_on_column(band, j as f64 * w, w, spec.thickness) {
                if f.method == Method::Trim && f.amplitude >= 1.0 {
                    return Err(err(
                        at.clone().key("groove").index(*k).key("depth"),
                        format!(
                            "{} m cuts through the {} m section",
                            band.amplitude, spec.thickness
                        ),
                    ));
                }
                features.push(f);
                integration = Some(*integ);
            }
        }
        let Some(integration) = integration else {
            continue;
        };
        if !matches!(
            spec.material,
            PlateMaterial::Isotropic(_) | PlateMaterial::MooneyRivlin { .. }
        ) {
            return Err(err(
                at.clone().key("groove"),
                format!("a groove crosses the layered section `{section}`; grooves need a single-material section"),
            ));
        }
        let q = spec.quadrature;
        rules[j] = Some(element_rule(
            &features,
            integration,
            q.in_plane[0],
            q.thickness,
        ));
        let mut etas: Vec<f64> = (0..=48).map(|k| k as f64 / 48.0).collect();
        for f in &features {
            etas.extend([f.eta.0, f.eta.1]);
        }
        etas.sort_by(f64::total_cmp);
        etas.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        profiles[j] = Some(
            etas.iter()
                .map(|&eta| {
                    let (lo, hi) = crate::tread::thickness_interval(&features, eta);
                    [eta, lo, hi]
                })
                .collect(),
        );
    }
    Ok(GrooveColumns { rules, profiles })
}

/// One groove input checked: its band across the mesh and its integration rule.
fn groove_band(
    loaded: &LoadedModel,
    g: &GrooveInput,
    length: f64,
    gat: &dyn Fn(&str) -> KeyPath,
) -> Result<(Band, Integration), InputError> {
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    if !(g.width > 0.0 && g.depth > 0.0 && g.width.is_finite() && g.depth.is_finite()) {
        return Err(err(gat("width"), "width and depth must be positive".into()));
    }
    let span = (g.center - 0.5 * g.width, g.center + 0.5 * g.width);
    if !(span.0 >= 0.0 && span.1 <= length) {
        return Err(err(
            gat("center"),
            format!(
                "the groove [{:.4}, {:.4}] m leaves the mesh's [0, {length:.4}] m across",
                span.0, span.1
            ),
        ));
    }
    let method = match g.method.as_deref().unwrap_or("trim") {
        "trim" => Method::Trim,
        "overlap" => Method::Overlap,
        other => {
            return Err(err(
                gat("method"),
                format!("`{other}`: use `trim` or `overlap`"),
            ))
        }
    };
    let side = match g.side.as_deref().unwrap_or("outer") {
        "outer" | "top" => Side::Top,
        "inner" | "bottom" => Side::Bottom,
        other => {
            return Err(err(
                gat("side"),
                format!("`{other}`: use `outer` (top, z = +t/2) or `inner` (bottom, z = −t/2)"),
            ))
        }
    };
    let shape = match &g.shape {
        None => super::default_groove_shape(),
        Some(p) => {
            let path = crate::input::relative_to(&loaded.path, p);
            match Geometry::read(&path).map_err(|e| err(gat("shape"), e.to_string()))? {
                Geometry::Curve(c) | Geometry::Fitted(c, _) => Shape { curve: c },
                Geometry::Surface(_) => {
                    return Err(err(gat("shape"), "a groove shape is a curve".into()))
                }
            }
        }
    };
    let points = g.points.unwrap_or(3);
    let subdomains = g.subdomains.unwrap_or(3);
    if !(1..=20).contains(&points) || !(1..=20).contains(&subdomains) {
        return Err(err(
            gat("points"),
            "points and subdomains must be 1 to 20".into(),
        ));
    }
    let integration = match g.integration.as_deref().unwrap_or("subdomain") {
        "subdomain" => Integration::Subdomain {
            points: points as usize,
            subdomains: subdomains as usize,
        },
        "global" => Integration::Global {
            points: points as usize,
        },
        other => {
            return Err(err(
                gat("integration"),
                format!("`{other}`: use `subdomain` or `global`"),
            ))
        }
    };
    Ok((
        Band {
            shape,
            side,
            method,
            amplitude: g.depth,
            span,
        },
        integration,
    ))
}
