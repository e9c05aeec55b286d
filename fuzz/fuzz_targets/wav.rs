#![no_main]
//! Fuzz target `wav`: see `checks/wav.rs` for the invariant it asserts.

#[path = "../checks/wav.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
