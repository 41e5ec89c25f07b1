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
    /// With --list: the methods tables in Markdown, made from the methods' declarations
    /// (README.md and docs/guide.md hold them; tests/docs.rs checks they agree).
    #[arg(long, requires = "list")]
    pub markdown: bool,
}

/// A table cell: `|` escaped, on one line.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The methods tables: METHODS, rows with the same text merged (the engines' rules share
/// theirs), then VIS_METHODS at their default settings.
pub fn markdown_tables() -> String {
    let mut out = String::from(
        "| method | stores per texel | gets right | gets wrong |\n|---|---|---|---|\n",
    );
    let mut rows: Vec<(Vec<&str>, [String; 3])> = Vec::new();
    for e in methods::METHODS {
        let t = &e.info.table;
        let text = [cell(t.stores), cell(t.right), cell(t.wrong)];
        match rows.last_mut() {
            Some((ids, last)) if *last == text => ids.push(e.info.id),
            _ => rows.push((vec![e.info.id], text)),
        }
    }
    for (ids, [stores, right, wrong]) in rows {
        let ids: Vec<String> = ids.iter().map(|i| format!("`{i}`")).collect();
        out += &format!("| {} | {stores} | {right} | {wrong} |\n", ids.join(", "));
    }
    let hs = ndfscope_core::shadows::vis::HorizonSettings::default();
    out += "\n| visibility method | kind | floats per texel | what it does |\n|---|---|---|---|\n";
    for m in ndfscope_core::shadows::vis::VIS_METHODS {
        let floats = match m.shadow_map() {
            Some(s) => format!(
                "{} + {}",
                s.floats,
                ndfscope_core::shadows::vis::RECEIVER_FLOATS
            ),
            None => m.floats(&hs).to_string(),
        };
        let default = if std::ptr::eq(*m, ndfscope_core::shadows::vis::DEFAULT_VIS) {
            " (the default)"
        } else {
            ""
        };
        out += &format!(
            "| `{}`{default} | {} | {floats} | {}: {} |\n",
            m.id,
            m.kind_label(),
            cell(m.name),
            cell(m.teaching)
        );
    }
    out
}

pub fn info(a: &InfoArgs) -> Result<()> {
    if a.list && a.markdown {
        print!("{}", markdown_tables());
        return Ok(());
    }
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
    if r.height_strength.is_some() || r.repaired_heights > 0 {
        println!(
            "             {} height(s) not finite (NaN, infinite) -> the mean height",
            r.repaired_heights
        );
    }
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
