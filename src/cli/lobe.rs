//! `ndfscope lobe`: one texel at one level, its footprint's NDF and every method's NDF
//! and lobe on one hemisphere grid.

use super::args::{
    MapArgs, MethodArgs, ShadingArgs, bake_all, load_surface, method_list, shading, shading_json,
};
use super::output::{map_json, out_dir, out_file, write_json};
use anyhow::{Result, bail};
use clap::Args;
use ndfscope_core::export::color::{density_color, side_by_side_rgb8, upscale_rgb8};
use ndfscope_core::export::write_png_rgb8;
use ndfscope_core::methods::Baked;
use ndfscope_core::methods::Base;
use ndfscope_core::parse;
use ndfscope_core::render::Prepared;
use serde_json::json;
use std::path::PathBuf;

#[derive(Args, Debug)]
#[group(id = "LobeCommandArgs")]
pub struct LobeArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// MIP level.
    #[arg(long, default_value_t = 0)]
    pub level: usize,
    /// Texel I,J (column, row) at that level.
    #[arg(long, value_parser = parse::usize2)]
    pub texel: (usize, usize),
    /// Cells per side of the hemisphere grid.
    #[arg(long, default_value_t = 64)]
    pub grid: usize,
    #[command(flatten)]
    pub shading: ShadingArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// A density grid (NaN outside the hemisphere) as RGB8 on a shared scale.
fn grid_png(v: &[f32], max: f32) -> Vec<u8> {
    v.iter().flat_map(|&x| density_color(x, max)).collect()
}

fn grid_max<'a>(grids: impl Iterator<Item = &'a Vec<f32>>) -> f32 {
    grids
        .flat_map(|g| g.iter())
        .filter(|x| x.is_finite())
        .fold(0.0f32, |m, &x| m.max(x))
}

pub fn lobe(a: &LobeArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    if !(4..=512).contains(&a.grid) {
        bail!("--grid {} must be between 4 and 512", a.grid);
    }
    let prepared = Prepared::new(surface);
    prepared.check_level(a.level)?;
    out_dir(&a.out, &inputs)?;
    let bakes = bake_all(&prepared, &list, &settings, Base::of(&s), a.level..=a.level);
    let refs: Vec<&Baked> = bakes.iter().map(|b| &b.0).collect();
    let grid = ndfscope_core::measure::inspect::HemiGrid::new(a.grid);
    let ins = ndfscope_core::measure::inspect::inspect(
        &prepared, &refs, &s, a.level, a.texel.0, a.texel.1, grid,
    )?;
    // Grid pictures are enlarged to at least 256 pixels a side.
    let f = (256 / grid.n).max(1);
    let n = grid.n * f;
    let grid_png = |v: &[f32], max: f32| upscale_rgb8(&grid_png(v, max), grid.n, grid.n, f);
    // One shared scale per row: NDFs (histogram and methods), lobes (ground truth and methods).
    let ndf_max =
        grid_max(std::iter::once(&ins.histogram).chain(ins.methods.iter().map(|m| &m.ndf)));
    let lobe_max = grid_max(
        std::iter::once(&ins.ground_truth_lobe).chain(ins.methods.iter().map(|m| &m.lobe)),
    );
    let mut ndf_row = vec![grid_png(&ins.histogram, ndf_max)];
    let mut lobe_row = vec![grid_png(&ins.ground_truth_lobe, lobe_max)];
    write_png_rgb8(
        &out_file(&a.out, "ndf_footprint.png", &inputs)?,
        n,
        n,
        &ndf_row[0],
    )?;
    write_png_rgb8(
        &out_file(&a.out, "lobe_ground_truth.png", &inputs)?,
        n,
        n,
        &lobe_row[0],
    )?;
    for m in &ins.methods {
        let np = grid_png(&m.ndf, ndf_max);
        let lp = grid_png(&m.lobe, lobe_max);
        write_png_rgb8(
            &out_file(&a.out, &format!("ndf_{}.png", m.id), &inputs)?,
            n,
            n,
            &np,
        )?;
        write_png_rgb8(
            &out_file(&a.out, &format!("lobe_{}.png", m.id), &inputs)?,
            n,
            n,
            &lp,
        )?;
        ndf_row.push(np);
        lobe_row.push(lp);
    }
    let (sbs, total) = side_by_side_rgb8(&ndf_row, n, n);
    write_png_rgb8(&out_file(&a.out, "ndf_row.png", &inputs)?, total, n, &sbs)?;
    let (sbs, total) = side_by_side_rgb8(&lobe_row, n, n);
    write_png_rgb8(&out_file(&a.out, "lobe_row.png", &inputs)?, total, n, &sbs)?;
    let mut v = serde_json::to_value(&ins)?;
    v["ndf_scale_max"] = json!(ndf_max);
    v["lobe_scale_max"] = json!(lobe_max);
    v["shading"] = shading_json(&s, &a.map);
    v["settings"] = serde_json::to_value(settings)?;
    v["map"] = map_json(&prepared);
    write_json(&a.out.join("lobe.json"), &v)?;
    println!(
        "texel {},{} at level {}: {} normals, mean ({:.4}, {:.4}, {:.4}), r = {:.4}, covariance eigenvalues {:.3e} {:.3e} {:.3e}",
        a.texel.0,
        a.texel.1,
        a.level,
        ins.footprint_count,
        ins.mean_normal[0],
        ins.mean_normal[1],
        ins.mean_normal[2],
        ins.r,
        ins.covariance_eigenvalues[0],
        ins.covariance_eigenvalues[1],
        ins.covariance_eigenvalues[2]
    );
    println!("{:<10} {:>12} {:>12}", "", "f(h)", "D(l)");
    println!("{:<10} {:>12.5}", "truth", ins.ground_truth_at_h);
    for m in &ins.methods {
        println!(
            "{:<10} {:>12.5} {:>12.5}",
            m.id, m.specular_at_h, m.diffuse_at_l
        );
        for st in &m.stats {
            println!("{:<10}   {}: {:?}", "", st.name, st.values);
        }
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
