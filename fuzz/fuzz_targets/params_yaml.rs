#![no_main]
//! Fuzz target `params_yaml`: see `checks/params_yaml.rs` for the invariant it asserts.

#[path = "../checks/params_yaml.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
