//! Issue 18: the URDF's `<visual>` boxes, cylinders, spheres and meshes of rigid bodies in
//! the results' `/scene`, decoded from the MCAP: one entity per body on the body's `/tf`
//! frame (locked to it), each shape at its place in the body frame (the link pose and the
//! visual's origin, less the body's centre of mass), with its material's colour; meshes
//! embedded byte for byte.

mod common;

use common::icada;
use foxglove::messages::{FrameTransform, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The first `/scene` update and the `/tf` transforms at t = 0 of a run's MCAP.
fn first_scene_and_frames(path: &std::path::Path) -> (SceneUpdate, Vec<FrameTransform>) {
    let bytes = std::fs::read(path).unwrap();
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    let scene = messages
        .iter()
        .find(|m| m.channel.topic == "/scene")
        .map(|m| SceneUpdate::decode(&m.data[..]).unwrap())
        .expect("a /scene update");
    let frames = messages
        .iter()
        .filter(|m| m.channel.topic == "/tf" && m.log_time == 0)
        .map(|m| FrameTransform::decode(&m.data[..]).unwrap())
        .collect();
    (scene, frames)
}

/// Runs `model` to `t_end` at h = 1 ms into `out`; its first scene and frames.
fn run_and_read(
    model: &std::path::Path,
    t_end: &str,
    out: &std::path::Path,
) -> (SceneUpdate, Vec<FrameTransform>) {
    let (code, _, err) = icada(&[
        "run",
        model.to_str().unwrap(),
        "--t-end",
        t_end,
        "--dt",
        "1e-3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    first_scene_and_frames(out)
}

const ROBOT: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.4 0.2 0.1"/></geometry>
      <material name="blue"/></visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry></visual>
    <visual><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material></visual>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
  </joint>
</robot>
"#;

#[test]
fn urdf_boxes_cylinders_and_spheres_sit_on_their_bodies_frames() {
    let urdf = common::temp_file("arm.urdf", ROBOT);
    let out = urdf.with_extension("mcap");
    let (scene, frames) = run_and_read(&urdf, "0.01", &out);
    assert_eq!(scene.entities.len(), 2);
    let entity = |body: &str| {
        scene
            .entities
            .iter()
            .find(|e| e.frame_id == body)
            .unwrap_or_else(|| panic!("an entity on frame `{body}`"))
    };
    let near = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-9);
    let position = |p: &Option<foxglove::messages::Pose>| {
        let v = p.as_ref().unwrap().position.unwrap();
        [v.x, v.y, v.z]
    };
    // The base's frame sits at its centre of mass (0.1, 0, 0): the box is 0.1 behind it.
    let base = entity("base");
    assert_eq!(base.id, "base/visual");
    assert!(base.frame_locked);
    let cube = &base.cubes[0];
    let size = cube.size.unwrap();
    assert!(near([size.x, size.y, size.z], [0.4, 0.2, 0.1]));
    assert!(near(position(&cube.pose), [-0.1, 0.0, 0.05]));
    let c = cube.color.unwrap();
    assert_eq!(
        [c.r, c.g, c.b, c.a],
        [0.0, 0.0, 1.0, 1.0],
        "the robot's `blue`"
    );
    // The arm's centre of mass is at 0.3 in the world: the cylinder's centre 0.05 ahead,
    // turned 90° about y (its axis along x), the sphere at the tip, 0.2 ahead.
    let arm = entity("arm");
    let cylinder = &arm.cylinders[0];
    let size = cylinder.size.unwrap();
    assert!(near([size.x, size.y, size.z], [0.04, 0.04, 0.3]));
    assert!(near(position(&cylinder.pose), [0.05, 0.0, 0.0]));
    let o = cylinder.pose.as_ref().unwrap().orientation.unwrap();
    let turn = UnitQuaternion::from_quaternion(Quaternion::new(o.w, o.x, o.y, o.z));
    let axis = turn * Vector3::z();
    assert!((axis - Vector3::x()).norm() < 1e-9, "cylinder axis {axis}");
    let sphere = &arm.spheres[0];
    assert!(near(position(&sphere.pose), [0.2, 0.0, 0.0]));
    assert!((sphere.size.unwrap().x - 0.1).abs() < 1e-12);
    assert_eq!(sphere.color.unwrap().r, 1.0);
    // Through /tf at t = 0 the box is where the URDF put it: (0, 0, 0.05) in the world.
    let tf = frames
        .iter()
        .find(|f| f.child_frame_id == "base")
        .expect("/tf of base");
    let t = tf.translation.unwrap();
    let r = tf.rotation.unwrap();
    let frame = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
    let world = Vector3::new(t.x, t.y, t.z) + frame * Vector3::from(position(&cube.pose));
    assert!(
        (world - Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-9,
        "{world}"
    );
    let (code, listing, err) = icada(&["inspect", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        listing.contains("kg, 1 visual shape\n") && listing.contains("kg, 2 visual shapes\n"),
        "{listing}"
    );
    // A package carries them: its run draws the same scene.
    let package = urdf.with_extension("icpkg");
    let (code, _, err) = icada(&[
        "build",
        urdf.to_str().unwrap(),
        "-o",
        package.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (from_package, _) = run_and_read(&package, "0.01", &urdf.with_extension("2.mcap"));
    assert_eq!(from_package, scene);
}

#[test]
fn the_jackals_stl_meshes_are_embedded() {
    let dir = common::temp_dir();
    let out = dir.path().join("jackal.mcap");
    let urdf = common::shared_data("clearpath_jackal/jackal.urdf");
    let (scene, _) = run_and_read(&urdf, "0.002", &out);
    let meshes = common::shared_data("clearpath_jackal/jackal_description/meshes");
    let wheel = std::fs::read(meshes.join("jackal-wheel.stl")).unwrap();
    let models: Vec<_> = scene.entities.iter().flat_map(|e| &e.models).collect();
    let wheels = models.iter().filter(|m| m.data[..] == wheel[..]).count();
    eprintln!(
        "{} entities, {} models, {wheels} wheels",
        scene.entities.len(),
        models.len()
    );
    assert_eq!(wheels, 4);
    assert!(models.iter().all(|m| m.media_type == "model/stl"));
    let base = std::fs::read(meshes.join("jackal-base.stl")).unwrap();
    assert!(models.iter().any(|m| m.data[..] == base[..]));
}

/// In an assembly: a negative size is refused naming the key; a mesh that is not there is
/// a warning and the rest is drawn.
#[test]
fn assembly_visuals_are_checked() {
    let body = |visual: &str| {
        format!(
            "name = \"v\"\n\n[[body]]\nname = \"block\"\nmass = 1.0\ninertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 1.0]\nvisual = [{visual}]\n"
        )
    };
    let text =
        body("{ shape = { kind = \"box\", size = [-0.1, 0.1, 0.1] }, position = [0.0, 0.0, 1.0] }");
    let file = common::temp_file("v.toml", &text);
    let message = common::refusal(&file, text);
    assert!(
        message.contains("body[0].visual[0].shape") && message.contains("non-negative"),
        "{message}"
    );
    let text = body("{ shape = { kind = \"mesh\", file = \"gone.stl\" }, position = [0.0, 0.0, 1.0] }, { shape = { kind = \"sphere\", radius = 0.1 }, position = [0.0, 0.0, 1.5] }");
    let file = common::temp_file("v.toml", &text);
    let pkg = common::build_text(&file, &text);
    assert!(
        pkg.record
            .warnings
            .iter()
            .any(|w| w.contains("body `block`: mesh `gone.stl` cannot be read")),
        "{:?}",
        pkg.record.warnings
    );
    assert_eq!(pkg.record.visuals.len(), 1);
    assert_eq!(pkg.record.visuals[0].position, [0.0, 0.0, 0.5]);
}
