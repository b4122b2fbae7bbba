#![warn(missing_docs)]
//! Wheel–soil interaction as an FMI 2.0 Co-Simulation FMU.
//!
//! Layers, from the C boundary inwards:
//! - [`fmi2`]: the generic FMI 2.0 Co-Simulation layer (C ABI, call-sequence state
//!   machine, logging, FMU state); it knows no physics.
//! - [`model`]: the small trait between the FMI layer and a model, plus the
//!   variable table type.
//! - [`soil`]: the wheel–soil model behind the trait, dispatching to the
//!   analytical Bekker/Janosi model ([`soil::bekker`]) or the DEM.
//! - [`dem`] and [`geom`]: the discrete element engine and its geometry, plain
//!   library modules that know nothing of FMI.

pub mod bed;
pub mod dem;
pub mod fmi2;
pub mod geom;
pub mod io;
pub mod materials;
pub mod model;
pub mod model_description;
pub mod scene;
pub mod soil;
pub mod test_rng;

pub use soil::variables;
