//! Issue 18, results a person can look at: the deformed surfaces in the MCAP as
//! `foxglove.SceneUpdate` triangles (decoded here from the file, not from the model), the
//! VTU series for ParaView with displacement and Green–Lagrange strain, and the wireframe
//! plot of the scene.

mod common;

use common::{icada, sample};
use foxglove::Decode;

/// (t, SceneUpdate) of every `/scene` message.
/// `icada export MODEL --results RESULTS ARGS…`: exit code, stdout, stderr.
fn export(
    model: &std::path::Path,
    results: &std::path::Path,
    args: &[&str],
) -> (i32, String, String) {
    let (model, results) = (model.to_str().unwrap(), results.to_str().unwrap());
    let mut all = vec!["export", model, "--results", results];
    all.extend_from_slice(args);
    icada(&all)
}

fn scenes(path: &std::path::Path) -> Vec<(f64, foxglove::messages::SceneUpdate)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/scene")
        .map(|m| {
            let scene = foxglove::messages::SceneUpdate::decode(&m.data[..]).unwrap();
            (m.log_time as f64 * 1e-9, scene)
        })
        .collect()
}

/// The spinning tire ring (12 × 2 plates, radius 0.3 m, thickness 0.01 m, 50 rad/s about
/// z): each sample's `/scene` has the ring's outer surface, 12 · 2 elements × 2 · 2 cells
/// × 2 = 192 triangles, at radius 0.305 m (within the 1.5 mm of centrifugal growth,
/// ρv²/E · r = 1100 · 15² / 5e7 · 0.3 m), turned by 50 t about the axis; the VTU series of
/// the same run starts undeformed, and the scene plot draws a PNG.
#[test]
fn the_spinning_ring_is_in_the_mcap_scene_and_the_vtu_series() {
    let dir = common::temp_dir();
    let mcap_path = dir.path().join("ring.mcap");
    let model = sample("tire_rim_ring.toml");
    let (code, _, err) = icada(&[
        "run",
        model.to_str().unwrap(),
        "--t-end",
        "0.05",
        "-o",
        mcap_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let scenes = scenes(&mcap_path);
    assert_eq!(scenes.len(), 6, "t = 0, 0.01, …, 0.05");
    let first = &scenes[0].1.entities[0].triangles[0];
    let polar = |p: &foxglove::messages::Point3| p.y.atan2(p.x);
    for (t, scene) in &scenes {
        assert_eq!(scene.entities.len(), 1);
        assert_eq!(scene.entities[0].id, "ring");
        let list = &scene.entities[0].triangles[0];
        assert_eq!(list.indices.len(), 3 * 192);
        for p in &list.points {
            let r = p.x.hypot(p.y);
            assert!((r - 0.305).abs() < 2e-3, "t = {t}: radius {r}");
            assert!((-1e-3..=0.2 + 1e-3).contains(&p.z), "t = {t}: z {}", p.z);
        }
        // Vertex 0 has turned with the ring.
        let turned = polar(&list.points[0]) - polar(&first.points[0]);
        let expected = 50.0 * t;
        let wrapped = (turned - expected + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(
            wrapped.abs() < 0.02,
            "t = {t}: turned {turned} vs {expected}"
        );
    }
    let pvd = dir.path().join("ring.pvd");
    let series = ["--vtu-series", pvd.to_str().unwrap(), "--divisions", "2"];
    let (code, _, err) = export(&model, &mcap_path, &series);
    assert_eq!(code, 0, "{err}");
    let index = std::fs::read_to_string(&pvd).unwrap();
    assert_eq!(index.matches("<DataSet").count(), 6, "{index}");
    // --from/--to keep the recorded times inside the window; an empty one is an error.
    let window = |from: &str, to: &str| {
        let pvd = dir.path().join(format!("window-{from}.pvd"));
        let (code, _, err) = export(
            &model,
            &mcap_path,
            &[
                "--vtu-series",
                pvd.to_str().unwrap(),
                "--from",
                from,
                "--to",
                to,
            ],
        );
        (code, std::fs::read_to_string(&pvd).unwrap_or_default(), err)
    };
    let (code, inside, err) = window("0.015", "0.035");
    assert_eq!(code, 0, "{err}");
    assert_eq!(inside.matches("<DataSet").count(), 2, "{inside}");
    let (code, _, err) = window("0.011", "0.012");
    assert_ne!(code, 0);
    assert!(err.contains("no recorded time lies in"), "{err}");
    let vtu = std::fs::read_to_string(dir.path().join("ring_0000.vtu")).unwrap();
    for field in ["displacement", "E_xx", "E_yy", "E_xy"] {
        assert!(vtu.contains(&format!("Name=\"{field}\"")), "{field}");
    }
    let values = |vtu: &str, name: &str| -> Vec<f64> {
        let start = vtu.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &vtu[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    assert!(values(&vtu, "displacement").iter().all(|u| u.abs() < 1e-9));
    assert!(values(&vtu, "E_yy").iter().all(|e| e.abs() < 1e-9));
    // At 0.05 s the ring is growing (E_xx runs around it): the largest hoop strain from the
    // gradients matches the largest radial stretch of the same file's vertices,
    // max r / 0.305 m − 1 (measured 2.8e-4 against 3.0e-4: bending and tangential strain
    // make the difference).
    let last = std::fs::read_to_string(dir.path().join("ring_0005.vtu")).unwrap();
    let hoop = values(&last, "E_xx");
    let largest = hoop.iter().copied().fold(f64::MIN, f64::max);
    let points = {
        let start = last.find("<Points>").unwrap();
        let body = &last[start..];
        let body = &body[body.find("ascii\">").unwrap() + 7..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(|v| v.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    };
    let stretch = points
        .chunks(3)
        .map(|p| p[0].hypot(p[1]) / 0.305 - 1.0)
        .fold(f64::MIN, f64::max);
    assert!(stretch > 1e-4, "{stretch}");
    assert!(
        (largest - stretch).abs() < 0.25 * stretch,
        "hoop strain {largest} vs stretch {stretch}"
    );
    // The same strain coloured on a picture: per triangle (the mean of its corners), so its
    // range lies within the vertices' and near their largest.
    let coloured = dir.path().join("ring-hoop.png");
    let (code, _, err) = export(
        &model,
        &mcap_path,
        &[
            "--png",
            coloured.to_str().unwrap(),
            "--at",
            "0.05",
            "--field",
            "E_xx",
            "--view",
            "xy",
            "--divisions",
            "2",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let top: f64 = err
        .split(" to ")
        .nth(1)
        .and_then(|s| s.trim().trim_end_matches(')').parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(err.contains("E_xx at t = 0.050000 s"), "{err}");
    assert!(
        top <= largest * (1.0 + 1e-4) && top > 0.8 * largest,
        "{top} vs {largest}"
    );
    assert_eq!(&std::fs::read(&coloured).unwrap()[1..4], b"PNG");
    let png = dir.path().join("ring.png");
    let (code, _, err) = icada(&[
        "plot",
        mcap_path.to_str().unwrap(),
        "--scene",
        "--view",
        "xy",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("scene at t = 0.050000 s"), "{err}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    // `--no-surfaces` leaves /scene and /state out.
    let bare = dir.path().join("bare.mcap");
    let (code, _, err) = icada(&[
        "run",
        model.to_str().unwrap(),
        "--t-end",
        "0.01",
        "--no-surfaces",
        "-o",
        bare.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(common::payloads(&bare)
        .iter()
        .all(|(topic, _)| topic != "/scene" && topic != "/state"));
    // Results of another model are refused.
    let (code, _, err) = export(
        &sample("plate_flat.toml"),
        &mcap_path,
        &["--vtu-series", pvd.to_str().unwrap()],
    );
    assert_ne!(code, 0);
    assert!(err.contains("results of another model"), "{err}");
}

/// The strain fields are exact for a homogeneous stretch: every vector of the flat plate
/// (positions and gradients) mapped by D = diag(1, 1.01, 1) gives E_yy = ½(1.01² − 1) =
/// 0.01005, E_xx = E_xy = 0, and the displacement (0, 0.01 y, 0) at every vertex.
#[test]
fn green_lagrange_strain_of_a_homogeneous_stretch() {
    let built = common::build_sample("plate_flat.toml");
    let s = built.structure();
    let mut p0 = s.reference.clone();
    s.fill_dependents(&mut p0);
    let mut p = p0.clone();
    for (i, x) in p.iter_mut().enumerate() {
        if i % 3 == 1 {
            *x *= 1.01;
        }
    }
    let meshes = icada_preprocessor::tessellate::deformed_plate_surfaces(s, &p0, &p, &[], 2);
    assert_eq!(meshes.len(), 1);
    let m = &meshes[0];
    let field = |name: &str| &m.fields.iter().find(|f| f.name == name).unwrap().values;
    for (k, pos) in m.positions.iter().enumerate() {
        let e_yy = field("E_yy")[k] as f64;
        assert!(
            (e_yy - 0.5 * (1.01_f64.powi(2) - 1.0)).abs() < 1e-6,
            "{e_yy}"
        );
        assert!((field("E_xx")[k] as f64).abs() < 1e-6);
        assert!((field("E_xy")[k] as f64).abs() < 1e-6);
        let u = &field("displacement")[3 * k..3 * k + 3];
        let y0 = pos[1] as f64 / 1.01;
        assert!((u[1] as f64 - 0.01 * y0).abs() < 1e-6, "{u:?} at {pos:?}");
        assert!(u[0].abs() < 1e-7 && u[2].abs() < 1e-7);
    }
}
