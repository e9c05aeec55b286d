#![no_main]
//! Fuzz target `candidates`: see `checks/candidates.rs` for the invariant it asserts.

#[path = "../checks/candidates.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
