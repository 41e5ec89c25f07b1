//! The headless command line: one file per command (compare, render, lobe, bake,
//! export, info), the flags they share in [`args`], and the output files in [`output`].

pub mod args;
mod bake;
mod budget;
mod colour;
mod compare;
mod environment;
mod export;
pub(crate) mod flip;
mod info;
mod lobe;
mod motion;
pub mod output;
mod parallax;
mod render;
mod render_gpu;
mod render_parallax;
mod shadows;
mod shape;

use clap::{Parser, Subcommand};

pub use bake::{BakeArgs, bake};
pub use compare::{CompareArgs, compare};
pub use export::{ExportArgs, export};
pub use info::{InfoArgs, info};
pub use lobe::{LobeArgs, lobe};
pub use render::{RenderArgs, render_cmd};

#[derive(Parser, Debug)]
#[command(
    name = "ndfscope",
    version,
    about = "Non-linear prefiltering of normal maps: every method against the supersampled ground truth",
    long_about = "Without a subcommand ndfscope opens the desktop app. The subcommands run headless.\n\
                  Maps: a file (PNG, JPEG, TGA, OpenEXR) or builtin:NAME[@WxH] (see `ndfscope info --list`).",
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Open this map in the app (a file or builtin:NAME[@WxH]) instead of the last one; a
    /// .gltf or .glb file opens as the mesh the map is put on (View > Shape).
    #[arg(value_name = "MAP")]
    pub map: Option<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render the texel-aligned view at one MIP level for every method and the exact ground truth.
    Compare(CompareArgs),
    /// Render the perspective view of the tiled plane for every method and supersampled.
    Render(RenderArgs),
    /// Inspect one texel: its footprint's NDF and every method's NDF and lobe.
    Lobe(LobeArgs),
    /// Bake one method's whole pyramid to a multi-part OpenEXR file.
    Bake(BakeArgs),
    /// Write the mip chains an engine loads: normals and the rule's roughness, DDS, KTX2 or PNG.
    Export(ExportArgs),
    /// Describe a map: size, depth, encoding, convention guess, repairs.
    Info(InfoArgs),
}
