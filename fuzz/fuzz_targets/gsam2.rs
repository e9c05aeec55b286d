#![no_main]
//! Fuzz target `gsam2`: see `checks/gsam2.rs` for the invariant it asserts.

#[path = "../checks/gsam2.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
