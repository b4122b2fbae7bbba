//! Scenes built from the DEM engine and the geometry: the wheel in the soil
//! bed. Knows nothing of FMI.

pub mod kinematics;
pub mod mesh;
pub mod wheel;
pub mod run;
