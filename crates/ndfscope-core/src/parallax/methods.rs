//! The parallax methods, one line each in [`PARALLAX_METHODS`] (MATH.md, "Parallax and
//! masking towards the viewer", "The methods" and "Masking of a prefiltered NDF"): where
//! a method's NDF is read (the texture point uv', parallax/offset.rs) and how its
//! normals are weighted towards the viewer ([`Mask`]).
//!
//! - `none`: the base point, the base-area NDF (today's methods);
//! - `offset`, `offset-limited`, `pom`: uv' moved, no masking;
//! - `smith-slope`: the base point, the visible-normal weighting with Smith's G1 from the
//!   footprint's slope moments (lean+mask on lean, the factor rho_v on the others);
//! - `horizon-mask`: the footprint's own texels weighted by the horizon map read towards
//!   the viewer and their projected area, at the footprint's cost (the method's
//!   parameters of the normals seen).
//!
//! The UI, the command line and the tests iterate over the list and read what a method
//! declares (its id, name, summary, `point` and `mask`).

use glam::{DVec2, Vec3};

use super::offset::{self, LevelHeights, ParallaxSettings};

/// Where a parallax method reads the method's NDF: the texture point uv' it declares
/// (parallax/offset.rs computes each). Declared as data, so that what reads the list (the
/// GPU's WGSL branches, the perspective view) matches on it, never on a function's
/// address (which the compiler may duplicate across crates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Point {
    /// The base point y (`offset::none`).
    Base,
    /// y + H_k(y) u (`offset::offset`).
    Offset,
    /// y + H_k(y) v.xy (`offset::offset_limited`).
    OffsetLimited,
    /// Parallax occlusion mapping's crossing (`offset::pom`).
    Pom,
}

impl Point {
    /// The function that computes this point.
    pub fn uv(self) -> fn(&LevelHeights, DVec2, Vec3, &ParallaxSettings) -> DVec2 {
        match self {
            Point::Base => offset::none,
            Point::Offset => offset::offset,
            Point::OffsetLimited => offset::offset_limited,
            Point::Pom => offset::pom,
        }
    }
}

/// How a parallax method weights the normals it reads towards the viewer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mask {
    /// Base-area weights (no masking).
    None,
    /// Smith's G1 from the footprint's slope moments: f^v_A = f_A rho_v(h) and D^v_A =
    /// D_A d(Bbar_v, l) / d(Bbar, l) (MATH.md, "smith-slope on the others"; on lean
    /// rho_v with lean's own Sigma is lean+mask's lobe exactly).
    SmithSlope,
    /// The footprint's level-0 texels x weighted by w_x V_x(v) max(0, v.n_x) / n_x.z,
    /// normalised (V_x(v) the horizon map towards the viewer), read at the footprint's
    /// cost (measure/parallax_masks.rs: how a method takes the weights).
    Horizon,
}

/// A parallax method: where a method's NDF is read for the ray through base point y
/// towards v, and how its normals are weighted.
#[derive(Debug)]
pub struct ParallaxMethod {
    /// The id the figures and the command line use.
    pub id: &'static str,
    pub name: &'static str,
    /// One line on what it does, for the UI and `--help`.
    pub summary: &'static str,
    /// Where it reads: uv' (level-0 texels, image) from the level's heights, y (image),
    /// v (tangent frame, v.z > 0) and the settings ([`Point::uv`]).
    pub point: Point,
    pub mask: Mask,
}

impl ParallaxMethod {
    /// uv' for base point `y` towards `v`.
    pub fn at(
        &self,
        heights: &LevelHeights,
        y: DVec2,
        v: Vec3,
        settings: &ParallaxSettings,
    ) -> DVec2 {
        (self.point.uv())(heights, y, v, settings)
    }
}

pub static NONE: ParallaxMethod = ParallaxMethod {
    id: "none",
    name: "No parallax (the base point)",
    summary: "the method as today: its NDF at the base point, base-area weights",
    point: Point::Base,
    mask: Mask::None,
};
pub static OFFSET: ParallaxMethod = ParallaxMethod {
    id: "offset",
    name: "Parallax offset (Kaneko et al. 2001)",
    summary: "read at y + H_k(y) v.xy / v.z: exact for a flat surface at that height",
    point: Point::Offset,
    mask: Mask::None,
};
pub static OFFSET_LIMITED: ParallaxMethod = ParallaxMethod {
    id: "offset-limited",
    name: "Parallax offset with offset limiting (Welsh 2004)",
    summary: "read at y + H_k(y) v.xy: the shift never exceeds the height",
    point: Point::OffsetLimited,
    mask: Mask::None,
};
pub static POM: ParallaxMethod = ParallaxMethod {
    id: "pom",
    name: "Parallax occlusion mapping (Tatarchuk 2006)",
    summary: "read where a stepped march of the level's heights meets the relief",
    point: Point::Pom,
    mask: Mask::None,
};
pub static SMITH_SLOPE: ParallaxMethod = ParallaxMethod {
    id: "smith-slope",
    name: "Masking by Smith's G1 from the slope moments",
    summary: "the base point, each normal weighted by the area of it the viewer sees \
              (Smith's G1 from the footprint's slope moments)",
    point: Point::Base,
    mask: Mask::SmithSlope,
};
pub static HORIZON_MASK: ParallaxMethod = ParallaxMethod {
    id: "horizon-mask",
    name: "Masking by the horizon map towards the viewer",
    summary: "the footprint's texels, each as much as the horizon map says it is seen \
              and by its projected area, read at the footprint's cost",
    point: Point::Base,
    mask: Mask::Horizon,
};

/// Every parallax method, in MATH.md's order.
pub static PARALLAX_METHODS: &[&ParallaxMethod] = &[
    &NONE,
    &OFFSET,
    &OFFSET_LIMITED,
    &POM,
    &SMITH_SLOPE,
    &HORIZON_MASK,
];

/// The parallax method of id `id`.
pub fn parallax_by_id(id: &str) -> Option<&'static ParallaxMethod> {
    PARALLAX_METHODS.iter().copied().find(|m| m.id == id)
}

/// The parallax methods a comma-separated list names ("all": every one), `none` always
/// first (the others are read against it), each once; an unknown id is refused naming it
/// and the ids known.
pub fn parse_parallax_methods(list: &str) -> Result<Vec<&'static ParallaxMethod>, String> {
    let mut out: Vec<&'static ParallaxMethod> = vec![&NONE];
    for id in list.split(',').map(str::trim) {
        if id == "all" {
            for m in PARALLAX_METHODS {
                if !out.iter().any(|o| std::ptr::eq(*o, *m)) {
                    out.push(m);
                }
            }
            continue;
        }
        let Some(m) = parallax_by_id(id) else {
            let known: Vec<&str> = PARALLAX_METHODS.iter().map(|m| m.id).collect();
            return Err(format!(
                "unknown parallax method {id:?} (known: {}, or all)",
                known.join(", ")
            ));
        };
        if !out.iter().any(|o| std::ptr::eq(*o, m)) {
            out.push(m);
        }
    }
    // In the list's order.
    out.sort_by_key(|m| PARALLAX_METHODS.iter().position(|p| std::ptr::eq(*p, *m)));
    Ok(out)
}
