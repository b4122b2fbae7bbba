//! Scenes built from the DEM engine and the geometry: the wheel in the soil
//! bed. Knows nothing of FMI.

pub mod config;
pub mod guard;
pub mod kinematics;
pub mod many;
pub mod mesh;
pub mod run;
pub mod stress;
pub mod velocity;
pub mod wheel;
pub mod wheel_body;

#[cfg(test)]
mod placed_tests;
