//! The consistency of a compiled system read back from a package (written here, not taken
//! from a library: it is this model's own bookkeeping). The preprocessor's constructors
//! build only consistent systems; a package whose content was edited and resealed is read
//! by serde field by field, so before it runs every cross reference is checked: the
//! structural per-coordinate lists have one entry per coordinate, element, load, probe,
//! constraint-row and elimination indices name coordinates, nodes and elements that exist,
//! every joint, force, drive and contact end names a body, node or FFR mesh node that
//! exists at the coordinate offset the system gives it, ground meshes index their vertices
//! and spring curves are tables of increasing stretch. A failure names the entity.

use crate::elements::ElementKind;
use crate::model::StructuralModel;
use crate::multibody::body::BodyKind;
use crate::multibody::forces::ForceKind;
use crate::multibody::joints::Endpoint;
use crate::multibody::system::MultibodySystem;

/// A compiled system whose parts do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{entity}: {problem}")]
pub struct InconsistentModel {
    /// The part, e.g. `joint \`hinge\`` or `element 3`.
    pub entity: String,
    pub problem: String,
}

type Checked = Result<(), InconsistentModel>;

fn fail(entity: impl Into<String>, problem: impl Into<String>) -> Checked {
    Err(InconsistentModel {
        entity: entity.into(),
        problem: problem.into(),
    })
}

fn within(entity: &dyn Fn() -> String, kind: &str, index: usize, count: usize) -> Checked {
    match index < count {
        true => Ok(()),
        false => fail(entity(), format!("{kind} {index} of {count}")),
    }
}

/// Checks every cross reference of `system` (see the module doc).
pub fn check(system: &MultibodySystem) -> Checked {
    check_structure(&system.structural)?;
    let s = &system.structural;
    let bodies = system.bodies.len();
    for b in &system.bodies {
        let entity = || format!("body `{}`", b.name);
        if let BodyKind::Rigid(r) = &b.kind {
            if !(r.mass.is_finite() && r.mass > 0.0) || r.inertia.iter().any(|x| !x.is_finite()) {
                return fail(entity(), "mass or inertia not positive and finite");
            }
        }
    }
    for j in &system.joints {
        let entity = || format!("joint `{}`", j.name);
        endpoint(system, &entity, &j.i)?;
        endpoint(system, &entity, &j.j)?;
        if let Some(c) = &j.coupling {
            endpoint(system, &entity, &c.leader_i)?;
            endpoint(system, &entity, &c.leader_j)?;
        }
    }
    for f in &system.force_elements {
        let entity = || format!("force element `{}`", f.name);
        endpoint(system, &entity, &f.i)?;
        endpoint(system, &entity, &f.j)?;
        if let ForceKind::Linear { curve: Some(c), .. } = &f.kind {
            let increasing = c.points.windows(2).all(|w| w[0][0] < w[1][0]);
            let finite = c.points.iter().flatten().all(|x| x.is_finite());
            if c.points.len() < 2 || !increasing || !finite {
                return fail(
                    entity(),
                    "spring curve is not a table of increasing stretch",
                );
            }
        }
    }
    for d in &system.drives {
        let entity = || format!("drive `{}`", d.name);
        endpoint(system, &entity, &d.i)?;
        endpoint(system, &entity, &d.j)?;
    }
    for (k, l) in system.body_loads.iter().enumerate() {
        within(&|| format!("body load {k}"), "body", l.body, bodies)?;
    }
    for d in &system.nodal_dampers {
        let entity = || format!("nodal damper `{}`", d.name);
        node_coordinates(s, &entity, d.node, 1)?;
    }
    for (k, g) in system.grounds.iter().enumerate() {
        if let crate::contact::Ground::Mesh(m) = g {
            crate::contact::GroundMesh::new(m.vertices.clone(), m.triangles.clone()).map_err(
                |e| InconsistentModel {
                    entity: format!("ground {k}"),
                    problem: e.to_string(),
                },
            )?;
        }
    }
    for c in &system.contacts {
        let entity = || format!("contact set `{}`", c.name);
        within(&entity, "ground", c.ground, system.grounds.len())?;
        for p in &c.points {
            match p {
                crate::contact::ContactPoint::Element { element, .. } => {
                    within(&entity, "element", *element, s.elements.len())?
                }
                crate::contact::ContactPoint::Body { body, .. } => {
                    within(&entity, "body", *body, bodies)?
                }
            }
        }
    }
    for t in &system.brush_tires {
        let entity = || format!("brush tire `{}`", t.name);
        within(&entity, "body", t.body, bodies)?;
        within(&entity, "ground", t.ground, system.grounds.len())?;
    }
    for d in &system.radial_dampers {
        d.check(s).map_err(|e| InconsistentModel {
            entity: format!("radial damper `{}`", d.name),
            problem: e.to_string(),
        })?;
    }
    Ok(())
}

/// The coordinates of `vectors` nodal vectors of structural node `node` exist.
fn node_coordinates(
    s: &StructuralModel,
    entity: &dyn Fn() -> String,
    node: usize,
    vectors: usize,
) -> Checked {
    within(entity, "structural node", node, s.nodes.len())?;
    let n = &s.nodes[node];
    let end = n
        .first_coordinate
        .checked_add(vectors.max(n.vectors.len()) * s.dimension);
    match end {
        Some(end) if end <= s.coordinate_count() && n.vectors.len() >= vectors => Ok(()),
        _ => fail(
            entity(),
            format!("node `{}` has no {vectors} nodal vectors", n.name),
        ),
    }
}

fn endpoint(system: &MultibodySystem, entity: &dyn Fn() -> String, e: &Endpoint) -> Checked {
    let at_body = |body: usize, first: usize| -> Checked {
        within(entity, "body", body, system.bodies.len())?;
        match first == system.body_first(body) {
            true => Ok(()),
            false => fail(
                entity(),
                format!("body {body} starts at coordinate {first}, not where the system has it"),
            ),
        }
    };
    match e {
        Endpoint::Ground { .. } => Ok(()),
        Endpoint::Body { body, first, .. } => at_body(*body, *first),
        Endpoint::Node { node, first, frame } => {
            let s = &system.structural;
            node_coordinates(s, entity, *node, if frame.is_some() { 4 } else { 1 })?;
            match s.nodes[*node].first_coordinate == *first && s.dimension == 3 {
                true => Ok(()),
                false => fail(
                    entity(),
                    format!("node {node} is not at coordinate {first}"),
                ),
            }
        }
        Endpoint::FlexibleNode {
            body,
            node,
            first,
            attachment,
        } => {
            at_body(*body, *first)?;
            let Some(modal) = system.bodies[*body].modal() else {
                return fail(entity(), format!("body {body} is not an FFR body"));
            };
            within(entity, "FFR mesh node", *node, modal.nodes.len())?;
            let n = modal.modes();
            let fits = |m: &nalgebra::DMatrix<f64>| m.nrows() == 3 && m.ncols() == n;
            match fits(&attachment.translation) && fits(&attachment.rotation) {
                true => Ok(()),
                false => fail(entity(), format!("attachment shapes are not 3 × {n}")),
            }
        }
    }
}

fn check_structure(s: &StructuralModel) -> Checked {
    let n = s.coordinate_count();
    let structure = || format!("structural model `{}`", s.name);
    let lists = [
        ("coordinate list", s.coordinates.len()),
        ("coordinate scales", s.coordinate_scale.len()),
        ("fixed flags", s.fixed.len()),
        ("prescribed values", s.prescribed.len()),
    ];
    for (what, len) in lists {
        if len != n {
            return fail(structure(), format!("{len} {what} for {n} coordinates"));
        }
    }
    if !matches!(s.dimension, 2 | 3) {
        return fail(structure(), format!("dimension {}", s.dimension));
    }
    if !s.initial_velocity.is_empty() && s.initial_velocity.len() != n {
        return fail(structure(), "initial velocity of the wrong length");
    }
    for (i, c) in s.coordinates.iter().enumerate() {
        within(&|| format!("coordinate {i}"), "node", c.node, s.nodes.len())?;
    }
    for (k, node) in s.nodes.iter().enumerate() {
        node_coordinates(s, &|| format!("node {k}"), k, node.vectors.len())?;
    }
    for (k, e) in s.elements.iter().enumerate() {
        let entity = || format!("element `{}`", e.name);
        if e.coordinates.len() != e.element.ndof() {
            return fail(
                entity(),
                format!(
                    "{} coordinates for {} unknowns",
                    e.coordinates.len(),
                    e.element.ndof()
                ),
            );
        }
        for &c in &e.coordinates {
            within(&|| format!("element {k}"), "coordinate", c, n)?;
        }
    }
    for (k, set) in s.load_sets.iter().enumerate() {
        for &(c, _) in &set.forces {
            within(&|| format!("load set {k}"), "coordinate", c, n)?;
        }
    }
    for p in &s.probes {
        within(
            &|| format!("probe `{}`", p.name),
            "element",
            p.element,
            s.elements.len(),
        )?;
    }
    for (k, row) in s.linear_rows.iter().enumerate() {
        for &(c, _) in &row.entries {
            within(&|| format!("constraint row {k}"), "coordinate", c, n)?;
        }
    }
    for &r in &s.redundant_rows {
        within(&structure, "redundant row", r, s.linear_rows.len())?;
    }
    for d in &s.reduction.dependents {
        let entity = || format!("dependent coordinate {}", d.coordinate);
        within(&entity, "coordinate", d.coordinate, n)?;
        for &(c, _) in d.independent.iter().chain(&d.fixed) {
            within(&entity, "coordinate", c, n)?;
        }
    }
    for r in &s.rigidity {
        let entity = || format!("rigidity of node {}", r.node);
        node_coordinates(s, &entity, r.node, 4)?;
        let vectors = s.nodes[r.node].vectors.len();
        if r.pairs
            .iter()
            .any(|&(a, b)| a == 0 || b == 0 || a >= vectors || b >= vectors)
        {
            return fail(entity(), "a pair names a vector the node does not have");
        }
    }
    for p in &s.pressures {
        let entity = || format!("pressure `{}`", p.name);
        for &e in &p.elements {
            within(&entity, "element", e, s.elements.len())?;
            if s.elements[e].element.kind() != ElementKind::Plate3443 {
                return fail(entity(), format!("element {e} is not a plate"));
            }
        }
    }
    Ok(())
}
