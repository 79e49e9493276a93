#![no_main]
//! The STL loader on arbitrary bytes.

#[path = "model.rs"]
mod model;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| model::load(bytes, ".stl"));
