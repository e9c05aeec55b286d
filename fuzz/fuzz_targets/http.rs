#![no_main]
//! Fuzz target `http`: see `checks/http.rs` for the invariant it asserts.

#[path = "../checks/http.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
