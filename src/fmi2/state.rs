//! FMU state snapshots and their serialised form.
//!
//! Layout of a serialised state: `MAGIC` (8 bytes), format version (u32 LE),
//! GUID length (u32 LE) and GUID bytes, payload length (u64 LE), the payload
//! (bincode of [`Snapshot`]), and an FNV-1a checksum (u64 LE) of all bytes
//! before it. A blob of another format version, another GUID (another
//! interface version of the FMU), a wrong length or checksum is refused.

use super::Fnv;
use crate::model::Values;
use serde::{Deserialize, Serialize};

/// First bytes of every serialised FMU state.
pub const MAGIC: &[u8; 8] = b"WSOILST\0";
/// Version of the serialised layout.
pub const FORMAT_VERSION: u32 = 1;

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
        let payload = bincode::serialize(self).map_err(|e| format!("cannot serialise state: {e}"))?;
        let mut out = Vec::with_capacity(payload.len() + guid.len() + 40);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid.as_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let mut h = Fnv::new();
        h.write(&out);
        out.extend_from_slice(&h.finish().to_le_bytes());
        Ok(out)
    }

    /// Parse and check a serialised state.
    pub fn from_bytes(bytes: &[u8], guid: &str) -> Result<Snapshot, String> {
        let take = |at: usize, n: usize| -> Result<&[u8], String> {
            bytes.get(at..at + n).ok_or_else(|| {
                format!("serialised state is truncated ({} bytes)", bytes.len())
            })
        };
        if take(0, 8)? != MAGIC {
            return Err("not a serialised state of this FMU (bad magic)".into());
        }
        let ver = u32::from_le_bytes(take(8, 4)?.try_into().unwrap());
        if ver != FORMAT_VERSION {
            return Err(format!(
                "serialised state has format version {ver}; this FMU reads version {FORMAT_VERSION}"
            ));
        }
        let glen = u32::from_le_bytes(take(12, 4)?.try_into().unwrap()) as usize;
        let g = take(16, glen)?;
        if g != guid.as_bytes() {
            return Err(format!(
                "serialised state belongs to FMU {} but this FMU is {guid}",
                String::from_utf8_lossy(g)
            ));
        }
        let at = 16 + glen;
        let plen = u64::from_le_bytes(take(at, 8)?.try_into().unwrap()) as usize;
        let body_end = (at + 8).checked_add(plen).ok_or("bad payload length")?;
        if bytes.len() != body_end + 8 {
            return Err(format!(
                "serialised state has {} bytes, its header says {}",
                bytes.len(),
                body_end + 8
            ));
        }
        let mut h = Fnv::new();
        h.write(&bytes[..body_end]);
        let sum = u64::from_le_bytes(bytes[body_end..].try_into().unwrap());
        if sum != h.finish() {
            return Err("serialised state is corrupt (checksum mismatch)".into());
        }
        bincode::deserialize(&bytes[at + 8..body_end])
            .map_err(|e| format!("serialised state is corrupt: {e}"))
    }
}
