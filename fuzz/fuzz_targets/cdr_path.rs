#![no_main]
//! Fuzz target `cdr_path`: the CDR decoder of `Path` (see `checks/cdr.rs`).

#[path = "../checks/cdr.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run::<coplan_record::msg::Path>(data));
