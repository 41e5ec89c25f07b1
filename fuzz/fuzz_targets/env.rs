//! Environments: OpenEXR and Radiance .hdr, found by their content.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| ndfscope_fuzz::run_env(data));
