#![no_main]
//! Fuzz target `truth`: see `checks/truth.rs` for the invariant it asserts.

#[path = "../checks/truth.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
