//! The HMMWV-like vehicle of `samples/vehicles/hmmwv/` (thesis §5.4.2): its three tire
//! variants build with the parts the thesis lists, bad suspension data is refused in one
//! line naming the file and key, and the brush-tire vehicle settles onto its wheels with
//! the weight on the ground.

mod common;

use common::{icada, refusal, temp_dir};
use std::path::PathBuf;

fn vehicle(name: &str) -> PathBuf {
    icada_samples::cases_dir()
        .parent()
        .expect("samples/")
        .join("vehicles/hmmwv")
        .join(name)
}

fn inspect(name: &str) -> serde_json::Value {
    let path = vehicle(name);
    let (code, out, err) = icada(&["inspect", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

fn count(list: &serde_json::Value, key: &str, value: &str) -> usize {
    list.as_array()
        .unwrap()
        .iter()
        .filter(|e| e[key] == value)
        .count()
}

/// Every variant: 24 suspension bodies (5 per corner) plus car body, sub-frames and rack,
/// the FFR chassis with 15 modes under 24 nodal conditions, 16 bearings, four spring and
/// four shock elements; per corner 2 arm pivots and the axle revolute, 3 ball joints and the
/// tie rod's universal joint at the rack.
#[test]
fn the_three_variants_build_with_the_thesis_parts() {
    for (variant, fixed, tires) in [
        ("brush.toml", 1, 0),
        ("pneumatic.toml", 5, 4),
        ("airless.toml", 5, 4),
    ] {
        let v = inspect(variant);
        let bodies = &v["bodies"];
        assert_eq!(count(bodies, "kind", "rigid"), 24, "{variant}");
        assert_eq!(count(bodies, "kind", "ffr (15 modes)"), 1, "{variant}");
        let joints = &v["joints"];
        assert_eq!(count(joints, "kind", "revolute"), 12, "{variant}");
        assert_eq!(count(joints, "kind", "spherical"), 12, "{variant}");
        assert_eq!(count(joints, "kind", "universal"), 4, "{variant}");
        assert_eq!(count(joints, "kind", "fixed"), fixed, "{variant}");
        let springs = &v["springs"];
        assert_eq!(count(springs, "kind", "bushing"), 16, "{variant}");
        assert_eq!(count(springs, "kind", "linear-curve"), 4, "{variant}");
        assert_eq!(count(springs, "kind", "linear"), 4, "{variant}");
        let chassis = &v["ffr_bodies"][0];
        assert_eq!(chassis["beam_elements"], 436, "{variant}");
        assert_eq!(chassis["frequencies"].as_array().unwrap().len(), 15);
        assert_eq!(chassis["conditions"].as_array().unwrap().len(), 24);
        assert_eq!(
            v["tires"].as_array().map_or(0, |t| t.len()),
            tires,
            "{variant}"
        );
    }
    // The thesis's contact law on the ANCF variants, its damping ramped in over 2 mm.
    for variant in ["pneumatic.toml", "airless.toml"] {
        let v = inspect(variant);
        for c in v["contacts"].as_array().unwrap() {
            assert_eq!(c["law"]["damping"], 4.0e3, "{variant}");
            assert_eq!(c["law"]["damping_ramp"], 2.0e-3, "{variant}");
        }
    }
    // The critical-damping variants change only the four contact sets' damping.
    for variant in ["pneumatic", "airless"] {
        let v = inspect(&format!("{variant}-critical-damping.toml"));
        let contacts = v["contacts"].as_array().unwrap();
        assert_eq!(contacts.len(), 4, "{variant}");
        for c in contacts {
            assert_eq!(c["law"]["damping"], 200.0, "{variant}");
            assert_eq!(c["law"]["damping_ramp"], 2.0e-3, "{variant}");
            assert_eq!(c["law"]["stiffness"], 5.0e4, "{variant}");
        }
        assert_eq!(v["tires"].as_array().unwrap().len(), 4, "{variant}");
    }
}

/// The front suspension's data with `edit` applied, beside an assembly that reads it.
fn refused_with(edit: impl Fn(&str) -> String) -> String {
    let dir = temp_dir();
    let data = std::fs::read_to_string(common::shared_data(
        "chrono_vehicle_data/hmmwv/suspension/HMMWV_DoubleWishboneFront.json",
    ))
    .unwrap();
    std::fs::write(dir.path().join("front.json"), edit(&data)).unwrap();
    let model = dir.path().join("car.toml");
    let text = r#"
name = "car"
[[body]]
name = "frame"
mass = 100.0
inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
position = [0.0, 0.0, 0.5]

[[suspension]]
name = "front"
kind = "double-wishbone"
data = "front.json"
location = [1.5, 0.0, 0.5]
chassis = "frame"
body.tierod = { mass = 0.5, inertia = [5.0e-3, 5.0e-3, 2.0e-5] }
body.upper_arm = { mass = 5.4431, inertia = [2.3300e-2, 3.6100e-2, 1.3200e-2] }
body.lower_arm = { mass = 16.329, inertia = [0.14688, 0.23163, 0.11852] }
"#;
    refusal(&model, text.to_string())
}

/// Chrono's files may carry `//` comments: read as JSON5, a commented copy builds; a
/// missing hardpoint, a falling spring curve and an unknown template are refused in one
/// line naming the data file and the key.
#[test]
fn bad_suspension_data_names_the_file_and_key() {
    let dir = temp_dir();
    let data = std::fs::read_to_string(common::shared_data(
        "chrono_vehicle_data/hmmwv/suspension/HMMWV_DoubleWishboneFront.json",
    ))
    .unwrap();
    let commented = data.replacen("{", "{ // front suspension, commented\n", 1);
    std::fs::write(dir.path().join("front.json"), commented).unwrap();
    let model = dir.path().join("car.toml");
    std::fs::write(
        &model,
        "name = \"car\"\n[[body]]\nname = \"frame\"\nmass = 100.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.5]\n[[suspension]]\nname = \"front\"\nkind = \"double-wishbone\"\ndata = \"front.json\"\nlocation = [1.5, 0.0, 0.5]\nchassis = \"frame\"\nbody.tierod = { mass = 0.5, inertia = [5.0e-3, 5.0e-3, 2.0e-5] }\nbody.upper_arm = { mass = 5.4431, inertia = [2.3300e-2, 3.6100e-2, 1.3200e-2] }\nbody.lower_arm = { mass = 16.329, inertia = [0.14688, 0.23163, 0.11852] }\n",
    )
    .unwrap();
    let (code, out, err) = icada(&["inspect", model.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["bodies"].as_array().unwrap().len(), 11);

    let missing = refused_with(|d| {
        d.replace(
            "\"Location Upright\": [ -0.053, 0.716, 0.215 ]",
            "\"Elsewhere\": 0",
        )
    });
    assert!(
        missing.contains("front.json: missing `Upper Control Arm.Location Upright`")
            && missing.contains("suspension[0].data"),
        "{missing}"
    );
    let falling = refused_with(|d| d.replace("[ 0.1, 52791.592 ]", "[ 0.1, 2791.592 ]"));
    assert!(
        falling.contains("front.json: `Spring.Spring Curve Data`: the curve is not monotonic"),
        "{falling}"
    );
    let template = refused_with(|d| d.replace("\"DoubleWishbone\"", "\"MacPhersonStrut\""));
    assert!(template.contains("not DoubleWishbone"), "{template}");
}

/// An unknown suspension kind and an unknown component are refused at their keys.
#[test]
fn unknown_suspension_kinds_and_components_are_refused() {
    let dir = temp_dir();
    let model = dir.path().join("car.toml");
    let base = "name = \"car\"\n[[body]]\nname = \"frame\"\nmass = 100.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.5]\n[[suspension]]\nname = \"front\"\ndata = \"front.json\"\nlocation = [1.5, 0.0, 0.5]\nchassis = \"frame\"\n";
    let kind = refusal(&model, format!("{base}kind = \"leaf-spring\"\n"));
    assert!(
        kind.contains("unknown suspension kind `leaf-spring`"),
        "{kind}"
    );
    let part = refusal(
        &model,
        format!("{base}kind = \"double-wishbone\"\nbody.hub = {{ mass = 1.0, inertia = [1.0, 1.0, 1.0] }}\n"),
    );
    assert!(
        part.contains("unknown component `hub`") && part.contains("suspension[0].body.hub"),
        "{part}"
    );
}

/// The brush-tire vehicle dropped onto its wheels from the design pose: its vertical
/// momentum obeys ∫ (Σ F_z − m g) dt = ΔP_z over the settling (P_z = Σ m_b v_z,b over the
/// bodies, the FFR chassis by its frame velocity; trapezoids on the 0.01 s samples, within
/// 2 % of m g Δt), it has come to rest on its springs by 0.5 s, and the driving moments
/// from 0.5 s push it forward.
#[test]
fn the_brush_vehicle_settles_with_its_weight_on_the_tires() {
    let dir = temp_dir();
    let out = dir.path().join("settle.mcap");
    let path = vehicle("brush.toml");
    let (code, _, err) = icada(&[
        "run",
        path.to_str().unwrap(),
        "--t-end",
        "0.8",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let masses: Vec<(String, f64)> = inspect("brush.toml")["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            (
                b["name"].as_str().unwrap().to_string(),
                b["mass"].as_f64().unwrap(),
            )
        })
        .collect();
    let total: f64 = masses.iter().map(|(_, m)| m).sum();
    assert!((total - 2632.583918).abs() < 1e-6, "{total}");
    let messages = common::payloads(&out);
    let series = |topic: &str| -> Vec<serde_json::Value> {
        messages
            .iter()
            .filter(|(tp, _)| tp == topic)
            .map(|(_, d)| serde_json::from_slice::<serde_json::Value>(d).unwrap())
            .collect()
    };
    let bodies = series("/bodies");
    let corners = ["front-left", "front-right", "rear-left", "rear-right"];
    let contacts: Vec<Vec<serde_json::Value>> = corners
        .iter()
        .map(|c| series(&format!("/contact/{c}")))
        .collect();
    let time = |k: usize| bodies[k]["t"].as_f64().unwrap();
    let load = |k: usize| -> f64 {
        contacts
            .iter()
            .map(|c| c[k]["total_force"][2].as_f64().unwrap())
            .sum()
    };
    let momentum = |k: usize| -> f64 {
        masses
            .iter()
            .map(|(name, m)| m * bodies[k]["bodies"][name]["velocity"][2].as_f64().unwrap())
            .sum()
    };
    let index = |t: f64| {
        (0..bodies.len())
            .find(|&k| (time(k) - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no sample at {t}"))
    };
    let (k0, k1) = (index(0.1), index(0.5));
    let weight = total * 9.81;
    let impulse: f64 = (k0..k1)
        .map(|k| 0.5 * (time(k + 1) - time(k)) * (load(k) + load(k + 1) - 2.0 * weight))
        .sum();
    let change = momentum(k1) - momentum(k0);
    eprintln!(
        "impulse {impulse:.1} N s, momentum change {change:.1} N s, m g dt {:.1} N s; tire load at 0.5 s {:.1} N vs weight {weight:.1} N",
        weight * 0.4,
        load(k1)
    );
    assert!((impulse - change).abs() < 0.02 * weight * 0.4);
    let chassis = |k: usize| bodies[k]["bodies"]["chassis"].clone();
    let vz = chassis(k1)["velocity"][2].as_f64().unwrap();
    let vx = chassis(index(0.8))["velocity"][0].as_f64().unwrap();
    eprintln!(
        "chassis z {:.4} m, v_z {vz:.4} m/s at 0.5 s; v_x {vx:.3} m/s at 0.8 s",
        chassis(k1)["position"][2].as_f64().unwrap()
    );
    assert!(vz.abs() < 0.05 && chassis(k1)["velocity"][0].as_f64().unwrap().abs() < 0.02);
    assert!(vx > 0.05, "{vx}");
}

/// `icada static` on the brush-tire vehicle (issue 16: the tie rods spun freely about their
/// axes on two ball joints and statics was singular; the rack end is now a universal
/// joint): the four tire loads carry the weight (Σ F_z = m g, 2632.583918 kg × 9.81, to
/// 1e-6), the horizontal tire forces cancel (the lateral scrub of each axle's pair), and the
/// left and right corners mirror each other.
#[test]
fn the_brush_vehicle_has_a_static_equilibrium() {
    let path = vehicle("brush.toml");
    let (code, out, err) = icada(&["static", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["converged"], true);
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 4);
    let force = |name: &str, axis: usize| -> f64 {
        contacts
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no contact {name}"))["total_force"][axis]
            .as_f64()
            .unwrap()
    };
    let weight = 2632.583918 * 9.81;
    let sum = |axis: usize| -> f64 {
        contacts
            .iter()
            .map(|c| c["total_force"][axis].as_f64().unwrap())
            .sum()
    };
    eprintln!(
        "tire loads {:.3} {:.3} {:.3} {:.3} N, sum {:.4} N vs m g {weight:.4} N",
        force("front-left", 2),
        force("front-right", 2),
        force("rear-left", 2),
        force("rear-right", 2),
        sum(2)
    );
    assert!(
        (sum(2) - weight).abs() < 1e-6 * weight,
        "{} vs {weight}",
        sum(2)
    );
    assert!(sum(0).abs() < 1e-6 * weight && sum(1).abs() < 1e-6 * weight);
    for axle in ["front", "rear"] {
        let (l, r) = (format!("{axle}-left"), format!("{axle}-right"));
        assert!((force(&l, 2) - force(&r, 2)).abs() < 1e-6 * weight);
        assert!((force(&l, 1) + force(&r, 1)).abs() < 1e-6 * weight);
    }
}

/// A `[[spring]]` curve that falls, or comes with a stiffness, and a bushing on a plain ANCF
/// node (no frame) are refused at their keys in one line.
#[test]
fn spring_curves_and_bushings_are_checked() {
    let dir = temp_dir();
    let model = dir.path().join("springs.toml");
    let bodies = "name = \"s\"\n[[body]]\nname = \"a\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.0]\n[[body]]\nname = \"b\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [1.0, 0.0, 0.0]\n";
    let spring = |extra: &str| {
        format!("{bodies}[[spring]]\nname = \"coil\"\nkind = \"linear\"\nparent = \"a\"\nchild = \"b\"\n{extra}")
    };
    let falling = refusal(
        &model,
        spring("curve = [[-0.1, -50.0], [0.0, 0.0], [0.1, -10.0]]\n"),
    );
    assert!(
        falling.contains("spring[0].curve") && falling.contains("not monotonic"),
        "{falling}"
    );
    let unordered = refusal(&model, spring("curve = [[0.1, 5.0], [0.0, 0.0]]\n"));
    assert!(unordered.contains("stretches must increase"), "{unordered}");
    let both = refusal(
        &model,
        spring("stiffness = 10.0\ncurve = [[0.0, 0.0], [0.1, 5.0]]\n"),
    );
    assert!(
        both.contains("spring[0].stiffness") && both.contains("not both"),
        "{both}"
    );
    let negative = refusal(
        &model,
        format!("{bodies}[[bushing]]\nname = \"mount\"\nparent = \"a\"\nchild = \"b\"\nstiffness = [1.0e6, -1.0, 1.0e6]\n"),
    );
    assert!(
        negative.contains("bushing[0]") && negative.contains("non-negative"),
        "{negative}"
    );
    let missing = refusal(
        &model,
        format!("{bodies}[[bushing]]\nname = \"mount\"\nparent = \"a\"\nchild = \"c\"\nstiffness = [1.0e6, 1.0e6, 1.0e6]\n"),
    );
    assert!(
        missing.contains("bushing[0].child") && missing.contains("no body named `c`"),
        "{missing}"
    );
}

/// A bushing is a spring along the parent frame's axes: a 1 kg block on a 1e4 N/m bushing
/// to the ground, launched at 0.1 m/s along y, oscillates at ω = 100 rad/s, so a quarter
/// period later (π/200 s) it stands 0.1/ω = 1 mm off (analytic; the trapezoidal rule's phase
/// error at ωh = 0.01 is about 1e-5 of a radian).
#[test]
fn a_bushing_is_a_spring_along_its_axes() {
    let dir = temp_dir();
    let model = dir.path().join("block.toml");
    std::fs::write(
        &model,
        "name = \"block\"\n[[body]]\nname = \"block\"\nmass = 1.0\ninertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]\nposition = [0.0, 0.0, 0.0]\nvelocity = [0.0, 0.1, 0.0]\n[[bushing]]\nname = \"mount\"\nparent = \"ground\"\nchild = \"block\"\nposition = [0.0, 0.0, 0.0]\nstiffness = [1.0e4, 1.0e4, 1.0e4]\nrotational_stiffness = [10.0, 10.0, 10.0]\n[dynamics]\nt_end = 0.015707963267948967\nstep = 1.0e-4\nalpha = 0.0\n",
    )
    .unwrap();
    let out = dir.path().join("block.mcap");
    let (code, _, err) = icada(&[
        "run",
        model.to_str().unwrap(),
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let last = common::payloads(&out)
        .into_iter()
        .filter(|(t, _)| t == "/bodies")
        .map(|(_, d)| serde_json::from_slice::<serde_json::Value>(&d).unwrap())
        .next_back()
        .unwrap();
    let block = &last["bodies"]["block"];
    let (y, vy) = (
        block["position"][1].as_f64().unwrap(),
        block["velocity"][1].as_f64().unwrap(),
    );
    eprintln!("y {y:.3e} m, v_y {vy:.6} m/s at a quarter period");
    assert!((y - 1e-3).abs() < 1e-7, "{y}");
    assert!(vy.abs() < 1e-4, "{vy}");
}
