#![no_main]
//! Fuzz target `ron_scenario`: see `kinopath_fuzz::ron_scenario`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::ron_scenario(data));
