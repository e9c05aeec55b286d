#![no_main]
//! Fuzz target `rle`: see `checks/rle.rs` for the invariant it asserts.

#[path = "../checks/rle.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
