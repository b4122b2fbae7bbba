//! The moving soil patch: soil that travels with the wheels.
//!
//! The ground plane is cut into tiles of the settled block's footprint
//! (`lx` × `ly`; tile (i, j) spans x ∈ [i·lx, (i+1)·lx), y ∈ [(j−½)·ly,
//! (j+½)·ly)). The block is settled periodic along x and y
//! (src/bed/tile.rs), so copies laid side by side join as its periodic
//! images did: no gaps, no overlap beyond the block's own.
//!
//! - **Live** tiles: those that reach into the square of half-size
//!   `size` around a wheel centre, or into the band of half-width
//!   `track_half` (half the wheel width plus a wheel radius) around a
//!   wheel's recent path (`track_length` of it, sampled every quarter
//!   tile). Live soil is simulated (the active zone still freezes what lies
//!   outside it).
//! - **Ring** tiles: the tiles next to a live one (eight neighbours) that are
//!   not live themselves. Their bodies are always frozen: a rigid rough
//!   border, as frozen soil is for the active zone, so live soil cannot
//!   flow out of the patch and no walls are needed.
//! - A tile is filled with a fresh copy of the block when it first enters
//!   the ring or the live set (the ring comes first unless a wheel jumps a
//!   tile in one update), and its bodies are removed from the world when it
//!   leaves both; a tile that comes back later is fresh soil again.
//!
//! The sets are recomputed whenever a wheel has moved an eighth of a tile
//! since the last update, so new soil is always laid at least `size` from
//! every wheel and frozen at once: the wheel never touches soil that has
//! just been laid or freed.

use crate::bed::tile::Placement;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};

/// One body of the block: template, centre, orientation (w, i, j, k).
pub type BlockBody = (u32, [f64; 3], [f64; 4]);

/// A tile in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tile {
    /// World tags of its bodies.
    pub tags: Vec<u32>,
    /// Part of the frozen border.
    pub ring: bool,
}

/// What changes between steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatchState {
    /// The tiles laid, by index.
    pub tiles: BTreeMap<(i64, i64), Tile>,
    /// Each wheel's recent path, oldest first.
    pub tracks: Vec<VecDeque<[f64; 2]>>,
    /// Wheel centres at the last update.
    pub last: Vec<[f64; 2]>,
    /// Tiles laid so far.
    pub laid: u64,
    /// Tiles dropped so far.
    pub dropped: u64,
}

/// The patch: the block and the state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Patch {
    /// Half-size of the live square around each wheel [m].
    pub size: f64,
    /// Length of the kept track [m].
    pub track_length: f64,
    /// Half-width of the kept track [m].
    pub track_half: f64,
    /// Tile footprint along x [m].
    pub lx: f64,
    /// Tile footprint along y [m].
    pub ly: f64,
    /// The settled block, x in [0, lx), y in [−ly/2, ly/2).
    pub block: Vec<BlockBody>,
    /// The state.
    pub st: PatchState,
}

/// Adds a tile's bodies to the world and returns their tags.
pub type Lay<'a> = dyn FnMut(&[Placement]) -> Result<Vec<u32>, String> + 'a;

/// What one update did.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Update {
    /// Tiles laid.
    pub laid: usize,
    /// Tiles dropped.
    pub dropped: usize,
    /// Tiles that changed between live and ring.
    pub switched: usize,
    /// Bodies to remove (world tags).
    pub remove: Vec<u32>,
}

impl Update {
    /// Whether anything changed.
    pub fn any(&self) -> bool {
        self.laid + self.dropped + self.switched > 0
    }
}

impl Patch {
    /// A patch with no tiles yet, for `wheels` wheels.
    pub fn new(
        size: f64,
        track_length: f64,
        track_half: f64,
        lx: f64,
        ly: f64,
        block: Vec<BlockBody>,
        wheels: usize,
    ) -> Patch {
        let st = PatchState {
            tiles: BTreeMap::new(),
            tracks: vec![VecDeque::new(); wheels],
            last: vec![[f64::NAN; 2]; wheels],
            laid: 0,
            dropped: 0,
        };
        Patch { size, track_length, track_half, lx, ly, block, st }
    }

    /// Tile index of a point.
    pub fn tile_of(&self, x: f64, y: f64) -> (i64, i64) {
        ((x / self.lx).floor() as i64, (y / self.ly + 0.5).floor() as i64)
    }

    /// Tiles that reach into the square of half-size `h` around (x, y).
    fn square(&self, x: f64, y: f64, h: f64, out: &mut BTreeMap<(i64, i64), bool>) {
        let (i0, j0) = self.tile_of(x - h, y - h);
        let (i1, j1) = self.tile_of(x + h, y + h);
        for i in i0..=i1 {
            for j in j0..=j1 {
                out.insert((i, j), false);
            }
        }
    }

    /// Live tiles (false) and ring tiles (true) for the wheel centres and tracks.
    pub fn wanted(&self, centres: &[[f64; 2]]) -> BTreeMap<(i64, i64), bool> {
        let mut live = BTreeMap::new();
        for c in centres {
            self.square(c[0], c[1], self.size, &mut live);
        }
        for tr in &self.st.tracks {
            for p in tr {
                self.square(p[0], p[1], self.track_half, &mut live);
            }
        }
        let mut all = live.clone();
        for &(i, j) in live.keys() {
            for di in -1..=1 {
                for dj in -1..=1 {
                    all.entry((i + di, j + dj)).or_insert(true);
                }
            }
        }
        all
    }

    /// Whether the update is due: a wheel moved an eighth of a tile (or it never ran).
    pub fn due(&self, centres: &[[f64; 2]]) -> bool {
        let step = 0.125 * self.lx.min(self.ly);
        centres.iter().zip(&self.st.last).any(|(c, l)| !((c[0] - l[0]).abs() < step && (c[1] - l[1]).abs() < step))
    }

    /// Record the tracks, then compute the tile sets: the tiles to lay are
    /// returned with their bodies (template, centre, orientation) through
    /// `lay`, which returns their world tags; the bodies of tiles to drop are
    /// listed in the update (the caller removes them and then calls
    /// [`Patch::retag`]).
    pub fn update(&mut self, centres: &[[f64; 2]], lay: &mut Lay) -> Result<Update, String> {
        self.record(centres);
        self.st.last = centres.to_vec();
        let want = self.wanted(centres);
        let mut up = Update::default();
        let gone: Vec<(i64, i64)> = self.st.tiles.keys().filter(|k| !want.contains_key(k)).copied().collect();
        for k in gone {
            let t = self.st.tiles.remove(&k).expect("listed");
            up.remove.extend(t.tags);
            up.dropped += 1;
        }
        for (&(i, j), &ring) in &want {
            match self.st.tiles.get_mut(&(i, j)) {
                Some(t) => {
                    if t.ring != ring {
                        t.ring = ring;
                        up.switched += 1;
                    }
                }
                None => {
                    let (dx, dy) = (i as f64 * self.lx, j as f64 * self.ly);
                    let bodies: Vec<_> = self
                        .block
                        .iter()
                        .map(|&(t, p, q)| {
                            let q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
                            (t, Vector3::new(p[0] + dx, p[1] + dy, p[2]), q)
                        })
                        .collect();
                    let tags = lay(&bodies)?;
                    self.st.tiles.insert((i, j), Tile { tags, ring });
                    up.laid += 1;
                }
            }
        }
        self.st.laid += up.laid as u64;
        self.st.dropped += up.dropped as u64;
        Ok(up)
    }

    /// Apply the world's tag map after a removal.
    pub fn retag(&mut self, map: &[Option<u32>]) {
        for t in self.st.tiles.values_mut() {
            for tag in &mut t.tags {
                *tag = map[*tag as usize].expect("a kept tile's body is kept");
            }
        }
    }

    /// Append each wheel's centre to its track every quarter tile, and keep
    /// `track_length` of path behind the newest point.
    fn record(&mut self, centres: &[[f64; 2]]) {
        let step = 0.25 * self.lx.min(self.ly);
        for (tr, c) in self.st.tracks.iter_mut().zip(centres) {
            let far = tr.back().is_none_or(|b| (c[0] - b[0]).hypot(c[1] - b[1]) >= step);
            if far {
                tr.push_back(*c);
            }
            let mut len = 0.0;
            let mut keep = tr.len();
            for k in (1..tr.len()).rev() {
                len += (tr[k][0] - tr[k - 1][0]).hypot(tr[k][1] - tr[k - 1][1]);
                if len > self.track_length {
                    keep = tr.len() - k;
                    break;
                }
            }
            while tr.len() > keep {
                tr.pop_front();
            }
        }
    }

    /// Tags of the ring's bodies (always frozen).
    pub fn ring_tags(&self) -> impl Iterator<Item = u32> + '_ {
        self.st.tiles.values().filter(|t| t.ring).flat_map(|t| t.tags.iter().copied())
    }

    /// All bodies' tags in tile order.
    pub fn all_tags(&self) -> Vec<u32> {
        self.st.tiles.values().flat_map(|t| t.tags.iter().copied()).collect()
    }

    /// Whether the footprint [x0, x1, y0, y1] lies in live tiles.
    pub fn covers(&self, fp: [f64; 4]) -> bool {
        let (i0, j0) = self.tile_of(fp[0], fp[2]);
        let (i1, j1) = self.tile_of(fp[1], fp[3]);
        (i0..=i1).all(|i| (j0..=j1).all(|j| self.st.tiles.get(&(i, j)).is_some_and(|t| !t.ring)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch() -> Patch {
        Patch::new(0.6, 2.0, 0.3, 0.5, 0.5, vec![(0, [0.25, 0.0, -0.05], [1.0, 0.0, 0.0, 0.0])], 1)
    }

    #[test]
    fn tiles_are_laid_ahead_dropped_behind_and_the_ring_surrounds_the_live_ones() {
        let mut p = patch();
        let mut next = 0u32;
        let mut lay = |b: &[Placement]| {
            let t: Vec<u32> = (next..next + b.len() as u32).collect();
            next += b.len() as u32;
            Ok(t)
        };
        p.update(&[[0.0, 0.0]], &mut lay).unwrap();
        // live: x from -0.6 to 0.6 reaches tiles i = -2..=1; y tiles are centred
        // on y = 0, so j = -1..=1; the ring is one more on each side
        let live = p.st.tiles.values().filter(|t| !t.ring).count();
        assert_eq!(live, 12);
        assert_eq!(p.st.tiles.len(), 30);
        for (&(i, j), t) in &p.st.tiles {
            assert_eq!(t.ring, !((-2..=1).contains(&i) && (-1..=1).contains(&j)), "tile {i} {j}");
        }
        // drive 20 m along a diagonal: the patch count stays bounded, the track is kept
        let mut max_tiles = 0;
        for k in 1..=400 {
            let s = 0.05 * k as f64;
            p.update(&[[s, 0.5 * s]], &mut lay).unwrap();
            max_tiles = max_tiles.max(p.st.tiles.len());
            assert!(p.covers([s - 0.3, s + 0.3, 0.5 * s - 0.3, 0.5 * s + 0.3]));
        }
        assert!(max_tiles < 120, "{max_tiles}");
        assert!(p.st.dropped > 100);
        // the track behind: 1.5 m back along the path is still live, 4 m back is gone
        let back = |d: f64| {
            let s = 20.0 - d / 1.25f64.sqrt();
            p.st.tiles.get(&p.tile_of(s, 0.5 * s)).is_some_and(|t| !t.ring)
        };
        assert!(back(1.5));
        assert!(!back(4.0));
    }
}
