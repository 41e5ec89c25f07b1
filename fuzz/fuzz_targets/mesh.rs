//! glTF 2.0 meshes (.gltf JSON with embedded buffers, and .glb), found by content.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| ndfscope_fuzz::run_mesh(data));
