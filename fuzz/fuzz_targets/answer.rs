#![no_main]
//! Fuzz target `answer`: see `checks/answer.rs` for the invariant it asserts.

#[path = "../checks/answer.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
