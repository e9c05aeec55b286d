#![no_main]
//! Fuzz target `cdr_string`: the CDR decoder of `StringMsg` (see `checks/cdr.rs`).

#[path = "../checks/cdr.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run::<coplan_record::msg::StringMsg>(data));
