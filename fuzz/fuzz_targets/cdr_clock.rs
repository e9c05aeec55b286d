#![no_main]
//! Fuzz target `cdr_clock`: the CDR decoder of `Clock` (see `checks/cdr.rs`).

#[path = "../checks/cdr.rs"]
#[allow(dead_code)]
mod check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| check::run::<coplan_record::msg::Clock>(data));
