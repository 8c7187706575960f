//! libFuzzer target: [`icada::fuzz_entry::nurbs_json`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| icada::fuzz_entry::nurbs_json(data));
