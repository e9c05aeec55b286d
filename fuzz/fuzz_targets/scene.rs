#![no_main]
//! Fuzz target `scene`: see `checks/scene.rs` for the invariant it asserts.

#[path = "../checks/scene.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
