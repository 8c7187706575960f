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
