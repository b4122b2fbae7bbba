//! Scenes built from the DEM engine and the geometry: the wheel in the soil
//! bed. Knows nothing of FMI.

pub mod config;
pub mod guard;
pub mod kinematics;
pub mod mesh;
pub mod patch;
pub mod patch_run;
#[cfg(test)]
mod patch_tests;
pub mod run;
pub mod stress;
pub mod velocity;
pub mod wheel;
pub mod wheel_body;
mod wheel_checks;

#[cfg(test)]
mod placed_tests;
#[cfg(test)]
mod zone_tests;
