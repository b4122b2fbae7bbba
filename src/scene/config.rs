//! The wheel scene's configuration, inputs and outputs (src/scene/wheel.rs
//! runs it).

use super::kinematics::Drive;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The soil bin: x in [0, length], y in [−width/2, width/2], floor at −depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// Length along x.
    pub length: f64,
    /// Width along y.
    pub width: f64,
    /// Soil depth.
    pub depth: f64,
}

/// Where a wheel of a scene with several wheels starts (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelStart {
    /// Wheel centre x [m].
    pub x: f64,
    /// Wheel centre y [m].
    pub y: f64,
    /// Heading [rad].
    pub heading: f64,
    /// Camber [rad].
    pub camber: f64,
}

/// How to build the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneConfig {
    /// Wheel diameter.
    pub diameter: f64,
    /// Wheel width.
    pub width: f64,
    /// Rim facets.
    pub facets: usize,
    /// Vertical load [N]; also sets the wheel mass (load/g).
    pub load: f64,
    /// Drive mode.
    pub drive: Drive,
    /// `true`: z is an input; `false`: z free under the load.
    pub position_mode: bool,
    /// DEM step as a fraction of the Rayleigh step.
    pub dt_fraction: f64,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Active-zone half-size in wheel radii (infinite: the whole bed is active).
    pub active_zone: f64,
    /// Depth of the active soil below the undisturbed surface (z = 0), in wheel
    /// radii: bodies whose centre lies deeper stay frozen (infinite: the full
    /// depth is active). Frozen soil below the disturbed layer acts as a
    /// rough rigid floor (docs/modelling.md, "Active depth").
    pub active_depth: f64,
    /// Start position of the wheel centre along x.
    pub x0: f64,
    /// Start position of the wheel centre along y.
    pub y0: f64,
    /// Start heading [rad] (the wheel-state interface; the slip interface
    /// sets the heading from its side slip every step).
    pub heading0: f64,
    /// Start camber [rad].
    pub camber0: f64,
    /// Start poses of several wheels in one soil; empty: one wheel at
    /// (`x0`, `y0`, `heading0`, `camber0`).
    pub starts: Vec<WheelStart>,
    /// Settling time before the velocities ramp up.
    pub settle_time: f64,
    /// Ramp time of the velocities.
    pub ramp_time: f64,
    /// Bins of the stress profile over [−90°, 90°] from the bottom.
    pub stress_bins: usize,
    /// Largest overlap over radius before a step counts as unstable.
    pub max_overlap_ratio: f64,
}

impl SceneConfig {
    /// Check the configuration against the bin before anything is built.
    pub fn validate(&self, bin: &Bin) -> Result<(), String> {
        let cfg = self;
        let r = cfg.diameter / 2.0;
        for (name, v) in [
            ("wheel diameter", cfg.diameter),
            ("wheel width", cfg.width),
            ("load", cfg.load),
            ("settle time", cfg.settle_time + 1.0),
            ("ramp time", cfg.ramp_time + 1.0),
            ("active zone", cfg.active_zone),
            ("active depth", cfg.active_depth),
        ] {
            let may_be_infinite = name == "active zone" || name == "active depth";
            if !(v.is_finite() || (may_be_infinite && v == f64::INFINITY)) || v <= 0.0 {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        if cfg.x0 - r < 0.0 || cfg.x0 + r > bin.length {
            return Err(format!(
                "wheel start x0 = {} m does not fit the {} m bin with radius {r} m",
                cfg.x0, bin.length
            ));
        }
        if !(cfg.y0.is_finite() && cfg.heading0.is_finite() && cfg.camber0.is_finite())
            || cfg.y0.abs() + cfg.width / 2.0 > bin.width / 2.0
        {
            return Err(format!(
                "wheel start y0 = {} m (heading {}, camber {}) does not fit the {} m wide bin with width {} m",
                cfg.y0, cfg.heading0, cfg.camber0, bin.width, cfg.width
            ));
        }
        if cfg.width >= bin.width {
            return Err(format!("wheel width {} m does not fit the {} m wide bin", cfg.width, bin.width));
        }
        crate::dem::check_dt_fraction("dem.dt_fraction", cfg.dt_fraction)?;
        if cfg.facets < 8 {
            return Err(format!("wheel facets = {} must be at least 8", cfg.facets));
        }
        Ok(())
    }

    /// Defaults for the paper's wheel.
    pub fn paper() -> Self {
        SceneConfig {
            diameter: 0.5349,
            width: 0.1699,
            facets: 72,
            load: 980.33,
            drive: Drive::Prescribed,
            position_mode: false,
            dt_fraction: crate::dem::DT_FRACTION_DEFAULT,
            threads: None,
            active_zone: 2.5,
            active_depth: f64::INFINITY,
            x0: 0.5,
            y0: 0.0,
            heading0: 0.0,
            camber0: 0.0,
            starts: Vec::new(),
            settle_time: 0.5,
            ramp_time: 0.5,
            stress_bins: 36,
            max_overlap_ratio: 0.6,
        }
    }
}

/// Inputs of one communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Travel speed along ground x.
    pub v_travel: f64,
    /// Spin rate.
    pub omega: f64,
    /// Side-slip angle.
    pub beta: f64,
    /// Wheel centre height (position mode).
    pub z: f64,
}

/// The wheel's motion as a multibody master gives it, for one communication
/// step (the wheel-state interface): world frame, held over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Wheel centre at the start of the step [m].
    pub pos: Vector3<f64>,
    /// Velocity of the centre [m/s].
    pub vel: Vector3<f64>,
    /// Heading [rad] ([`super::kinematics::SlipKinematics::heading`]).
    pub heading: f64,
    /// Camber [rad].
    pub camber: f64,
    /// Heading rate [rad/s].
    pub heading_rate: f64,
    /// Camber rate [rad/s].
    pub camber_rate: f64,
    /// Spin about the wheel's axis [rad/s].
    pub omega: f64,
}

/// What the scene reports after a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    /// Soil force on the wheel, wheel frame.
    pub force: [f64; 3],
    /// Soil moment on the wheel about its centre, wheel frame.
    pub moment: [f64; 3],
    /// Soil force on the wheel, world frame.
    pub force_world: [f64; 3],
    /// Soil moment on the wheel about its centre, world frame.
    pub moment_world: [f64; 3],
    /// Soil force along travel.
    pub drawbar_pull: f64,
    /// Soil force across travel (left).
    pub side_force: f64,
    /// Depth of the lowest point below the undisturbed surface.
    pub sinkage: f64,
    /// Slip ratio from the velocities in use.
    pub slip: f64,
    /// Spin rate in use.
    pub omega: f64,
    /// Travel speed in use.
    pub v_travel: f64,
    /// −My/r.
    pub gross_traction: f64,
    /// Eq. 16: rim-tangential contact forces times lever arm, over r.
    pub gross_traction_eq16: f64,
    /// Entry angle from the bottom, forward.
    pub entry_angle: f64,
    /// Exit angle from the bottom, backward.
    pub exit_angle: f64,
    /// Wheel contacts (last DEM step).
    pub contacts: usize,
    /// Active particles.
    pub active: usize,
    /// Kinetic energy of the active soil.
    pub kinetic_energy: f64,
    /// Largest overlap over radius.
    pub max_overlap_ratio: f64,
    /// Wheel centre height.
    pub z: f64,
    /// Wheel centre along x.
    pub x: f64,
    /// Wheel centre along y.
    pub y: f64,
}
