#![no_main]
//! Fuzz target `movingai`: see `kinopath_fuzz::movingai`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::movingai(data));
