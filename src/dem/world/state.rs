//! Save and restore: the state a world continues from bitwise, and the
//! per-step scratch that restore rebuilds.

use super::geometry::{GeoContact, GeometryLoad};
use super::pairs::PairStats;
use super::World;
use crate::dem::clump::ClumpTemplate;
use crate::dem::material::{Material, PairCoeffs};
use crate::dem::neighbor::{Domain, NeighborList};
use crate::dem::particles::Particles;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Everything needed to continue a world bitwise (the geometry bodies' own
/// state included, through
/// [`GeometryBody::state`](crate::dem::GeometryBody::state)).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldSnapshot {
    state: State,
    geometry: Vec<Vec<f64>>,
}

/// The world's serialised state (everything but the geometry bodies and the
/// per-step scratch).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct State {
    pub(super) material: Material,
    pub(super) templates: Vec<ClumpTemplate>,
    pub(super) pp: PairCoeffs,
    pub(super) pg: PairCoeffs,
    pub(super) gravity: Vector3<f64>,
    pub(super) dt: f64,
    pub(super) domain: Domain,
    pub(super) reorder_every: u32,
    pub(super) reorder_request: bool,
    pub(super) builds_since_reorder: u32,
    pub(super) particles: Particles,
    pub(super) list: NeighborList,
    pub(super) geo: Vec<GeoContact>,
    pub(super) geo_start: Vec<u32>,
    pub(super) loads: Vec<GeometryLoad>,
    pub(super) time: f64,
    pub(super) steps: u64,
    pub(super) forces_ready: bool,
}

impl World {
    /// Snapshot of the whole state (serde), for bitwise continuation.
    pub fn snapshot(&self) -> WorldSnapshot {
        WorldSnapshot { state: self.st.clone(), geometry: self.geometry.iter().map(|g| g.state()).collect() }
    }

    /// Restore a snapshot taken from a world with the same geometry bodies.
    pub fn restore(&mut self, s: &WorldSnapshot) -> Result<(), String> {
        if s.geometry.len() != self.geometry.len() {
            return Err(format!(
                "restore: snapshot has {} geometry bodies, world has {}",
                s.geometry.len(),
                self.geometry.len()
            ));
        }
        for (g, gs) in self.geometry.iter_mut().zip(&s.geometry) {
            g.set_state(gs)?;
        }
        self.st = s.state.clone();
        // Pair outputs are per-step scratch; the body forces they produced are in the state.
        self.reset_pair_slots();
        self.stats = PairStats::default();
        // The near-plane masks belong to the list they were made with.
        self.near.invalidate();
        // Activity comes with the state.
        self.live.invalidate();
        // Every touching pair rewrites its slots each step and the others must
        // be zero, so zeroed scratch continues bitwise; only `pair_contacts` and
        // `stability` see no pair forces until the next step.
        Ok(())
    }

    /// Serialise the snapshot with bincode.
    pub fn save_bytes(&self) -> Vec<u8> {
        bincode::serialize(&self.snapshot()).expect("world snapshot serialises")
    }

    /// Restore from [`World::save_bytes`].
    pub fn restore_bytes(&mut self, b: &[u8]) -> Result<(), String> {
        let s: WorldSnapshot = bincode::deserialize(b).map_err(|e| format!("restore: {e}"))?;
        self.restore(&s)
    }
}
