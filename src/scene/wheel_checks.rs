//! The wheel scene's contact bookkeeping, checks and save/restore (the
//! scene itself is in src/scene/wheel.rs).

use super::guard::{overlap_message, FORCE_GUARD_TAU, FORCE_LIMIT_LOAD, FORCE_LIMIT_POSITION};
use super::patch::Patch;
use super::wheel::{Bin, Outputs, SceneConfig, SceneError, SceneState, WheelScene, G};
use super::wheel_body::wheel_of;
use crate::dem::{ClumpTemplate, Material};
use serde::{Deserialize, Serialize};

impl WheelScene {
    /// Stress bins and eq. 16 from the wheel's contacts of the last DEM step;
    /// returns the eq. 16 torque (positive where it resists the spin).
    /// Only the first wheel's contacts fill the stress profile.
    pub(super) fn accumulate_contacts(&mut self, k: usize) -> f64 {
        let id = self.wheels[k];
        let wb = wheel_of(&self.world, id);
        let (c, axis, fwd) = (wb.centre, wb.axis(), wb.forward());
        let spin_sign = if wb.spin < 0.0 { -1.0 } else { 1.0 };
        let n = self.cfg.stress_bins;
        let mut t16 = 0.0;
        let mut st = if k == 0 { Some(&mut self.st.stress) } else { None };
        for gc in self.world.geometry_contacts().iter().filter(|g| g.geometry as usize == id) {
            // Forces on the wheel are the reaction of those on the sphere.
            let fn_w = -gc.f_normal;
            let ft_w = -gc.f_tangential;
            let d = gc.point - c;
            let d_plane = d - axis * d.dot(&axis);
            // Moment of the tangential force about the axis; a force that
            // resists the spin gives a moment against it.
            let m_axis = d.cross(&ft_w).dot(&axis);
            t16 += -spin_sign * m_axis;
            let theta = fwd.dot(&d_plane).atan2(-d_plane.z);
            let k = ((theta + std::f64::consts::FRAC_PI_2) / std::f64::consts::PI * n as f64).floor();
            if let Some(st) = st.as_deref_mut() {
                if k >= 0.0 && (k as usize) < n {
                    let k = k as usize;
                    st.normal[k] += fn_w.norm();
                    let lever = d_plane.norm().max(1e-12);
                    st.shear[k] += -spin_sign * m_axis / lever;
                }
            }
        }
        if let Some(st) = st {
            st.steps += 1;
        }
        t16
    }

    /// Entry and exit angles (from the bottom, forward and backward) of the
    /// wheel's contacts carrying more than 2 % of the largest contact force.
    pub(super) fn patch_angles(&self, k: usize) -> (f64, f64, usize) {
        let wb = self.wheel_k(k);
        let (c, axis, fwd) = (wb.centre, wb.axis(), wb.forward());
        let id = self.wheels[k];
        let cs: Vec<_> = self.world.geometry_contacts().iter().filter(|g| g.geometry as usize == id).collect();
        let fmax = cs.iter().map(|g| g.f_normal.norm()).fold(0.0, f64::max);
        let (mut entry, mut exit) = (0.0f64, 0.0f64);
        for g in &cs {
            if g.f_normal.norm() < 0.02 * fmax {
                continue;
            }
            let d = g.point - c;
            let d = d - axis * d.dot(&axis);
            let theta = fwd.dot(&d).atan2(-d.z);
            entry = entry.max(theta);
            exit = exit.max(-theta);
        }
        (entry, exit, cs.len())
    }

    pub(super) fn check(&self, k: usize, o: &Outputs, non_finite: bool, guard_peak: f64) -> Result<(), SceneError> {
        let which = if self.wheels.len() > 1 { format!("wheel {k}: ") } else { String::new() };
        let finite = o.force.iter().chain(o.moment.iter()).all(|x| x.is_finite())
            && [o.sinkage, o.gross_traction, o.gross_traction_eq16, o.kinetic_energy, o.z]
                .iter()
                .all(|x| x.is_finite());
        if non_finite || !finite {
            return Err(SceneError {
                message: "the DEM went unstable: non-finite positions or forces. Remedy: a smaller dem.dt_fraction (e.g. half), then restore an earlier FMU state or reset".into(),
                fatal: true,
            });
        }
        if o.max_overlap_ratio > self.cfg.max_overlap_ratio {
            let (c, ratio) = (&self.cfg, o.max_overlap_ratio);
            let message = overlap_message(ratio, c.max_overlap_ratio, c.dt_fraction, c.load, c.position_mode);
            return Err(SceneError { message, fatal: true });
        }
        let m_bed: f64 = self.tags.iter().map(|&t| self.world.body_template(t).mass).sum();
        if o.kinetic_energy > m_bed * G * self.radius * 10.0 {
            return Err(SceneError {
                message: format!(
                    "the DEM went unstable: the soil's kinetic energy {:.3e} J exceeds ten times its weight times the wheel radius. Remedy: a smaller dem.dt_fraction",
                    o.kinetic_energy
                ),
                fatal: true,
            });
        }
        let (limit, mode) =
            if self.cfg.position_mode { (FORCE_LIMIT_POSITION, "position") } else { (FORCE_LIMIT_LOAD, "load") };
        if guard_peak > limit * self.cfg.load {
            return Err(SceneError {
                message: format!(
                    "{which}the DEM went unstable: the wheel force, averaged over {FORCE_GUARD_TAU} s, reached {guard_peak:.0} N, more than \
                     {limit} x wheel.load = {:.0} N in vertical_mode = {mode}: the wheel-soil contact blew up. Remedy: a smaller \
                     dem.dt_fraction, a wider wheel.width or a smaller dem.particle_radius{}; then restore an earlier FMU state or reset",
                    limit * self.cfg.load,
                    if self.cfg.position_mode { ", or a z input that does not drive the wheel deep into the soil" } else { "" }
                ),
                fatal: true,
            });
        }
        Ok(())
    }

    /// The moving patch: the wheel's footprint must lie in live tiles (it
    /// always does unless a state jumps further than the patch in one step).
    pub(super) fn check_in_patch(&self, k: usize) -> Result<(), SceneError> {
        let wb = self.wheel_k(k);
        let patch = self.patch.as_ref().expect("a patch");
        if patch.covers(wb.footprint()) {
            return Ok(());
        }
        Err(SceneError {
            message: format!(
                "wheel {k} at ({:.3}, {:.3}) m left the live soil of the moving patch (dem.patch_size = {} m around each wheel): it moved \
                 further within one communication step than the patch follows. Remedy: a shorter communication step or a larger \
                 dem.patch_size",
                wb.centre.x, wb.centre.y, patch.size
            ),
            fatal: false,
        })
    }

    /// The wheel-state interface: the whole mesh must stay 1 cm inside the bin's walls.
    pub(super) fn check_in_bin(&self, k: usize) -> Result<(), SceneError> {
        let wb = self.wheel_k(k);
        let which = if self.wheels.len() > 1 { format!("wheel {k} ") } else { String::new() };
        let [x0, x1, y0, y1] = wb.footprint();
        let (l, w) = (self.bin.length, self.bin.width);
        let m = 0.01;
        if x0 < m || x1 > l - m || y0 < -w / 2.0 + m || y1 > w / 2.0 - m {
            return Err(SceneError {
                message: format!(
                    "the {which}wheel left the soil bin: at centre ({:.3}, {:.3}) m, heading {:.1} deg, it spans x {x0:.3} .. {x1:.3} m and y \
                     {y0:.3} .. {y1:.3} m, while the bin (world frame, fixed) spans x {m} .. {:.3} m and y {:.3} .. {:.3} m (dem.bed_length \
                     x dem.bed_width, 1 cm kept from the walls). Remedy: a path inside the bin (wheel_state.pos), a longer dem.bed_length or \
                     a wider dem.bed_width, a shorter run, dem.patch = true (the soil travels with the wheel), or soil_model = \
                     bekker_janosi (1), which has no bin",
                    wb.centre.x,
                    wb.centre.y,
                    wb.heading.to_degrees(),
                    l - m,
                    -w / 2.0 + m,
                    w / 2.0 - m
                ),
                fatal: false,
            });
        }
        Ok(())
    }

    /// The slip interface: the wheel travels along x and stops at the bin's ends.
    pub(super) fn check_bin_ends(&self) -> Result<(), SceneError> {
        let wb = self.wheel();
        let (r, l, x0) = (self.radius, self.bin.length, self.cfg.x0);
        if wb.centre.x + r > l - 0.01 {
            return Err(SceneError {
                message: format!(
                    "the wheel reached the end of the {l} m bin at x = {:.3} m: from its start at x = {x0:.3} m it can travel {:.3} m forward. \
                     Remedy: a longer dem.bed_length, a smaller dem.wheel_x0 (at least {:.3} m), a shorter run, or \
                     dem.patch = true (the soil travels with the wheel)",
                    wb.centre.x,
                    l - 0.01 - r - x0,
                    r + 0.01
                ),
                fatal: false,
            });
        }
        if wb.centre.x - r < 0.01 {
            return Err(SceneError {
                message: format!(
                    "the wheel reached the start of the {l} m bin at x = {:.3} m travelling backward at {:.3} m/s: from its start at \
                     x = {x0:.3} m it can travel {:.3} m backward. Remedy: a larger dem.wheel_x0 (at most {:.3} m; 0 = automatic places a \
                     wheel that starts reversing at the far end), a longer dem.bed_length, or a shorter run",
                    wb.centre.x,
                    wb.velocity.x,
                    x0 - 0.01 - r,
                    l - 0.01 - r
                ),
                fatal: false,
            });
        }
        Ok(())
    }

    /// Bytes of the whole scene (configuration, material, templates and
    /// state), so [`WheelScene::from_bytes`] continues it bitwise anywhere.
    pub fn save(&self) -> Vec<u8> {
        let full = Full {
            cfg: self.cfg.clone(),
            material: self.material.clone(),
            templates: self.templates.clone(),
            bin: self.bin,
            tags: self.tags.clone(),
            world: self.world.save_bytes(),
            st: self.st.clone(),
            patch: self.patch.clone(),
        };
        bincode::serialize(&full).expect("scene state serialises")
    }

    /// A scene from [`WheelScene::save`].
    pub fn from_bytes(b: &[u8]) -> Result<WheelScene, String> {
        let full: Full = bincode::deserialize(b).map_err(|e| format!("scene state is corrupt: {e}"))?;
        if full.st.stress.normal.len() != full.cfg.stress_bins {
            return Err("scene state is corrupt: stress bins do not match its configuration".into());
        }
        // An empty bed with the same geometry, then the world's state over it.
        let mut cfg = full.cfg.clone();
        let (zone, depth, behind) = (cfg.active_zone, cfg.active_depth, cfg.active_behind);
        cfg.active_zone = f64::INFINITY;
        cfg.active_depth = f64::INFINITY;
        cfg.active_behind = f64::INFINITY;
        let mut s = WheelScene::build(cfg, full.material, full.templates, &[], full.bin, false)?;
        s.cfg.active_zone = zone;
        s.cfg.active_depth = depth;
        s.cfg.active_behind = behind;
        s.world.restore_bytes(&full.world)?;
        let st = &full.st;
        let nw = s.wheels.len();
        if st.zone.len() != nw
            || st.guards.len() != nw
            || st.last.len() != nw
            || full.patch.is_some() != s.patch.is_some()
        {
            return Err("scene state is corrupt: its wheels or patch do not match its configuration".into());
        }
        let finite =
            [st.t, st.carry, st.vz, st.free].iter().chain(st.guards.iter().map(|g| &g.mean)).all(|x| x.is_finite())
                && st.carry >= 0.0;
        if !finite || s.world.stability().non_finite {
            return Err("scene state is corrupt: non-finite time, wheel speeds or particle state".into());
        }
        s.tags = full.tags;
        s.st = full.st;
        if let Some(p) = full.patch {
            s.pinned = vec![false; s.world.particles().n_bodies()];
            for t in p.ring_tags() {
                if t as usize >= s.pinned.len() {
                    return Err("scene state is corrupt: a patch tile names a body the world does not hold".into());
                }
                s.pinned[t as usize] = true;
            }
            s.patch = Some(p);
        }
        Ok(s)
    }
}

/// Serialised form of a scene.
#[derive(Serialize, Deserialize)]
struct Full {
    cfg: SceneConfig,
    material: Material,
    templates: Vec<ClumpTemplate>,
    bin: Bin,
    tags: Vec<u32>,
    world: Vec<u8>,
    st: SceneState,
    patch: Option<Patch>,
}
