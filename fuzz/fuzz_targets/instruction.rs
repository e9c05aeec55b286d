#![no_main]
//! Fuzz target `instruction`: see `checks/instruction.rs` for the invariant it asserts.

#[path = "../checks/instruction.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
