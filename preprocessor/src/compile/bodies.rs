//! `[[body]]` → rigid bodies (mass, inertia checked positive definite and against the
//! triangle inequality, initial pose and twist) and `[[body_load]]` → applied body forces
//! and torques with their time histories.

use super::*;
use crate::frames::orientation_of;
use icada_solver::multibody::body::{Body, BodyKind};
use icada_solver::multibody::rigid::RigidInertia;
use icada_solver::multibody::system::BodyLoad;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Body indices by name.
pub(super) type BodyNames = HashMap<String, usize>;

/// Adds every `[[body]]`; returns the body indices by name.
pub(super) fn add_bodies(
    loaded: &LoadedModel,
    system: &mut MultibodySystem,
) -> Result<BodyNames, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    if !(m.bodies.is_empty() && m.ffr_bodies.is_empty()) && system.structural.dimension != 3 {
        return Err(err(
            root("body"),
            "rigid bodies need a spatial (3-D) model; the meshes are planar".to_string(),
        ));
    }
    let mut names = BodyNames::new();
    for (i, b) in m.bodies.iter().enumerate() {
        let at = |k: &str| root("body").index(i).key(k);
        if !(b.mass > 0.0 && b.mass.is_finite()) {
            return Err(err(at("mass"), format!("must be positive, got {}", b.mass)));
        }
        let [ixx, iyy, izz, ixy, ixz, iyz] = b.inertia;
        let inertia = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let eig = SymmetricEigen::new(inertia).eigenvalues;
        let (e0, e1, e2) = (eig[0], eig[1], eig[2]);
        if eig.iter().any(|&l| l.is_nan() || l <= 0.0)
            || e0 > e1 + e2 + 1e-12 * (e0 + e1 + e2)
            || e1 > e0 + e2 + 1e-12 * (e0 + e1 + e2)
            || e2 > e0 + e1 + 1e-12 * (e0 + e1 + e2)
        {
            return Err(err(at("inertia"), format!("is not a physical inertia (principal moments {e0:.4e}, {e1:.4e}, {e2:.4e} must be positive and satisfy the triangle inequality)")));
        }
        let orientation = orientation_of(b.orientation).ok_or_else(|| {
            err(
                at("orientation").key("axis"),
                "must be a non-zero vector".to_string(),
            )
        })?;
        if names.insert(b.name.clone(), i).is_some() || b.name == "ground" {
            return Err(err(
                at("name"),
                format!("duplicate or reserved body name `{}`", b.name),
            ));
        }
        system.bodies.push(Body {
            name: b.name.clone(),
            position: Vector3::from(b.position),
            orientation,
            velocity: Vector3::from(b.velocity),
            angular_velocity: Vector3::from(b.angular_velocity),
            kind: BodyKind::Rigid(RigidInertia {
                mass: b.mass,
                inertia,
            }),
        });
    }
    Ok(names)
}

/// Adds every `[[body_load]]` on the bodies named in it.
pub(super) fn add_body_loads(
    loaded: &LoadedModel,
    names: &BodyNames,
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    for (i, l) in m.body_loads.iter().enumerate() {
        let at = |k: &str| root("body_load").index(i).key(k);
        let b = *names
            .get(&l.body)
            .ok_or_else(|| err(at("body"), format!("no body named `{}`", l.body)))?;
        if l.force.iter().chain(&l.torque).any(|x| !x.is_finite()) {
            return Err(err(
                root("body_load").index(i),
                "force and torque must be finite".to_string(),
            ));
        }
        let function = match &l.time {
            None => icada_solver::time_function::TimeFunction::Constant,
            Some(t) => time_function_of(t).map_err(|msg| err(at("time"), msg))?,
        };
        system.body_loads.push(BodyLoad {
            body: b,
            force: Vector3::from(l.force),
            torque: Vector3::from(l.torque),
            function,
        });
    }
    Ok(())
}
