//! End-to-end tests of the `icada` binary: JSON shapes and one-line errors on bad input.

mod common;

use common::{icada, payloads, sample};
use std::path::Path;
use std::process::Command;

#[test]
fn static_json_reports_probe_displacement() {
    let path = sample("slender_cantilever.toml");
    let (code, out, err) = icada(&["static", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    assert_eq!(v["converged"], true);
    let tip = &v["probes"][0];
    assert_eq!(tip["name"], "tip");
    // Table 15, SSM, 10 elements: −0.01994095 m.
    let uy = tip["displacement"][1].as_f64().unwrap();
    assert!((uy + 0.01994095).abs() <= 1e-6 * 0.01994095, "{uy}");
    assert!(v["iterations"].as_u64().unwrap() >= 1);
}

#[test]
fn validate_json_has_the_architecture_shape() {
    let (code, out, err) = icada(&["validate", "slender-cantilever", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let case = &v["cases"][0];
    assert_eq!(case["case"], "slender-cantilever");
    assert!(Path::new(case["sample"].as_str().unwrap()).exists());
    assert_eq!(case["unit"], "m");
    let results = case["results"].as_array().unwrap();
    assert_eq!(results.len(), 16 + 30);
    for r in results {
        for key in [
            "formulation",
            "plane",
            "elements",
            "value",
            "reference",
            "source",
            "tolerance",
            "passed",
        ] {
            assert!(r.get(key).is_some(), "missing {key} in {r}");
        }
        // Issue 18: each result says whether it is within the tolerance its case states.
        assert_ne!(r["passed"], false, "{r}");
    }
    assert!(results.iter().any(|r| r["passed"] == true));
}

#[test]
fn validate_reports_held_out_references_as_null() {
    let (code, out, _) = icada(&["validate", "curved-cantilever", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for r in v["cases"][0]["results"].as_array().unwrap() {
        assert!(r["reference"].is_null());
        assert!(r["value"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn unknown_validation_case_is_an_error() {
    let (code, _, err) = icada(&["validate", "no-such-case"]);
    assert_ne!(code, 0);
    assert!(err.contains("no-such-case"), "{err}");
}

/// Writes a variant of the slender sample with `edit` applied and runs `icada static` on it.
fn bad_input(tag: &str, edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(sample("slender_cantilever.toml")).unwrap();
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let path = dir.join("model.toml");
    std::fs::write(&path, edit(text)).unwrap();
    let (code, out, err) = icada(&["static", path.to_str().unwrap()]);
    assert_ne!(code, 0, "{tag}: expected failure, got {out}");
    assert!(out.is_empty(), "{tag}: nothing on stdout");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{tag}: one-line error, got {err}"
    );
    assert!(!err.contains("panicked"), "{tag}: {err}");
    assert!(
        err.contains("model.toml"),
        "{tag}: error names the file: {err}"
    );
    err
}

#[test]
fn unknown_key_names_file_line_and_key() {
    let err = bad_input("unknown", |t| {
        t.replace("height = 0.01", "height = 0.01\nheigth = 0.02")
    });
    assert!(err.contains("heigth"), "{err}");
    assert!(err.contains("model.toml:"), "{err}");
}

#[test]
fn negative_height_is_rejected_with_its_line() {
    let err = bad_input("height", |t| t.replace("height = 0.01", "height = -0.01"));
    assert!(
        err.contains("beam[0].height") && err.contains("must be positive"),
        "{err}"
    );
    let line = t_line("height = 0.01");
    assert!(err.contains(&format!("model.toml:{line}:")), "{err}");
}

fn t_line(needle: &str) -> usize {
    let text = std::fs::read_to_string(sample("slender_cantilever.toml")).unwrap();
    text.lines().position(|l| l.starts_with(needle)).unwrap() + 1
}

#[test]
fn zero_width_and_zero_elements_are_rejected() {
    let err = bad_input("width", |t| t.replace("width = 0.01", "width = 0.0"));
    assert!(err.contains("beam[0].width"), "{err}");
    let err = bad_input("elements", |t| t.replace("elements = 10", "elements = 0"));
    assert!(err.contains("beam[0].elements"), "{err}");
}

#[test]
fn poisson_ratio_outside_range_is_rejected() {
    for (tag, nu) in [("nu-high", "0.5"), ("nu-low", "-1.0")] {
        let err = bad_input(tag, |t| {
            t.replace("poisson_ratio = 0.3", &format!("poisson_ratio = {nu}"))
        });
        assert!(
            err.contains("material[0].poisson_ratio") && err.contains("(-1, 0.5)"),
            "{err}"
        );
    }
}

#[test]
fn probe_on_missing_node_is_rejected() {
    let err = bad_input("probe", |t| {
        t.replace(
            "[[probe]]\nname = \"tip\"\nbeam = \"beam\"\nnode = \"last\"",
            "[[probe]]\nname = \"tip\"\nbeam = \"beam\"\nnode = 11",
        )
    });
    assert!(
        err.contains("probe[0].node") && err.contains("node 11 does not exist"),
        "{err}"
    );
}

#[test]
fn load_on_missing_coordinate_is_rejected() {
    let err = bad_input("load", |t| {
        t.replace("coordinate = \"r\"", "coordinate = \"r_z\"")
    });
    assert!(
        err.contains("load[0].coordinate") && err.contains("r_z"),
        "{err}"
    );
}

#[test]
fn unconstrained_model_is_reported_as_rigid_body_modes() {
    let err = bad_input("rigid", |t| {
        t.replace(
            "coordinates = [\"r\", \"r_x\", \"r_y\"]",
            "coordinates = [\"r[1]\"]",
        )
    });
    assert!(err.contains("unconstrained rigid-body mode"), "{err}");
    assert!(
        err.contains("translation x") && err.contains("rotation z"),
        "{err}"
    );
}

#[test]
fn unsupported_formulation_for_element_is_rejected() {
    let err = bad_input("form", |t| {
        t.replace(
            "element = \"beam2d-omar-shabana\"",
            "element = \"beam2d-hoel\"",
        )
    });
    assert!(
        err.contains("beam[0].formulation") && err.contains("not available"),
        "{err}"
    );
}

const PLATE: &str = r#"
name = "plate-errors"

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7800.0

[[orthotropic]]
name = "ply"
youngs_moduli = [1.4e11, 1.0e10, 1.0e10]
poisson_ratios = [0.3, 0.3, 0.4]
shear_moduli = [3.5e9, 5.0e9, 5.0e9]

[[laminate]]
name = "two"
layers = [{ material = "ply", thickness = 0.005 }, { material = "ply", thickness = 0.006, angle_deg = 90.0 }]

[[mooney_rivlin]]
name = "rubber"
mu10 = 2.5e6
mu01 = 2.0e6
k = 1.33e8

[[plate]]
name = "p"
formulation = "GCM"
material = "steel"
thickness = 0.01
mesh = [2, 2]
rectangle = { length = 1.0, width = 1.0 }

[[clamp]]
plate = "p"
node = "u0"
coordinates = ["all"]
"#;

fn bad_plate(tag: &str, edit: impl Fn(&str) -> String) -> String {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let path = dir.join("model.toml");
    std::fs::write(&path, edit(PLATE)).unwrap();
    let (code, out, err) = icada(&["static", path.to_str().unwrap()]);
    assert_ne!(code, 0, "{tag}: expected failure, got {out}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{tag}: one-line error, got {err}"
    );
    assert!(
        !err.contains("panicked") && err.contains("model.toml"),
        "{tag}: {err}"
    );
    err
}

#[test]
fn plate_sample_without_errors_solves() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let path = dir.join("model.toml");
    std::fs::write(&path, PLATE).unwrap();
    let (code, _, err) = icada(&["static", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn inverted_reference_names_the_element_and_the_point() {
    // A 0.3 m thick shell on a 0.1 m radius: the inner side (z < −0.1 m) turns inside out.
    let err = bad_plate("inverted", |t| {
        t.replace(
            "rectangle = { length = 1.0, width = 1.0 }",
            "cylinder = { radius = 0.1, length = 0.5, sweep_deg = 90.0 }",
        )
        .replace("thickness = 0.01", "thickness = 0.3")
    });
    assert!(
        err.contains("plate[0]") && err.contains("element [0, 0]"),
        "{err}"
    );
    assert!(
        err.contains("|J0|") && err.contains("integration point (x, y, z)"),
        "{err}"
    );
}

#[test]
fn layer_stack_thickness_mismatch_is_rejected() {
    let err = bad_plate("layers", |t| {
        t.replace(
            "material = \"steel\"\nthickness",
            "laminate = \"two\"\nthickness",
        )
    });
    assert!(
        err.contains("plate[0].thickness") && err.contains("add up to 0.011"),
        "{err}"
    );
}

#[test]
fn non_positive_mooney_rivlin_coefficients_are_rejected() {
    for (tag, from, to, key) in [
        (
            "mu10",
            "mu10 = 2.5e6",
            "mu10 = 0.0",
            "mooney_rivlin[0].mu10",
        ),
        ("k", "k = 1.33e8", "k = -1.0", "mooney_rivlin[0].k"),
    ] {
        let err = bad_plate(tag, |t| t.replace(from, to));
        assert!(
            err.contains(key) && err.contains("must be positive"),
            "{err}"
        );
    }
}

fn write_temp(_tag: &str, text: &str) -> common::TempFile {
    common::temp_file("model.toml", text)
}

#[test]
fn run_writes_mcap_readable_by_the_python_reader_and_deterministic() {
    let model = sample("double_pendulum.toml");
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    for out in [&a, &b] {
        let (code, stdout, err) = icada(&[
            "run",
            model.to_str().unwrap(),
            "--t-end",
            "0.2",
            "-o",
            out.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        for key in [
            "steps",
            "newton_iterations",
            "jacobian_evaluations",
            "wall_time_s",
            "final_bodies",
            "energy_drift",
            "energy_error_max",
            "max_position_violation",
            "max_velocity_violation",
            "profile",
            "peak_memory_mb",
        ] {
            assert!(v.get(key).is_some(), "summary lacks {key}");
        }
    }
    let (pa, pb) = (payloads(&a), payloads(&b));
    assert!(!pa.is_empty());
    assert_eq!(pa, pb, "identical runs must give identical payloads");
    for topic in ["/probes", "/energy", "/constraints", "/solver", "/tf"] {
        assert!(pa.iter().any(|(t, _)| t == topic), "missing {topic}");
    }
    // The official Python reader (PyPI `mcap`), from the virtual environment `.ci/run` sets
    // up from `tests/python-requirements.txt` (ICADA_PYTHON); never installed from here.
    let python = std::env::var("ICADA_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let have = Command::new(&python)
        .args(["-c", "import mcap"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    assert!(
        have,
        "{python} cannot import the Python `mcap` reader: run the tests through `.ci/run`, or set ICADA_PYTHON to a Python with tests/python-requirements.txt installed"
    );
    let script = format!(
        "from mcap.reader import make_reader\nr = make_reader(open(r'{}', 'rb'))\nn = sum(1 for _ in r.iter_messages())\nassert [m.name for m in r.iter_metadata()] == ['model']\nprint(n)",
        a.display()
    );
    let out = Command::new(&python)
        .args(["-c", &script])
        .output()
        .expect("python3");
    assert!(
        out.status.success(),
        "python mcap reader failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert_eq!(n, pa.len());
}

const PENDULUM: &str = r#"
name = "errors"
gravity = [0.0, 0.0, -9.81]

[[body]]
name = "rod"
mass = 1.0
inertia = [1.0e-4, 0.0833, 0.0833, 0.0, 0.0, 0.0]
position = [0.5, 0.0, 0.0]

[[joint]]
name = "pin"
kind = "revolute"
parent = "ground"
child = "rod"
position = [0.0, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]

[dynamics]
t_end = 0.1
step = 1e-3
"#;

fn bad_run(tag: &str, text: &str, extra: &[&str]) -> String {
    let path = write_temp(tag, text);
    let mut args = vec!["run", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, out, err) = icada(&args);
    assert_ne!(code, 0, "{tag}: expected failure, got {out}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{tag}: one-line error, got {err}"
    );
    assert!(!err.contains("panicked"), "{tag}: {err}");
    err
}

#[test]
fn multibody_input_errors_are_reported() {
    let ok = write_temp("mb-ok", PENDULUM);
    assert_eq!(icada(&["run", ok.to_str().unwrap()]).0, 0);
    let e = bad_run(
        "mb-missing",
        &PENDULUM.replace("child = \"rod\"", "child = \"arm\""),
        &[],
    );
    assert!(
        e.contains("joint[0].child") && e.contains("no body named `arm`"),
        "{e}"
    );
    let e = bad_run(
        "mb-mass",
        &PENDULUM.replace("mass = 1.0", "mass = 0.0"),
        &[],
    );
    assert!(e.contains("body[0].mass") && e.contains("positive"), "{e}");
    let e = bad_run(
        "mb-inertia",
        &PENDULUM.replace(
            "inertia = [1.0e-4, 0.0833, 0.0833",
            "inertia = [1.0, 0.0833, 0.0833",
        ),
        &[],
    );
    assert!(
        e.contains("body[0].inertia") && e.contains("triangle"),
        "{e}"
    );
    let e = bad_run(
        "mb-inertia-neg",
        &PENDULUM.replace("inertia = [1.0e-4", "inertia = [-1.0e-4"),
        &[],
    );
    assert!(e.contains("body[0].inertia"), "{e}");
    let redundant = format!(
        "{PENDULUM}\n[[joint]]\nname = \"pin2\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"rod\"\nposition = [0.0, 0.0, 0.0]\naxis = [0.0, 1.0, 0.0]\n"
    );
    let e = bad_run("mb-redundant", &redundant, &[]);
    assert!(
        e.contains("redundant") && e.contains("pin2 (revolute)"),
        "{e}"
    );
    let e = bad_run(
        "mb-step",
        &PENDULUM.replace("step = 1e-3", "step = 0.0"),
        &[],
    );
    assert!(e.contains("dynamics.step") && e.contains("positive"), "{e}");
    let e = bad_run(
        "mb-tend",
        &PENDULUM.replace("t_end = 0.1", "t_end = -1.0"),
        &[],
    );
    assert!(
        e.contains("dynamics.t_end") && e.contains("after the start"),
        "{e}"
    );
    let e = bad_run(
        "mb-rho",
        &PENDULUM.replace("step = 1e-3", "step = 1e-3\nrho_inf = 0.2"),
        &[],
    );
    assert!(
        e.contains("dynamics.rho_inf") && e.contains("[0.5, 1]"),
        "{e}"
    );
    let e = bad_run("mb-dt-cli", PENDULUM, &["--dt", "-0.001"]);
    assert!(e.contains("--dt"), "{e}");
}

#[test]
fn inconsistent_node_to_body_joint_is_reported() {
    let text = r#"
name = "inconsistent"
[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7800.0
[[beam]]
name = "b"
element = "beam3d-yakoub-shabana"
formulation = "SSM"
material = "steel"
elements = 2
height = 0.02
width = 0.02
line = { start = [0.0, 0.0, 0.0], end = [1.0, 0.0, 0.0] }
[[body]]
name = "hub"
mass = 1.0
inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]
position = [0.0, 0.0, 0.0]
[[joint]]
name = "weld"
kind = "node-to-body"
parent = { mesh = "b", node = "last" }
child = "hub"
position = [0.5, 0.0, 0.0]
[dynamics]
t_end = 0.01
step = 1e-3
"#;
    let e = bad_run("mb-inconsistent", text, &[]);
    assert!(
        e.contains("weld (node-to-body)") && e.contains("violated"),
        "{e}"
    );
}

/// `icada build` then `icada run PKG` gives MCAP payloads bit-identical to running the
/// assembly, for ANCF meshes with eliminated constraints, rigid bodies and FFR bodies (the
/// reduced body with its invariants is stored in the package).
#[test]
fn package_runs_bit_identically_to_its_assembly() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    for name in [
        "l_pendulum_soft.toml",
        "double_pendulum.toml",
        "tire_rim_ring.toml",
        "airless_tire.toml",
        "fsae_frame.toml",
        "ffr_spinning_beam.toml",
    ] {
        let model = sample(name);
        let pkg = dir.join(format!("{name}.icpkg"));
        let view = dir.join(format!("{name}.json"));
        let (code, _, err) = icada(&[
            "build",
            model.to_str().unwrap(),
            "-o",
            pkg.to_str().unwrap(),
            "--json-view",
            view.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&view).unwrap()).unwrap();
        assert_eq!(v["format_version"], icada_formats::package::FORMAT_VERSION);
        assert!(v["content"]["model"]["system"]["structural"]["reference"].is_array());
        let (a, b) = (
            dir.join(format!("{name}-a.mcap")),
            dir.join(format!("{name}-b.mcap")),
        );
        for (input, out) in [(&model, &a), (&pkg, &b)] {
            let (code, _, err) = icada(&[
                "run",
                input.to_str().unwrap(),
                "--t-end",
                "0.02",
                "-o",
                out.to_str().unwrap(),
            ]);
            assert_eq!(code, 0, "{name}: {err}");
        }
        let (pa, pb) = (payloads(&a), payloads(&b));
        assert!(!pa.is_empty());
        assert!(pa == pb, "{name}: package and assembly runs differ");
    }
}

/// A damaged package is refused with one line naming the file; a newer format too.
#[test]
fn damaged_packages_are_refused() {
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let pkg = dir.join("y.icpkg");
    let model = sample("y_pendulum.toml");
    let (code, _, err) = icada(&[
        "build",
        model.to_str().unwrap(),
        "-o",
        pkg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&pkg).unwrap();
    let cases: [(&str, Vec<u8>, &str); 3] = [
        ("truncated", bytes[..bytes.len() / 2].to_vec(), "truncated"),
        (
            "corrupted",
            {
                let mut b = bytes.clone();
                let k = b.len() - 10;
                b[k] ^= 0x55;
                b
            },
            "corrupted",
        ),
        (
            "newer",
            {
                let mut b = bytes.clone();
                b[8..12].copy_from_slice(&99u32.to_le_bytes());
                b
            },
            "newer",
        ),
    ];
    for (tag, data, expect) in cases {
        let path = dir.join(format!("{tag}.icpkg"));
        std::fs::write(&path, data).unwrap();
        for cmd in ["run", "inspect"] {
            let (code, _, err) = icada(&[cmd, path.to_str().unwrap()]);
            assert_ne!(code, 0, "{tag} {cmd} accepted");
            assert!(
                err.contains(expect) && err.contains(&format!("{tag}.icpkg")),
                "{tag} {cmd}: {err}"
            );
            assert_eq!(err.trim().lines().count(), 1, "{err}");
        }
    }
}

/// `icada inspect --json` has the ARCHITECTURE keys and the counts of the Y pendulum.
#[test]
fn inspect_json_reports_constraints_and_discontinuities() {
    let model = sample("y_pendulum.toml");
    let (code, out, err) = icada(&["inspect", model.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "bodies",
        "joints",
        "total_mass",
        "elements",
        "coordinates",
        "linear_constraints",
        "nonlinear_constraints",
        "discontinuities",
    ] {
        assert!(v.get(key).is_some(), "inspect lacks {key}");
    }
    assert_eq!(v["coordinates"]["full"], 144);
    assert_eq!(v["coordinates"]["independent"], 144 - 48 - 6);
    assert_eq!(v["linear_constraints"]["equations"], 48);
    assert_eq!(v["linear_constraints"]["rank"], 48);
    assert_eq!(v["linear_constraints"]["by_kind"]["discontinuity"], 48);
    let discs = v["discontinuities"].as_array().unwrap();
    assert_eq!(discs.len(), 4);
    for d in discs {
        let angle = d["angle"].as_f64().unwrap();
        assert!(
            (angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12,
            "{angle}"
        );
    }
    assert!((v["total_mass"].as_f64().unwrap() - 300.0).abs() < 1e-9);
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let vtu = dir.join("y.vtu");
    let (code, _, err) = icada(&[
        "export",
        model.to_str().unwrap(),
        "--mesh",
        vtu.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&vtu).unwrap();
    assert!(text.contains("NumberOfPoints=\"12\" NumberOfCells=\"3\""));
    assert!(text.contains("Name=\"discontinuity\""));
}

/// Connection and reference-node errors name the entity.
#[test]
fn connection_errors_name_the_entities() {
    let ring = std::fs::read_to_string(sample("tire_rim_ring.toml")).unwrap();
    let cases = [
        (
            ring.replace("nodes = \"v0\"", "nodes = [0, 9]"),
            "node [0, 9] does not exist",
        ),
        (
            ring.replace(
                "reference = \"rim\"\nmesh = \"ring\"\nnodes = \"v1\"",
                "reference = \"hub\"\nmesh = \"ring\"\nnodes = \"v1\"",
            ),
            "no reference node named `hub`",
        ),
        (
            ring.replace(
                "inertia = [0.17, 0.17, 0.3, 0.0, 0.0, 0.0]",
                "inertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            ),
            "reference node `rim`",
        ),
        (
            ring.replace("mass = 5.0", "mass = -1.0"),
            "reference-node mass must be positive",
        ),
    ];
    for (i, (text, expect)) in cases.iter().enumerate() {
        let path = write_temp(&format!("conn{i}"), text);
        let (code, _, err) = icada(&["inspect", path.to_str().unwrap()]);
        assert_ne!(code, 0, "case {i} accepted");
        assert!(err.contains(expect), "case {i}: {err}");
        assert!(
            err.contains("model.toml:"),
            "case {i} lacks a location: {err}"
        );
    }
    // Two coincident nodes of different meshes joined, clamped to different displacements.
    let l = std::fs::read_to_string(sample("l_pendulum.toml")).unwrap();
    let conflicting = format!(
        "{l}\n[[clamp]]\nbeam = \"arm\"\nnode = \"last\"\ncoordinates = [\"r\"]\n\n[[clamp]]\nbeam = \"leg\"\nnode = \"first\"\ncoordinates = [\"r\"]\ndisplacement = [0.1, 0.0, 0.0]\n"
    );
    let path = write_temp("conflict", &conflicting);
    let (code, _, err) = icada(&["inspect", path.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("inconsistent") && err.contains("arm/1"),
        "{err}"
    );
}

/// Issue 18: `icada inspect jackal.urdf | head -1` panicked with exit 101 ("failed printing
/// to stdout: Broken pipe"). A reader that closes the pipe before the report is written
/// (here: at once) ends the program quietly.
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    let urdf = common::shared_data("clearpath_jackal/jackal.urdf");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_icada"))
        .args(["inspect", urdf.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("icada starts");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("icada ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

/// Issue 18: a tire `mesh = [10000, 1000]` passed validation and then aborted on a failed
/// allocation after several GB. The estimate (40 kB per nodal coordinate, 1.2e8 of them)
/// refuses it at once, naming the key, the estimate and the limit.
#[test]
fn a_model_too_large_for_memory_is_refused_before_allocating() {
    let path = common::sample("hmmwv_tire.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("mesh = [90, 24]"));
    let start = std::time::Instant::now();
    let message = common::refusal(
        &path,
        text.replace("mesh = [90, 24]", "mesh = [10000, 1000]"),
    );
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
    assert!(message.contains("tire[0].mesh"), "{message}");
    assert!(
        message
            .contains("a [10000, 1000] tire has 1.201e8 nodal coordinates and needs about 4.8 TB"),
        "{message}"
    );
    assert!(message.contains("above the memory limit of"), "{message}");
    assert!(message.contains("--max-memory"), "{message}");
    // `--max-memory` sets the limit: the bundled 90 × 24 tire (27,000 coordinates,
    // about 1.1 GB) is refused under 100 MB and builds under 4 GiB.
    let (code, _, err) = icada(&["inspect", path.to_str().unwrap(), "--max-memory", "100M"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("above the memory limit of 100.0 MB (--max-memory)"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let (code, _, err) = icada(&["inspect", path.to_str().unwrap(), "--max-memory", "4GiB"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = icada(&["inspect", path.to_str().unwrap(), "--max-memory", "4X"]);
    assert_ne!(code, 0);
    assert!(err.contains("the unit is one of"), "{err}");
}

/// Issue 18: `icada validate --help` listed 5 of the cases; `static --help` did not say
/// that URDFs are accepted.
#[test]
fn help_lists_every_validation_case_and_the_urdf_input() {
    let (code, out, _) = icada(&["validate", "--help"]);
    assert_eq!(code, 0);
    let names = icada_validation::case_names();
    assert!(names.len() > 20, "{names:?}");
    for name in names {
        assert!(out.contains(name), "validate --help lacks {name}: {out}");
    }
    let (code, _, err) = icada(&["validate", "no-such-case"]);
    assert_ne!(code, 0);
    assert!(err.contains("slender-cantilever"), "{err}");
    for command in ["static", "run", "inspect", "build", "modes"] {
        let (code, out, _) = icada(&[command, "--help"]);
        assert_eq!(code, 0);
        assert!(out.contains("URDF"), "{command} --help: {out}");
    }
}

/// Reads an MCAP with the official Python reader (the `.ci/run` virtual environment):
/// message count, the last message time (s) and the `end` of the model metadata.
fn python_read(path: &Path) -> (usize, f64, String) {
    let python = std::env::var("ICADA_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let script = format!(
        "from mcap.reader import make_reader\nr = make_reader(open(r'{}', 'rb'))\nn = 0\nt = 0\nfor _, _, m in r.iter_messages():\n    n += 1\n    t = max(t, m.log_time)\nend = [m.metadata['end'] for m in r.iter_metadata() if m.name == 'model']\nprint(n, t / 1e9, end[0])",
        path.display()
    );
    let out = Command::new(&python)
        .args(["-c", &script])
        .output()
        .expect("python");
    assert!(
        out.status.success(),
        "python mcap reader failed on {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let words: Vec<&str> = text.split_whitespace().collect();
    (
        words[0].parse().unwrap(),
        words[1].parse().unwrap(),
        words[2].to_string(),
    )
}

/// Issue 18: a run that fails keeps its results: the MCAP is finalized (the Python reader
/// opens it) up to the last completed step, its metadata says `failed`, and the one-line
/// report names the time, the reason and the worst equation's entity. Here a 1e30 N step
/// load at t = 0.05 s on the cable tip: no step size converges.
#[test]
fn a_failed_run_keeps_its_results_to_the_last_step() {
    let text = std::fs::read_to_string(sample("cable_cantilever.toml")).unwrap()
        + "\n[[load]]\nbeam = \"cable\"\nnode = \"last\"\nforce = [0.0, 1.0e30]\ntime = { kind = \"step\", time = 0.05 }\n";
    let model = common::temp_file("cable.toml", &text);
    let dir = common::temp_dir();
    let (mcap_path, csv_path) = (dir.path().join("run.mcap"), dir.path().join("run.csv"));
    let (code, _, err) = icada(&[
        "run",
        model.to_str().unwrap(),
        "--t-end",
        "0.2",
        "-o",
        mcap_path.to_str().unwrap(),
        "--csv",
        csv_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let failed_at: f64 = err
        .split("no convergence at t = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!((0.048..=0.05 + 1e-9).contains(&failed_at), "{err}");
    assert!(err.contains("worst equation:"), "{err}");
    assert!(
        err.contains("the results written hold the steps up to it"),
        "{err}"
    );
    let (messages, last, end) = python_read(&mcap_path);
    assert!(messages > 0);
    assert_eq!(end, "failed");
    assert!((last - failed_at).abs() < 1e-6, "last sample at {last} s");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let last_row = csv.lines().last().unwrap();
    let t: f64 = last_row.split(',').next().unwrap().parse().unwrap();
    assert!((t - failed_at).abs() < 1e-6, "{last_row}");
}

/// Issue 18: Ctrl-C (SIGINT) stops a run after its current step: exit 130, and the MCAP is
/// finalized to that step (metadata `interrupted`).
#[test]
fn an_interrupted_run_keeps_its_results() {
    interrupted_run_keeps_its_results("cable_cantilever.toml", &[], 1500);
}

/// A low-passed run interrupted between output times (its last sample off the grid) keeps
/// its results too: the filter runs over the uniform samples (it refused the whole run).
#[test]
fn an_interrupted_low_passed_run_keeps_its_results() {
    interrupted_run_keeps_its_results("fsae_frame_on_springs.toml", &["--lowpass", "10"], 4000);
}

fn interrupted_run_keeps_its_results(name: &str, extra: &[&str], after_ms: u64) {
    let dir = common::temp_dir();
    let mcap_path = dir.path().join("run.mcap");
    let model = sample(name);
    let child = Command::new(env!("CARGO_BIN_EXE_icada"))
        .args([
            "run",
            model.to_str().unwrap(),
            "--t-end",
            "10000",
            "-o",
            mcap_path.to_str().unwrap(),
        ])
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("icada starts");
    std::thread::sleep(std::time::Duration::from_millis(after_ms));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("icada ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{name}: {err}");
    assert!(err.contains("interrupted at t = "), "{err}");
    let (messages, last, end) = python_read(&mcap_path);
    assert_eq!(end, "interrupted");
    assert!(
        messages > 0 && last > 0.0 && last < 10000.0,
        "{messages} {last}"
    );
}

/// Issue 18: a misspelt table (`[[tyre]]`) names the key it resembles, on one line.
#[test]
fn a_misspelt_table_suggests_the_known_one() {
    let text = std::fs::read_to_string(sample("cable_cantilever.toml")).unwrap()
        + "\n[[tyre]]\nname = \"t\"\n";
    let err = common::refusal(&sample("cable_cantilever.toml"), text);
    assert!(err.contains("unknown field `tyre`"), "{err}");
    assert!(err.ends_with("; did you mean `tire`?"), "{err}");
    assert!(!err.contains("duplicate"), "{err}");
}

/// Issue 18: `icada plot RUN.mcap TOPIC.FIELD… -o FIG` draws time histories of any channel
/// field, several on one plot, as PNG or SVG; a wrong field names the ones there are.
#[test]
fn plot_draws_mcap_series_to_png_and_svg() {
    let dir = common::temp_dir();
    let mcap_path = dir.path().join("run.mcap");
    let (code, _, err) = icada(&[
        "run",
        sample("double_pendulum.toml").to_str().unwrap(),
        "--t-end",
        "0.5",
        "-o",
        mcap_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let png = dir.path().join("energy.png");
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/energy.kinetic",
        "/energy.potential",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("/energy.kinetic: 51 points, t = 0.000000 … 0.500000 s"),
        "{err}"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (1000, 600));
    let svg = dir.path().join("probe.svg");
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/constraints.position",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<svg") && text.contains("<polyline"),
        "{text}"
    );
    // The same series of a second run beside the first, each named by its file.
    let other = dir.path().join("other.mcap");
    std::fs::copy(&mcap_path, &other).unwrap();
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/energy.kinetic",
        "--compare",
        other.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let stem = mcap_path.file_stem().unwrap().to_string_lossy();
    assert!(
        err.contains(&format!("{stem}: /energy.kinetic: 51 points"))
            && err.contains("other: /energy.kinetic: 51 points"),
        "{err}"
    );
    // A difference of two series of one unit.
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/energy.kinetic - /energy.potential",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("/energy.kinetic - /energy.potential: 51 points"),
        "{err}"
    );
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/energy.kinetic - /constraints.position",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("the same unit"), "{err}");
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "/energy.kinetc",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("no field `kinetc` (fields: external_work, kinetic, potential, strain, t)"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// Issue 18: a tire that names no formulation gets GCM, which locks in bending; it says so
/// with the tire's line, and an explicit `formulation` silences it.
#[test]
fn a_tire_without_a_formulation_is_warned_about() {
    let path = sample("tire_tread_grooves.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let explicit = "formulation = \"GCM\"\n";
    assert!(text.contains(explicit));
    let warnings = |text: String| {
        let loaded = icada_formats::model_file::parse_model(&path, text).unwrap();
        icada_preprocessor::package::Package::compile(&loaded)
            .unwrap()
            .record
            .warnings
    };
    let implicit = warnings(text.replacen(explicit, "", 1));
    assert_eq!(implicit.len(), 1, "{implicit:?}");
    assert!(
        implicit[0].contains(
            "tire_tread_grooves.toml:17:1: `tire[0]`: tire `tire` names no `formulation`, so GCM"
        ),
        "{implicit:?}"
    );
    assert!(warnings(text).is_empty());
}

/// Issue 18: a run reported "no convergence" while its last residual was 5e-12: the step
/// budget (50 steps or halvings per planned step) had run out on steps that converged. It
/// is its own error now, saying so. The rolling cylinder at h = 0.2 s needs about 1e-3 s
/// steps where it touches the ground, and halves its way there at every contact change.
#[test]
fn a_run_out_of_step_budget_says_its_steps_converged() {
    let (code, _, err) = icada(&[
        "run",
        sample("rolling_cylinder.toml").to_str().unwrap(),
        "--dt",
        "0.2",
        "--t-end",
        "1",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("exceed the budget of 300 steps"), "{err}");
    assert!(err.contains("the last step converged"), "{err}");
    assert!(!err.contains("no convergence"), "{err}");
}
