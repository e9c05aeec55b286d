#![no_main]
//! Fuzz target `label_image`: see `checks/label_image.rs` for the invariant it asserts.

#[path = "../checks/label_image.rs"]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run(data));
