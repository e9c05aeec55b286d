#![no_main]
//! Fuzz target `cdr_rustdds`: see `checks/cdr_rustdds.rs` for the invariant it asserts.

#[path = "../checks/cdr_rustdds.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
