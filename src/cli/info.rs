//! `ndfscope info`: what is in a map, or the lists of built-in maps and methods.

use super::args::{FormatArgs, load_options};
use anyhow::{Result, bail};
use clap::Args;
use ndfscope_core::map;
use ndfscope_core::methods;
use ndfscope_core::shadows::Heights;
use serde_json::json;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Normal map file or builtin:NAME[@WxH]; omit with --list.
    #[arg(long)]
    pub map: Option<String>,
    #[command(flatten)]
    pub format: FormatArgs,
    /// List the built-in maps and the methods.
    #[arg(long)]
    pub list: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn info(a: &InfoArgs) -> Result<()> {
    if a.list {
        println!("built-in maps (builtin:NAME or builtin:NAME@WxH):");
        for b in map::BUILTINS {
            println!(
                "  {:<10} {}{}",
                b.name,
                b.description,
                if b.has_color {
                    " (with colour map)"
                } else {
                    ""
                }
            );
        }
        println!("methods:");
        for m in methods::METHODS {
            println!("  {:<10} {}", m.id(), m.info.name);
        }
        println!("visibility methods (compare --shadows):");
        for m in ndfscope_core::shadows::vis::VIS_METHODS {
            println!("  {:<16} {:<12} {}", m.id, m.kind_label(), m.name);
        }
        return Ok(());
    }
    let Some(spec) = &a.map else {
        bail!("info needs --map PATH|builtin:NAME, or --list");
    };
    let opts = load_options(&a.format);
    let surface = map::open(spec, &opts)?;
    let m = &surface.normals;
    let levels = ndfscope_core::pyramid::level_count(m.width, m.height);
    // The heights the shadows use: the height map's own, or integrated from the normals
    // with the part of their slopes no height gives back.
    let companion = ndfscope_core::map::builtin_part(spec)
        .is_none()
        .then(|| ndfscope_core::shadows::heights::companion_height_map(std::path::Path::new(spec)))
        .flatten();
    let too_large = opts.height_strength.is_none()
        && companion.is_none()
        && m.width * m.height > ndfscope_core::shadows::heights::MAX_REPORTED_INTEGRATION;
    let heights = if too_large {
        None
    } else {
        Some(Heights::of_map(spec, &opts, m)?)
    };
    let heights_json = match &heights {
        Some(h) => json!({
            "source": h.source.label(),
            "strength": h.strength,
            "residual": h.residual,
            "file": h.companion.as_ref().map(|f| f.display().to_string()),
        }),
        None => json!({
            "source": "integrated from the normals",
            "strength": null,
            "residual": null,
            "note": "not integrated: the map has more than 16777216 texels",
        }),
    };
    if a.json {
        let mut v = serde_json::to_value(&m.report)?;
        v["width"] = json!(m.width);
        v["height"] = json!(m.height);
        v["levels"] = json!(levels);
        v["has_color"] = json!(surface.albedo.is_some());
        v["heights"] = heights_json;
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let r = &m.report;
    println!("map          {}", r.source);
    println!(
        "size         {}x{} ({} MIP levels, down to 1x1)",
        m.width, m.height, levels
    );
    println!(
        "format       {}, {} channel(s), {} bit",
        r.format, r.channels, r.bit_depth
    );
    if let Some(e) = r.float_encoding {
        println!("encoding     {e:?}");
    }
    println!(
        "convention   applied {}, guessed from the data {}",
        r.convention.map_or("-".to_string(), |c| format!("{c:?}")),
        r.convention_guess
            .map_or("undecided".to_string(), |c| format!("{c:?}"))
    );
    if let (Some(applied), Some(guess)) = (r.convention, r.convention_guess)
        && applied != guess
    {
        let flag = if guess == map::Convention::DirectX {
            "add --dx"
        } else {
            "drop --dx"
        };
        println!("             the data looks {guess:?}: {flag}");
    }
    println!(
        "repaired     {} invalid (NaN, infinite, zero) -> (0,0,1), {} back-facing -> n.z = 1e-3",
        r.repaired_invalid, r.repaired_back_facing
    );
    if surface.albedo.is_some() {
        println!("colour map   yes (built in)");
    }
    match &heights {
        None => println!(
            "heights      integrated from the normals when shadows need them (the residual is \
             not computed here for a map of more than 16777216 texels)"
        ),
        Some(h) => println!("heights      {}", h.describe()),
    }
    Ok(())
}
