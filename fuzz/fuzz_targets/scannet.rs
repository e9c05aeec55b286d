#![no_main]
//! Fuzz target `scannet`: see `checks/scannet.rs` for the invariant it asserts.

#[path = "../checks/scannet.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
