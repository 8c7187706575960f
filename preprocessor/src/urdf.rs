//! URDF → rigid multibody model (urdf-rs for the content, roxmltree a second time for line
//! numbers). urdf-rs accepts many broken files silently, so the XML is checked first
//! ([`crate::urdf_check`]: xacro, required attributes, joint types, geometry, numbers) and
//! the tree here: duplicate link or joint names, joints naming missing links or their own
//! link, links with two parents, kinematic loops, several roots, zero axes, negative mass or
//! non-positive-definite inertia on moving links, and missing mesh files (a warning: the
//! geometry is dropped). Each error names the file and line. The links' `<visual>`s go
//! with their bodies ([`crate::urdf_visuals`]).
//!
//! Links joined by `fixed` joints are lumped into one rigid body (mass, centre of mass and
//! inertia combined with the parallel-axis theorem); `revolute` and `continuous` joints become
//! revolute joints, `prismatic` prismatic ones, `floating` leaves the child free. The body
//! frame is the frame of the group's first link at the zero joint configuration (link poses
//! chained from the root through the joint origins, rpy as fixed-axis roll–pitch–yaw). A
//! root link named `world` is the ground. Gravity is −9.81 m/s² along Z (the URDF convention).
//!
//! `<mimic joint multiplier offset>` (q_f = m q_l + o) becomes a mimic row Δq_f = m Δq_l
//! ([`icada_formats::model_file::MimicInput`]); the offset poses the follower: with every
//! free joint at 0, a follower starts at its own coordinate o + m q_l (down a chain of
//! mimics), turned about or slid along its axis after the origin. A mimic cycle is refused.
//!
//! `<limit lower upper>` of a revolute or prismatic joint becomes its stop
//! ([`icada_formats::model_file::JointLimitsInput`], from the start coordinate, with the
//! default stiffness and damping); an empty range, a start outside it or a revolute range
//! past ±π of the start is a warning with the line, and the joint moves freely.

use crate::urdf_visuals::{link_visuals, resolve_mesh};
use icada_formats::model_file::LoadedModel;
use icada_formats::model_file::{
    parse_model, AxisAngleInput, BodyInput, JointEnd, JointInput, JointLimitsInput, MimicInput,
};
use icada_formats::InputError;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// A lumped group: name, mass, first moment Σm c, second moment about the origin, links.
type Group = (String, f64, Vector3<f64>, Matrix3<f64>, Vec<String>);

/// Mass given to a massless moving link, as a fraction of the robot's mass.
const MASSLESS_FRACTION: f64 = 1e-6;
/// Radius of gyration of that mass (m).
const MASSLESS_RADIUS: f64 = 0.01;

/// What an import found besides the model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrdfReport {
    pub robot: String,
    pub links: usize,
    pub joints: usize,
    /// Sum of the file's inertial masses (kg).
    pub total_mass: f64,
    /// Rigid bodies and the links lumped into each.
    pub bodies: Vec<(String, Vec<String>)>,
    pub warnings: Vec<String>,
}

pub(crate) fn rotation(rpy: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner()
}

/// Reads a URDF into a model the multibody builder takes, with a report.
pub fn read_urdf(path: &Path) -> Result<(LoadedModel, UrdfReport), InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| InputError::unreadable(path, &e))?;
    read_urdf_text(path, &text)
}

/// [`read_urdf`] of the text of a URDF at `path` (meshes are looked up beside it).
pub fn read_urdf_text(path: &Path, text: &str) -> Result<(LoadedModel, UrdfReport), InputError> {
    let fail = |position: Option<(usize, usize)>, message: String| InputError {
        file: path.to_path_buf(),
        position,
        key: String::new(),
        message,
    };
    let line_of = |offset: usize| {
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        (line, col)
    };
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        fail(
            Some((e.pos().row as usize, e.pos().col as usize)),
            format!("not well-formed XML: {e}"),
        )
    })?;
    let findings =
        crate::urdf_check::check_urdf(&doc).map_err(|f| fail(Some(f.position), f.message))?;
    // Positions of <link> and <joint> elements (direct children of <robot>), in order.
    let mut link_at: Vec<(String, (usize, usize))> = Vec::new();
    let mut joint_at: Vec<(String, (usize, usize))> = Vec::new();
    for node in doc.root_element().children().filter(|n| n.is_element()) {
        let name = node.attribute("name").unwrap_or("").to_string();
        let pos = line_of(node.range().start);
        match node.tag_name().name() {
            "link" => link_at.push((name, pos)),
            "joint" => joint_at.push((name, pos)),
            _ => {}
        }
    }
    let mut seen = HashMap::new();
    for (name, pos) in &link_at {
        if seen.insert(name.clone(), *pos).is_some() {
            return Err(fail(Some(*pos), format!("duplicate link name `{name}`")));
        }
    }
    let link_pos: HashMap<String, (usize, usize)> = seen;
    let mut joint_pos = HashMap::new();
    for (name, pos) in &joint_at {
        if joint_pos.insert(name.clone(), *pos).is_some() {
            return Err(fail(Some(*pos), format!("duplicate joint name `{name}`")));
        }
    }
    let mut robot =
        urdf_rs::read_from_string(text).map_err(|e| fail(None, format!("URDF: {e}")))?;
    // `world` named as a parent but not declared is the ground (Drake, Gazebo convention).
    if robot.joints.iter().any(|j| j.parent.link == "world")
        && !robot.links.iter().any(|l| l.name == "world")
    {
        robot.links.push(urdf_rs::Link {
            name: "world".to_string(),
            inertial: Default::default(),
            visual: vec![],
            collision: vec![],
        });
    }
    let jpos = |name: &str| joint_pos.get(name).copied();
    let lpos = |name: &str| link_pos.get(name).copied();
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for j in &robot.joints {
        let (p, c) = (j.parent.link.as_str(), j.child.link.as_str());
        for (role, l) in [("parent", p), ("child", c)] {
            if !links.contains_key(l) {
                return Err(fail(
                    jpos(&j.name),
                    format!("joint `{}` names a missing {role} link `{l}`", j.name),
                ));
            }
        }
        if p == c {
            return Err(fail(
                jpos(&j.name),
                format!("joint `{}` connects link `{p}` to itself", j.name),
            ));
        }
        if let Some(other) = parent_joint.insert(c, j) {
            return Err(fail(
                jpos(&j.name),
                format!(
                    "link `{c}` has two parents (joints `{}` and `{}`)",
                    other.name, j.name
                ),
            ));
        }
        let moving = !matches!(
            j.joint_type,
            urdf_rs::JointType::Fixed | urdf_rs::JointType::Floating
        );
        if moving && Vector3::from(j.axis.xyz.0).norm() == 0.0 {
            return Err(fail(
                jpos(&j.name),
                format!("joint `{}` has a zero axis", j.name),
            ));
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    if roots.is_empty() {
        return Err(fail(
            None,
            "the links form a kinematic loop (no root link)".to_string(),
        ));
    }
    if roots.len() > 1 {
        return Err(fail(
            lpos(roots[1]),
            format!(
                "several root links ({}): a URDF is one tree",
                roots.join(", ")
            ),
        ));
    }
    let root = roots[0];
    // World poses at the zero configuration, by walking down from the root.
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let start = mimic_starts(&robot, &jpos, &fail)?;
    let mut pose: HashMap<&str, (Matrix3<f64>, Vector3<f64>)> = HashMap::new();
    pose.insert(root, (Matrix3::identity(), Vector3::zeros()));
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let l = order[k];
        let (r, x) = pose[l];
        for j in children.get(l).map(|v| v.as_slice()).unwrap_or(&[]) {
            let c = j.child.link.as_str();
            let mut rj = rotation(j.origin.rpy.0);
            let mut xj = Vector3::from(j.origin.xyz.0);
            if let Some(&q0) = start.get(j.name.as_str()) {
                let axis = Vector3::from(j.axis.xyz.0).normalize();
                if j.joint_type == urdf_rs::JointType::Prismatic {
                    xj += rj * axis * q0;
                } else {
                    rj *= Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), q0)
                        .into_inner();
                }
            }
            pose.insert(c, (r * rj, x + r * xj));
            order.push(c);
        }
        k += 1;
    }
    if let Some(l) = robot
        .links
        .iter()
        .find(|l| !pose.contains_key(l.name.as_str()))
    {
        return Err(fail(
            lpos(&l.name),
            format!("link `{}` is on a kinematic loop", l.name),
        ));
    }
    // Groups of links joined by fixed joints; the group's first link names the body.
    let mut group: HashMap<&str, &str> = HashMap::new();
    for &l in &order {
        let g = match parent_joint.get(l) {
            Some(j) if j.joint_type == urdf_rs::JointType::Fixed => group[j.parent.link.as_str()],
            _ => l,
        };
        group.insert(l, g);
    }
    let mut report = UrdfReport {
        robot: robot.name.clone(),
        links: robot.links.len(),
        joints: robot.joints.len(),
        ..Default::default()
    };
    report.warnings.extend(findings.into_iter().map(|f| {
        format!(
            "{}:{}:{}: {}",
            path.display(),
            f.position.0,
            f.position.1,
            f.message
        )
    }));
    let base = path.parent().unwrap_or(Path::new("."));
    for l in &robot.links {
        for g in l
            .visual
            .iter()
            .map(|v| &v.geometry)
            .chain(l.collision.iter().map(|c| &c.geometry))
        {
            if let urdf_rs::Geometry::Mesh { filename, .. } = g {
                if resolve_mesh(base, filename).is_none() {
                    report.warnings.push(format!(
                        "{}:{}: mesh `{filename}` of link `{}` not found; geometry dropped",
                        path.display(),
                        lpos(&l.name).map_or(0, |p| p.0),
                        l.name
                    ));
                }
            }
        }
    }
    // Lump each group: mass, centre of mass and inertia (world), then in the body frame.
    let ground = root == "world" && links[root].inertial.mass.value == 0.0;
    let mut bodies: BTreeMap<usize, Group> = BTreeMap::new();
    let index_of: HashMap<&str, usize> = order.iter().enumerate().map(|(i, l)| (*l, i)).collect();
    for &l in &order {
        let link = links[l];
        let m = link.inertial.mass.value;
        let ine = &link.inertial.inertia;
        let i_local = Matrix3::new(
            ine.ixx, ine.ixy, ine.ixz, ine.ixy, ine.iyy, ine.iyz, ine.ixz, ine.iyz, ine.izz,
        );
        if m < 0.0 || !m.is_finite() {
            return Err(fail(lpos(l), format!("link `{l}` has a negative mass {m}")));
        }
        report.total_mass += m;
        let g = group[l];
        let entry = bodies.entry(index_of[g]).or_insert_with(|| {
            (
                g.to_string(),
                0.0,
                Vector3::zeros(),
                Matrix3::zeros(),
                vec![],
            )
        });
        entry.4.push(l.to_string());
        if m == 0.0 {
            continue;
        }
        let (r, x) = pose[l];
        let ri = r * rotation(link.inertial.origin.rpy.0);
        let c = x + r * Vector3::from(link.inertial.origin.xyz.0);
        // Accumulate first and second moments in the world: Σm, Σm c, Σ(R I Rᵀ + m (|c|² 1 − c cᵀ)).
        entry.1 += m;
        entry.2 += m * c;
        entry.3 += ri * i_local * ri.transpose()
            + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
    }
    let mut model = parse_model(path, format!("name = {:?}\n", robot.name))?;
    let lm = &mut model.model;
    lm.description = format!("URDF robot `{}`", robot.name);
    lm.gravity = Some(vec![0.0, 0.0, -9.81]);
    let body_name = |g: &str| {
        if ground && g == root {
            "ground".to_string()
        } else {
            g.to_string()
        }
    };
    for (name, m, mc, second, members) in bodies.values() {
        if ground && name == root {
            continue;
        }
        let (r, x) = pose[name.as_str()];
        let (m, c, i_body) = if *m == 0.0 {
            // A massless moving link (kinematic frames, steering knuckles without inertial):
            // a regularizing point-like mass keeps the iteration matrix regular.
            let m_reg = MASSLESS_FRACTION * report.total_mass.max(1.0);
            let i_reg = m_reg * MASSLESS_RADIUS * MASSLESS_RADIUS;
            report.warnings.push(format!(
                "{}:{}: link `{name}` moves but carries no mass; given {m_reg:.3e} kg and {i_reg:.3e} kg m² to keep the model regular",
                path.display(),
                lpos(name).map_or(0, |p| p.0)
            ));
            (m_reg, x, Matrix3::identity() * i_reg)
        } else {
            let c = mc / *m;
            let i_world =
                second - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * *m;
            (*m, c, r.transpose() * i_world * r)
        };
        let m = &m;
        let eig = nalgebra::SymmetricEigen::new(0.5 * (i_body + i_body.transpose())).eigenvalues;
        let (a, b, d) = (eig[0], eig[1], eig[2]);
        let tol = 1e-12 * (a.abs() + b.abs() + d.abs());
        if eig.iter().any(|&l| l <= 0.0) || a > b + d + tol || b > a + d + tol || d > a + b + tol {
            return Err(fail(
                lpos(name),
                format!("link `{name}` (with {members:?}) has a non-positive-definite inertia (principal moments {a:.4e}, {b:.4e}, {d:.4e})"),
            ));
        }
        let rot = Rotation3::from_matrix(&r);
        let orientation = rot.axis_angle().map(|(axis, angle)| AxisAngleInput {
            axis: [axis[0], axis[1], axis[2]],
            angle_deg: angle.to_degrees(),
        });
        lm.bodies.push(BodyInput {
            name: name.clone(),
            mass: *m,
            inertia: [
                i_body[(0, 0)],
                i_body[(1, 1)],
                i_body[(2, 2)],
                i_body[(0, 1)],
                i_body[(0, 2)],
                i_body[(1, 2)],
            ],
            position: [c[0], c[1], c[2]],
            orientation,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            visual: members
                .iter()
                .flat_map(|l| link_visuals(&robot, links[l.as_str()], pose[l.as_str()], base))
                .collect(),
        });
        report.bodies.push((name.clone(), members.clone()));
    }
    for j in &robot.joints {
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed | urdf_rs::JointType::Floating => continue,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => "revolute",
            urdf_rs::JointType::Prismatic => "prismatic",
            urdf_rs::JointType::Spherical => "spherical",
            urdf_rs::JointType::Planar => {
                return Err(fail(
                    jpos(&j.name),
                    format!("joint `{}`: planar joints are not supported yet", j.name),
                ))
            }
        };
        let limits = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic => {
                let q0 = start.get(j.name.as_str()).copied().unwrap_or(0.0);
                let revolute = j.joint_type == urdf_rs::JointType::Revolute;
                let (limits, warning) =
                    joint_limits(&j.name, j.limit.lower, j.limit.upper, q0, revolute);
                if let Some(w) = warning {
                    let line = jpos(&j.name).map_or(0, |p| p.0);
                    report
                        .warnings
                        .push(format!("{}:{line}: {w}", path.display()));
                }
                limits
            }
            _ => None,
        };
        let c = j.child.link.as_str();
        let (r, x) = pose[c];
        let axis = r * Vector3::from(j.axis.xyz.0).normalize();
        lm.joints.push(JointInput {
            name: j.name.clone(),
            kind: kind.to_string(),
            parent: JointEnd::Named(body_name(group[j.parent.link.as_str()])),
            child: JointEnd::Named(body_name(group[c])),
            position: Some([x[0], x[1], x[2]]),
            axis: Some([axis[0], axis[1], axis[2]]),
            gradients: false,
            motor: None,
            mimic: j.mimic.as_ref().map(|m| MimicInput {
                joint: m.joint.clone(),
                multiplier: m.multiplier.unwrap_or(1.0),
            }),
            limits,
        });
    }
    Ok((model, report))
}

/// A revolute or prismatic joint's `<limit lower upper>` as stop limits from its start
/// coordinate q₀, or a warning why they are not enforced: an empty range (URDF's default
/// [0, 0] when `lower` and `upper` are left out), a revolute range reaching past ±π (the
/// stop measures the angle in (−π, π]; a range of a full turn or more limits nothing), or a
/// start outside the range.
fn joint_limits(
    name: &str,
    lower: f64,
    upper: f64,
    q0: f64,
    revolute: bool,
) -> (Option<JointLimitsInput>, Option<String>) {
    use std::f64::consts::PI;
    let refuse = |why: String| {
        (
            None,
            Some(format!(
                "joint `{name}`: limits [{lower}, {upper}] not enforced: {why}"
            )),
        )
    };
    if lower >= upper {
        return refuse("an empty range (URDF's default when lower and upper are left out)".into());
    }
    if revolute && upper - lower >= 2.0 * PI {
        return (None, None);
    }
    let (l, u) = (lower - q0, upper - q0);
    if !(l <= 0.0 && 0.0 <= u) {
        return refuse(format!("the joint starts outside them, at {q0}"));
    }
    if revolute && (l <= -PI || u >= PI) {
        return refuse("a stop measures the angle within ±π of the start".into());
    }
    let limits = JointLimitsInput {
        lower: l,
        upper: u,
        stiffness: None,
        damping: None,
    };
    (Some(limits), None)
}

/// The start coordinate q₀ = o + m q₀(leader) of each mimic follower with a non-zero one
/// (free joints start at 0); a missing leader or a cycle of mimics is an error.
fn mimic_starts<'a>(
    robot: &'a urdf_rs::Robot,
    jpos: &dyn Fn(&str) -> Option<(usize, usize)>,
    fail: &dyn Fn(Option<(usize, usize)>, String) -> InputError,
) -> Result<HashMap<&'a str, f64>, InputError> {
    let by_name: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let mut out = HashMap::new();
    for j in &robot.joints {
        let mut chain = vec![j.name.as_str()];
        let (mut q0, mut gain) = (0.0, 1.0);
        let mut at = j;
        while let Some(m) = &at.mimic {
            let Some(&leader) = by_name.get(m.joint.as_str()) else {
                return Err(fail(
                    jpos(&at.name),
                    format!("joint `{}` mimics a missing joint `{}`", at.name, m.joint),
                ));
            };
            if matches!(
                leader.joint_type,
                urdf_rs::JointType::Fixed
                    | urdf_rs::JointType::Floating
                    | urdf_rs::JointType::Planar
                    | urdf_rs::JointType::Spherical
            ) || matches!(
                at.joint_type,
                urdf_rs::JointType::Fixed
                    | urdf_rs::JointType::Floating
                    | urdf_rs::JointType::Planar
                    | urdf_rs::JointType::Spherical
            ) {
                return Err(fail(
                    jpos(&at.name),
                    format!(
                        "joint `{}` mimics `{}`: mimic couples revolute, continuous and prismatic joints",
                        at.name, leader.name
                    ),
                ));
            }
            if chain.contains(&leader.name.as_str()) {
                chain.push(&leader.name);
                return Err(fail(
                    jpos(&j.name),
                    format!("the mimic joints form a cycle ({})", chain.join(" → ")),
                ));
            }
            chain.push(&leader.name);
            q0 += gain * m.offset.unwrap_or(0.0);
            gain *= m.multiplier.unwrap_or(1.0);
            at = leader;
        }
        if q0 != 0.0 {
            out.insert(j.name.as_str(), q0);
        }
    }
    Ok(out)
}

/// An assembly that names a `urdf`: the URDF's bodies and joints join the assembly's own
/// content. Each link named by a tire's `wheel` becomes an ANCF reference node (eq. 8 mass
/// from its inertial; its joints attach to the node's frame), the tire is centred on the
/// link origin about its joint axis, and both bead edges are tied rigidly to the node
/// (eq. 7), so those constraints are eliminated at preprocessing. Gravity is the URDF's
/// unless the assembly gives one. An assembly `[[joint]]` with a URDF joint's name replaces
/// it (its position and axis default to the URDF joint's). Returns the assembly unchanged
/// when it names no URDF.
pub fn merge_urdf(loaded: LoadedModel) -> Result<(LoadedModel, Option<UrdfReport>), InputError> {
    use icada_formats::model_file::{ConnectionInput, NodeRef, ReferenceNodeInput};
    use icada_formats::KeyPath;
    let Some(rel) = loaded.model.urdf.clone() else {
        return Ok((loaded, None));
    };
    let path = crate::input::relative_to(&loaded.path, &rel);
    let (robot, report) = read_urdf(&path)?;
    let mut model = loaded.model.clone();
    let mut bodies = robot.model.bodies;
    let mut joints = robot.model.joints;
    for (i, tire) in loaded.model.tires.iter().enumerate() {
        let Some(link) = &tire.wheel else { continue };
        let at = KeyPath::default().key("tire").index(i).key("wheel");
        let Some(bi) = bodies.iter().position(|b| &b.name == link) else {
            let lumped = report
                .bodies
                .iter()
                .find(|(_, members)| members.contains(link))
                .map(|(b, _)| b.clone());
            let msg = match lumped {
                Some(b) => format!(
                    "link `{link}` is fixed to `{b}` in {}; put the tire on `{b}`",
                    path.display()
                ),
                None => format!("{} has no moving link `{link}`", path.display()),
            };
            return Err(loaded.error(&at, msg));
        };
        let body = bodies.remove(bi);
        let Some(joint) = joints
            .iter()
            .find(|j| matches!(&j.child, JointEnd::Named(c) if c == link))
        else {
            return Err(loaded.error(
                &at,
                format!(
                    "link `{link}` has no joint to a parent in {}",
                    path.display()
                ),
            ));
        };
        let origin = joint.position.expect("URDF joints carry their origin");
        let axis = joint.axis.unwrap_or([0.0, 1.0, 0.0]);
        let r = match &body.orientation {
            None => Matrix3::identity(),
            Some(o) => *Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vector3::from(o.axis)),
                o.angle_deg.to_radians(),
            )
            .matrix(),
        };
        let c = r.transpose() * (Vector3::from(body.position) - Vector3::from(origin));
        model.reference_nodes.push(ReferenceNodeInput {
            name: link.clone(),
            position: origin,
            orientation: body.orientation,
            mass: body.mass,
            center_of_mass: [c[0], c[1], c[2]],
            inertia: body.inertia,
        });
        for j in joints.iter_mut().chain(model.joints.iter_mut()) {
            for end in [&mut j.parent, &mut j.child] {
                if matches!(end, JointEnd::Named(n) if n == link) {
                    *end = JointEnd::Node {
                        mesh: link.clone(),
                        node: NodeRef::Index(0),
                    };
                }
            }
        }
        let t = &mut model.tires[i];
        t.center.get_or_insert(origin);
        t.axis.get_or_insert(axis);
        for (k, edge) in ["v0", "v1"].into_iter().enumerate() {
            model.connections.push(ConnectionInput {
                name: format!("{}-bead-{}", tire.name, k + 1),
                kind: "rigid".into(),
                reference: link.clone(),
                mesh: Some(tire.name.clone()),
                nodes: Some(NodeRef::Named(edge.into())),
                child: None,
                axis: None,
            });
        }
    }
    model.bodies.extend(bodies);
    // An assembly joint named like a URDF joint replaces it; where and about what axis
    // default to the URDF's.
    for own in model.joints.iter_mut() {
        if let Some(k) = joints.iter().position(|u| u.name == own.name) {
            let urdf_joint = joints.remove(k);
            if own.position.is_none() {
                own.position = urdf_joint.position;
            }
            if own.axis.is_none() {
                own.axis = urdf_joint.axis;
            }
        }
    }
    model.joints.extend(joints);
    if model.gravity.is_none() {
        model.gravity = robot.model.gravity;
    }
    Ok((
        LoadedModel {
            path: loaded.path,
            text: loaded.text,
            model,
            origins: loaded.origins,
        },
        Some(report),
    ))
}
