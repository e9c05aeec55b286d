#![no_main]
//! Fuzz target `trajectory`: see `checks/trajectory.rs` for the invariant it asserts.

#[path = "../checks/trajectory.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
