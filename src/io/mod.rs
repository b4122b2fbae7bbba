//! File formats: versioned, checksummed binary containers (bed files and their
//! cache) and VTK output for ParaView.

pub mod checksum;
pub mod container;
pub mod vtk;
