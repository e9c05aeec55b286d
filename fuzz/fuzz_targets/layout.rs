#![no_main]
//! Fuzz target `layout`: see `checks/layout.rs` for the invariant it asserts.

#[path = "../checks/layout.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
