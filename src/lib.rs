//! # multifilm
//!
//! Optics of multilayer thin films after H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden,
//! *An Accurate Illumination Model for Objects Coated with Multilayer Films*, Eurographics 2000
//! (short presentations): complex refractive indices, Fresnel coefficients, the composite
//! reflectivity γ and transmissivity τ of an N-layer film by the recurrence of the paper's
//! Eqs. 1–4, and reflectance and transmittance by Eqs. 5–6.
//!
//! ## Conventions
//! - Complex refractive index ñ = n + ik, k ≥ 0 absorbs; fields vary as exp(i(k·r − ωt)).
//! - Wavelengths are vacuum wavelengths in nm; thicknesses and roughness lengths in nm.
//! - Medium 0 is the ambient medium (real n₀ > 0), layers 1..N from the ambient side down,
//!   the substrate is medium N+1; boundary j lies between media j−1 and j.
//! - Hot functions take cos θ₀ (incidence in the ambient medium), clamped to [0, 1].
//! - q_j = ñ_j cos θ_j = √((ñ_j − s)(ñ_j + s)) with s = n₀ sin θ₀, on the branch Im q ≥ 0
//!   (Re q ≥ 0 when Im q = 0).
//! - p coefficients follow Born & Wolf (r_p = −r_s at normal incidence).
//! - Unpolarized values are the mean of s and p (Eq. 5); both are always available.
//!
//! ## Architecture
//! Data flows one way: [`material`] and [`library`] give ñ(λ); a validated [`Stack`] is sampled
//! ([`SampledStack`], one wavelength) or planned ([`SpectralPlan`], a wavelength grid); every
//! evaluator — the scalar recurrence ([`recurrence`]), the SIMD batch kernel ([`kernel`]), the
//! rough composites ([`rough`]) and [`fresnel`] — is a loop around one private step of Eqs. 1–6,
//! generic over the lane type; [`colour`] and [`table`] build on them. `docs/architecture.md` in
//! the repository maps every paper equation to the function that implements it and names the owner
//! of each edge-case policy.
//!
//! ## Example
//! ```
//! use multifilm::{Layer, Material, Stack};
//! // The paper's Teapot stack (Table 1) with constant indices.
//! let d = |n: f64| Material::constant(n, 0.0).unwrap();
//! let stack = Stack::with_ambient_index(
//!     1.0,
//!     vec![
//!         Layer::new(d(1.4), 1000.0),
//!         Layer::new(Material::constant(0.05, 3.3)?, 5.0),
//!         Layer::new(d(1.4), 1000.0),
//!     ],
//!     Material::constant(1.0, 6.9)?,
//! )?;
//! let at_550 = stack.sample(550.0)?;
//! let r = at_550.evaluate(1.0); // normal incidence
//! assert!(r.r() > 0.0 && r.r() < 1.0);
//! assert_eq!(r.kt(), 0.0); // the paper's k_t is 0 on an absorbing substrate
//! # Ok::<(), multifilm::Error>(())
//! ```
//!
//! ## Features
//! - `std` (default): SIMD dispatch, file I/O and the maths of the standard library. Without it
//!   the crate is `#![no_std]` with `alloc` and needs `libm`: `cargo build --no-default-features
//!   --features libm` (see `docs/no-std.md` for what is left out and why).
//! - `libm`: the maths of a no_std build from the `libm` crate.
//! - `serde` (implies `std`): JSON stacks and table files.
//! - `rayon` (implies `std`): the kernel on all cores.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!(
    "multifilm needs its maths from `std` or `libm`: without the default `std` feature, enable \
     `libm` (cargo build --no-default-features --features libm)"
);

pub mod bsdf;
pub mod coating;
pub mod colour;
mod error;
#[cfg(not(feature = "std"))]
mod float;
pub mod fresnel;
#[cfg(feature = "serde")]
pub mod json;
pub mod kernel;
pub mod library;
pub mod material;
mod once;
pub mod paper;
mod plan;
mod polarized;
mod prelude;
pub mod recurrence;
pub mod rough;
pub mod stack;
mod step;
pub mod table;

#[cfg(not(feature = "std"))]
use float::FloatFuncs;

pub use coating::Coating;
pub use error::{Error, NameKind, Result};
pub use material::{Dispersion, Formula, Material, NkTable, OutOfRange};
pub use num_complex::Complex64;
pub use plan::{KernelOptions, SpectralPlan};
pub use polarized::Polarized;
pub use recurrence::{Amplitudes, Response, Response32, SampledStack};
pub use stack::{Layer, Roughness, Stack};

/// cos θ from an angle in degrees (a helper for the edges of a program; hot code takes cos θ).
pub fn cos_from_degrees(angle_deg: f64) -> f64 {
    angle_deg.to_radians().cos()
}

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
