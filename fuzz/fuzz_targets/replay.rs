#![no_main]
//! Fuzz target `replay`: see `checks/replay.rs` for the invariant it asserts.

#[path = "../checks/replay.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
