//! The discrete element engine: particles, contact laws, neighbour search,
//! integration. Knows nothing of FMI.
//!
//! - [`material`]: validated material and per-pair coefficients.
//! - [`clump`]: multi-sphere templates (mass properties of the union).
//! - [`contact`]: the contact law composed from parts.
//! - [`particles`]: structure-of-arrays storage.
//! - [`neighbor`]: cell grid, Verlet list, history transfer.
//! - [`geometry`]: geometry bodies (plane walls; meshes plug in here).
//! - [`integrate`]: velocity Verlet + symplectic rigid-body rotation.
//! - [`world`]: the world and its timed step stages.

pub mod clump;
pub mod contact;
pub mod geometry;
pub mod integrate;
pub mod material;
pub mod neighbor;
pub mod particles;
pub mod world;

pub use clump::ClumpTemplate;
pub use geometry::{BodyMotion, GeometryBody, PlaneWall};
pub use material::{Material, PairCoeffs};
pub use neighbor::Domain;
pub use world::{GeoContact, GeometryLoad, Stability, StageTimers, World, WorldConfig, WorldSnapshot};
