//! Fuzz target `sweep_record`: the checks of `slit2fnn_tests::fuzz_checks::sweep_record`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::sweep_record(data));
