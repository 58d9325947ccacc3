//! Fuzz target `descriptions`: the checks of `slit2fnn_tests::fuzz_checks::descriptions`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::descriptions(data));
