//! The wheel–soil models behind the FMU.

pub mod bekker;
