//! `[[beam]]` → ANCF beam meshes: element kind, formulation, plane assumption, material,
//! quadrature and centre line (straight or circular arc), each checked with its key.

use super::*;
use crate::beam_mesh::{add_beam, CentreLine};
use icada_solver::elements::{BeamSpec, Formulation, QuadratureOrder};
use icada_solver::material::{LinearElastic, Plane};
use selection::check_points;

/// Meshes every `[[beam]]`, registering each under its name.
pub(super) fn add_beams(
    loaded: &LoadedModel,
    materials: &MaterialTables,
    structure: &mut Structure,
) -> Result<(), InputError> {
    for (i, b) in loaded.model.beams.iter().enumerate() {
        let info = beam(
            loaded,
            i,
            b,
            &materials.isotropic,
            &mut structure.model,
            &mut structure.dimension,
        )?;
        if !structure.insert(&b.name, info) {
            return Err(loaded.error(
                &root("beam").index(i).key("name"),
                format!("duplicate beam name `{}`", b.name),
            ));
        }
    }
    Ok(())
}

/// Meshes beam `i` into `model`, checking its dimension against the earlier beams'.
pub(super) fn beam(
    loaded: &LoadedModel,
    i: usize,
    b: &icada_formats::model_file::BeamInput,
    materials: &HashMap<String, LinearElastic>,
    model: &mut StructuralModel,
    dimension: &mut Option<usize>,
) -> Result<MeshInfo, InputError> {
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let at = |k: &str| root("beam").index(i).key(k);
    let kind = parse_kind(&b.element).ok_or_else(|| {
        let names: Vec<_> = ElementKind::ALL.iter().map(|k| k.name()).collect();
        err(
            at("element"),
            format!(
                "unknown element `{}` (expected one of {})",
                b.element,
                names.join(", ")
            ),
        )
    })?;
    let formulation = Formulation::parse(&b.formulation).ok_or_else(|| {
        let names: Vec<_> = Formulation::ALL.iter().map(|f| f.name()).collect();
        err(
            at("formulation"),
            format!(
                "unknown formulation `{}` (expected one of {})",
                b.formulation,
                names.join(", ")
            ),
        )
    })?;
    if !kind.formulations().contains(&formulation) {
        let names: Vec<_> = kind.formulations().iter().map(|f| f.name()).collect();
        return Err(err(
            at("formulation"),
            format!(
                "{} is not available for {} (available: {})",
                formulation.name(),
                kind.name(),
                names.join(", ")
            ),
        ));
    }
    let plane = match b.plane.as_deref() {
        None | Some("stress") => Plane::Stress,
        Some("strain") => Plane::Strain,
        Some(other) => {
            return Err(err(
                at("plane"),
                format!("unknown plane assumption `{other}` (expected stress or strain)"),
            ))
        }
    };
    if kind.dimension() == 3 && b.plane.is_some() {
        return Err(err(
            at("plane"),
            format!(
                "{} is spatial; `plane` applies to planar elements only",
                kind.name()
            ),
        ));
    }
    let material = *materials.get(&b.material).ok_or_else(|| {
        err(
            at("material"),
            format!("no material named `{}`", b.material),
        )
    })?;
    let elements = b.elements;
    if !(1..=1_000_000).contains(&elements) {
        return Err(err(
            at("elements"),
            format!("must be between 1 and 1000000, got {elements}"),
        ));
    }
    crate::memory::check_unknowns(
        &format!("a beam of {elements} elements"),
        (elements + 1) as f64 * 12.0,
    )
    .map_err(|msg| err(at("elements"), msg))?;
    for (key, value) in [("height", b.height), ("width", b.width)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(err(at(key), format!("must be positive, got {value}")));
        }
    }
    let shear_correction = match b.shear_correction {
        Some(k) if !(k > 0.0 && k.is_finite()) => {
            return Err(err(
                at("shear_correction"),
                format!("must be positive, got {k}"),
            ))
        }
        Some(k) => k,
        None => kind.default_shear_correction(&material),
    };
    let quadrature = match b.quadrature {
        None => QuadratureOrder::for_element(kind, formulation),
        Some(q) => {
            for (key, n) in [
                ("length", q.length),
                ("height", q.height),
                ("width", q.width),
            ] {
                check_points(&err, at("quadrature").key(key), n)?;
            }
            QuadratureOrder {
                length: q.length as usize,
                height: q.height as usize,
                width: q.width as usize,
            }
        }
    };
    let dim = kind.dimension();
    match *dimension {
        None => *dimension = Some(dim),
        Some(d) if d != dim => {
            return Err(err(
                at("element"),
                format!("{} is {dim}-D but earlier beams are {d}-D", kind.name()),
            ))
        }
        _ => {}
    }
    let line = match (&b.line, &b.arc) {
        (Some(l), None) => {
            for (key, v) in [("start", &l.start), ("end", &l.end)] {
                if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
                    return Err(err(
                        at("line").key(key),
                        format!("needs {dim} finite components, got {:?}", v),
                    ));
                }
            }
            if let Some(h) = &l.height_direction {
                if h.len() != 3 || dim != 3 {
                    return Err(err(
                        at("line").key("height_direction"),
                        "needs 3 components and a spatial element".to_string(),
                    ));
                }
            }
            let c = CentreLine::Line {
                start: l.start.clone(),
                end: l.end.clone(),
                height_direction: l.height_direction.clone(),
            };
            if c.length() <= 0.0 {
                return Err(err(at("line"), "start and end coincide".to_string()));
            }
            c
        }
        (None, Some(a)) => {
            if dim != 2 {
                return Err(err(
                    at("arc"),
                    "arcs are available for planar elements only".to_string(),
                ));
            }
            if !(a.radius > 0.0 && a.radius.is_finite()) {
                return Err(err(
                    at("arc").key("radius"),
                    format!("must be positive, got {}", a.radius),
                ));
            }
            if a.sweep_deg == 0.0 || !a.sweep_deg.is_finite() || a.sweep_deg.abs() > 360.0 {
                return Err(err(
                    at("arc").key("sweep_deg"),
                    format!("must be non-zero and at most 360, got {}", a.sweep_deg),
                ));
            }
            CentreLine::Arc {
                center: a.center,
                radius: a.radius,
                start_deg: a.start_deg,
                sweep_deg: a.sweep_deg,
            }
        }
        _ => {
            return Err(err(
                root("beam").index(i),
                "give exactly one of `line` or `arc`".to_string(),
            ))
        }
    };
    let spec = BeamSpec {
        kind,
        formulation,
        plane,
        material,
        shear_correction,
        length: line.length() / elements as f64,
        height: b.height,
        width: b.width,
        quadrature,
    };
    let first_element = model.elements.len();
    model.dimension = dim;
    let nodes = add_beam(model, &b.name, &line, elements as usize, &spec)
        .map_err(|e| err(root("beam").index(i), e.to_string()))?;
    let info = MeshInfo::Beam(BeamInfo {
        kind,
        nodes,
        first_element,
        element_length: spec.length,
    });
    Ok(info)
}
