//! Fuzz target `controller`: the checks of `slit2fnn_tests::fuzz_checks::controller`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::controller(data));
