#![no_main]
//! Fuzz target `plan`: see `kinopath_fuzz::plan`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::plan(data));
