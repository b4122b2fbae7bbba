//! The velocity-field CSV of the DEM soil (`dem.velocity_csv`): the binned
//! particle velocities at and under the rim (src/scene/velocity.rs), sampled
//! once per communication step and written every `dem.velocity_interval`.
//!
//! Sampling once per communication step, not every DEM step: a pass over the
//! bed per DEM step would cost about as much as a share of the step itself,
//! while the field near the wheel changes over the time a particle takes to
//! cross a bin (a particle diameter at the rim speed, about 0.3 s in the
//! default scene), far longer than a communication step (0.01 s in the
//! sweeps), so the extra samples would add little.

use super::variables::*;
use crate::fmi2::model::{StepError, Values};
use crate::scene::velocity::{VelocityGrid, MAX_BINS};
use crate::scene::wheel::WheelScene;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::PathBuf;

/// The CSV's header.
pub const HEADER: &str =
    "time_s,x_m,z_m,vx_mps,vy_mps,vz_mps,samples,instants,wheel_vx_mps,wheel_vz_mps,wheel_omega_radps";

/// Velocity-field output settings, progress and the sums since the last record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VelocityOut {
    path: PathBuf,
    interval: f64,
    next: f64,
    header_written: bool,
    grid: VelocityGrid,
}

/// The bin edge `dem.velocity_bin` asks for: the value, or 0 = one sphere diameter.
fn bin_of(values: &Values) -> f64 {
    match values.real(DEM_VELOCITY_BIN) {
        b if b > 0.0 => b,
        _ => 2.0 * values.real(DEM_PARTICLE_RADIUS),
    }
}

/// Check `dem.velocity_csv` and `dem.velocity_bin` before any factory work.
pub fn check(values: &Values) -> Result<(), String> {
    let path = values.string(DEM_VELOCITY_CSV);
    if path.is_empty() {
        return Ok(());
    }
    if let Err(e) = std::fs::OpenOptions::new().create(true).append(true).open(path) {
        return Err(format!(
            "dem.velocity_csv = {path:?}: cannot open it for writing ({e}). Remedy: a path in a folder you can write to, or \"\" for none"
        ));
    }
    let (r, bin) = (values.real(WHEEL_DIAMETER) / 2.0, bin_of(values));
    let (nx, nz) = VelocityGrid::shape(r, bin);
    if nx.saturating_mul(nz) > MAX_BINS {
        let min = 3.0 * r * 2.5 * r / MAX_BINS as f64;
        return Err(format!(
            "dem.velocity_bin = {bin} m makes {nx} x {nz} bins over the 3 r x 2.5 r grid (r = {r} m from wheel.diameter), more than \
             {MAX_BINS}. Remedy: dem.velocity_bin >= {:.2e} m, or 0 for one particle diameter",
            min.sqrt()
        ));
    }
    Ok(())
}

impl VelocityOut {
    /// The output the parameters ask for; `None` when `dem.velocity_csv` is empty.
    pub fn new(values: &Values) -> Result<Option<VelocityOut>, String> {
        let path = values.string(DEM_VELOCITY_CSV);
        if path.is_empty() {
            return Ok(None);
        }
        let grid = VelocityGrid::new(values.real(WHEEL_DIAMETER) / 2.0, values.real(WHEEL_WIDTH), bin_of(values))
            .map_err(|e| format!("dem.velocity_bin = {}: {e}", values.real(DEM_VELOCITY_BIN)))?;
        let interval = values.real(DEM_VELOCITY_INTERVAL);
        Ok(Some(VelocityOut { path: PathBuf::from(path), interval, next: interval, header_written: false, grid }))
    }

    /// Sample the scene at the end of the communication step ending at
    /// `t_end`, and write a record when one is due.
    pub fn step(&mut self, scene: &WheelScene, t_end: f64) -> Result<(), StepError> {
        self.grid.sample_world(scene.world(), scene.wheel());
        if t_end < self.next - 1e-12 {
            return Ok(());
        }
        let g = self.grid.take();
        let w = g.wheel_mean();
        let res = (|| -> std::io::Result<()> {
            let mut f =
                std::io::BufWriter::new(std::fs::OpenOptions::new().create(true).append(true).open(&self.path)?);
            if !self.header_written {
                writeln!(f, "{HEADER}")?;
            }
            for b in g.means() {
                writeln!(
                    f,
                    "{t_end:.6},{:.5},{:.5},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e}",
                    b.x, b.z, b.v[0], b.v[1], b.v[2], b.samples, g.instants, w[0], w[1], w[2]
                )?;
            }
            f.flush()
        })();
        res.map_err(|e| StepError {
            message: format!("cannot write dem.velocity_csv {}: {e}", self.path.display()),
            fatal: false,
        })?;
        self.header_written = true;
        self.next += self.interval;
        Ok(())
    }
}
