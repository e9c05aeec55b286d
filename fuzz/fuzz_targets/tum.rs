#![no_main]
//! Fuzz target `tum`: see `checks/tum.rs` for the invariant it asserts.

#[path = "../checks/tum.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
