#![no_main]
//! Fuzz target `ros_map`: see `kinopath_fuzz::ros_map`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::ros_map(data));
