//! Colour maps and roughness maps, any format (named .tga so that content without a
//! signature is decoded); the roughness loader's channel and gloss flag are picked from
//! the input's length.
#![no_main]

use ndfscope_core::map::load::load_color_map_from_bytes;
use ndfscope_core::map::load_roughness_map_from_bytes;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.tga");
    if let Ok(c) = load_color_map_from_bytes(path, data) {
        ndfscope_fuzz::check_colors(&c);
    }
    let (channel, gloss) = ndfscope_fuzz::roughness_options_for(data);
    if let Ok(r) = load_roughness_map_from_bytes(path, data, channel, gloss) {
        ndfscope_fuzz::check_roughness(&r);
    }
});
