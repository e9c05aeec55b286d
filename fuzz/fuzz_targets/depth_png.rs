#![no_main]
//! Fuzz target `depth_png`: see `checks/depth_png.rs` for the invariant it asserts.

#[path = "../checks/depth_png.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
