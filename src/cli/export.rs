//! `ndfscope export`: the mip chains an engine loads, normals and roughness, from a
//! normal map and a roughness (a map or a constant) by one engine's rule.

use super::args::{MapArgs, load_surface_checked_later, with_convention_check};
use anyhow::{Result, anyhow, bail};
use clap::Args;
use ndfscope_core::export::engine_chain::{ChainRule, RoughnessInput};
use ndfscope_core::export::engine_export::{
    Container, EngineExport, NormalChannels, write_engine_export,
};
use std::path::PathBuf;

const FILES: &str = "Files, named from --out (its extension dropped when it is the \
container's): --out out --format ktx2 writes out_normal.ktx2 and out_roughness.ktx2 \
(out_orm.ktx2 with --orm); dds likewise; png writes one file per level, out_normal_<k>.png \
and out_roughness_<k>.png, k = 0 (full size) down to the 1x1 level. Every chain runs from \
level 0 down to 1x1, level k max(1, W >> k) x max(1, H >> k). Normals: n_A = normalize(R_k n) \
as (n + 1) / 2, in the input's convention (--dx: DirectX, -y): RGBA with A = 1 (PNG: RGB), or \
with --normal-channels rg x and y only (not PNG), or with --bc BC5 of x and y. Roughness: \
perceptual, the rule's r'_A of the roughness's own R_k and r = |R_k n|; one channel (--bc: \
BC4) or, with --orm, glTF's ORM (R occlusion 1, G roughness, B metallic 0; A = 1 in KTX2 and \
DDS). KTX2 holds formats three.js and wgpu load: 8-bit R8, RG8, RGBA8 UNORM; --bits 16 as \
half floats R16F, RG16F, RGBA16F. DDS and PNG 16-bit are UNORM.";

/// The export's after-help: the files, then the rules, each read from its method's
/// declaration.
fn files_help() -> String {
    let rules: Vec<String> = ChainRule::ids()
        .into_iter()
        .filter_map(ChainRule::from_id)
        .map(|r| match r.method() {
            None => format!("{} (the roughness only filtered by R_k)", r.id()),
            Some(m) => match m.rule {
                Some(rule) => format!("{} ({}: {})", r.id(), m.name, rule.formula),
                None => format!("{} ({}: {})", r.id(), m.name, m.table.stores),
            },
        })
        .collect();
    format!(
        "{FILES} Rules (MATH.md, \"The engines' roughness rules\"): {}. A chain of {} \
         is a bake of every level.",
        rules.join("; "),
        ChainRule::Fit.id()
    )
}

/// The help of --rule.
fn rule_help() -> String {
    format!("The roughness rule: {}", ChainRule::ids().join(", "))
}

#[derive(Args, Debug)]
#[command(after_help = files_help())]
pub struct ExportArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// Constant perceptual roughness in [0, 1], where no --roughness-map is given.
    #[arg(
        long,
        value_name = "R",
        default_value_t = 0.5,
        allow_hyphen_values = true,
        conflicts_with = "roughness_map"
    )]
    pub roughness: f32,
    #[arg(long, help = rule_help())]
    pub rule: String,
    /// Container: one DDS or KTX2 file per chain, or one PNG per level.
    #[arg(long, value_parser = ["dds", "ktx2", "png"])]
    pub format: String,
    /// Bits per channel of uncompressed data.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(8..=16))]
    pub bits: u32,
    /// Block compression: BC5 normals, BC4 roughness (dds and ktx2, 8-bit).
    #[arg(long)]
    pub bc: bool,
    /// Roughness in the green channel of an occlusion-roughness-metallic texture.
    #[arg(long)]
    pub orm: bool,
    /// Channels of uncompressed normals: rgba (x, y, z, A = 1; PNG: RGB) or rg (x and y,
    /// z rebuilt by the shader as for BC5; dds and ktx2).
    #[arg(long, value_name = "C", default_value = "rgba", value_parser = ["rgba", "rg"])]
    pub normal_channels: String,
    /// Base of the output names (see below).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn export(a: &ExportArgs) -> Result<()> {
    let rule = ChainRule::from_id(&a.rule)
        .ok_or_else(|| anyhow!("--rule {}: one of {}", a.rule, ChainRule::ids().join(", ")))?;
    let container =
        Container::from_id(&a.format).ok_or_else(|| anyhow!("--format {}", a.format))?;
    let export = EngineExport {
        rule,
        container,
        bits: a.bits,
        bc: a.bc,
        orm: a.orm,
        flip_y: a.map.format.dx,
        normal_channels: NormalChannels::from_id(&a.normal_channels)
            .ok_or_else(|| anyhow!("--normal-channels {}: rgba or rg", a.normal_channels))?,
    };
    export.check()?;
    if !a.roughness.is_finite() || !(0.0..=1.0).contains(&a.roughness) {
        bail!(
            "--roughness {}: a perceptual roughness in [0, 1]",
            a.roughness
        );
    }
    // The roughness map (--roughness-map, --roughness-channel, --gloss) is read with the
    // normal map and is one of its inputs.
    let (surface, inputs) = load_surface_checked_later(&a.map)?;
    // The folder of --out is created if missing, before any work.
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        super::output::out_dir(dir, &inputs)?;
    }
    let roughness = match &surface.roughness {
        None => RoughnessInput::Constant(a.roughness),
        Some(m) => RoughnessInput::Map {
            width: m.width,
            height: m.height,
            texels: &m.texels,
        },
    };
    let progress = |f: f32| eprint!("\rexporting {:>3.0}%", f * 100.0);
    // The convention is guessed while the chains are made and written.
    let files = with_convention_check(&surface.normals, a.map.format.dx, || {
        let files = write_engine_export(
            &surface.normals,
            roughness,
            &export,
            &a.out,
            &inputs,
            &progress,
        );
        // The progress line ends before the result, a note or the error line.
        eprintln!();
        files
    });
    let files = files?;
    println!(
        "wrote {} file(s), {} levels from {}x{} ({} rule): {}",
        files.len(),
        ndfscope_core::pyramid::level_count(surface.normals.width, surface.normals.height),
        surface.normals.width,
        surface.normals.height,
        rule.id(),
        summary(&files)
    );
    Ok(())
}

fn summary(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    if names.len() <= 2 {
        names.join(", ")
    } else {
        format!("{} ... {}", names[0], names[names.len() - 1])
    }
}
