//! Fuzz target `waypoints`: the checks of `slit2fnn_tests::fuzz_checks::waypoints`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| slit2fnn_tests::fuzz_checks::waypoints(data));
