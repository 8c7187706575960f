//! libFuzzer target: [`icada::fuzz_entry::package_file`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| icada::fuzz_entry::package_file(data));
