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

/// Start pose of one wheel (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelStart {
    /// Centre along x [m].
    pub x: f64,
    /// Centre along y [m].
    pub y: f64,
    /// Heading [rad].
    pub heading: f64,
    /// Camber [rad].
    pub camber: f64,
}

/// The moving soil patch (src/scene/patch.rs): the soil is laid as square
/// tiles of the settled periodic block around the wheels and dropped behind
/// them; the bed's bodies are then one tile (periodic in x and y) spanning
/// the [`Bin`]'s length × width, and the bin has no walls but its floor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PatchConfig {
    /// Half-size of the live square of soil around each wheel centre [m]:
    /// every tile that reaches into it is simulated.
    pub size: f64,
    /// Length of each wheel's recent path [m] along which the tiles stay
    /// live, so following wheels meet the rut.
    pub track_length: f64,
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
    /// How far the active zone reaches behind the wheel centre, against its
    /// direction of travel along x, in wheel radii (infinite: as far as
    /// `active_zone`, a zone symmetric about the wheel). The soil behind has
    /// been passed; how little of it the wheel needs is measured in
    /// `examples/active_depth.rs`.
    pub active_behind: f64,
    /// Start position of the wheel centre along x.
    pub x0: f64,
    /// Start position of the wheel centre along y.
    pub y0: f64,
    /// Start heading [rad] (the wheel-state interface; the slip interface
    /// sets the heading from its side slip every step).
    pub heading0: f64,
    /// Start camber [rad].
    pub camber0: f64,
    /// Settling time before the velocities ramp up.
    pub settle_time: f64,
    /// Ramp time of the velocities.
    pub ramp_time: f64,
    /// Bins of the stress profile over [−90°, 90°] from the bottom.
    pub stress_bins: usize,
    /// Largest overlap over radius before a step counts as unstable.
    pub max_overlap_ratio: f64,
    /// Start poses of several wheels (all of this diameter, width, load and
    /// facets); empty: one wheel at (`x0`, `y0`, `heading0`, `camber0`).
    pub starts: Vec<WheelStart>,
    /// The moving soil patch; `None`: the fixed bin with walls.
    pub patch: Option<PatchConfig>,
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
            ("active zone behind", cfg.active_behind),
        ] {
            let may_be_infinite = matches!(name, "active zone" | "active depth" | "active zone behind");
            if !(v.is_finite() || (may_be_infinite && v == f64::INFINITY)) || v <= 0.0 {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        if let Some(p) = &cfg.patch {
            for (name, v) in [("dem.patch_size", p.size), ("dem.track_length", p.track_length)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!("{name} = {v} must be finite and >= 0"));
                }
            }
            if p.size < r + cfg.width {
                return Err(format!(
                    "dem.patch_size = {} m is smaller than the wheel (radius {r} m plus width {} m): the live soil must hold the \
                     wheel's contact. Remedy: dem.patch_size >= {:.3} m",
                    p.size,
                    cfg.width,
                    r + cfg.width
                ));
            }
        }
        for (k, s) in cfg.starts.iter().enumerate() {
            if ![s.x, s.y, s.heading, s.camber].iter().all(|v| v.is_finite()) {
                return Err(format!(
                    "wheel {k}: start ({}, {}) m, heading {}, camber {} must be finite",
                    s.x, s.y, s.heading, s.camber
                ));
            }
        }
        if cfg.patch.is_some() {
            // No walls but the floor: the start may lie anywhere.
            crate::dem::check_dt_fraction("dem.dt_fraction", cfg.dt_fraction)?;
            if cfg.facets < 8 {
                return Err(format!("wheel facets = {} must be at least 8", cfg.facets));
            }
            return Ok(());
        }
        for (k, st) in cfg.wheel_starts().iter().enumerate() {
            let which = if cfg.starts.is_empty() { String::new() } else { format!("wheel {k}: ") };
            if st.x - r < 0.0 || st.x + r > bin.length {
                return Err(format!(
                    "{which}wheel start x0 = {} m does not fit the {} m bin with radius {r} m",
                    st.x, bin.length
                ));
            }
            if !(st.y.is_finite() && st.heading.is_finite() && st.camber.is_finite())
                || st.y.abs() + cfg.width / 2.0 > bin.width / 2.0
            {
                return Err(format!(
                    "{which}wheel start y0 = {} m (heading {}, camber {}) does not fit the {} m wide bin with width {} m",
                    st.y, st.heading, st.camber, bin.width, cfg.width
                ));
            }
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

    /// The wheels' start poses: `starts`, or the one wheel of `x0`, `y0`,
    /// `heading0`, `camber0` when it is empty.
    pub fn wheel_starts(&self) -> Vec<WheelStart> {
        if self.starts.is_empty() {
            vec![WheelStart { x: self.x0, y: self.y0, heading: self.heading0, camber: self.camber0 }]
        } else {
            self.starts.clone()
        }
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
            active_behind: f64::INFINITY,
            x0: 0.5,
            y0: 0.0,
            heading0: 0.0,
            camber0: 0.0,
            settle_time: 0.5,
            ramp_time: 0.5,
            stress_bins: 36,
            max_overlap_ratio: 0.6,
            starts: Vec::new(),
            patch: None,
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
