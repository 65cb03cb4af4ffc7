//! photomoments core: the hot loops of direct dense visual servoing with photometric moments.
//!
//! * [`moments`] turns an image into all weighted photometric moments
//!   `m[p][q] = Σ x^p y^q w(x, y) I(x, y) dA` up to an order, in one pass over the pixels
//!   (eq. 1 of Bakthavatchalam, Tahri & Chaumette, T-RO 2018).
//! * [`kernel`] holds the SIMD inner loop (run-time dispatch with `pulp`); `quad` its AVX-512
//!   fast path, the image folded about the principal point in both axes; [`simd`] the level
//!   every dispatch point runs at (the CPU's best, or `PHOTOMOMENTS_SIMD`'s cap).
//! * [`interaction`] assembles the interaction matrices of the moments, eq. (15) with the
//!   closed-form image-gradient moments of eqs. (22) and (27), for any weight
//!   `w = K exp(-P(x, y))` with a polynomial `P` (uniform: `P = 0`; radial: `P = a (x²+y²)²`).
//! * [`features`] builds the visual features of eqs. (33) and (44) with exact Jacobians
//!   (forward-mode dual numbers).
//! * [`render`] is the camera simulator's renderer: textured planes and quads in float64,
//!   with a trilinear mip-map that follows each pixel's footprint (`render/quads.rs` the 3-D
//!   scenes' quads); [`luminance`] and [`luminance_matrix`] the luminance feature's passes.
//! * `python` (feature `python`) is the pyo3 binding, built by maturin into `photomoments._core`.
//!
//! Nothing here panics on user input: every entry point validates and returns [`Error`].

pub mod dct;
pub mod error;
pub mod features;
pub mod image;
pub mod interaction;
pub mod kernel;
pub mod luminance;
pub mod luminance_matrix;
pub mod mi;
pub mod moments;
pub mod pca;
pub mod pgm;
pub mod pixel_ops;
pub mod pool;
mod quad;
pub mod render;
pub mod robust;
pub mod simd;
pub mod solve;

#[cfg(feature = "python")]
mod python;
#[cfg(feature = "python")]
mod python_batch;
#[cfg(feature = "python")]
mod python_cost;
#[cfg(feature = "python")]
mod python_mapping;
#[cfg(feature = "python")]
mod python_render;

pub use error::Error;
pub use features::{features, features_with, FeatureOptions, FeatureSet, Features};
pub use image::{ImageView, Pixel, PixelKind};
pub use interaction::{interaction_matrix, moment_indices, required_order, GradientTerm};
pub use luminance::Luminance;
pub use moments::{Geometry, MomentEngine, MAX_ORDER};
pub use render::{render_plane, render_quads, Edge, MipTexture, Quad, RenderOptions};
