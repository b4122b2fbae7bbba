//! FMU state snapshots and their serialised form.
//!
//! A serialised state is a [`crate::io::container`] of kind [`KIND`] keyed by
//! the FMU's GUID: magic, kind, format version, GUID, payload (bincode of
//! [`Snapshot`]) and an FNV-1a checksum. A blob of another format version,
//! another GUID (another interface version of the FMU), a wrong length or
//! checksum is refused.

use super::model::Values;
use crate::io::container::{self, ContainerError};
use serde::{Deserialize, Serialize};

/// Container kind of serialised FMU states.
pub const KIND: &[u8; 8] = b"FMUSTATE";
/// Version of the serialised layout.
/// 2: contact histories hold single-precision displacements (issue 10 item 1).
/// 3: geometry contact records without the relative velocity and sphere tag
/// (read by nothing; 200 → 168 bytes a record, issue 10).
pub const FORMAT_VERSION: u32 = 3;

/// Everything needed to put an instance back where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot {
    /// Communication time.
    pub time: f64,
    /// Call-sequence state, as its index.
    pub machine: u8,
    /// Start time from fmi2SetupExperiment.
    pub start_time: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// Time of the last successful step.
    pub last_successful_time: f64,
    /// All variable values.
    pub values: Values,
    /// The model's own state.
    pub model: Vec<u8>,
}

impl Snapshot {
    /// Serialise with header and checksum.
    pub fn to_bytes(&self, guid: &str) -> Result<Vec<u8>, String> {
        container::encode(KIND, FORMAT_VERSION, guid, self).map_err(|e| format!("cannot serialise state: {e}"))
    }

    /// Parse and check a serialised state.
    pub fn from_bytes(bytes: &[u8], guid: &str) -> Result<Snapshot, String> {
        match container::decode::<Snapshot>(bytes, KIND, FORMAT_VERSION, Some(guid)) {
            Ok((_, s)) => Ok(s),
            Err(ContainerError::NotContainer(e)) => Err(format!("not a serialised state of this FMU ({e})")),
            Err(ContainerError::Version { found, expected }) => {
                Err(format!("serialised state has format version {found}; this FMU reads version {expected}"))
            }
            Err(ContainerError::KeyMismatch { found, expected }) => {
                Err(format!("serialised state belongs to FMU {found} but this FMU is {expected}"))
            }
            Err(e) => Err(format!("serialised state is {e}")),
        }
    }
}
