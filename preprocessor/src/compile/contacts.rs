//! `[[ground]]` and `[[contact]]` → the system's grounds and contact sets (thesis §2.2.2):
//! planes, height maps, bump tracks and OBJ/STL mesh files (meshed or read by [`crate::ground`]), and points on rigid bodies (given in world coordinates at the initial pose) or an
//! n × n Gauss grid per element on a face of a plate or tire mesh (the outer one, z = +t/2,
//! unless `surface` says otherwise; on a grooved element the face of the material, from its
//! sampled thickness profile), or with `rule = "quadrature"` the elements' own in-plane
//! Gauss points, on a grooved element those of its subdomain rule on the material's surface.

use super::bodies::BodyNames;
use super::*;
use crate::ground::{height_map, read_mesh_file, BumpTrack};
use icada_solver::contact::{ContactLaw, ContactPoint, ContactSet, Ground, GroundMesh};
use icada_solver::multibody::body::BodyKind;
use icada_solver::pressure::PressureSurface;
use icada_solver::quadrature::gauss_legendre;
use nalgebra::Vector3;

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A mesh ground, or why its mesh is unusable.
fn mesh_ground(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Ground, String> {
    GroundMesh::new(vertices, triangles)
        .map(|m| Ground::Mesh(Box::new(m)))
        .map_err(|e| e.to_string())
}

/// Adds every `[[ground]]` and `[[contact]]`; returns the ground names in order.
pub(super) fn add_contacts(
    loaded: &LoadedModel,
    structure: &Structure,
    names: &BodyNames,
    grooved: &[GroovedSurface],
    system: &mut MultibodySystem,
) -> Result<Vec<String>, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut grounds: Vec<&str> = Vec::new();
    for (i, g) in m.grounds.iter().enumerate() {
        let at = |k: &str| root("ground").index(i).key(k);
        if grounds.contains(&g.name.as_str()) {
            return Err(err(
                at("name"),
                format!("ground `{}` is defined twice", g.name),
            ));
        }
        let others = g.point.is_some()
            || g.normal.is_some()
            || g.height_map.is_some()
            || g.bump_track.is_some();
        let shape = match (&g.mesh, others) {
            (Some(_), true) => {
                return Err(err(
                    root("ground").index(i),
                    "give exactly one of `point` with `normal`, `height_map`, `bump_track` or `mesh`"
                        .to_string(),
                ))
            }
            (Some(rel), false) => {
                let file = crate::input::relative_to(&loaded.path, rel);
                let (v, t) =
                    read_mesh_file(&file).map_err(|e| err(at("mesh"), e.to_string()))?;
                mesh_ground(v, t).map_err(|e| err(at("mesh"), format!("{}: {e}", file.display())))?
            }
            (None, _) => match (&g.point, &g.normal, &g.height_map, &g.bump_track) {
            (Some(point), Some(normal), None, None) => {
                let n = Vector3::from(*normal);
                if !finite(point) {
                    return Err(err(at("point"), "must be finite".to_string()));
                }
                if !finite(normal) || n.norm() < 1e-12 {
                    return Err(err(
                        at("normal"),
                        "must be a finite, non-zero vector".to_string(),
                    ));
                }
                Ground::Plane {
                    point: Vector3::from(*point),
                    normal: n.normalize(),
                }
            }
            (None, None, Some(h), None) => {
                if !(h.spacing.iter().all(|d| *d > 0.0 && d.is_finite()) && finite(&h.origin)) {
                    return Err(err(
                        at("height_map"),
                        "needs a finite origin and positive spacing".to_string(),
                    ));
                }
                let file = crate::input::relative_to(&loaded.path, &h.file);
                let text = std::fs::read_to_string(&file).map_err(|e| {
                    err(
                        at("height_map").key("file"),
                        format!("{}: {e}", file.display()),
                    )
                })?;
                let (v, t) = height_map(&file, &text, h.origin, h.spacing)
                    .map_err(|e| err(at("height_map").key("file"), e.to_string()))?;
                mesh_ground(v, t).map_err(|e| err(at("height_map"), e))?
            }
            (None, None, None, Some(b)) => {
                let track = BumpTrack {
                    count: b.count,
                    height: b.height,
                    width: b.width,
                    spacing: b.spacing,
                    rounding: b.rounding,
                    start: b.start,
                    lead: b.lead,
                    half_width: b.half_width,
                    resolution: b.resolution,
                    base: b.base,
                };
                let lengths = [b.width, b.spacing, b.half_width, b.resolution, b.lead];
                if b.count == 0
                    || !lengths.iter().all(|x| *x > 0.0 && x.is_finite())
                    || !(b.rounding >= 0.0
                        && b.height.is_finite()
                        && b.start.is_finite()
                        && b.base.is_finite())
                    || b.spacing < b.width + 2.0 * b.rounding
                {
                    return Err(err(
                        at("bump_track"),
                        "needs count ≥ 1, positive width, spacing, half_width, resolution and lead, rounding ≥ 0, and spacing ≥ width + 2 rounding".to_string(),
                    ));
                }
                let (v, t) = track.mesh();
                mesh_ground(v, t).map_err(|e| err(at("bump_track"), e))?
            }
            _ => {
                return Err(err(
                    root("ground").index(i),
                    "give exactly one of `point` with `normal`, `height_map`, `bump_track` or `mesh`"
                        .to_string(),
                ))
            }
            },
        };
        grounds.push(&g.name);
        system.grounds.push(shape);
    }
    for (i, c) in m.contacts.iter().enumerate() {
        let at = |k: &str| root("contact").index(i).key(k);
        let ground = grounds.iter().position(|g| *g == c.ground).ok_or_else(|| {
            err(
                at("ground"),
                format!(
                    "no [[ground]] named `{}` (known: {})",
                    c.ground,
                    grounds.join(", ")
                ),
            )
        })?;
        for (key, value) in [
            ("stiffness", c.stiffness),
            ("damping", c.damping),
            ("friction", c.friction),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(err(at(key), format!("must be non-negative, got {value}")));
            }
        }
        if c.stiffness == 0.0 {
            return Err(err(at("stiffness"), "must be positive".to_string()));
        }
        let slip_velocity = match c.slip_velocity {
            Some(v) if v > 0.0 && v.is_finite() => v,
            Some(v) => {
                return Err(err(
                    at("slip_velocity"),
                    format!("must be positive, got {v}"),
                ))
            }
            None if c.friction > 0.0 => {
                return Err(err(
                    at("slip_velocity"),
                    "a contact with friction needs its slip velocity v_s (m/s)".to_string(),
                ))
            }
            None => 1.0,
        };
        let stick_length = match c.stick_length {
            None => icada_solver::contact::DEFAULT_STICK_LENGTH,
            Some(u) if u > 0.0 && u.is_finite() => u,
            Some(u) => {
                return Err(err(
                    at("stick_length"),
                    format!("must be positive, got {u}"),
                ))
            }
        };
        let damping_ramp = match c.damping_ramp {
            None => 0.0,
            Some(d) if d >= 0.0 && d.is_finite() => d,
            Some(d) => {
                return Err(err(
                    at("damping_ramp"),
                    format!("must be a non-negative penetration (m), got {d}"),
                ))
            }
        };
        let points = match (&c.body, &c.plate) {
            (Some(body), None) => {
                if c.grid.is_some() || c.surface.is_some() || c.rule.is_some() {
                    return Err(err(
                        at("grid"),
                        "`grid`, `rule` and `surface` are for plate contacts; give `points` or a `cylinder` on a body"
                            .to_string(),
                    ));
                }
                // The carrier's pose at the start: position and axes.
                let (origin, axes, carrier) = if let Some(&b) = names.get(body) {
                    let owner = &system.bodies[b];
                    if !matches!(owner.kind, BodyKind::Rigid(_)) {
                        return Err(err(
                            at("body"),
                            format!("`{body}` is an FFR body; contact points go on rigid bodies"),
                        ));
                    }
                    (owner.position, owner.orientation, Carrier::Body(b))
                } else if let Some(MeshInfo::Reference { element, .. }) = structure.meshes.get(body)
                {
                    let e0 = system.structural.elements[*element].element.reference();
                    let axes = nalgebra::Matrix3::from_column_slice(&e0[3..12]);
                    (
                        Vector3::new(e0[0], e0[1], e0[2]),
                        axes,
                        Carrier::Node(*element),
                    )
                } else {
                    return Err(err(
                        at("body"),
                        format!("no rigid body or reference node named `{body}`"),
                    ));
                };
                let mut world: Vec<(KeyPath, Vector3<f64>)> = c
                    .points
                    .iter()
                    .enumerate()
                    .map(|(j, p)| (at("points").index(j), Vector3::from(*p)))
                    .collect();
                if let Some(cyl) = &c.cylinder {
                    let cat = |k: &str| at("cylinder").key(k);
                    world.extend(
                        cylinder_points(cyl, origin)
                            .map_err(|(k, msg)| err(cat(k), msg))?
                            .into_iter()
                            .map(|p| (at("cylinder"), p)),
                    );
                }
                if world.is_empty() {
                    return Err(err(
                        at("points"),
                        "lists no points and no cylinder".to_string(),
                    ));
                }
                let inverse = axes
                    .try_inverse()
                    .ok_or_else(|| err(at("body"), format!("`{body}` has a singular frame")))?;
                let mut out = Vec::new();
                for (key, p) in world {
                    if !p.iter().all(|x| x.is_finite()) {
                        return Err(err(key, "must be finite".to_string()));
                    }
                    let local = inverse * (p - origin);
                    out.push(match carrier {
                        Carrier::Body(b) => ContactPoint::Body {
                            body: b,
                            point: local,
                        },
                        Carrier::Node(e) => ContactPoint::Element {
                            element: e,
                            local: [local[0], local[1], local[2]],
                        },
                    });
                }
                out
            }
            (None, Some(plate)) => {
                let Some(MeshInfo::Plate(mesh)) = structure.meshes.get(plate) else {
                    return Err(err(
                        at("plate"),
                        format!("no plate or tire mesh named `{plate}`"),
                    ));
                };
                if !c.points.is_empty() {
                    return Err(err(
                        at("points"),
                        "plate contacts take a `grid`, not points".to_string(),
                    ));
                }
                let by_quadrature = match c.rule.as_deref() {
                    None | Some("grid") => false,
                    Some("quadrature") if c.grid.is_none() => true,
                    Some("quadrature") => {
                        return Err(err(
                            at("grid"),
                            "`grid` is for the grid rule; drop it with rule = \"quadrature\""
                                .to_string(),
                        ))
                    }
                    Some(other) => {
                        return Err(err(
                            at("rule"),
                            format!("unknown rule `{other}` (expected grid or quadrature)"),
                        ))
                    }
                };
                let n = c.grid.unwrap_or(3);
                if !(1..=10).contains(&n) {
                    return Err(err(
                        at("grid"),
                        format!("must be 1 to 10 points per direction, got {n}"),
                    ));
                }
                let surface = match c.surface.as_deref() {
                    None => PressureSurface::Top,
                    Some(name) => PressureSurface::parse(name).ok_or_else(|| {
                        err(
                            at("surface"),
                            format!("unknown surface `{name}` (expected outer, inner or mid)"),
                        )
                    })?,
                };
                let mut out = Vec::new();
                for &e in mesh.elements.iter().flatten() {
                    let element = &system.structural.elements[e].element;
                    let locals = if by_quadrature {
                        quadrature_points(element, surface)
                    } else {
                        let [l, w] = element.extents().into();
                        let t = element.thickness();
                        let mut grid = gauss_grid(n, n, l, w, surface.z(t));
                        if let Some(g) = grooved.iter().find(|g| g.element == e) {
                            for p in &mut grid {
                                p[2] = t * surface_zeta(&g.samples, p[1] / w, surface);
                            }
                        }
                        grid
                    };
                    out.extend(
                        locals
                            .into_iter()
                            .map(|local| ContactPoint::Element { element: e, local }),
                    );
                }
                out
            }
            _ => {
                return Err(err(
                    root("contact").index(i),
                    "give either `body` with `points` or `plate` with `grid`".to_string(),
                ))
            }
        };
        system.contacts.push(ContactSet {
            name: c.name.clone(),
            ground,
            law: ContactLaw {
                stiffness: c.stiffness,
                damping: c.damping,
                friction: c.friction,
                slip_velocity,
                stick_length,
                damping_ramp,
            },
            points,
            derived: Default::default(),
        });
    }
    Ok(grounds.into_iter().map(String::from).collect())
}

/// ζ = z/t of `surface` at η on a grooved element, interpolated linearly in its sampled
/// thickness profile (η, ζ_lo, ζ_hi).
fn surface_zeta(samples: &[[f64; 3]], eta: f64, surface: PressureSurface) -> f64 {
    let k = samples
        .partition_point(|s| s[0] <= eta)
        .clamp(1, samples.len().max(2) - 1);
    let (a, b) = (samples[k - 1], samples[k.min(samples.len() - 1)]);
    let f = if b[0] > a[0] {
        ((eta - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let [lo, hi] = [1, 2].map(|c| a[c] + f * (b[c] - a[c]));
    match surface {
        PressureSurface::Top => hi,
        PressureSurface::Bottom => lo,
        PressureSurface::Mid => 0.5 * (lo + hi),
    }
}

/// An nx × ny Gauss grid over [0, l] × [0, w] at height z (physical local coordinates).
fn gauss_grid(nx: usize, ny: usize, l: f64, w: f64, z: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for &(x, _) in &gauss_legendre(nx, 0.0, l) {
        for &(y, _) in &gauss_legendre(ny, 0.0, w) {
            out.push([x, y, z]);
        }
    }
    out
}

/// A plate element's own in-plane quadrature points on `surface`: its Gauss grid, or on an
/// element with an explicit rule (a grooved or ribbed tread, ch. 3) the rule's distinct
/// in-plane points, each on the surface of the material over it. A rule column holds n
/// Gauss points on its material interval [ζ_a, ζ_b]; with the n-point nodes g_1 < … < g_n on
/// [0, 1], ζ_b − ζ_a = (ζ_n − ζ_1)/(g_n − g_1) and ζ_a = ζ_1 − (ζ_b − ζ_a) g_1 recover it.
fn quadrature_points(
    element: &icada_solver::elements::Element,
    surface: PressureSurface,
) -> Vec<[f64; 3]> {
    let spec = element.plate_spec().expect("plate meshes hold plates");
    let t = spec.thickness;
    let Some(rule) = &spec.rule else {
        let [nx, ny] = spec.quadrature.in_plane;
        return gauss_grid(nx, ny, spec.length, spec.width, surface.z(t));
    };
    let mut columns: Vec<([f64; 2], Vec<f64>)> = Vec::new();
    for ([xi, eta, zeta], _) in rule {
        let same = |p: &[f64; 2]| (p[0] - xi).abs() < 1e-12 && (p[1] - eta).abs() < 1e-12;
        match columns.iter_mut().find(|(p, _)| same(p)) {
            Some((_, zs)) => zs.push(*zeta),
            None => columns.push(([*xi, *eta], vec![*zeta])),
        }
    }
    columns
        .into_iter()
        .map(|([xi, eta], zs)| {
            let (first, last) = zs
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), z| (a.min(*z), b.max(*z)));
            let (g1, gn) = gauss_legendre(zs.len(), 0.0, 1.0)
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), (g, _)| {
                    (a.min(*g), b.max(*g))
                });
            let (bottom, top) = if zs.len() > 1 {
                let width = (last - first) / (gn - g1);
                let bottom = first - width * g1;
                (bottom, bottom + width)
            } else {
                (-0.5, 0.5)
            };
            let z = match surface {
                PressureSurface::Top => top,
                PressureSurface::Bottom => bottom,
                PressureSurface::Mid => 0.5 * (bottom + top),
            };
            [xi * spec.length, eta * spec.width, z * t]
        })
        .collect()
}

/// What carries body points: a rigid body or an ANCF reference-node element.
#[derive(Clone, Copy)]
enum Carrier {
    Body(usize),
    Node(usize),
}

/// The world points of a wheel cylinder (initial pose), or the key and reason it is refused.
fn cylinder_points(
    cyl: &icada_formats::model_file::WheelCylinderInput,
    origin: Vector3<f64>,
) -> Result<Vec<Vector3<f64>>, (&'static str, String)> {
    if !(cyl.radius > 0.0 && cyl.radius.is_finite()) {
        return Err(("radius", format!("must be positive, got {}", cyl.radius)));
    }
    if !(cyl.width >= 0.0 && cyl.width.is_finite()) {
        return Err(("width", format!("must be non-negative, got {}", cyl.width)));
    }
    let axis = Vector3::from(cyl.axis);
    if !(finite(&cyl.axis) && axis.norm() > 1e-12) {
        return Err(("axis", "must be a finite, non-zero vector".to_string()));
    }
    let axis = axis.normalize();
    let centre = match cyl.center {
        Some(c) if finite(&c) => Vector3::from(c),
        Some(_) => return Err(("center", "must be finite".to_string())),
        None => origin,
    };
    let around = cyl.around.unwrap_or(72);
    if !(8..=720).contains(&around) {
        return Err(("around", format!("must be 8 to 720 points, got {around}")));
    }
    let across = cyl.across.unwrap_or(if cyl.width > 0.0 { 3 } else { 1 });
    if !(1..=20).contains(&across) || (across > 1 && cyl.width == 0.0) {
        return Err((
            "across",
            format!("must be 1 to 20 circles (1 for a zero width), got {across}"),
        ));
    }
    let first = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (first - axis * axis.dot(&first)).normalize();
    let e2 = axis.cross(&e1);
    let mut out = Vec::new();
    for j in 0..across {
        let s = if across == 1 {
            0.0
        } else {
            cyl.width * (j as f64 / (across - 1) as f64 - 0.5)
        };
        for i in 0..around {
            let phi = std::f64::consts::TAU * i as f64 / around as f64;
            out.push(centre + axis * s + cyl.radius * (phi.cos() * e1 + phi.sin() * e2));
        }
    }
    Ok(out)
}
