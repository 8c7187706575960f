//! Every committed fuzz input (`fuzz/seeds/TARGET`, `fuzz/corpus/TARGET`: the readers'
//! seeds and what libFuzzer kept) through the same entry points the fuzz targets call
//! ([`icada::fuzz_entry`]): none may panic. A regression pass of the fuzzing in CI.

use std::path::Path;

fn replay(target: &str, entry: fn(&[u8])) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut count = 0;
    for dir in ["seeds", "corpus"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        let mut files: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
        files.sort();
        for file in files {
            let data = std::fs::read(&file).unwrap();
            let outcome = std::panic::catch_unwind(|| entry(&data));
            assert!(outcome.is_ok(), "{} panics", file.display());
            count += 1;
        }
    }
    count
}

#[test]
fn the_fuzz_corpora_replay_without_panics() {
    let counts = [
        (
            "assembly_toml",
            replay("assembly_toml", icada::fuzz_entry::assembly_toml),
        ),
        ("urdf", replay("urdf", icada::fuzz_entry::urdf)),
        (
            "nurbs_json",
            replay("nurbs_json", icada::fuzz_entry::nurbs_json),
        ),
        (
            "package_file",
            replay("package_file", icada::fuzz_entry::package_file),
        ),
    ];
    for (target, n) in counts {
        assert!(n > 0, "no inputs for {target}");
    }
}
