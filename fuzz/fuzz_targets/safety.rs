#![no_main]
//! Fuzz target `safety`: see `checks/safety.rs` for the invariant it asserts.

#[path = "../checks/safety.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
