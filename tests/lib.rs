//! Cross-crate integration tests of the slit2fnn workspace live in `tests/`
//! beside this file as `test_*.rs` (cargo finds each, a binary of its
//! own); this library holds the properties the fuzz targets check
//! ([`fuzz_checks`]), shared by `fuzz/` and the corpus replay.

pub mod fuzz_checks;
