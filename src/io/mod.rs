//! File formats: versioned, checksummed binary containers (bed files and their
//! cache) and VTK output for ParaView.

pub mod container;
pub mod vtk;
