//! The lifted-cylinder protocol (module docs of `bed::repose`).

use super::super::factory::{bodies_of, LATTICE_GAP};
use super::{assign_fill, base_layer, bulk_density, fill, fit, settle, Protocol, ReposeResult, ReposeSpec};
use crate::bed::factory::Rng;
use crate::dem::{BodyMotion, ClumpTemplate, GeometryBody, Material, PlaneWall, World, WorldConfig};
use crate::geom::SurfaceContact;
use nalgebra::Vector3;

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

/// Run the lifted-cylinder test.
pub(super) fn run(
    spec: &ReposeSpec,
    mat: Material,
    templates: Vec<ClumpTemplate>,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<ReposeResult, String> {
    let density = mat.density;
    let r = spec.template.radius;
    let base = spec.size.median_class();
    let tpl = templates[base as usize].clone();
    // Spacing of the largest class, count of the mean volume (one class: the template's own).
    let (rb, volume) = crate::bed::size::lattice_figures(&templates);
    let rc = 0.5 * spec.diameter;
    let gap = LATTICE_GAP * r;
    let h = 2.0 * rb + gap;
    // Fill: lattice sites inside the cylinder, layer by layer, until the
    // particles would make `fill_height` at solid fraction 0.6.
    let want = (std::f64::consts::PI * rc * rc * spec.fill_height * 0.6 / volume).ceil() as usize;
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
    // Base out to three cylinder radii, on a square grid through the axis.
    let r_base = 3.0 * rc;
    let nb = (r_base / h).ceil() as i64;
    let inside = |x: f64, y: f64| (x * x + y * y).sqrt() <= r_base;
    let mut bodies = base_layer((&tpl, base), r, h, (0.0, 0.0), -nb..=nb, -nb..=nb, inside, &mut rng);
    let n_base = bodies.len();
    bodies.extend(fill(&sites, 2.0 * r + 0.5 * gap, h, gap, want, &mut rng));
    assign_fill(&mut bodies, n_base, templates.len(), spec.seed);
    let top = bodies.iter().map(|b| b.pos[2]).fold(0.0, f64::max) + rb;
    let mut cfg = WorldConfig::new(mat, templates.clone());
    cfg.dt_fraction = spec.dt_fraction;
    let mut w = World::new(cfg)?;
    w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::z())));
    let cyl = w.add_geometry(Box::new(LiftedCylinder { radius: rc, bottom: 0.0, height: top + h, speed: 0.0 }));
    for (k, b) in bodies.iter().enumerate() {
        let tag = w.add_body(b.template as usize, b.position(), Vector3::zeros(), b.rotation(), Vector3::zeros())?;
        if k < n_base {
            w.set_active(tag, false);
        }
    }
    let filled = bodies.len() - n_base;
    progress(&format!("fill: {filled} particles on a base of {n_base}"), 0.0);
    settle(&mut w, (2.0 * top / 9.81).sqrt(), 3.0, "fill", progress);
    let len = 2.0 * rb;
    // The square inscribed in the cylinder, one particle length in from it.
    let half = rc / std::f64::consts::SQRT_2 - len;
    let settled = bodies_of(&w).split_off(n_base);
    let bulk = bulk_density(&settled, &templates, ((-half, -half), (half, half)), 2.0 * r, len, density);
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
    let bodies = bodies_of(&w).split_off(n_base);
    let fit = fit::heap_angle(&bodies, &templates, 2.0 * r, 2.0 * r, len);
    Ok(ReposeResult {
        protocol: Protocol::Cylinder,
        angle_deg: fit.angle_deg,
        bulk_density: bulk,
        particles: bodies.len(),
        filled,
        fit,
        simulated,
        seconds: 0.0,
        bodies,
        templates,
    })
}
