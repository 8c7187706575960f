//! The input readers as fuzz entry points (`fuzz/`, libFuzzer on stable Rust): each takes
//! arbitrary bytes and must return, never panic, abort or hang, whatever they hold. The
//! corpus replay test (`tests/fuzz_corpus.rs`) runs the same functions on every committed
//! corpus file.

use std::path::Path;

/// An assembly file (TOML): parsed, and compiled when it parses.
pub fn assembly_toml(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz/assembly.toml");
    if let Ok(loaded) = icada_formats::model_file::parse_model(path, text.to_string()) {
        let _ = icada_preprocessor::package::Package::compile(&loaded);
    }
}

/// A URDF: checked, read and turned into a model, compiled when it reads.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz/robot.urdf");
    if let Ok((loaded, _)) = icada_preprocessor::urdf::read_urdf_text(path, text) {
        let _ = icada_preprocessor::package::Package::compile(&loaded);
    }
}

/// A NURBS geometry file (JSON), and its curve or surface evaluated where it parses.
pub fn nurbs_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    use icada_preprocessor::nurbs::Geometry;
    let fractions = [0.0, 0.25, 0.5, 0.75, 1.0];
    match Geometry::from_json("fuzz", text) {
        Ok(Geometry::Curve(c) | Geometry::Fitted(c, _)) => {
            let (a, b) = c.domain();
            for f in fractions {
                let u = a + (b - a) * f;
                let _ = (c.point(u), c.derivatives(u));
            }
            let _ = (c.length(), c.breakpoints());
        }
        Ok(Geometry::Surface(s)) => {
            let ((a, b), (c, d)) = s.domain();
            for f in fractions {
                for g in fractions {
                    let _ = s.derivatives(a + (b - a) * f, c + (d - c) * g);
                }
            }
        }
        Err(_) => {}
    }
}

/// A package file's bytes as they are, and then their payload (what follows a package
/// header, or all of them) sealed with its own hash: a damaged package is refused by its
/// hash before anything is decoded, so only the sealed form reaches the decoder with the
/// fuzzer's changes. A sealed package that decodes and passes the consistency check has its
/// start state, constraints and forces evaluated.
pub fn package_file(data: &[u8]) {
    use icada_formats::package::{seal, HEADER};
    use icada_preprocessor::package::decode;
    let path = Path::new("fuzz/model.icpkg");
    let _ = decode(path, data);
    let payload = match data.get(HEADER..) {
        Some(rest) if data.starts_with(b"ICADAPKG") => rest,
        _ => data,
    };
    if let Ok(package) = decode(path, &seal(payload)) {
        // What a run evaluates first: the start state, the constraints and the forces there.
        let system = &package.model.system;
        let (q, v) = system.initial_state();
        let _ = system.constraint_rows(&q, &v, 0.0);
        let _ = system.element_forces(&q, &v);
        let loading = icada_solver::multibody::system::Loading::At(0.0);
        for b in 0..system.bodies.len() {
            let _ = system.body_force(b, &q, &v, loading);
        }
    }
}
