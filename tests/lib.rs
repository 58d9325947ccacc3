//! Cross-crate integration tests of the slit2fnn workspace live beside this
//! file as `test_*.rs`; this library is empty.
