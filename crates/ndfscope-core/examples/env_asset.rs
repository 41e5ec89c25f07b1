//! Makes a shipped environment: reads an HDR environment (OpenEXR or Radiance `.hdr`),
//! resamples it with the area-weighted box of `Environment::resized` and writes it as a
//! half-float OpenEXR with ZIP compression (lossless for the halves).
//!
//! `cargo run -p ndfscope-core --example env_asset -- IN OUT [WIDTH HEIGHT]`
//! (default 256 x 128).

use exr::prelude::*;
use ndfscope_core::lighting::Environment;

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: env_asset IN OUT [WIDTH HEIGHT]");
        std::process::exit(2);
    }
    let w: usize = args.get(3).map_or(Ok(256), |s| s.parse())?;
    let h: usize = args.get(4).map_or(Ok(128), |s| s.parse())?;
    let env = Environment::from_spec(&args[1])?.resized(w, h)?;
    let half = |v: f32| f16::from_f32(v);
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let t = env.at(p.0, p.1);
        (half(t.x), half(t.y), half(t.z))
    });
    let image = Image::from_layer(Layer::new(
        (w, h),
        LayerAttributes::named("environment"),
        Encoding::SMALL_LOSSLESS,
        channels,
    ));
    image.write().to_file(&args[2])?;
    let p = env.power();
    println!(
        "{}: {w}x{h}, power sum E dOmega = ({:.4}, {:.4}, {:.4})",
        args[2], p[0], p[1], p[2]
    );
    Ok(())
}
