//! libFuzzer target: [`icada::fuzz_entry::urdf`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| icada::fuzz_entry::urdf(data));
