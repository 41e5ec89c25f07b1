//! ndfscope core: normal maps, the one reduction operator, every prefiltering method,
//! the exact ground truth, the CPU reference renderer, metrics, inspection and exports.
//! It knows no screen: the app and the command line are built on top of it.
//! `shared/MATH.md` of the project is the model every function here follows.
//!
//! The modules below are listed by the stage of the data they serve, in the order the
//! data goes through them:
//!
//! 1. **In**: `map` (normal, height, colour and roughness maps, builtins, repairs),
//!    `parse` (the command line's values), `planes` (the float images everything
//!    passes around).
//! 2. **Filter**: `pyramid` (the one reduction operator R_k and the footprints),
//!    `methods` (every NDF method: one file each and one line in the list), `sh`,
//!    `ggx`, `ggx_fit`, `lobe_error`, `brdf` (the lobes they evaluate), `numerics`,
//!    `quadrature`; `shadows` (heights, the horizon and the true visibility, the
//!    shadow map, the visibility methods, their figures).
//! 3. **Render and measure**: `scene` (shading, camera), `prepared` (a surface made
//!    ready), `ground_truth`, `render` (the CPU reference renderer), `env` (light from
//!    an environment: its truth by quadrature and the methods' prefiltered reads), `aniso`,
//!    `ewa` (the methods' lookup kernels),
//!    `reference`, `noisy`, `split`, `cost_curve` (the perspective view's references,
//!    the debiased figures and the cost curve), `metrics`, `inspect` (one texel under
//!    the microscope), `correlation` (colour that follows the normals: the independent
//!    floor and the colour-shading covariance), `color` (tone mapping, heatmaps).
//! 4. **Out**: `export` (bake files, images), `texture` (DDS, KTX2, BC4),
//!    `engine_rules`, `engine_chain`, `engine_export` (the engines' roughness rules and
//!    the mip chains they load).
//! 5. Around them: `error`, `skip` (tests that cannot run say so).

// 1. In.
pub mod map;
pub mod parse;
pub mod planes;

// 2. Filter.
pub mod brdf;
pub mod ggx;
pub mod ggx_fit;
pub mod lobe_error;
pub mod methods;
pub mod numerics;
pub mod pyramid;
pub mod quadrature;
pub mod sh;
pub mod shadows;

// 3. Render and measure.
pub mod aniso;
pub mod color;
pub mod correlation;
pub mod cost_curve;
pub mod env;
pub mod ewa;
pub mod ground_truth;
pub mod inspect;
pub mod metrics;
pub mod noisy;
pub mod prepared;
pub mod reference;
pub mod render;
pub mod scene;
pub mod split;

// 4. Out.
pub mod engine_chain;
pub mod engine_export;
pub mod engine_rules;
pub mod export;
pub mod texture;

// 5. Around them.
pub mod error;
pub mod skip;

pub use error::{Error, Result};
