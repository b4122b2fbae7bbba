//! The draw-down box protocol (module docs of `bed::repose`): a box periodic
//! across y, back wall at x = 0, a gate at x = `box_length` over the floor's
//! edge (the lip); the gate is removed at once and the slope left standing is
//! measured. What flows out falls onto a catch floor one fill height below,
//! far enough that its pile never reaches the lip.

use super::super::factory::{bodies_of, LATTICE_GAP};
use super::{assign_fill, base_layer, bulk_density, fill, fit, settle, Protocol, ReposeResult, ReposeSpec};
use crate::bed::factory::Rng;
use crate::dem::neighbor::Domain;
use crate::dem::{BodyMotion, ClumpTemplate, GeometryBody, Material, PlaneWall, World, WorldConfig};
use crate::geom::SurfaceContact;
use nalgebra::Vector3;

/// The box's floor z = 0, ending at the lip x = `lip`: only spheres whose
/// centre is short of the lip touch it (past it they fall; the lip's edge is
/// ignored, as the cylinder's rim is).
#[derive(Debug, Clone, PartialEq)]
pub struct Ledge {
    /// Where the floor ends [m].
    pub lip: f64,
}

impl GeometryBody for Ledge {
    fn contacts(&self, c: &Vector3<f64>, r: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        if c.x < self.lip && c.z > -r {
            let overlap = r - c.z;
            if overlap > -margin {
                out.push(SurfaceContact {
                    point: Vector3::new(c.x, c.y, 0.0),
                    normal: Vector3::z(),
                    overlap,
                    feature: 0,
                });
            }
        }
    }
    fn motion(&self) -> BodyMotion {
        BodyMotion::default()
    }
}

/// The box's front wall, the plane x = `x` facing −x, until it is opened.
#[derive(Debug, Clone, PartialEq)]
pub struct Gate {
    /// Position [m].
    pub x: f64,
    /// Removed: no contacts.
    pub open: bool,
}

impl GeometryBody for Gate {
    fn contacts(&self, c: &Vector3<f64>, r: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        let dist = self.x - c.x;
        let overlap = r - dist;
        if !self.open && overlap > -margin && dist > -r {
            out.push(SurfaceContact {
                point: Vector3::new(self.x, c.y, c.z),
                normal: -Vector3::x(),
                overlap,
                feature: 0,
            });
        }
    }
    fn motion(&self) -> BodyMotion {
        BodyMotion { reference: Vector3::new(self.x, 0.0, 0.0), ..Default::default() }
    }
    fn state(&self) -> Vec<f64> {
        vec![self.x, self.open as u8 as f64]
    }
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 2 {
            return Err(format!("gate state has {} numbers, expected 2", s.len()));
        }
        (self.x, self.open) = (s[0], s[1] != 0.0);
        Ok(())
    }
}

/// Run the draw-down test.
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
    let (lip, depth) = (spec.box_length, spec.box_depth);
    let y0 = -0.5 * depth;
    let gap = LATTICE_GAP * r;
    let h = 2.0 * rb + gap;
    let nj = (depth / h).floor() as usize;
    let ni = ((lip - gap) / h).floor() as usize;
    if nj < 3 || ni < 3 {
        return Err(format!("repose: the box ({lip} m by {depth} m) holds fewer than 3 particles along a side"));
    }
    let mut rng = Rng::new(spec.seed);
    let y_first = y0 + 0.5 * h;
    let x_first = 0.5 * gap + 0.5 * h;
    let (ii, jj) = (0..=ni as i64 - 1, 0..=nj as i64 - 1);
    let mut bodies = base_layer((&tpl, base), r, h, (x_first, y_first), ii, jj, |_, _| true, &mut rng);
    let n_base = bodies.len();
    let sites: Vec<(f64, f64)> =
        (0..nj).flat_map(|j| (0..ni).map(move |i| (x_first + i as f64 * h, y_first + j as f64 * h))).collect();
    let want = (lip * depth * spec.fill_height * 0.6 / volume).ceil() as usize;
    bodies.extend(fill(&sites, 2.0 * r + 0.5 * gap, h, gap, want, &mut rng));
    assign_fill(&mut bodies, n_base, templates.len(), spec.seed);
    let top = bodies.iter().map(|b| b.pos[2]).fold(0.0, f64::max) + rb;
    let mut cfg = WorldConfig::new(mat, templates.clone());
    cfg.dt_fraction = spec.dt_fraction;
    cfg.domain = Domain {
        lo: Vector3::new(-lip, y0, -2.0 * spec.fill_height),
        hi: Vector3::new(3.0 * lip, y0 + depth, top + h),
        periodic: [false, true],
    };
    let mut w = World::new(cfg)?;
    w.add_geometry(Box::new(Ledge { lip }));
    w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::x())));
    let gate = w.add_geometry(Box::new(Gate { x: lip, open: false }));
    w.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, -spec.fill_height), Vector3::z())));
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
    let settled = bodies_of(&w).split_off(n_base);
    let bulk = bulk_density(&settled, &templates, ((len, y0), (lip - len, y0 + depth)), 2.0 * r, len, density);
    w.geometry_as::<Gate>(gate).expect("gate").open = true;
    // At least the time to fall to the catch floor and for the slope to form.
    let t_fall = (2.0 * (spec.fill_height + top) / 9.81).sqrt();
    settle(&mut w, 2.0 * t_fall, 6.0, "draw-down", progress);
    if w.stability().non_finite {
        return Err("repose: the simulation diverged; lower dt_fraction".into());
    }
    let simulated = w.time();
    let bodies: Vec<_> =
        bodies_of(&w).split_off(n_base).into_iter().filter(|b| b.pos[0] < lip && b.pos[2] > 0.0).collect();
    let fit = fit::box_slope_angle(&bodies, &templates, lip, (y0, depth), 2.0 * r, 2.0 * r, len);
    Ok(ReposeResult {
        protocol: Protocol::DrawDown,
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
