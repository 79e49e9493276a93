#![no_main]
//! The PLY loader on arbitrary bytes.

#[path = "model.rs"]
mod model;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| model::load(bytes, ".ply"));
