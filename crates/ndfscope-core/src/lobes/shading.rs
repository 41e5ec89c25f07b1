//! What one normal is shaded with: the light, the view, the base lobe and its weights
//! (MATH.md, "One normal's shading").

use glam::Vec3;

crate::parse::named_enum_parse!(Lobe, "lobe");

/// The base lobe of one normal's shading (MATH.md, "One normal's shading" and "GGX base
/// lobe and roughness maps").
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Lobe {
    /// Normalised Blinn-Phong of exponent `Shading::alpha`.
    #[default]
    BlinnPhong,
    /// GGX of alpha = max(r^2, 0.002), r the texel's perceptual roughness (the surface's
    /// roughness map, else `Shading::roughness`).
    Ggx,
}

impl Lobe {
    /// Both lobes, in the order the command line and the app list them.
    pub const ALL: [Lobe; 2] = [Lobe::BlinnPhong, Lobe::Ggx];

    /// The name used on the command line and in JSON: "blinn-phong", "ggx".
    pub fn name(self) -> &'static str {
        match self {
            Lobe::BlinnPhong => "blinn-phong",
            Lobe::Ggx => "ggx",
        }
    }
}

impl std::fmt::Display for Lobe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Distant light and viewer, the base lobe (Blinn-Phong exponent or GGX roughness) and
/// the weights of `I = kd * albedo * D(l) + ks * f(h)` (MATH.md, "One normal's
/// shading"). A missing `lobe` or `roughness` (an older record) reads as Blinn-Phong
/// and 0.5.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Shading {
    /// Blinn-Phong exponent (the Blinn-Phong lobe only).
    pub alpha: f32,
    /// Direction towards the light (normalised on use).
    pub light: Vec3,
    /// Direction towards the viewer, used by the texel-aligned view (normalised on use).
    pub view: Vec3,
    pub kd: f32,
    pub ks: f32,
    /// The base lobe.
    #[serde(default)]
    pub lobe: Lobe,
    /// Constant perceptual roughness in [0, 1] of the GGX lobe where the surface has no
    /// roughness map.
    #[serde(default = "default_roughness")]
    pub roughness: f32,
}

/// The constant roughness of a surface without a roughness map.
pub const DEFAULT_ROUGHNESS: f32 = 0.5;

fn default_roughness() -> f32 {
    DEFAULT_ROUGHNESS
}

impl Default for Shading {
    fn default() -> Self {
        Shading {
            alpha: 64.0,
            light: Vec3::new(-0.4, 0.3, 0.866),
            view: Vec3::new(0.4, -0.3, 0.866),
            kd: 0.0,
            ks: 1.0,
            lobe: Lobe::BlinnPhong,
            roughness: DEFAULT_ROUGHNESS,
        }
    }
}

impl Shading {
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.alpha.is_finite() && self.alpha > 0.0 && self.alpha <= 1e5) {
            return Err(crate::Error::invalid(format!(
                "alpha {} must be a positive exponent up to 100000",
                self.alpha
            )));
        }
        if !(self.roughness.is_finite() && (0.0..=1.0).contains(&self.roughness)) {
            return Err(crate::Error::invalid(format!(
                "roughness {} must be a perceptual roughness in [0, 1]",
                self.roughness
            )));
        }
        for (name, v) in [("light", self.light), ("view", self.view)] {
            if !v.is_finite() || v.length() < 1e-6 {
                return Err(crate::Error::invalid(format!(
                    "{name} direction {v} must be a non-zero vector"
                )));
            }
        }
        if !(self.kd.is_finite() && self.ks.is_finite()) {
            return Err(crate::Error::invalid("kd and ks must be finite"));
        }
        Ok(())
    }

    pub fn l(&self) -> Vec3 {
        self.light.normalize()
    }
    pub fn v(&self) -> Vec3 {
        self.view.normalize()
    }
    pub fn h(&self) -> Vec3 {
        crate::lobes::brdf::half_vector(self.l(), self.v())
    }
}
