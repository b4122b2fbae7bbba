//! Angle of repose by the lifted-cylinder test.
//!
//! An open vertical cylinder standing on a rough floor is filled with
//! particles (jittered lattice, random orientations, as the bed factory), the
//! fill settles, and the cylinder is lifted at a constant speed until its rim
//! clears the heap; the heap then settles. The floor is a plane covered by one
//! layer of frozen particles of the same template lying flat in random
//! directions (a heap on the material itself, as a rough base plate glued with
//! the material makes it in the laboratory): on the bare plane the heap's toe
//! slides out and the angle measures the wall friction instead. The cylinder
//! uses the material's particle–geometry coefficients.
//!
//! The angle is read off the heap's profile: column tops (the highest sphere
//! top) in rings of one sphere diameter around the cylinder axis, the median
//! over eight sectors per ring (robust against a single particle perched on
//! the flank), and a least-squares line through the rings whose height lies
//! between 20 % and 80 % of the heap's height above the base layer (leaving
//! out the rounded top and the toe). The angle of repose is atan of minus its
//! slope.
//!
//! Defaults ([`ReposeSpec::standard`]): cylinder 0.3 m across (about 16
//! sphere diameters of the default template), filled to about 0.3 m,
//! lifted at 0.1 m/s, base layer out to three cylinder radii.

use super::factory::{bed_body, Rng, SETTLE_SPEED};
use super::spec::{Shape, TemplateSpec};
use super::BedBody;
use crate::dem::{BodyMotion, ClumpTemplate, GeometryBody, Material, PlaneWall, World, WorldConfig};
use crate::geom::SurfaceContact;
use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

/// The inner face of an open vertical cylinder about the z axis, from
/// `bottom` to `bottom + height`, moving along z. Only spheres whose centre is
/// inside and between bottom and top touch it (the rim edge is ignored: once a
/// centre is below the rim the particle is free to flow out).
#[derive(Debug, Clone, PartialEq)]
pub struct LiftedCylinder {
    /// Inner radius [m].
    pub radius: f64,
    /// Height of the lower rim [m].
    pub bottom: f64,
    /// Height of the wall [m].
    pub height: f64,
    /// Lift speed [m/s].
    pub speed: f64,
}

impl GeometryBody for LiftedCylinder {
    fn contacts(&self, c: &Vector3<f64>, r: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        if c.z < self.bottom || c.z > self.bottom + self.height {
            return;
        }
        let rho = (c.x * c.x + c.y * c.y).sqrt();
        if !(rho > 0.0) || rho >= self.radius {
            return;
        }
        let overlap = rho + r - self.radius;
        if overlap > -margin {
            let u = Vector3::new(c.x / rho, c.y / rho, 0.0);
            out.push(SurfaceContact {
                point: Vector3::new(u.x * self.radius, u.y * self.radius, c.z),
                normal: -u,
                overlap,
                feature: 0,
            });
        }
    }
    fn motion(&self) -> BodyMotion {
        BodyMotion {
            reference: Vector3::new(0.0, 0.0, self.bottom),
            velocity: Vector3::new(0.0, 0.0, self.speed),
            angular_velocity: Vector3::zeros(),
        }
    }
    fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let r = self.radius;
        Some((Vector3::new(-r, -r, self.bottom), Vector3::new(r, r, self.bottom + self.height)))
    }
    fn advance(&mut self, dt: f64) {
        self.bottom += self.speed * dt;
    }
    fn state(&self) -> Vec<f64> {
        vec![self.radius, self.bottom, self.height, self.speed]
    }
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 4 {
            return Err(format!("cylinder state has {} numbers, expected 4", s.len()));
        }
        (self.radius, self.bottom, self.height, self.speed) = (s[0], s[1], s[2], s[3]);
        Ok(())
    }
}

/// Inputs of the test.
#[derive(Debug, Clone, PartialEq)]
pub struct ReposeSpec {
    /// Material (`MaterialFile::resolve` spec).
    pub material: String,
    /// Particle template.
    pub template: TemplateSpec,
    /// Arrangement of the template's spheres.
    pub shape: Shape,
    /// Inner diameter of the cylinder [m].
    pub diameter: f64,
    /// Height of the settled fill [m] (sizes the number of particles).
    pub fill_height: f64,
    /// Lift speed [m/s].
    pub lift_speed: f64,
    /// Seed of the fill.
    pub seed: u64,
    /// Time step as a fraction of the Rayleigh step.
    pub dt_fraction: f64,
}

impl ReposeSpec {
    /// The test as run for the bed's figures, for `material`.
    pub fn standard(material: &str) -> Self {
        ReposeSpec {
            material: material.into(),
            template: TemplateSpec::default(),
            shape: Shape::Line,
            diameter: 0.3,
            fill_height: 0.3,
            lift_speed: 0.1,
            seed: 1,
            dt_fraction: crate::dem::DT_FRACTION_DEFAULT,
        }
    }

    /// Check the fields; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.template.validate_shaped(self.shape).map_err(|e| format!("repose: {e}"))?;
        for (f, v) in [("diameter", self.diameter), ("fill_height", self.fill_height), ("lift_speed", self.lift_speed)]
        {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("repose: {f} = {v} must be positive and finite"));
            }
        }
        if self.diameter < 6.0 * self.template.radius {
            return Err(format!("repose: diameter = {} m must be at least 3 sphere diameters", self.diameter));
        }
        crate::dem::check_dt_fraction("repose: dt_fraction", self.dt_fraction)?;
        Ok(())
    }
}

/// Result of the test.
#[derive(Debug, Clone, PartialEq)]
pub struct ReposeResult {
    /// Angle of repose [degrees].
    pub angle_deg: f64,
    /// Particles in the heap (the frozen base not counted).
    pub particles: usize,
    /// Height of the heap above the base layer (highest ring) [m].
    pub heap_height: f64,
    /// Radius of the outermost ring with particles [m].
    pub heap_radius: f64,
    /// Rings used by the fit.
    pub fit_rings: usize,
    /// Heap profile: (ring centre radius, median column top above the base layer) [m].
    pub profile: Vec<(f64, f64)>,
    /// Simulated time [s].
    pub simulated: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Final bodies of the heap, base left out (for VTK output).
    pub bodies: Vec<BedBody>,
    /// The template.
    pub templates: Vec<ClumpTemplate>,
}

fn settle(w: &mut World, t_min: f64, t_cap: f64, stage: &str, progress: &mut dyn FnMut(&str, f64)) {
    let n = w.particles().body_active.iter().filter(|a| **a).count().max(1);
    let mass = w.body_template(0).mass;
    let threshold = 0.5 * mass * SETTLE_SPEED * SETTLE_SPEED;
    let chunk = ((0.005 / w.dt()).ceil() as usize).max(1);
    let t0 = w.time();
    let mut quiet = 0;
    loop {
        w.step_n(chunk);
        let t = w.time() - t0;
        let ke = w.kinetic_energy() / n as f64;
        quiet = if ke < threshold && t >= t_min { quiet + 1 } else { 0 };
        progress(&format!("{stage}: t = {t:.2} s, KE/particle = {ke:.2e} J"), (t / t_cap).min(1.0));
        if quiet >= 2 || t >= t_cap {
            return;
        }
    }
}

/// Run the test; `progress` gets messages and a 0–1 fraction per stage.
pub fn run(spec: &ReposeSpec, progress: &mut dyn FnMut(&str, f64)) -> Result<ReposeResult, String> {
    let t_wall = Instant::now();
    spec.validate()?;
    let mat = Material::resolve(&spec.material).map_err(|e| format!("repose: material = {:?}: {e}", spec.material))?;
    let tpl = spec.template.template_shaped(spec.shape, mat.density)?;
    let r = spec.template.radius;
    let rc = 0.5 * spec.diameter;
    let rb = tpl.bounding_radius;
    let gap = super::factory::LATTICE_GAP * r;
    let h = 2.0 * rb + gap;
    // Fill: lattice sites inside the cylinder, layer by layer, until the
    // particles would make `fill_height` at solid fraction 0.6.
    let want = (std::f64::consts::PI * rc * rc * spec.fill_height * 0.6 / tpl.volume).ceil() as usize;
    let n = (rc / h).ceil() as i64;
    let mut sites = Vec::new();
    for j in -n..=n {
        for i in -n..=n {
            let (x, y) = (i as f64 * h, j as f64 * h);
            if (x * x + y * y).sqrt() + rb + 0.5 * gap <= rc {
                sites.push((x, y));
            }
        }
    }
    if sites.is_empty() {
        return Err("repose: the cylinder holds no particle".into());
    }
    let mut rng = Rng::new(spec.seed);
    // Base: one layer of particles lying flat (axis horizontal, random
    // direction) on a square grid out to three cylinder radii, frozen.
    let axis = if tpl.offsets.len() > 1 { (tpl.offsets[1] - tpl.offsets[0]).normalize() } else { Vector3::x() };
    let r_base = 3.0 * rc;
    let nb = (r_base / h).ceil() as i64;
    let mut bodies = Vec::new();
    for j in -nb..=nb {
        for i in -nb..=nb {
            let (x, y) = (i as f64 * h, j as f64 * h);
            if (x * x + y * y).sqrt() > r_base {
                continue;
            }
            let psi = std::f64::consts::TAU * rng.uniform();
            let dir = Vector3::new(psi.cos(), psi.sin(), 0.0);
            let q = UnitQuaternion::rotation_between(&axis, &dir)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
            bodies.push(bed_body(0, Vector3::new(x, y, r), &q));
        }
    }
    let n_base = bodies.len();
    let z0 = 2.0 * r + 0.5 * gap;
    let mut k = 0;
    while bodies.len() - n_base < want {
        for &(x, y) in &sites {
            let mut p = Vector3::new(x, y, z0 + 0.5 * h + k as f64 * h);
            for a in 0..3 {
                p[a] += 0.45 * gap * (2.0 * rng.uniform() - 1.0);
            }
            bodies.push(bed_body(0, p, &rng.rotation()));
        }
        k += 1;
    }
    let top = bodies.iter().map(|b| b.pos[2]).fold(0.0, f64::max) + rb;
    let mut cfg = WorldConfig::new(mat, vec![tpl.clone()]);
    cfg.dt_fraction = spec.dt_fraction;
    let mut w = World::new(cfg)?;
    w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::z())));
    let cyl = w.add_geometry(Box::new(LiftedCylinder { radius: rc, bottom: 0.0, height: top + h, speed: 0.0 }));
    for (k, b) in bodies.iter().enumerate() {
        let tag = w.add_body(0, b.position(), Vector3::zeros(), b.rotation(), Vector3::zeros())?;
        if k < n_base {
            w.set_active(tag, false);
        }
    }
    progress(&format!("fill: {} particles on a base of {n_base}", bodies.len() - n_base), 0.0);
    settle(&mut w, (2.0 * top / 9.81).sqrt(), 3.0, "fill", progress);
    // Lift until the rim clears the heap.
    let heap_top = (0..w.particles().n_spheres()).map(|s| w.particles().s_pos[s].z + r).fold(0.0, f64::max);
    w.geometry_as::<LiftedCylinder>(cyl).expect("cylinder").speed = spec.lift_speed;
    let lift_time = (heap_top + r) / spec.lift_speed;
    let chunk = ((0.01 / w.dt()).ceil() as usize).max(1);
    let t0 = w.time();
    while w.time() - t0 < lift_time {
        w.step_n(chunk);
        progress(
            &format!("lift: rim at z = {:.3} m", w.geometry_as::<LiftedCylinder>(cyl).unwrap().bottom),
            (w.time() - t0) / lift_time,
        );
    }
    w.geometry_as::<LiftedCylinder>(cyl).unwrap().speed = 0.0;
    settle(&mut w, 0.2, 5.0, "heap", progress);
    if w.stability().non_finite {
        return Err("repose: the simulation diverged; lower dt_fraction".into());
    }
    let simulated = w.time();
    let bodies = super::factory::bodies_of(&w).split_off(n_base);
    let templates = vec![tpl];
    let (angle, profile, fit_rings, heap_height, heap_radius) = heap_angle(&bodies, &templates, 2.0 * r, 2.0 * r);
    Ok(ReposeResult {
        angle_deg: angle,
        particles: bodies.len(),
        heap_height,
        heap_radius,
        fit_rings,
        profile,
        simulated,
        seconds: t_wall.elapsed().as_secs_f64(),
        bodies,
        templates,
    })
}

/// Angle [deg], profile, rings fitted, heap height (above `base`) and radius
/// of a heap about the z axis on a base at height `base`, from rings of width `ring`.
pub fn heap_angle(
    bodies: &[BedBody],
    templates: &[ClumpTemplate],
    ring: f64,
    base: f64,
) -> (f64, Vec<(f64, f64)>, usize, f64, f64) {
    const SECTORS: usize = 8;
    let mut tops: Vec<[f64; SECTORS]> = Vec::new();
    for b in bodies {
        for (c, r) in b.spheres(templates) {
            let rho = (c.x * c.x + c.y * c.y).sqrt();
            let i = (rho / ring) as usize;
            let phi = c.y.atan2(c.x) + std::f64::consts::PI;
            let s = ((phi / std::f64::consts::TAU * SECTORS as f64) as usize).min(SECTORS - 1);
            if tops.len() <= i {
                tops.resize(i + 1, [0.0; SECTORS]);
            }
            tops[i][s] = tops[i][s].max(c.z + r - base);
        }
    }
    let profile: Vec<(f64, f64)> = tops
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut v = *t;
            v.sort_by(f64::total_cmp);
            ((i as f64 + 0.5) * ring, 0.5 * (v[SECTORS / 2 - 1] + v[SECTORS / 2]))
        })
        .collect();
    let height = profile.iter().map(|p| p.1).fold(0.0, f64::max);
    let radius = profile.iter().filter(|p| p.1 > 0.0).map(|p| p.0 + 0.5 * ring).fold(0.0, f64::max);
    let pts: Vec<_> = profile.iter().filter(|p| p.1 >= 0.2 * height && p.1 <= 0.8 * height).copied().collect();
    if pts.len() < 2 {
        return (f64::NAN, profile, pts.len(), height, radius);
    }
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    ((-slope).atan().to_degrees(), profile, pts.len(), height, radius)
}
