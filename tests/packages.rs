//! The elimination of constant linear constraints and the package round trip.

mod common;

/// The velocity transformation (eq. 47–54, §2.3.1): C_p B = 0 to round-off, rank(C_p) +
/// dim q + fixed = dim p, and the thesis counts for these models.
#[test]
fn elimination_is_exact_and_counts_add_up() {
    use icada_formats::model_file::read_model;
    use icada_preprocessor::package::Package;
    // (sample, coordinates, linear equations, rank, redundant, rigidity equations)
    let expected = [
        ("l_pendulum.toml", 48, 12, 12, 0, 0),
        ("y_pendulum.toml", 144, 48, 48, 0, 0),
        ("tire_rim_ring.toml", 36 * 12 + 12, 24 * 12, 24 * 12, 0, 6),
    ];
    for (name, n, eq, rank, redundant, rigidity) in expected {
        let path = icada_samples::cases_dir().join(name);
        let built = Package::compile(&read_model(&path).unwrap()).unwrap();
        let m = &built.structure();
        let e = &built.record.elimination;
        assert_eq!(m.coordinate_count(), n, "{name} coordinates");
        assert_eq!(e.equations, eq, "{name} equations");
        assert_eq!(e.rank, rank, "{name} rank");
        assert_eq!(e.redundant.len(), redundant, "{name} redundant");
        assert!(e.max_cb <= 1e-14, "{name}: |C_p B| = {}", e.max_cb);
        let fixed = m.fixed.iter().filter(|f| **f).count();
        let independent = icada_solver::assembly::Assembler::new(m).free_count();
        assert_eq!(
            rank + independent + fixed,
            n,
            "{name}: rank + dim q + fixed"
        );
        let rig: usize = m.rigidity.iter().map(|r| r.pairs.len()).sum();
        assert_eq!(rig, rigidity, "{name} rigidity equations");
    }
}

/// Golden comparison of packages: a round trip through the binary file is identical to the
/// original (no first difference); a changed modulus is named by its field path.
#[test]
fn package_round_trip_and_first_difference() {
    use icada_formats::model_file::read_model;
    use icada_formats::package;
    use icada_preprocessor::package::Package;
    let path = icada_samples::cases_dir().join("y_pendulum.toml");
    let pkg = Package::compile(&read_model(&path).unwrap()).unwrap();
    let (bytes, hash) = package::encode(&pkg).unwrap();
    let (back, hash2): (Package, String) = package::decode(&path, &bytes).unwrap();
    assert_eq!(hash, hash2);
    let (a, b) = (
        package::json_view(&pkg, &hash),
        package::json_view(&back, &hash2),
    );
    assert_eq!(package::first_difference(&a, &b), None);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("2.0e12", "2.1e12");
    let tmp = common::temp_dir();
    let dir = tmp.path();
    let other = dir.join("y.toml");
    std::fs::write(&other, text).unwrap();
    let mut changed = Package::compile(&read_model(&other).unwrap()).unwrap();
    // The content is { model, record }: the modulus (in the model) is met before the source
    // (in the record); with the models equal, the source is the first difference.
    let c = package::json_view(&changed, &hash);
    let diff = package::first_difference(&a, &c).unwrap();
    assert!(diff.contains("youngs_modulus"), "{diff}");
    changed.model = pkg.model.clone();
    assert!(
        package::first_difference(&package::json_view(&changed, &hash), &a)
            .unwrap()
            .starts_with("content.record.source")
    );
}

fn sample_files() -> Vec<std::path::PathBuf> {
    let cases = icada_samples::cases_dir();
    let vehicles = cases.parent().unwrap().join("vehicles/hmmwv");
    let mut files = Vec::new();
    for dir in [cases, vehicles] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// Every bundled sample, compiled, written and read back, passes the consistency check of a
/// package read from disk (no false alarm on a model the preprocessor built).
#[test]
fn every_sample_reads_back_as_a_consistent_package() {
    use icada_preprocessor::package::{decode, open};
    let mut checked = 0;
    for path in sample_files() {
        let Ok(pkg) = open(&path) else {
            // A base file that the variants include is not a whole model by itself.
            assert!(
                path.ends_with("vehicle.toml"),
                "{} does not compile",
                path.display()
            );
            continue;
        };
        let (bytes, _) = icada_formats::package::encode(&pkg).unwrap();
        if let Err(e) = decode(&path, &bytes) {
            panic!("{e}");
        }
        checked += 1;
    }
    assert!(checked >= 60, "{checked} samples checked");
}

/// Edited and resealed packages whose parts do not fit together are refused with the
/// entity named, not run: a joint end on a body that does not exist, an FFR mesh-node
/// attachment with the wrong number of modes, an element coordinate beyond the model.
#[test]
fn edited_packages_that_do_not_fit_together_are_refused() {
    use icada_preprocessor::package::{decode, open, Package};
    use icada_solver::multibody::joints::Endpoint;
    let refused = |pkg: &Package| {
        let (bytes, _) = icada_formats::package::encode(pkg).unwrap();
        let path = std::path::Path::new("edited.icpkg");
        decode(path, &bytes).unwrap_err().to_string()
    };
    let cases = icada_samples::cases_dir();
    let mut pkg = open(&cases.join("double_pendulum.toml")).unwrap();
    let joint = pkg.model.system.joints[1].name.clone();
    match &mut pkg.model.system.joints[1].j {
        Endpoint::Body { body, .. } => *body = 7,
        other => panic!("double pendulum joint end {other:?}"),
    }
    let err = refused(&pkg);
    assert!(
        err.contains("edited.icpkg: package content is inconsistent"),
        "{err}"
    );
    assert!(
        err.contains(&format!("joint `{joint}`: body 7 of 2")),
        "{err}"
    );

    let mut pkg = open(&cases.join("ffr_ancf_double_pendulum.toml")).unwrap();
    let attachment = pkg
        .model
        .system
        .joints
        .iter_mut()
        .find_map(|j| match &mut j.j {
            Endpoint::FlexibleNode { attachment, .. } => Some(attachment),
            _ => match &mut j.i {
                Endpoint::FlexibleNode { attachment, .. } => Some(attachment),
                _ => None,
            },
        });
    let attachment = attachment.expect("a joint at an FFR mesh node");
    attachment.translation = nalgebra::DMatrix::zeros(3, 1);
    let err = refused(&pkg);
    assert!(err.contains("attachment shapes are not 3 ×"), "{err}");

    let mut pkg = open(&cases.join("l_pendulum.toml")).unwrap();
    let structure = &mut pkg.model.system.structural;
    let n = structure.coordinate_count();
    structure.elements[0].coordinates[3] = n + 5;
    let name = structure.elements[0].name.clone();
    let err = refused(&pkg);
    assert!(
        err.contains(&format!("element 0: coordinate {} of {n}", n + 5)),
        "{err} ({name})"
    );
}
