#![no_main]
//! Fuzz target `depth_npy`: see `checks/depth_npy.rs` for the invariant it asserts.

#[path = "../checks/depth_npy.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
