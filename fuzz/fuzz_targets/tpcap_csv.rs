#![no_main]
//! Fuzz target `tpcap_csv`: see `kinopath_fuzz::tpcap_csv`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| kinopath_fuzz::tpcap_csv(data));
