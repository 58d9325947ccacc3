//! Fuzz target `units`: the checks of `slit2fnn_tests::fuzz_checks::units`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::units(data));
