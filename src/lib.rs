#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate rejects NaN together with the out-of-range
// values, on purpose; `partial_cmp` would hide that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// The lane kernels and rigid-body loops index several arrays in lockstep by
// one lane or sphere index; iterator chains over four zips read worse.
#![allow(clippy::needless_range_loop)]
//! Wheel–soil interaction as an FMI 2.0 Co-Simulation FMU.
//!
//! Layers, from the C boundary inwards:
//! - [`fmi2`]: the generic FMI 2.0 Co-Simulation layer (C ABI, call-sequence state
//!   machine, logging, FMU state); it knows no physics.
//!   Its [`fmi2::model`] is the small trait between the FMI layer and a model,
//!   with the variable table's types and typed handles.
//! - [`soil`]: the wheel–soil model behind the trait, with its variable table
//!   ([`soil::variables`]), dispatching to the analytical Bekker/Janosi model
//!   ([`soil::bekker`]) or the DEM ([`soil::dem`]).
//! - [`scene`]: the wheel in the DEM soil bed, and the kinematics both soil
//!   models share; [`bed`]: the particle factory and bed files.
//! - [`dem`] and [`geom`]: the discrete element engine and its geometry;
//!   [`io`]: containers, checksum, VTK; [`materials`]: material files. These,
//!   and [`scene`] and [`bed`], are plain library modules that know nothing
//!   of FMI (checked by `tests/architecture.rs`).
//! - [`calibrate`]: the search of the particle model's undetermined choices
//!   against bulk density, repose and wheel targets (`wheelsoil calibrate`).

pub mod bed;
pub mod calibrate;
pub mod dem;
pub mod fmi2;
pub mod geom;
pub mod io;
pub mod materials;
pub mod scene;
pub mod soil;
pub mod test_rng;
