#![no_main]
//! Fuzz target `settings`: see `kinopath_fuzz::settings`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::settings(data));
