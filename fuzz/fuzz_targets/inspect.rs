//! Fuzz target `inspect`: the checks of `slit2fnn_tests::fuzz_checks::inspect`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::inspect(data));
