//! `extends`: an assembly written as changes to another (`bulldozer_composite.toml` on
//! `bulldozer.toml`): entries replaced by name or appended, tables merged key by key, and
//! every error located in the file that gave the offending entry.

mod common;

use icada_formats::model_file::{parse_model, read_model};

const BASE: &str = r#"
name = "base"
description = "the base"
gravity = [0.0, 0.0, -9.81]

[[material]]
name = "steel"
youngs_modulus = 2.0e11
poisson_ratio = 0.3
density = 7850.0

[[material]]
name = "soft"
youngs_modulus = 1.0e6
poisson_ratio = 0.3
density = 1000.0

[[plate]]
name = "plate"
formulation = "GCM"
material = "steel"
thickness = 0.01
mesh = [2, 2]
rectangle = { length = 1.0, width = 1.0 }

[dynamics]
t_end = 1.0
step = 1.0e-3
"#;

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_variant_replaces_entries_by_name_and_merges_tables() {
    let dir = common::temp_dir();
    write(dir.path(), "base.toml", BASE);
    let variant = write(
        dir.path(),
        "variant.toml",
        r#"
extends = "base.toml"
name = "variant"
[[material]]
name = "steel"
youngs_modulus = 2.1e11
poisson_ratio = 0.3
density = 7800.0
[[material]]
name = "rubber"
youngs_modulus = 1.0e7
poisson_ratio = 0.45
density = 1100.0
[dynamics]
t_end = 2.0
"#,
    );
    let loaded = read_model(&variant).expect("the variant reads");
    let m = &loaded.model;
    assert_eq!(m.name, "variant");
    assert_eq!(m.description, "the base");
    let names: Vec<&str> = m.materials.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(names, ["steel", "soft", "rubber"]);
    assert_eq!(m.materials[0].youngs_modulus, 2.1e11);
    let d = m.dynamics.as_ref().unwrap();
    assert_eq!((d.t_end, d.step), (2.0, 1.0e-3));
    assert_eq!(m.plates.len(), 1);
    // Checks of the merged model point at the file that gave the entry.
    let in_base = loaded.error(
        &icada_formats::KeyPath::default()
            .key("plate")
            .index(0)
            .key("thickness"),
        "x",
    );
    assert!(in_base.file.ends_with("base.toml"), "{in_base}");
    assert_eq!(in_base.position.map(|p| p.0), Some(22), "{in_base}");
    let in_variant = loaded.error(
        &icada_formats::KeyPath::default()
            .key("material")
            .index(2)
            .key("density"),
        "x",
    );
    assert!(in_variant.file.ends_with("variant.toml"), "{in_variant}");
    assert_eq!(in_variant.position.map(|p| p.0), Some(13), "{in_variant}");
}

#[test]
fn the_composite_bulldozer_differs_from_its_base_only_in_its_tires() {
    let base = read_model(&common::sample("bulldozer.toml")).unwrap().model;
    let composite = read_model(&common::sample("bulldozer_composite.toml"))
        .unwrap()
        .model;
    assert_eq!(composite.name, "bulldozer-composite");
    assert_eq!(composite.tires.len(), 4);
    for (b, c) in base.tires.iter().zip(&composite.tires) {
        assert_eq!(b.name, c.name);
        assert_eq!(c.sections[0].laminate.as_deref(), Some("composite-wall"));
        assert_eq!((&b.center, &b.mesh), (&c.center, &c.mesh));
    }
    assert_eq!(base.reference_nodes, composite.reference_nodes);
    assert_eq!(base.connections, composite.connections);
    assert_eq!(base.contacts, composite.contacts);
    assert_eq!(base.dynamics, composite.dynamics);
}

#[test]
fn bad_extends_are_refused_with_the_file_and_line() {
    let dir = common::temp_dir();
    let base = write(dir.path(), "base.toml", BASE);
    let path = dir.path().join("v.toml");
    let refuse = |text: &str| {
        let e = parse_model(&path, text.to_string()).expect_err("refused");
        e.to_string()
    };
    let e = refuse("extends = \"../base.toml\"\nname = \"v\"\n");
    assert!(
        e.contains("v.toml:1:") && e.contains("in this folder"),
        "{e}"
    );
    let e = refuse("extends = \"missing.toml\"\nname = \"v\"\n");
    assert!(
        e.contains("missing.toml") && e.contains("cannot read"),
        "{e}"
    );
    let e = refuse("extends = \"v.toml\"\nname = \"v\"\n");
    assert!(e.contains("cycle"), "{e}");
    // A type error in the base names the base's line.
    std::fs::write(
        &base,
        BASE.replace("thickness = 0.01", "thickness = \"thin\""),
    )
    .unwrap();
    let e = refuse("extends = \"base.toml\"\nname = \"v\"\n");
    assert!(e.contains("base.toml:22:"), "{e}");
}
