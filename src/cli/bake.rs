//! `ndfscope bake`: one method's whole pyramid as a multi-part OpenEXR file.

use super::args::{BaseLobeArgs, MapArgs, SettingsArgs, bake_all, load_surface};
use anyhow::{Result, bail};
use clap::Args;
use ndfscope_core::export::{refuse_overwrite, write_bake_exr};
use ndfscope_core::methods;
use ndfscope_core::render::Prepared;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BakeArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// Method id.
    #[arg(long)]
    pub method: String,
    #[command(flatten)]
    pub settings: SettingsArgs,
    #[command(flatten)]
    pub base: BaseLobeArgs,
    /// Output OpenEXR file.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn bake(a: &BakeArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let entry = methods::parse_list(&a.method)?;
    let [entry] = entry.as_slice() else {
        bail!("--method takes one method id, got '{}'", a.method);
    };
    let settings = a.settings.settings()?;
    let base = a.base.base()?;
    refuse_overwrite(&a.out, &inputs)?;
    if a.out
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("exr"))
        != Some(true)
    {
        bail!(
            "{}: the bake is written as OpenEXR; name the file .exr",
            a.out.display()
        );
    }
    let prepared = Prepared::new(surface);
    let top = prepared.level_count() - 1;
    let bakes = bake_all(&prepared, &[*entry], &settings, base, 0..=top);
    let baked = &bakes[0].0;
    write_bake_exr(&a.out, baked)?;
    println!(
        "wrote {}: {} levels of {} channels ({})",
        a.out.display(),
        baked.level_count(),
        baked.channels(),
        baked.method.channel_names().join(", ")
    );
    Ok(())
}
