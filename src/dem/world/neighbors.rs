//! The neighbour stage: displacement check, reorder by cell, Verlet list
//! rebuild; contact histories follow the spheres to their new indices.

use super::geometry::rebuild_geo_start;
use super::World;
use crate::dem::neighbor::cell_order;
use std::time::Instant;

impl World {
    /// The neighbour stage outside the step (the first force evaluation):
    /// rebuild when the list itself says so.
    pub(super) fn neighbors(&mut self) {
        let st = &self.st;
        let need = st.list.needs_rebuild(&st.particles, &st.domain);
        self.neighbors_after_drift(need);
    }

    /// The neighbour stage, told whether the list must be rebuilt (the
    /// displacement criterion fired, or the list is invalid).
    pub(super) fn neighbors_after_drift(&mut self, rebuild: bool) {
        let t0 = Instant::now();
        let st = &mut self.st;
        if rebuild {
            st.list.park_frozen(&st.particles);
            // Also at the first build: bodies arrive in whatever order the
            // caller added them.
            let due = st.builds_since_reorder >= st.reorder_every || st.list.builds == 0;
            let reorder = st.reorder_request || (st.reorder_every > 0 && due);
            if reorder && st.particles.n_bodies() > 0 {
                let rmax = st.particles.s_radius.iter().copied().fold(0.0, f64::max);
                let order = cell_order(&st.particles, 2.0 * rmax + st.list.skin, &st.domain);
                let perm = st.particles.permute(&order);
                // Geometry history follows the spheres to their new indices.
                let mut inv = vec![0u32; perm.len()];
                for (new, &old) in perm.iter().enumerate() {
                    inv[old as usize] = new as u32;
                }
                for g in &mut st.geo {
                    g.sphere = inv[g.sphere as usize];
                }
                st.geo.sort_by_key(|g| g.sphere);
                rebuild_geo_start(&st.geo, &mut st.geo_start, perm.len());
                st.list.rebuild(&st.particles, &st.domain, Some(&perm));
                st.builds_since_reorder = 0;
                st.reorder_request = false;
                self.timers.reorders += 1;
            } else {
                st.list.rebuild(&st.particles, &st.domain, None);
                st.builds_since_reorder += 1;
            }
            self.reset_pair_slots();
            self.timers.rebuilds += 1;
        }
        self.timers.neighbors += t0.elapsed();
    }
}
