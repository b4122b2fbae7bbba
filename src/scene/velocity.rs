//! The soil's velocity field at and under the rim (the paper's figures 7 and
//! 9): particle-centre velocities binned on a grid in the wheel's vertical
//! mid-plane and averaged over sampling instants.
//!
//! Frame: bin positions are relative to the wheel centre, x along the wheel's
//! heading (horizontal), z up; only particles whose centre lies in the slab
//! |y| < width/2 about the mid-plane count. Velocities are in the ground frame
//! (the soil bin's, as the paper's figure 9, where the wheel's own forward and
//! rim velocities are drawn beside them), resolved along the same heading,
//! lateral (left) and up axes. The wheel's mean velocity and spin over the
//! same instants are kept, so a reader can form velocities relative to the
//! rim (figure 7) without another source.

use super::wheel_body::WheelBody;
use crate::dem::World;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The wheel's frame at one instant: centre and the horizontal heading and
/// lateral unit vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFrame {
    /// Wheel centre, world frame.
    pub centre: Vector3<f64>,
    /// Heading, horizontal unit vector.
    pub forward: Vector3<f64>,
    /// Left, horizontal unit vector (z × forward).
    pub lateral: Vector3<f64>,
}

impl GridFrame {
    /// The frame of a wheel at heading `heading` [rad] about z, centred at `centre`.
    pub fn new(centre: Vector3<f64>, heading: f64) -> GridFrame {
        let (s, c) = heading.sin_cos();
        GridFrame { centre, forward: Vector3::new(c, s, 0.0), lateral: Vector3::new(-s, c, 0.0) }
    }
}

/// Velocity sums per bin over the sampling instants since the last take.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VelocityGrid {
    /// Bin edge length [m] (square bins in x and z).
    pub bin: f64,
    /// Bins along x.
    pub nx: usize,
    /// Bins along z.
    pub nz: usize,
    /// Half-width of the slab about the mid-plane [m].
    pub half_width: f64,
    /// Lower x edge of the grid relative to the wheel centre [m].
    pub x_min: f64,
    /// Lower z edge of the grid relative to the wheel centre [m] (the top edge is 0).
    pub z_min: f64,
    /// Sum of (forward, lateral, up) velocity per bin, row-major in z then x.
    pub sum: Vec<[f64; 3]>,
    /// Particle samples per bin.
    pub count: Vec<u64>,
    /// Sampling instants accumulated.
    pub instants: u64,
    /// Sum over the instants of the wheel's (forward, up) velocity and spin.
    pub wheel: [f64; 3],
}

/// One bin's mean over the instants accumulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinMean {
    /// Bin centre along the heading, relative to the wheel centre [m].
    pub x: f64,
    /// Bin centre height relative to the wheel centre [m].
    pub z: f64,
    /// Mean (forward, lateral, up) velocity, ground frame [m/s].
    pub v: [f64; 3],
    /// Particle samples averaged.
    pub samples: u64,
}

/// Most bins a grid may hold (the check of `dem.velocity_bin` keeps to it).
pub const MAX_BINS: usize = 1_000_000;

impl VelocityGrid {
    /// Bins (nx, nz) for a wheel of radius `r` and bins of `bin` metres:
    /// x over [−1.5 r, 1.5 r], z from the centre down to 1.5 r below the
    /// lowest rim point (2.5 r below the centre), rounded up to whole bins.
    pub fn shape(r: f64, bin: f64) -> (usize, usize) {
        // Less a rounding error, so 3 r / bin = 6.000000000000001 makes 6 bins.
        let n = |span: f64| (span / bin * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        (n(3.0 * r), n(2.5 * r))
    }

    /// An empty grid for a wheel of radius `r` and width `width`.
    pub fn new(r: f64, width: f64, bin: f64) -> Result<VelocityGrid, String> {
        if !(bin.is_finite() && bin > 0.0 && r.is_finite() && r > 0.0 && width.is_finite() && width > 0.0) {
            return Err(format!("velocity grid: bin {bin} m, radius {r} m and width {width} m must be finite and > 0"));
        }
        let (nx, nz) = Self::shape(r, bin);
        if nx.saturating_mul(nz) > MAX_BINS {
            return Err(format!("velocity grid: {nx} x {nz} bins is more than {MAX_BINS}"));
        }
        Ok(VelocityGrid {
            bin,
            nx,
            nz,
            half_width: width / 2.0,
            x_min: -(nx as f64) * bin / 2.0,
            z_min: -(nz as f64) * bin,
            sum: vec![[0.0; 3]; nx * nz],
            count: vec![0; nx * nz],
            instants: 0,
            wheel: [0.0; 3],
        })
    }

    /// Add one instant: the particles as (centre, velocity) in the world frame,
    /// the wheel's frame, its velocity (world) and spin.
    pub fn sample(
        &mut self,
        frame: &GridFrame,
        wheel_velocity: Vector3<f64>,
        spin: f64,
        particles: impl Iterator<Item = (Vector3<f64>, Vector3<f64>)>,
    ) {
        let inv = 1.0 / self.bin;
        for (p, v) in particles {
            let d = p - frame.centre;
            if d.dot(&frame.lateral).abs() >= self.half_width {
                continue;
            }
            let (i, k) = ((d.dot(&frame.forward) - self.x_min) * inv, (d.z - self.z_min) * inv);
            // NaN and everything outside the grid fail these.
            if !(i >= 0.0 && k >= 0.0 && i < self.nx as f64 && k < self.nz as f64) {
                continue;
            }
            let j = k as usize * self.nx + i as usize;
            let s = &mut self.sum[j];
            s[0] += v.dot(&frame.forward);
            s[1] += v.dot(&frame.lateral);
            s[2] += v.z;
            self.count[j] += 1;
        }
        self.instants += 1;
        self.wheel[0] += wheel_velocity.dot(&frame.forward);
        self.wheel[1] += wheel_velocity.z;
        self.wheel[2] += spin;
    }

    /// Add one instant of a scene: the active particles of `world` around `wheel`.
    pub fn sample_world(&mut self, world: &World, wheel: &WheelBody) {
        let frame = GridFrame::new(wheel.centre, wheel.heading);
        let ps = world.particles();
        let it = ps.body.iter().zip(&ps.body_active).filter(|(_, a)| **a).map(|(b, _)| (b.pos, b.vel));
        self.sample(&frame, wheel.velocity, wheel.spin, it);
    }

    /// The sums so far, leaving an empty grid of the same shape.
    pub fn take(&mut self) -> VelocityGrid {
        let empty = VelocityGrid {
            sum: vec![[0.0; 3]; self.sum.len()],
            count: vec![0; self.count.len()],
            instants: 0,
            wheel: [0.0; 3],
            ..*self
        };
        std::mem::replace(self, empty)
    }

    /// The mean of every bin that has samples, row-major (z up, then x forward).
    pub fn means(&self) -> Vec<BinMean> {
        let mut out = Vec::new();
        for k in 0..self.nz {
            for i in 0..self.nx {
                let j = k * self.nx + i;
                let n = self.count[j];
                if n == 0 {
                    continue;
                }
                let s = self.sum[j];
                let m = 1.0 / n as f64;
                out.push(BinMean {
                    x: self.x_min + (i as f64 + 0.5) * self.bin,
                    z: self.z_min + (k as f64 + 0.5) * self.bin,
                    v: [s[0] * m, s[1] * m, s[2] * m],
                    samples: n,
                });
            }
        }
        out
    }

    /// The wheel's mean (forward, up) velocity and spin over the instants.
    pub fn wheel_mean(&self) -> [f64; 3] {
        let m = 1.0 / self.instants.max(1) as f64;
        [self.wheel[0] * m, self.wheel[1] * m, self.wheel[2] * m]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_average_known_velocities_and_ignore_particles_outside() {
        // r = 0.2, bin 0.1: x over [-0.3, 0.3] (6 bins), z over [-0.5, 0] (5 bins).
        let mut g = VelocityGrid::new(0.2, 0.1, 0.1).unwrap();
        assert_eq!((g.nx, g.nz), (6, 5));
        // A wheel at (1, 2, 0.3) heading 90 degrees: its forward is world +y, its left world -x.
        let c = Vector3::new(1.0, 2.0, 0.3);
        let f = GridFrame::new(c, std::f64::consts::FRAC_PI_2);
        // Wheel frame (x fwd, y left, z up) -> world.
        let at = |x: f64, y: f64, z: f64| c + f.forward * x + f.lateral * y + Vector3::z() * z;
        let vel = |vf: f64, vl: f64, vz: f64| f.forward * vf + f.lateral * vl + Vector3::z() * vz;
        let inside = [
            // two in the bin x [0, 0.1], z [-0.3, -0.2]
            (at(0.05, 0.01, -0.25), vel(1.0, 0.5, -2.0)),
            (at(0.02, -0.04, -0.21), vel(3.0, -0.5, 0.0)),
            // one in the bin x [-0.3, -0.2], z [-0.1, 0]
            (at(-0.29, 0.0, -0.01), vel(-1.0, 0.0, 4.0)),
        ];
        let outside = [
            (at(0.05, 0.06, -0.25), vel(100.0, 0.0, 0.0)), // beyond the slab |y| < 0.05
            (at(0.05, -0.05, -0.25), vel(100.0, 0.0, 0.0)), // on its edge
            (at(0.31, 0.0, -0.25), vel(100.0, 0.0, 0.0)),  // ahead of the grid
            (at(0.0, 0.0, 0.01), vel(100.0, 0.0, 0.0)),    // above the centre
            (at(0.0, 0.0, -0.51), vel(100.0, 0.0, 0.0)),   // below the grid
            (Vector3::new(f64::NAN, 0.0, 0.0), vel(100.0, 0.0, 0.0)),
        ];
        let all: Vec<_> = inside.iter().chain(&outside).copied().collect();
        g.sample(&f, vel(0.5, 0.0, -0.1), 2.0, all.iter().copied());
        // a second instant: the first particle alone, at another velocity
        g.sample(&f, vel(1.5, 0.0, 0.1), 4.0, [(at(0.05, 0.0, -0.25), vel(-1.0, 0.0, 2.0))].into_iter());
        let m = g.means();
        assert_eq!(m.len(), 2, "{m:?}");
        // row-major from the bottom: the bin at z -0.25 comes first
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(m[0].x, 0.05) && close(m[0].z, -0.25), "{:?}", m[0]);
        assert_eq!(m[0].samples, 3);
        let want = [(1.0 + 3.0 - 1.0) / 3.0, 0.0, (-2.0 + 0.0 + 2.0) / 3.0];
        assert!((0..3).all(|j| close(m[0].v[j], want[j])), "{:?}", m[0].v);
        assert!(close(m[1].x, -0.25) && close(m[1].z, -0.05), "{:?}", m[1]);
        assert_eq!(m[1].samples, 1);
        assert!(close(m[1].v[0], -1.0) && close(m[1].v[2], 4.0));
        assert_eq!(g.instants, 2);
        let w = g.wheel_mean();
        assert!(close(w[0], 1.0) && close(w[1], 0.0) && close(w[2], 3.0), "{w:?}");
        // take leaves an empty grid of the same shape
        let before = g.clone();
        let got = g.take();
        assert_eq!(got, before);
        assert_eq!((g.nx, g.nz, g.instants), (6, 5, 0));
        assert!(g.means().is_empty() && g.count.len() == 30);
    }

    #[test]
    fn a_grid_too_fine_is_refused() {
        assert!(VelocityGrid::new(0.26745, 0.17, 1e-4).is_err());
        assert!(VelocityGrid::new(0.26745, 0.17, 0.0).is_err());
        assert!(VelocityGrid::new(0.26745, 0.17, 0.03).is_ok());
    }
}
