//! Removing bodies from a running world (the moving soil patch drops the
//! soil it leaves behind): the remaining bodies keep their order, their
//! state and every contact history among them; tags are renumbered densely
//! in the old tag order, so a world that adds and drops soil for ever does
//! not grow its tag tables.

use super::geometry::rebuild_geo_start;
use super::World;

impl World {
    /// Remove the bodies with the given tags (unknown or repeated tags are an
    /// error; nothing is changed then). Returns the map old tag → new tag
    /// (`None` for a removed body). The remaining bodies keep their relative
    /// order in memory, their kinematics, forces and activity, their contact
    /// histories with each other (pairs and geometry) and those parked for
    /// frozen pairs, so the world continues deterministically. Costs one
    /// neighbour-list rebuild.
    pub fn remove_bodies(&mut self, tags: &[u32]) -> Result<Vec<Option<u32>>, String> {
        let st = &mut self.st;
        let nt = st.particles.index_of_tag.len();
        let mut gone = vec![false; nt];
        for &t in tags {
            let Some(g) = gone.get_mut(t as usize) else {
                return Err(format!("remove_bodies: tag {t} but only {nt} bodies exist"));
            };
            if *g {
                return Err(format!("remove_bodies: tag {t} given twice"));
            }
            *g = true;
        }
        // New tags: ranks of the kept old tags; likewise for the sphere tags.
        let mut tag_map = vec![None; nt];
        let mut next = 0u32;
        for (t, g) in gone.iter().enumerate() {
            if !*g {
                tag_map[t] = Some(next);
                next += 1;
            }
        }
        let p = &st.particles;
        let ns = p.n_spheres();
        let mut s_gone_by_tag = vec![false; ns];
        for b in 0..p.n_bodies() {
            if gone[p.body_tag[b] as usize] {
                for s in p.sphere_start[b]..p.sphere_start[b + 1] {
                    s_gone_by_tag[p.s_tag[s as usize] as usize] = true;
                }
            }
        }
        let mut s_tag_map = vec![u32::MAX; ns];
        let mut next = 0u32;
        for (t, g) in s_gone_by_tag.iter().enumerate() {
            if !*g {
                s_tag_map[t] = next;
                next += 1;
            }
        }
        // Park the histories of frozen pairs under their old tags, then keep
        // those between two remaining spheres under the new ones.
        st.list.park_frozen(&st.particles);
        st.list.frozen_hist.retain(|e| s_tag_map[e.0 as usize] != u32::MAX && s_tag_map[e.1 as usize] != u32::MAX);
        for e in &mut st.list.frozen_hist {
            e.0 = s_tag_map[e.0 as usize];
            e.1 = s_tag_map[e.1 as usize];
        }
        st.list.frozen_hist.sort_by_key(|e| (e.0, e.1));
        // Compact the arrays in the current order (a permutation that omits
        // the removed bodies).
        let order: Vec<u32> = (0..st.particles.n_bodies() as u32)
            .filter(|&b| !gone[st.particles.body_tag[b as usize] as usize])
            .collect();
        let perm = st.particles.permute(&order);
        let p = &mut st.particles;
        p.index_of_tag = vec![0; order.len()];
        for b in 0..p.n_bodies() {
            let t = tag_map[p.body_tag[b] as usize].expect("kept body");
            p.body_tag[b] = t;
            p.index_of_tag[t as usize] = b as u32;
        }
        for t in &mut p.s_tag {
            *t = s_tag_map[*t as usize];
        }
        // Geometry histories follow their spheres; those of removed spheres go.
        let mut inv = vec![u32::MAX; ns];
        for (new, &old) in perm.iter().enumerate() {
            inv[old as usize] = new as u32;
        }
        st.geo.retain(|g| inv[g.sphere as usize] != u32::MAX);
        for g in &mut st.geo {
            g.sphere = inv[g.sphere as usize];
        }
        st.geo.sort_by_key(|g| g.sphere);
        rebuild_geo_start(&st.geo, &mut st.geo_start, perm.len());
        // The list, rebuilt with the histories carried from the old indices.
        st.list.rebuild(&st.particles, &st.domain, Some(&perm));
        self.reset_pair_slots();
        self.near.invalidate();
        self.live.invalidate();
        self.timers.rebuilds += 1;
        Ok(tag_map)
    }
}
