//! Angle of repose by two independent protocols, selected by
//! [`ReposeSpec::protocol`].
//!
//! **Lifted cylinder** ([`Protocol::Cylinder`], `cylinder.rs`): an open
//! vertical cylinder standing on a rough floor is filled with particles
//! (jittered lattice, random orientations, as the bed factory), the fill
//! settles, and the cylinder is lifted at a constant speed until its rim
//! clears the heap; the heap then settles. The angle is read off the heap's
//! profile in rings about the axis ([`fit::heap_angle`]).
//!
//! **Draw-down box** ([`Protocol::DrawDown`], `drawdown.rs`): a box, periodic
//! across (no side-wall friction), is filled and settles; its front wall (a
//! gate) is then removed at once, the fill flows out over the floor's edge
//! (the lip) and falls away, and the slope left standing between the back
//! wall and the lip is measured ([`fit::box_slope_angle`]). No heap is built
//! up by flow onto a base: the angle is that of a slope left by draining, so
//! it does not share the cylinder's lift speed nor its toe.
//!
//! In both, the floor is a plane covered by one layer of frozen particles of
//! the same template lying flat in random directions (a heap on the material
//! itself, as a rough base plate glued with the material makes it in the
//! laboratory): on the bare plane the heap's toe slides out and the angle
//! measures the wall friction instead. Walls use the material's
//! particle–geometry coefficients. The bulk density is that of the settled
//! fill before release, by centre counting in a box one particle length in
//! from the walls, the base layer and the fill's surface.
//!
//! Defaults ([`ReposeSpec::standard`]): cylinder 0.3 m across (about 16
//! sphere diameters of the default template), filled to about 0.3 m, lifted
//! at 0.1 m/s, base layer out to three cylinder radii; box 0.25 m long and
//! 0.12 m across, filled to 0.3 m (deeper than long, so a slope below 45°
//! reaches the back wall below the fill's top).

mod cylinder;
mod drawdown;
pub mod fit;
mod json;

pub use cylinder::LiftedCylinder;
pub use drawdown::{Gate, Ledge};
pub use fit::SlopeFit;

use super::factory::{bed_body, Rng, SETTLE_SPEED};
use super::size::SizeSpec;
use super::spec::{Shape, TemplateSpec};
use super::BedBody;
use crate::dem::{ClumpTemplate, Material, World};
use nalgebra::{UnitQuaternion, Vector3};
use std::time::Instant;

/// Which test measures the angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Protocol {
    /// A cylinder lifted off a fill on a rough base.
    #[default]
    Cylinder,
    /// A box whose front gate is removed; the slope left standing.
    DrawDown,
}

impl Protocol {
    /// Every protocol.
    pub const ALL: [Protocol; 2] = [Protocol::Cylinder, Protocol::DrawDown];
    /// Its name on the command line and in the JSON output.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Cylinder => "cylinder",
            Protocol::DrawDown => "drawdown",
        }
    }
    /// Parse a name; the error lists the names.
    pub fn parse(s: &str) -> Result<Protocol, String> {
        Protocol::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("repose: protocol = {s:?} is not one of cylinder, drawdown"))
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
    /// Which test.
    pub protocol: Protocol,
    /// Inner diameter of the cylinder [m] (cylinder).
    pub diameter: f64,
    /// Length of the box from the back wall to the gate and lip [m] (draw-down).
    pub box_length: f64,
    /// Width of the box across, its periodic length [m] (draw-down).
    pub box_depth: f64,
    /// Height of the settled fill [m] (sizes the number of particles).
    pub fill_height: f64,
    /// Lift speed [m/s] (cylinder).
    pub lift_speed: f64,
    /// Seed of the fill.
    pub seed: u64,
    /// Size distribution of the fill ([`crate::bed::size`]); the base layer
    /// is of the median template.
    pub size: SizeSpec,
    /// Time step as a fraction of the Rayleigh step.
    pub dt_fraction: f64,
}

impl ReposeSpec {
    /// The test as run for the bed's figures, for `material` (cylinder).
    pub fn standard(material: &str) -> Self {
        ReposeSpec {
            material: material.into(),
            template: TemplateSpec::default(),
            shape: Shape::Line,
            protocol: Protocol::Cylinder,
            diameter: 0.3,
            box_length: 0.25,
            box_depth: 0.12,
            fill_height: 0.3,
            lift_speed: 0.1,
            seed: 1,
            size: SizeSpec::mono(),
            dt_fraction: crate::dem::DT_FRACTION_DEFAULT,
        }
    }

    /// Check the fields; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.template.validate_shaped(self.shape).map_err(|e| format!("repose: {e}"))?;
        self.size.validate().map_err(|e| format!("repose: {e}"))?;
        for (f, v) in [
            ("diameter", self.diameter),
            ("box_length", self.box_length),
            ("box_depth", self.box_depth),
            ("fill_height", self.fill_height),
            ("lift_speed", self.lift_speed),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("repose: {f} = {v} must be positive and finite"));
            }
        }
        let d = 2.0 * self.template.radius;
        match self.protocol {
            Protocol::Cylinder if self.diameter < 3.0 * d => {
                return Err(format!("repose: diameter = {} m must be at least 3 sphere diameters", self.diameter));
            }
            Protocol::DrawDown if self.box_length < 6.0 * d => {
                return Err(format!("repose: box_length = {} m must be at least 6 sphere diameters", self.box_length));
            }
            // The periodic axis must hold three neighbour cut-offs (world check).
            Protocol::DrawDown if self.box_depth < 5.0 * d => {
                return Err(format!("repose: box_depth = {} m must be at least 5 sphere diameters", self.box_depth));
            }
            _ => {}
        }
        crate::dem::check_dt_fraction("repose: dt_fraction", self.dt_fraction)?;
        Ok(())
    }
}

/// Result of the test.
#[derive(Debug, Clone, PartialEq)]
pub struct ReposeResult {
    /// The protocol that measured it.
    pub protocol: Protocol,
    /// Angle of repose [degrees].
    pub angle_deg: f64,
    /// Bulk density of the settled fill before release [kg/m³].
    pub bulk_density: f64,
    /// Particles in the heap or slope (the frozen base not counted).
    pub particles: usize,
    /// Particles filled in before release.
    pub filled: usize,
    /// The fit: profile, points used, height above the base layer, extent
    /// (heap radius; box length).
    pub fit: SlopeFit,
    /// Simulated time [s].
    pub simulated: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Final bodies of the heap, base left out (for VTK output).
    pub bodies: Vec<BedBody>,
    /// The template.
    pub templates: Vec<ClumpTemplate>,
}

impl ReposeResult {
    /// One JSON object with the inputs and figures (no bodies).
    pub fn to_json(&self, spec: &ReposeSpec) -> String {
        json::result(self, spec)
    }
}

/// The fill's bodies after `n_base`: each given a size class from the class
/// stream of `seed` (nothing changes for one class).
fn assign_fill(bodies: &mut [BedBody], n_base: usize, classes: usize, seed: u64) {
    super::size::assign_classes(&mut bodies[n_base..], classes, seed);
}

/// Step until the mean kinetic energy per active particle stays below that of
/// one moving at [`SETTLE_SPEED`], not before `t_min`, at most `t_cap`.
fn settle(w: &mut World, t_min: f64, t_cap: f64, stage: &str, progress: &mut dyn FnMut(&str, f64)) {
    let mass = w.body_template(0).mass;
    let threshold = 0.5 * mass * SETTLE_SPEED * SETTLE_SPEED;
    let chunk = ((0.005 / w.dt()).ceil() as usize).max(1);
    let t0 = w.time();
    let mut quiet = 0;
    loop {
        w.step_n(chunk);
        let n = w.particles().body_active.iter().filter(|a| **a).count().max(1);
        let t = w.time() - t0;
        let ke = w.kinetic_energy() / n as f64;
        quiet = if ke < threshold && t >= t_min { quiet + 1 } else { 0 };
        progress(&format!("{stage}: t = {t:.2} s, KE/particle = {ke:.2e} J"), (t / t_cap).min(1.0));
        if quiet >= 2 || t >= t_cap {
            return;
        }
    }
}

/// The base: one layer of particles of template `index` lying flat (axis horizontal, random
/// direction) at the lattice sites (x0 + i h, y0 + j h) for i in `is`, j in
/// `js` for which `inside(x, y)`, resting on the plane z = 0 (centre at one
/// sphere radius `r`); to be frozen.
#[allow(clippy::too_many_arguments)]
fn base_layer(
    (tpl, index): (&ClumpTemplate, u32),
    r: f64,
    h: f64,
    (x0, y0): (f64, f64),
    is: std::ops::RangeInclusive<i64>,
    js: std::ops::RangeInclusive<i64>,
    inside: impl Fn(f64, f64) -> bool,
    rng: &mut Rng,
) -> Vec<BedBody> {
    let axis = if tpl.offsets.len() > 1 { (tpl.offsets[1] - tpl.offsets[0]).normalize() } else { Vector3::x() };
    let mut out = Vec::new();
    for j in js {
        for i in is.clone() {
            let (x, y) = (x0 + i as f64 * h, y0 + j as f64 * h);
            if !inside(x, y) {
                continue;
            }
            let psi = std::f64::consts::TAU * rng.uniform();
            let dir = Vector3::new(psi.cos(), psi.sin(), 0.0);
            let q = UnitQuaternion::rotation_between(&axis, &dir)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
            out.push(bed_body(index, Vector3::new(x, y, r), &q));
        }
    }
    out
}

/// Fill: layers of the lattice `sites` (jittered within the lattice gap,
/// random orientations) from `z0` up, `h` apart, until `want` particles.
fn fill(sites: &[(f64, f64)], z0: f64, h: f64, gap: f64, want: usize, rng: &mut Rng) -> Vec<BedBody> {
    let mut out = Vec::with_capacity(want + sites.len());
    let mut k = 0;
    while out.len() < want {
        for &(x, y) in sites {
            let mut p = Vector3::new(x, y, z0 + 0.5 * h + k as f64 * h);
            for a in 0..3 {
                p[a] += 0.45 * gap * (2.0 * rng.uniform() - 1.0);
            }
            out.push(bed_body(0, p, &rng.rotation()));
        }
        k += 1;
    }
    out
}

/// Bulk density [kg/m³] of the bodies in a horizontal box `(lo, hi)` in x and
/// y, from one particle length `len` above `base` to one below the fill's
/// surface (the median of the column tops over the box, columns `len` wide).
fn bulk_density(
    bodies: &[BedBody],
    tpl: &[ClumpTemplate],
    (lo, hi): ((f64, f64), (f64, f64)),
    base: f64,
    len: f64,
    density: f64,
) -> f64 {
    let (nx, ny) = (((hi.0 - lo.0) / len).ceil() as usize, ((hi.1 - lo.1) / len).ceil() as usize);
    let mut tops = vec![f64::NEG_INFINITY; nx.max(1) * ny.max(1)];
    for b in bodies {
        for (c, r) in b.spheres(tpl) {
            if c.x >= lo.0 && c.x < hi.0 && c.y >= lo.1 && c.y < hi.1 {
                let (i, j) = (((c.x - lo.0) / len) as usize, ((c.y - lo.1) / len) as usize);
                let k = j.min(ny - 1) * nx + i.min(nx - 1);
                tops[k] = tops[k].max(c.z + r);
            }
        }
    }
    let mut t: Vec<f64> = tops.into_iter().filter(|t| t.is_finite()).collect();
    if t.is_empty() {
        return f64::NAN;
    }
    t.sort_by(f64::total_cmp);
    let surface = t[t.len() / 2];
    let (zlo, zhi) = (base + len, surface - len);
    if !(zhi > zlo) {
        return f64::NAN;
    }
    let phi =
        super::measure::solid_fraction(bodies, tpl, &Vector3::new(lo.0, lo.1, zlo), &Vector3::new(hi.0, hi.1, zhi));
    phi * density
}

/// Run the test; `progress` gets messages and a 0–1 fraction per stage.
pub fn run(spec: &ReposeSpec, progress: &mut dyn FnMut(&str, f64)) -> Result<ReposeResult, String> {
    let t_wall = Instant::now();
    spec.validate()?;
    let mat = Material::resolve(&spec.material).map_err(|e| format!("repose: material = {:?}: {e}", spec.material))?;
    let templates = spec.size.templates(&spec.template, spec.shape, mat.density)?;
    let mut r = match spec.protocol {
        Protocol::Cylinder => cylinder::run(spec, mat, templates, progress)?,
        Protocol::DrawDown => drawdown::run(spec, mat, templates, progress)?,
    };
    r.seconds = t_wall.elapsed().as_secs_f64();
    Ok(r)
}

/// A heap whose profile left fewer than two points to fit has no angle: an
/// error naming the remedy, for a command to return after it printed the
/// figures (`wheelsoil repose` printed "angle of repose = NaN deg" and
/// succeeded). The calibration keeps the NaN (an empty cell of its table).
pub fn require_angle(spec: &ReposeSpec, angle_deg: f64, points: usize) -> Result<(), String> {
    if angle_deg.is_finite() {
        return Ok(());
    }
    let remedy = match spec.protocol {
        Protocol::DrawDown => {
            format!(
                "a longer --box-length (now {} m) or a higher --fill-height (now {} m)",
                spec.box_length, spec.fill_height
            )
        }
        Protocol::Cylinder => {
            format!(
                "a larger --diameter (now {} m) or a higher --fill-height (now {} m)",
                spec.diameter, spec.fill_height
            )
        }
    };
    Err(format!(
        "repose: the heap left {points} profile point(s) to fit, and the angle needs at least 2: the heap is too small \
         for its particles. Remedy: {remedy}, or smaller particles (--radius)"
    ))
}

#[cfg(test)]
mod require_angle_tests {
    use super::{require_angle, Protocol, ReposeSpec};

    #[test]
    fn repose_without_an_angle_is_an_error_naming_the_remedy() {
        // It printed "angle of repose = NaN deg (1 profile points fitted)" and succeeded.
        let mut spec = ReposeSpec::standard("1311");
        spec.protocol = Protocol::DrawDown;
        let e = require_angle(&spec, f64::NAN, 1).unwrap_err();
        assert!(e.contains("1 profile point") && e.contains("--box-length"), "{e}");
        spec.protocol = Protocol::Cylinder;
        let e = require_angle(&spec, f64::NAN, 0).unwrap_err();
        assert!(e.contains("--diameter"), "{e}");
        assert!(require_angle(&spec, 31.5, 6).is_ok());
    }
}
