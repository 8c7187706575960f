//! End-to-end tests of the `icada` binary on real models: modes, URDF vehicles, export,
//! FFR frames and multibody statics.

mod common;

use common::{icada, payloads, sample, shared_data};
use std::path::Path;

#[test]
fn modes_json_lists_frequencies() {
    let model = sample("cable_cantilever.toml");
    let (code, out, err) = icada(&["modes", model.to_str().unwrap(), "--count", "3", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    let f1 = modes[0]["frequency_hz"].as_f64().unwrap();
    // Euler–Bernoulli: 8.179899 Hz.
    assert!((f1 - 8.179899304).abs() < 1e-6, "{f1}");
    let (code, _, err) = icada(&["modes", sample("double_pendulum.toml").to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("not supported"), "{err}");
}

/// Sum of `<mass value="…"/>` in a URDF, read independently of the importer.
fn file_mass(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    text.split("<mass")
        .skip(1)
        .map(|rest| {
            let v = rest.split("value=").nth(1).unwrap();
            let q = v.chars().next().unwrap();
            v[1..]
                .split(q)
                .next()
                .unwrap()
                .trim()
                .parse::<f64>()
                .unwrap()
        })
        .sum()
}

/// Real vehicle URDFs build into packages and inspect with the total mass of their
/// inertial elements (massless moving links get 1e-6 of the robot's mass, with a warning).
#[test]
fn real_urdfs_build_with_their_total_mass() {
    let files = [
        "husky_bullet3/husky_fixed.urdf",
        "clearpath_jackal/jackal.urdf",
        "cifasis_weed_robot/weed_robot.urdf",
        "urdf_rs_sample/sample.urdf",
        "clearpath_warthog/warthog.urdf",
        "audibot/audibot.urdf",
        "mit_racecar_bullet3/racecar_fixed.urdf",
    ];
    let tmp = common::temp_dir();
    let dir = tmp.path();
    for rel in files {
        let path = shared_data(rel);
        if !path.exists() {
            panic!("missing shared data file {}", path.display());
        }
        let pkg = dir.join("robot.icpkg");
        let (code, out, err) = icada(&[
            "build",
            path.to_str().unwrap(),
            "-o",
            pkg.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 0, "{rel}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let expected = file_mass(&path);
        let total = v["total_mass"].as_f64().unwrap();
        assert!(
            (total - expected).abs() <= 1e-5 * expected,
            "{rel}: {total} vs {expected}"
        );
        assert!(!v["bodies"].as_array().unwrap().is_empty());
        let (code, _, err) = icada(&["inspect", pkg.to_str().unwrap()]);
        assert_eq!(code, 0, "{rel}: {err}");
    }
}

/// Broken URDFs give one-line errors with file and line, never a panic.
#[test]
fn broken_urdfs_are_reported_with_file_and_line() {
    let cases = [
        ("husky_bullet3/husky.urdf", "unexpanded xacro", true),
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_double.urdf",
            "duplicate link name",
            true,
        ),
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_double_joint.urdf",
            "duplicate joint name",
            true,
        ),
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_loop.urdf",
            "kinematic loop",
            false,
        ),
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_parent_itself.urdf",
            "to itself",
            true,
        ),
        // Issue 18: a garbage character in a vector was accepted (urdf-rs reads "0 0 1 }").
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_bracket.urdf",
            ":9:20: `<origin rpy=\"0 0 1 }\">` of joint `fl_caster_rotation_joint`: `}` is not a finite number",
            true,
        ),
        // Issue 18: refused for its real fault, not for a `${` inside a comment.
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_no_filename_in_mesh.urdf",
            "`<mesh>` of link `base_link` lacks its `filename` attribute",
            true,
        ),
        // Issue 18: urdf-rs said "Expected token XmlEvent::EndElement …, found StartElement(material, …)".
        (
            "mit_racecar_bullet3/racecar.urdf",
            "`<material>` inside `<geometry>` of link",
            true,
        ),
        (
            "mit_racecar_bullet3/racecar_differential.urdf",
            "holds 4 numbers, not 3",
            true,
        ),
        // Issue 18: urdf-rs said "custom: unknown variant `ball`".
        (
            "bad_inputs_drake/joint_parsing_test_tag_mismatch_2.urdf",
            "joint `ball_joint`: type `ball` is not URDF; use `spherical`",
            true,
        ),
        // urdf-rs read a `<drake:joint>` as a URDF joint.
        (
            "bad_inputs_drake/joint_parsing_test_tag_mismatch_1.urdf",
            "`<drake:joint>` `fixed_joint` (type `fixed`) is an extension, not URDF",
            true,
        ),
        (
            "bad_inputs_drake/joint_parsing_test.urdf",
            "is an extension, not URDF",
            true,
        ),
        (
            "bad_inputs_urdfdom_2012/fail_pr2_desc_no_joint2.urdf",
            "not well-formed XML",
            true,
        ),
        ("bad_inputs_drake/bad.urdf", "not well-formed XML", true),
    ];
    for (rel, expect, with_line) in cases {
        let path = shared_data(rel);
        let (code, _, err) = icada(&["inspect", path.to_str().unwrap()]);
        assert_ne!(code, 0, "{rel} accepted");
        assert!(err.contains(expect), "{rel}: {err}");
        assert!(
            err.contains(path.file_name().unwrap().to_str().unwrap()),
            "{rel}: {err}"
        );
        if with_line {
            let name = path.file_name().unwrap().to_str().unwrap();
            let after = err.split(name).nth(1).unwrap_or("");
            assert!(
                after.starts_with(':') && after[1..].chars().next().unwrap().is_ascii_digit(),
                "{rel} lacks a line: {err}"
            );
        }
        assert_eq!(err.trim().lines().count(), 1, "{rel}: {err}");
    }
}

/// A free-floating URDF vehicle under gravity conserves energy (rigid bodies, joints).
#[test]
fn urdf_vehicle_runs() {
    let path = shared_data("clearpath_jackal/jackal.urdf");
    let (code, out, err) = icada(&[
        "run",
        path.to_str().unwrap(),
        "--t-end",
        "0.1",
        "--dt",
        "1e-3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["energy_error_max"].as_f64().unwrap() < 1e-9, "{v}");
    assert!(v["max_position_violation"].as_f64().unwrap() < 1e-9, "{v}");
}

/// `icada export --surface OUT.glb` writes a binary glTF of the tessellated tire (grooves
/// included); `--mesh OUT.glb` is the same, unknown formats are refused.
#[test]
fn export_writes_gltf_surfaces() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let out = dir.join("tire.glb");
    let model = sample("tire_tread_grooves.toml");
    let (code, _, err) = icada(&[
        "export",
        model.to_str().unwrap(),
        "--surface",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    assert_eq!(doc["meshes"][0]["name"], "tire");
    let bad = dir.join("tire.obj");
    let (code, _, err) = icada(&[
        "export",
        model.to_str().unwrap(),
        "--mesh",
        bad.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("unsupported mesh format"), "{err}");
}

/// `icada modes DIR` on the FSAE frame tables: 15 elastic free–free modes in JSON (the
/// same values as `icada validate fsae-frame`) and the mode shapes as VTK.
#[test]
fn modes_of_a_frame_table_directory() {
    let dir = shared_data("fe_chassis_frame_xangoer");
    let tmp = common::temp_dir();
    let vtk = tmp.path().join("fsae.vtu");
    let (code, out, err) = icada(&[
        "modes",
        dir.to_str().unwrap(),
        "--count",
        "15",
        "--json",
        "--vtk",
        vtk.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 15);
    assert_eq!(modes[0]["mode"], 1);
    let f1 = modes[0]["frequency_hz"].as_f64().unwrap();
    assert!((f1 - 35.409).abs() < 1e-3, "{f1}");
    let text = std::fs::read_to_string(&vtk).unwrap();
    assert!(text.contains("Name=\"mode 15 ("));
}

/// The FSAE frame as a 15-mode FFR body: `icada run` writes each FFR probe's deformation and
/// tube axial stresses, raw and low-passed, to MCAP and CSV; `icada modes` lists the kept
/// modes; `icada inspect` the reference conditions; a cut-off above Nyquist is one line.
#[test]
fn fsae_frame_ffr_run_probes_modes_and_inspect() {
    let model = sample("fsae_frame.toml");
    let m = model.to_str().unwrap();
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let (mcap_path, csv_path) = (dir.join("fsae.mcap"), dir.join("fsae.csv"));
    let (code, _, err) = icada(&[
        "run",
        m,
        "--t-end",
        "0.1",
        "--lowpass",
        "20",
        "-o",
        mcap_path.to_str().unwrap(),
        "--csv",
        csv_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let records: Vec<serde_json::Value> = payloads(&mcap_path)
        .into_iter()
        .filter(|(t, _)| t == "/ffr/chassis/hoop-top")
        .map(|(_, d)| serde_json::from_slice(&d).unwrap())
        .collect();
    assert_eq!(records.len(), 11, "t = 0, 0.01, …, 0.1");
    let last = records.last().unwrap();
    assert_eq!(last["deformation"].as_array().unwrap().len(), 3);
    let stresses = last["axial_stress"].as_object().unwrap();
    assert!(!stresses.is_empty());
    assert_eq!(
        last["axial_stress_filtered"].as_object().unwrap().len(),
        stresses.len()
    );
    // The frame sags under gravity: the hoop top moves.
    let dz = last["deformation"][2].as_f64().unwrap();
    assert!(dz.abs() > 1e-7, "{dz}");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("chassis_q15") && header.contains("chassis.hoop-top_sigma["));
    assert!(header.contains("chassis.hoop-top_sigma_bending["));
    assert!(header.contains("_filtered"));
    assert_eq!(csv.lines().count(), 12);
    // Above the Nyquist rate of the 0.01 s output.
    let (code, _, err) = icada(&["run", m, "--t-end", "0.1", "--lowpass", "80"]);
    assert_eq!(code, 1);
    assert!(err.contains("below half the output rate"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");

    let (code, out, err) = icada(&["modes", m, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["kind"], "ffr-bodies");
    let modes = v["bodies"][0]["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 15);
    // Reduced-frame frequencies of the closing note (2 elements per tube): 11.804 Hz first.
    let f1 = modes[0]["frequency_hz"].as_f64().unwrap();
    assert!((f1 - 11.804).abs() < 1e-3, "{f1}");
    assert_eq!(modes[5]["damping_ratio"], 0.05);

    let (code, out, err) = icada(&["inspect", m]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("ffr body chassis: 129 frame nodes, 178 beam elements"),
        "{out}"
    );
    assert!(
        out.contains("reference conditions: 0.x 0.y 0.z 1.x 1.z 2.x"),
        "{out}"
    );
}

/// `icada static` on an assembly with bodies and joints solves the multibody equilibrium:
/// the FSAE frame on its four supports reports its pose, modal coordinates and the
/// supports' forces, which carry its weight (44.6456 kg × 9.81); a vehicle that nothing
/// ties to the ground (the Jackal without ground contact) is one error naming its parts.
#[test]
fn static_solves_multibody_assemblies() {
    let path = sample("fsae_frame.toml");
    let (code, out, err) = icada(&["static", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["converged"], true);
    assert_eq!(v["bodies"][0]["name"], "chassis");
    assert_eq!(
        v["bodies"][0]["modal_coordinates"]
            .as_array()
            .unwrap()
            .len(),
        15
    );
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 4);
    let lift: f64 = joints.iter().map(|j| j["force"][2].as_f64().unwrap()).sum();
    let weight = 44.6456 * 9.81;
    assert!((lift - weight).abs() < 1e-4 * weight, "{lift} vs {weight}");
    let probes = v["ffr_probes"].as_array().unwrap();
    assert_eq!(probes.len(), 2);
    assert_eq!(probes[0]["probe"], "hoop-top");
    assert!(probes[0]["deformation"][2].as_f64().unwrap().is_finite());
    assert!(!probes[0]["axial_stress"].as_array().unwrap().is_empty());
    // Extreme-fiber stress = |axial| + bending, element by element.
    for ((a, b), m) in probes[0]["axial_stress"]
        .as_array()
        .unwrap()
        .iter()
        .zip(probes[0]["bending_stress"].as_array().unwrap())
        .zip(probes[0]["max_normal_stress"].as_array().unwrap())
    {
        let (a, b, m) = (
            a[1].as_f64().unwrap(),
            b[1].as_f64().unwrap(),
            m[1].as_f64().unwrap(),
        );
        assert!(b >= 0.0 && (m - (a.abs() + b)).abs() <= 1e-9 * m.abs().max(1.0));
    }
    // inspect lists the springs and their ends (FFR mesh nodes as body.node).
    let springs_model = sample("fsae_frame_on_springs.toml");
    let (code, out, err) = icada(&["inspect", springs_model.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let springs = v["springs"].as_array().unwrap();
    assert_eq!(springs.len(), 12);
    assert_eq!(springs[0]["name"], "front-left-spring");
    assert_eq!(springs[0]["parent"], "ground");
    assert_eq!(springs[0]["child"], "chassis.0");
    assert_eq!(springs[0]["stiffness"], serde_json::json!([2.0e4]));
    let jackal = sample("jackal_flexible_tires.toml");
    let (code, _, err) = icada(&["static", jackal.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("body `base_link`, the ANCF meshes: no chain of joints"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// Issue 18: `icada modes --count 4` was ignored for FFR bodies (all 15 kept modes printed).
#[test]
fn modes_count_applies_to_ffr_bodies() {
    let model = sample("fsae_frame.toml");
    let (code, out, err) = icada(&["modes", model.to_str().unwrap(), "--count", "4", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["bodies"][0]["modes"].as_array().unwrap().len(), 4);
    assert_eq!(v["bodies"][0]["kept_modes"], 15);
    let (code, out, err) = icada(&["modes", model.to_str().unwrap(), "--count", "4"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("15 kept modes under its reference conditions; the lowest 4"),
        "{out}"
    );
    assert_eq!(
        out.lines()
            .filter(|l| l.trim_start().starts_with("mode"))
            .count(),
        4
    );
}

/// Issue 18: the rigid-body modes of a free structure printed as small negative Hz. The
/// free–free planar cable has three (two translations, one rotation): 0 Hz and "rigid"; its
/// first elastic mode is the free–free Euler–Bernoulli beam's, (4.7300)² / (2π L²) √(EI/ρA) = 52.06 Hz
/// (E = 2e11 Pa, ρ = 7800 kg/m³, 0.01 m square, L = 1 m), within 1e-4 at 30 cubic elements.
#[test]
fn rigid_body_modes_print_as_zero_and_rigid() {
    let text = std::fs::read_to_string(sample("cable_cantilever.toml"))
        .unwrap()
        .replace(
            "[[clamp]]\nbeam = \"cable\"\nnode = \"first\"\ncoordinates = [\"all\"]\n",
            "",
        );
    assert!(!text.contains("[[clamp]]"));
    let file = common::temp_file("free_cable.toml", &text);
    let (code, out, err) = icada(&["modes", file.to_str().unwrap(), "--count", "4", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = v["modes"].as_array().unwrap();
    for m in &modes[..3] {
        assert_eq!(m["rigid"], true, "{m}");
        assert_eq!(m["frequency_hz"], 0.0, "{m}");
    }
    assert_eq!(modes[3]["rigid"], false);
    let (e, rho, side, l) = (2e11_f64, 7800.0_f64, 0.01_f64, 1.0_f64);
    let (area, inertia) = (side * side, side.powi(4) / 12.0);
    let beta_l = 4.730_040_745_f64;
    let expected = beta_l * beta_l / (2.0 * std::f64::consts::PI * l * l)
        * (e * inertia / (rho * area)).sqrt();
    let f = modes[3]["frequency_hz"].as_f64().unwrap();
    assert!((f - expected).abs() < 1e-4 * expected, "{f} vs {expected}");
    let (code, out, err) = icada(&["modes", file.to_str().unwrap(), "--count", "4"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(3 rigid-body)"), "{out}");
    assert_eq!(out.matches("rigid\n").count(), 3, "{out}");
    assert!(!out.contains(" -"), "{out}");
}
