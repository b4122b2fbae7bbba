//! The DEM soil behind the FMU: parameters to a bed and a wheel scene (checked
//! with the FMU's names first), the scene's outputs in the FMU's shape,
//! stress-profile and velocity-field CSV output.

use super::variables::*;
use super::velocity_csv::VelocityOut;
use super::StepOutputs;
use crate::bed::{self, BedSpec};
use crate::dem::Material;
use crate::fmi2::model::{Log, LogCategory, StepError, Values};
use crate::scene::config::WheelStart;
use crate::scene::kinematics::{slip_ratio, SlipKinematics, WheelState};
use crate::scene::wheel::{Bin, Inputs, Placed, SceneConfig, WheelScene};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Stress-profile output settings and progress.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct StressOut {
    path: PathBuf,
    interval: f64,
    next: f64,
    header_written: bool,
}

/// The DEM soil: the scene and what the FMU adds around it.
pub struct DemSoil {
    scene: WheelScene,
    stress: Option<StressOut>,
    velocity: Option<VelocityOut>,
}

use super::dem_bed::find_bed;
#[cfg(test)]
use super::dem_bed::Throttle;
pub use super::dem_bed::{bed_spec, prebuilt_bed_name};

/// Everything of [`DemSoil`] as bytes.
#[derive(Serialize, Deserialize)]
struct Saved {
    scene: Vec<u8>,
    stress: Option<StressOut>,
    velocity: Option<VelocityOut>,
}

/// The scene's outputs in the FMU's shape.
fn outputs_of(o: &crate::scene::wheel::Outputs) -> StepOutputs {
    let (f, m, fw, mw) = (o.force, o.moment, o.force_world, o.moment_world);
    StepOutputs {
        forces: [
            f[0],
            f[1],
            f[2],
            m[0],
            m[1],
            m[2],
            o.drawbar_pull,
            o.side_force,
            o.gross_traction,
            o.gross_traction_eq16,
            fw[0],
            fw[1],
            fw[2],
            mw[0],
            mw[1],
            mw[2],
        ],
        sinkage: o.sinkage,
        slip: o.slip,
        omega: o.omega,
        v_travel: o.v_travel,
        beta: 0.0,
        camber: 0.0,
        entry_angle: o.entry_angle,
        exit_angle: o.exit_angle,
        contacts: o.contacts as i32,
        active: o.active as i32,
        kinetic_energy: o.kinetic_energy,
        max_overlap_ratio: o.max_overlap_ratio,
        patch_tiles: 0,
    }
}

/// Bed edge the wheel keeps away from (the scene's end-of-bin check).
const END_MARGIN: f64 = 0.01;

/// Auto start of the wheel centre: `min(0.5 m, length/3)`, at least r + 5 cm
/// from the end it starts at; mirrored to the far end when the wheel starts
/// reversing (`v_travel` < 0), so both directions get the same travel.
fn auto_x0(length: f64, r: f64, reversing: bool) -> f64 {
    let d = (length / 3.0).min(0.5).max(r + 0.05);
    if reversing {
        length - d
    } else {
        d
    }
}

/// Memory the system reports as available [bytes], where it says (Linux).
fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// What the parameter checks settle beyond the values themselves.
struct Checked {
    spec: BedSpec,
    material: Material,
    x0: f64,
    y0: f64,
    threads: Option<usize>,
    particles: u64,
}

/// The start along x of the slip interface: `dem.wheel_x0`, or automatic.
fn slip_x0(values: &Values, lo: f64, hi: f64, rw: f64) -> Result<f64, String> {
    let (length, dia) = (values.real(DEM_BED_LENGTH), values.real(WHEEL_DIAMETER));
    Ok(match values.real(DEM_WHEEL_X0) {
        x if x > 0.0 => {
            if !(lo..=hi).contains(&x) {
                return Err(format!(
                    "dem.wheel_x0 = {x} m puts the wheel (radius {rw} m from wheel.diameter) outside the dem.bed_length = {length} m bin: \
                     it must lie in [{lo:.3}, {hi:.3}] m. Remedy: a dem.wheel_x0 in that range, 0 for the automatic start, or a longer dem.bed_length"
                ));
            }
            x
        }
        _ => {
            let x = auto_x0(length, rw, values.real(V_TRAVEL) < 0.0);
            if !(lo..=hi).contains(&x) {
                return Err(format!(
                    "dem.bed_length = {length} m is too short for the wheel (wheel.diameter = {dia} m): the automatic start needs at least {:.3} m. \
                     Remedy: a longer dem.bed_length",
                    2.0 * (rw + 0.05)
                ));
            }
            x
        }
    })
}

/// Check every DEM parameter before anything is built or allocated. Each
/// error names the FMU variable the user sets, its value, the limit and the
/// remedy; the engine's own checks (in the bed and scene modules) stay as a
/// second line that a user should never reach.
fn check(
    values: &Values,
    state: Option<&(WheelState, SlipKinematics)>,
    log: &mut dyn FnMut(LogCategory, &str),
) -> Result<Checked, String> {
    let spec = bed_spec(values)?;
    let material = Material::resolve(values.string(MATERIAL)).map_err(|e| {
        format!(
            "material = {:?}: {e}. Remedy: 1311, 1111, or path/to/file.txt#name of a material file",
            values.string(MATERIAL)
        )
    })?;
    let t = &spec.template;
    let (r, n, d) = (t.radius, t.spheres, t.distance);
    if n > 1 && !(d > 0.0 && d < 2.0) {
        return Err(format!(
            "dem.clump_distance = {d} must lie strictly between 0 and 2 sphere radii (the spheres of a particle overlap, \
             as the paper's fixed overlap). Remedy: e.g. 0.7 (the default), or dem.clump_spheres = 1 for single spheres"
        ));
    }
    // A particle's length in radii, and the bed's limits from it (as the factory's checks).
    let len_r = 2.0 + (n as f64 - 1.0) * if n > 1 { d } else { 0.0 };
    let block_r = (3.0 * 2.4f64).max(3.0 * len_r);
    let (length, width, depth, blocks) = (spec.length, spec.width, spec.depth, spec.blocks);
    let lb = length / blocks as f64;
    if lb < block_r * r {
        let max_blocks = (length / (block_r * r)).floor();
        return Err(format!(
            "dem.bed_blocks = {blocks} cuts dem.bed_length = {length} m into blocks of {lb:.4} m, shorter than 3 particle lengths \
             ({:.4} m with dem.particle_radius = {r} m): each block is settled under periodic boundaries and must hold several \
             particles along x. Remedy: {}a longer dem.bed_length, or dem.particle_radius <= {:.4} m",
            block_r * r,
            if max_blocks >= 1.0 { format!("dem.bed_blocks <= {max_blocks}, ") } else { String::new() },
            lb / block_r
        ));
    }
    for (name, value, lengths, larger) in
        [("dem.bed_width", width, 3.0, "wider"), ("dem.bed_depth", depth, 2.0, "deeper")]
    {
        if value < lengths * len_r * r {
            return Err(format!(
                "{name} = {value} m must be at least {lengths} particle lengths ({:.4} m with dem.particle_radius = {r} m). \
                 Remedy: a {larger} {name} or dem.particle_radius <= {:.4} m",
                lengths * len_r * r,
                value / (lengths * len_r)
            ));
        }
    }
    let (dia, wheel_w) = (values.real(WHEEL_DIAMETER), values.real(WHEEL_WIDTH));
    let rw = dia / 2.0;
    if wheel_w >= width {
        return Err(format!(
            "wheel.width = {wheel_w} m does not fit the dem.bed_width = {width} m bin. Remedy: a wider dem.bed_width (the paper's is 0.48 m)"
        ));
    }
    // A rim narrower than a few grains cuts between them instead of bearing on
    // them: the load then rests on a handful of contacts and the forces jump
    // by the full load from step to step.
    let min_w = 3.0 * 2.0 * r;
    if wheel_w < min_w {
        return Err(format!(
            "wheel.width = {wheel_w} m is narrower than 3 particle diameters ({min_w:.4} m with dem.particle_radius = {r} m): \
             the rim would cut between particles instead of bearing on them. Remedy: wheel.width >= {min_w:.4} m, or \
             dem.particle_radius <= {:.4} m",
            wheel_w / 6.0
        ));
    }
    if dia < 2.0 * len_r * r {
        return Err(format!(
            "wheel.diameter = {dia} m is smaller than 2 particle lengths ({:.4} m with dem.particle_radius = {r} m). \
             Remedy: a larger wheel.diameter or a smaller dem.particle_radius",
            2.0 * len_r * r
        ));
    }
    let (lo, hi) = (rw + END_MARGIN, length - rw - END_MARGIN);
    let patch = super::dem_patch::patch_config(values)?;
    let (x0, y0) = if patch.is_some() {
        // The moving patch has no bin: the wheel starts where it is put.
        state.map_or((values.real(DEM_WHEEL_X0), 0.0), |(st, _)| (st.pos[0], st.pos[1]))
    } else if let Some((st, _)) = state {
        // The wheel-state interface: the wheel starts where the state puts it.
        let (x, y) = (st.pos[0], st.pos[1]);
        let yhi = width / 2.0 - wheel_w / 2.0 - END_MARGIN;
        if !(lo..=hi).contains(&x) || y.abs() > yhi {
            return Err(format!(
                "wheel_state.pos = ({x}, {y}) m at the start puts the wheel (radius {rw} m, width {wheel_w} m) outside the dem.bed_length x \
                 dem.bed_width = {length} x {width} m soil bin, which is fixed in the world frame with x from 0 to {length} m and y from \
                 {:.3} to {:.3} m: the start must lie in x [{lo:.3}, {hi:.3}] m, y [{:.3}, {yhi:.3}] m. Remedy: a start position in \
                 that range (dem.wheel_x0 is not used with kinematics = wheel_state), or a larger bin",
                -width / 2.0,
                width / 2.0,
                -yhi
            ));
        }
        (x, y)
    } else {
        (slip_x0(values, lo, hi, rw)?, 0.0)
    };
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let threads = match values.int(DEM_THREADS) {
        0 => None,
        k if k as usize > cores => {
            log(LogCategory::Warning, &format!(
                "dem.threads = {k} is more than the {cores} cores of this machine: using {cores} (more threads than cores only wait on each other; results do not depend on the count)"
            ));
            Some(cores)
        }
        k => Some(k as usize),
    };
    // The budget, before the factory or the scene allocates anything.
    let particles = match &patch {
        None => bed::estimate_particles(&spec).map_err(|e| format!("the DEM bed parameters: {e}"))?,
        Some(p) => {
            let tile = super::dem_patch::tile_spec(&spec);
            let per =
                bed::estimate_particles(&tile).map_err(|e| format!("the DEM soil tile (dem.patch = moving): {e}"))?;
            per.saturating_mul(super::dem_patch::tiles_estimate(p.size, p.track_length, tile.length, 1))
        }
    };
    let budget = values.int(DEM_MAX_PARTICLES).max(1) as u64;
    let bytes = particles.saturating_mul(bed::BYTES_PER_PARTICLE);
    let r_for = |n_max: f64| r * (particles as f64 / n_max).cbrt();
    if particles > budget && patch.is_some() {
        return Err(format!(
            "the moving soil patch (dem.patch = moving: tiles of {width} x {width} x {depth} m with dem.particle_radius = {r} m, \
             dem.patch_size = {} m, dem.track_length = {} m) holds up to about {particles} particles, more than dem.max_particles = \
             {budget}. Remedy: a smaller dem.patch_size or dem.track_length, dem.particle_radius >= {:.4} m, a shallower dem.bed_depth, \
             or a larger dem.max_particles where the machine has the memory",
            values.real(DEM_PATCH_SIZE),
            values.real(DEM_TRACK_LENGTH),
            r_for(budget as f64)
        ));
    }
    if particles > budget {
        return Err(format!(
            "the bed of dem.bed_length x dem.bed_width x dem.bed_depth = {length} x {width} x {depth} m with dem.particle_radius = {r} m \
             takes about {particles} particles to make (about {:.1} GiB), more than dem.max_particles = {budget}. \
             Remedy: dem.particle_radius >= {:.4} m, a smaller bed, or a larger dem.max_particles where the machine has the memory and time \
             (the paper's bed, 92,106 particles, takes about 10 minutes to make on 2 cores)",
            bytes as f64 / (1u64 << 30) as f64,
            r_for(budget as f64)
        ));
    }
    if let Some(avail) = mem_available() {
        if bytes as f64 > 0.8 * avail as f64 {
            return Err(format!(
                "the bed of {particles} particles (dem.particle_radius = {r} m in a {length} x {width} x {depth} m bed) needs about {:.1} GiB, \
                 more than 80 % of the {:.1} GiB this machine has available. Remedy: dem.particle_radius >= {:.4} m or a smaller bed",
                bytes as f64 / (1u64 << 30) as f64,
                avail as f64 / (1u64 << 30) as f64,
                r_for(0.8 * avail as f64 / bed::BYTES_PER_PARTICLE as f64)
            ));
        }
    }
    match values.string(DEM_BED_CACHE) {
        "" => {}
        dir => {
            if let Err(e) = std::fs::create_dir_all(dir) {
                return Err(format!(
                    "dem.bed_cache = {dir:?}: the folder cannot be made ({e}). Remedy: a folder you can write to, or \"\" for the default cache"
                ));
            }
        }
    }
    match values.string(DEM_STRESS_CSV) {
        "" => {}
        path => {
            if let Err(e) = std::fs::OpenOptions::new().create(true).append(true).open(path) {
                return Err(format!("dem.stress_csv = {path:?}: cannot open it for writing ({e}). Remedy: a path in a folder you can write to, or \"\" for none"));
            }
        }
    }
    super::velocity_csv::check(values)?;
    Ok(Checked { spec, material, x0, y0, threads, particles })
}

impl DemSoil {
    /// Build the scene from the parameters.
    pub fn new(
        values: &Values,
        resources: Option<&Path>,
        states: &[(WheelState, SlipKinematics)],
        log: Log,
    ) -> Result<DemSoil, String> {
        // The slip interface: none; the wheel-state interface: one per wheel.
        let state = states.first();
        let (effective, preset) = super::fidelity::effective(values)?;
        let values = &effective;
        if let Some((p, own)) = preset {
            log(
                LogCategory::Event,
                &format!(
                    "dem.fidelity = {}: dem.particle_radius {} m, bed {} x {} x {} m in {} blocks, dem.active_zone {} r, \
                     dem.active_depth {}, dem.dt_fraction {}{}",
                    p.name,
                    p.particle_radius,
                    p.bed_length,
                    p.bed_width,
                    p.bed_depth,
                    p.bed_blocks,
                    p.active_zone,
                    if p.active_depth == 0.0 { "full".to_string() } else { format!("{} r", p.active_depth) },
                    p.dt_fraction,
                    if own.is_empty() { String::new() } else { format!("; set as well, and used: {}", own.join(", ")) }
                ),
            );
        }
        let Checked { spec, material, x0, y0, threads, particles } = check(values, state, log)?;
        let r = values.real(WHEEL_DIAMETER) / 2.0;
        let zone = values.real(DEM_ACTIVE_ZONE);
        let cfg = SceneConfig {
            diameter: 2.0 * r,
            width: values.real(WHEEL_WIDTH),
            facets: values.int(DEM_WHEEL_FACETS) as usize,
            load: values.real(WHEEL_LOAD),
            drive: values.enumeration(DRIVE_MODE)?,
            position_mode: values.enumeration(VERTICAL_MODE)? == VerticalMode::Position,
            dt_fraction: values.real(DEM_DT_FRACTION),
            threads,
            active_zone: if zone == 0.0 { f64::INFINITY } else { zone },
            active_depth: match values.real(DEM_ACTIVE_DEPTH) {
                0.0 => f64::INFINITY,
                d => d,
            },
            active_behind: match values.real(DEM_ACTIVE_BEHIND) {
                0.0 => f64::INFINITY,
                d => d,
            },
            x0,
            y0,
            heading0: state.map_or(0.0, |(_, k)| k.heading),
            camber0: state.map_or(0.0, |(_, k)| k.camber),
            starts: if states.len() > 1 {
                states
                    .iter()
                    .map(|(st, k)| WheelStart { x: st.pos[0], y: st.pos[1], heading: k.heading, camber: k.camber })
                    .collect()
            } else {
                Vec::new()
            },
            settle_time: values.real(DEM_SETTLE_TIME),
            ramp_time: values.real(DEM_RAMP_TIME),
            stress_bins: 36,
            max_overlap_ratio: 0.6,
            patch: super::dem_patch::patch_config(values)?,
        };
        // Which particle the material makes is said every time: the built-in
        // names changed particle on 2026-12-17 (issue 9).
        {
            let material = values.string(MATERIAL);
            let t = &spec.template;
            let size = match spec.size.is_mono() {
                true => "one size".to_string(),
                false => format!(
                    "{} size spread {} in {} classes about dem.particle_radius = {} m",
                    spec.size.distribution.name(),
                    spec.size.spread,
                    spec.size.classes,
                    t.radius
                ),
            };
            let whose = match crate::calibrate::preset::particle_preset_of(material) {
                Some(p) if p == material => "is a calibrated preset: its particle is".to_string(),
                Some(p) => {
                    format!("makes the calibrated particle of preset {p} ({material}-lit: the knobs' particle):")
                }
                None => "makes the particle of the dem.clump_* knobs:".to_string(),
            };
            log(
                LogCategory::Event,
                &format!(
                    "material = {material:?} {whose} a line of {} spheres {} radii apart{}, {size}",
                    t.spheres,
                    t.distance,
                    if t.radius_ratio == 1.0 {
                        String::new()
                    } else {
                        format!(", the last of {} radii", t.radius_ratio)
                    }
                ),
            );
        }
        if cfg.patch.is_some() && !spec.size.is_mono() {
            return Err(format!(
                "dem.patch = moving takes one particle size, and material = {:?} asks for a size distribution. Remedy: \
                 dem.patch = bin (1), or a preset of one size",
                spec.material
            ));
        }
        let tile = cfg.patch.map(|_| super::dem_patch::tile_spec(&spec));
        let bin = match &tile {
            Some(t) => super::dem_patch::tile_bin(t),
            None => Bin { length: spec.length, width: spec.width, depth: spec.depth },
        };
        cfg.validate(&bin)?;
        log(LogCategory::Event, &format!("DEM bed: {particles} particles to make it (the factory's count before the trim; within dem.max_particles)"));
        let bed = match &tile {
            Some(t) => super::dem_patch::find_tile(t, values, resources, log)?,
            None => find_bed(&spec, values, resources, log)?,
        };
        let bodies: Vec<_> = bed.bodies.iter().map(|b| (b.template, b.position(), b.rotation())).collect();
        let zone_text = if zone == 0.0 { "off (whole bed)".to_string() } else { format!("{zone} wheel radii") };
        let scene = WheelScene::new(cfg, material, bed.templates.clone(), &bodies, bin)?;
        let wheels = states.len().max(1);
        if scene.wheel_count() != wheels {
            return Err(format!(
                "wheels = {wheels} with soil_model = dem: the DEM scene of this build carries {} wheel(s); several wheels in one DEM soil                  are not in it yet. Remedy: wheels = 1, or soil_model = bekker_janosi (1), whose ground carries up to 4 wheels with ruts",
                scene.wheel_count()
            ));
        }
        let (ahead, behind) = (spec.length - r - END_MARGIN - x0, x0 - r - END_MARGIN);
        let msg = match scene.patch() {
            Some(p) => format!(
                "DEM scene: moving soil patch of {} x {} m tiles ({} particles each), {} tiles and {} particles at the start, dem.patch_size \
                 {} m, dem.track_length {} m, DEM step {:.3e} s, wheel at ({x0:.3}, {y0:.3}) m, active zone {zone_text}; no limit on distance",
                p.lx,
                p.ly,
                bodies.len(),
                p.st.tiles.len(),
                scene.world().particles().n_bodies(),
                p.size,
                p.track_length,
                scene.dt()
            ),
            None => format!(
                "DEM scene: {} particles, DEM step {:.3e} s, wheel at x = {x0:.3} m, active zone {zone_text}; the wheel can travel {ahead:.3} m forward \
                 and {behind:.3} m backward before the bin ends (dem.bed_length, dem.wheel_x0)",
                bodies.len(),
                scene.dt(),
            ),
        };
        log(LogCategory::Event, &msg);
        let stress = match values.string(DEM_STRESS_CSV) {
            "" => None,
            p => Some(StressOut {
                path: PathBuf::from(p),
                interval: values.real(DEM_STRESS_INTERVAL),
                next: values.real(DEM_STRESS_INTERVAL),
                header_written: false,
            }),
        };
        let velocity = VelocityOut::new(values)?;
        Ok(DemSoil { scene, stress, velocity })
    }

    /// The wheel scene (read-only: profiling and diagnostics).
    pub fn scene(&self) -> &WheelScene {
        &self.scene
    }

    /// The wheel scene, to switch measurement knobs (e.g.
    /// [`crate::dem::World::set_hot_workers`]) in benchmarks.
    #[doc(hidden)]
    pub fn scene_mut(&mut self) -> &mut WheelScene {
        &mut self.scene
    }

    /// Outputs at the start (before any step): all zero, the wheel above the bed.
    pub fn initial_outputs(&self) -> StepOutputs {
        StepOutputs { patch_tiles: self.patch_tiles(), ..outputs_of(&self.scene.outputs()) }
    }

    /// Tiles of the moving patch laid and dropped so far (0 without a patch).
    fn patch_tiles(&self) -> i32 {
        self.scene.patch().map_or(0, |p| (p.st.laid + p.st.dropped).min(i32::MAX as u64) as i32)
    }

    /// One communication step.
    pub fn step(&mut self, values: &Values, t: f64, h: f64) -> Result<StepOutputs, StepError> {
        let inp = Inputs {
            v_travel: values.real(V_TRAVEL),
            omega: values.real(OMEGA),
            beta: values.real(SLIP_ANGLE),
            z: values.real(Z),
        };
        let o = self.scene.advance(h, &inp).map_err(|e| StepError { message: e.message, fatal: e.fatal })?;
        self.write_stress(values, t, h)?;
        self.write_velocity(t + h)?;
        Ok(StepOutputs { beta: inp.beta, patch_tiles: self.patch_tiles(), ..outputs_of(&o) })
    }

    /// One communication step of the wheel-state interface: each wheel
    /// follows its state (position-driven; the bin fixed in the world), the
    /// loads come back in the world frame, and the derived kinematics are
    /// reported as the wheels'. One output per state, in order.
    pub fn step_states(
        &mut self,
        values: &Values,
        states: &[(WheelState, SlipKinematics)],
        t: f64,
        h: f64,
    ) -> Result<Vec<StepOutputs>, StepError> {
        let p: Vec<Placed> = states
            .iter()
            .map(|(st, k)| Placed {
                pos: Vector3::from(st.pos),
                vel: Vector3::from(st.lin_vel),
                heading: k.heading,
                camber: k.camber,
                heading_rate: k.heading_rate,
                camber_rate: k.camber_rate,
                omega: k.omega,
            })
            .collect();
        let os = self.scene.advance_placed_many(h, &p).map_err(|e| StepError { message: e.message, fatal: e.fatal })?;
        if os.len() != states.len() {
            return Err(StepError {
                message: format!("the DEM scene gave {} wheel outputs for {} wheel states", os.len(), states.len()),
                fatal: true,
            });
        }
        self.write_stress(values, t, h)?;
        self.write_velocity(t + h)?;
        let r = self.scene.radius();
        let tiles = self.patch_tiles();
        Ok(os
            .iter()
            .zip(states)
            .map(|(o, (_, k))| {
                let mut out = outputs_of(o);
                // Drawbar pull and side force in the slip interface's ground frame,
                // whose x is the travel direction (reversed when reversing).
                let (sn, cs) = k.travel_yaw.sin_cos();
                let f = Vector3::from(o.force_world);
                out.forces[6] = f.x * cs + f.y * sn;
                out.forces[7] = -f.x * sn + f.y * cs;
                out.slip = slip_ratio(k.v_travel, k.omega, k.beta, r);
                out.v_travel = k.v_travel;
                out.omega = k.omega;
                out.beta = k.beta;
                out.camber = k.camber;
                out.patch_tiles = tiles;
                out
            })
            .collect())
    }

    /// Stress profiles to the CSV file when one is due.
    fn write_stress(&mut self, values: &Values, t: f64, h: f64) -> Result<(), StepError> {
        if let Some(s) = &mut self.stress {
            if t + h >= s.next - 1e-12 {
                let prof = self.scene.take_stress();
                let r = self.scene.radius();
                let (sig, tau) = prof.stresses(r, values.real(WHEEL_WIDTH));
                let res = (|| -> std::io::Result<()> {
                    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&s.path)?;
                    if !s.header_written {
                        writeln!(f, "time_s,theta_deg,normal_stress_pa,shear_stress_pa,steps")?;
                    }
                    for ((th, a), b) in prof.angles().iter().zip(&sig).zip(&tau) {
                        writeln!(f, "{:.6},{:.3},{:.6e},{:.6e},{}", t + h, th.to_degrees(), a, b, prof.steps)?;
                    }
                    Ok(())
                })();
                res.map_err(|e| StepError {
                    message: format!("cannot write dem.stress_csv {}: {e}", s.path.display()),
                    fatal: false,
                })?;
                s.header_written = true;
                s.next += s.interval;
            }
        }
        Ok(())
    }

    /// The velocity field sampled, and to the CSV file when one is due.
    fn write_velocity(&mut self, t_end: f64) -> Result<(), StepError> {
        match &mut self.velocity {
            Some(v) => v.step(&self.scene, t_end),
            None => Ok(()),
        }
    }

    /// The whole state.
    pub fn save(&self) -> Vec<u8> {
        bincode::serialize(&Saved {
            scene: self.scene.save(),
            stress: self.stress.clone(),
            velocity: self.velocity.clone(),
        })
        .expect("serialises")
    }

    /// From [`DemSoil::save`].
    pub fn from_bytes(b: &[u8]) -> Result<DemSoil, String> {
        let s: Saved = bincode::deserialize(b).map_err(|e| format!("DEM state is corrupt: {e}"))?;
        Ok(DemSoil { scene: WheelScene::from_bytes(&s.scene)?, stress: s.stress, velocity: s.velocity })
    }
}

#[cfg(test)]
#[path = "dem_tests.rs"]
mod tests;
