//! What a bed is made from: the bin, the particle template, the material and
//! the numerics, validated, and the canonical key the cache is indexed by.

use super::size::SizeSpec;
use crate::dem::{ClumpTemplate, Material};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Version of the factory's method. Part of every bed key: bump it whenever a
/// change to the factory (insertion, settle criteria, trimming) or to the
/// contact law would make a different bed from the same spec, so that cached
/// beds are remade. 2: eq. 11's rolling guard acts on each body's sum of couples.
pub const FACTORY_VERSION: u32 = 2;

/// A multi-sphere particle: `spheres` spheres of `radius` with centres on a
/// straight line, neighbouring centres `distance` radii apart; the last
/// sphere may be smaller (`radius_ratio`).
///
/// The same fields describe the other [`Shape`]s (triangle, tetrahedron: edge
/// `distance` radii) through [`TemplateSpec::template_shaped`]. The shape is
/// not a field (yet): [`BedSpec`] and its [`BedSpec::key`] describe line
/// templates only, and a bed of another shape is made with
/// [`crate::bed::make_bed_shaped`] and not cached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TemplateSpec {
    /// Number of spheres, 1 to 4, in a line.
    pub spheres: usize,
    /// Sphere radius [m].
    pub radius: f64,
    /// Centre distance of neighbouring spheres, in sphere radii (0 < d < 2:
    /// the spheres overlap, as the paper's "fixed overlap"); ignored for one sphere.
    pub distance: f64,
    /// Radius of the last sphere over `radius`, in (0, 1] (1: equal spheres,
    /// the paper's choice as far as it says). Non-equal radii are one of the
    /// shape choices the paper leaves open (issue 9): a smaller last sphere
    /// makes a particle of two lobes. Every centre distance stays `distance`
    /// × `radius`; the spheres must overlap and none may lie inside another,
    /// so with a ratio q the distance lies in (1 − q, 1 + q).
    pub radius_ratio: f64,
}

impl Default for TemplateSpec {
    /// The template chosen for the paper's bed: two 9.5 mm spheres at a
    /// centre distance of 0.7 r (solid fraction 0.60, bulk density
    /// 1,980 kg/m³ with material 1311; the measurement is in the module docs
    /// of [`crate::bed`]).
    fn default() -> Self {
        TemplateSpec { spheres: 2, radius: 0.0095, distance: 0.7, radius_ratio: 1.0 }
    }
}

impl TemplateSpec {
    /// Check the fields; the error names the field and value.
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=4).contains(&self.spheres) {
            return Err(format!("template.spheres = {} must be 1 to 4", self.spheres));
        }
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(format!("template.radius = {} must be positive and finite", self.radius));
        }
        let q = self.radius_ratio;
        if !(q > 0.0 && q <= 1.0) {
            return Err(format!(
                "template.radius_ratio = {q} must lie in (0, 1] (the last sphere's radius over radius)"
            ));
        }
        if self.spheres > 1 && !(self.distance > 1.0 - q && self.distance < 1.0 + q) {
            return Err(if q == 1.0 {
                format!("template.distance = {} must lie in (0, 2) sphere radii (overlapping spheres)", self.distance)
            } else {
                format!(
                    "template.distance = {} must lie in ({}, {}) sphere radii with radius_ratio = {q} \
                     (the last sphere overlapping its neighbour, not inside it)",
                    self.distance,
                    1.0 - q,
                    1.0 + q
                )
            });
        }
        Ok(())
    }

    /// Sphere centres along x, centred on the origin.
    pub fn sphere_centres(&self) -> Vec<Vector3<f64>> {
        let n = self.spheres;
        let step = self.distance * self.radius;
        (0..n).map(|k| Vector3::new((k as f64 - 0.5 * (n as f64 - 1.0)) * step, 0.0, 0.0)).collect()
    }

    /// The clump template (mass properties of the union) at solid `density`.
    pub fn template(&self, density: f64) -> Result<ClumpTemplate, String> {
        self.template_shaped(Shape::Line, density)
    }

    /// Check the fields for `shape`: [`TemplateSpec::validate`], and the
    /// sphere count the shape needs (3 for a triangle, 4 for a tetrahedron).
    pub fn validate_shaped(&self, shape: Shape) -> Result<(), String> {
        self.validate()?;
        match shape.spheres() {
            Some(n) if n != self.spheres => {
                Err(format!("template.spheres = {} does not fit shape {} ({n} spheres)", self.spheres, shape.name()))
            }
            _ => Ok(()),
        }
    }

    /// Sphere centres of the template in `shape`, centred on the origin:
    /// [`Shape::Line`] along x as [`TemplateSpec::sphere_centres`];
    /// [`Shape::Triangle`] an equilateral triangle in the xy plane and
    /// [`Shape::Tetrahedron`] a regular tetrahedron, each with edge
    /// `distance` × `radius`.
    pub fn centres_shaped(&self, shape: Shape) -> Vec<Vector3<f64>> {
        let a = self.distance * self.radius;
        match shape {
            Shape::Line => self.sphere_centres(),
            Shape::Triangle => {
                let rc = a / 3f64.sqrt();
                (0..3)
                    .map(|k| {
                        let phi = std::f64::consts::FRAC_PI_2 + k as f64 * 2.0 * std::f64::consts::PI / 3.0;
                        Vector3::new(rc * phi.cos(), rc * phi.sin(), 0.0)
                    })
                    .collect()
            }
            Shape::Tetrahedron => {
                // Alternate corners of a cube of side a/√2: edge a.
                let h = a / (2.0 * 2f64.sqrt());
                [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]]
                    .iter()
                    .map(|s| Vector3::new(s[0] * h, s[1] * h, s[2] * h))
                    .collect()
            }
        }
    }

    /// Radii of the spheres, in the order of [`TemplateSpec::centres_shaped`]:
    /// `radius`, and the last one `radius_ratio` × `radius`.
    pub fn radii(&self, n: usize) -> Vec<f64> {
        (0..n).map(|k| if k + 1 == n && n > 1 { self.radius * self.radius_ratio } else { self.radius }).collect()
    }

    /// Largest extent of a particle in `shape`: the largest over sphere pairs
    /// of their centre distance plus both radii, and at least one diameter [m].
    pub fn extent_shaped(&self, shape: Shape) -> f64 {
        let c = self.centres_shaped(shape);
        let r = self.radii(c.len());
        let mut e: f64 = 2.0 * self.radius;
        for i in 0..c.len() {
            for j in i + 1..c.len() {
                e = e.max((c[i] - c[j]).norm() + r[i] + r[j]);
            }
        }
        e
    }

    /// The clump template of `shape` (mass properties of the union) at solid `density`.
    pub fn template_shaped(&self, shape: Shape, density: f64) -> Result<ClumpTemplate, String> {
        self.validate_shaped(shape)?;
        let c = self.centres_shaped(shape);
        let r = self.radii(c.len());
        let s: Vec<_> = c.into_iter().zip(r).collect();
        ClumpTemplate::new(&s, density)
    }

    /// The template of `shape` (its sphere count, this radius and radius
    /// ratio) whose union volume equals `volume` [m³], found by bisection of
    /// the centre distance in its valid range (the union volume grows with
    /// it). The error says when `volume` lies outside the range the shape
    /// reaches.
    pub fn with_volume(&self, shape: Shape, volume: f64) -> Result<TemplateSpec, String> {
        let spheres = shape.spheres().unwrap_or(self.spheres);
        let at = |d: f64| TemplateSpec { spheres, distance: d, ..self.clone() };
        let vol = |d: f64| -> Result<f64, String> { Ok(at(d).template_shaped(shape, 1.0)?.volume) };
        let q = self.radius_ratio;
        let (mut lo, mut hi) = ((1.0 - q).max(0.0) + 1e-3, 1.0 + q - 1e-3);
        let (vlo, vhi) = (vol(lo)?, vol(hi)?);
        if !(volume > vlo && volume < vhi) {
            return Err(format!(
                "template: union volume {volume:.4e} m3 is out of reach of shape {} with {spheres} spheres \
                 of radius {} m and radius_ratio {} ({vlo:.4e} to {vhi:.4e} m3)",
                shape.name(),
                self.radius,
                self.radius_ratio
            ));
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if vol(mid)? < volume {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(at(0.5 * (lo + hi)))
    }
}

/// How a template's sphere centres are arranged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Shape {
    /// 1 to 4 spheres on a straight line, neighbouring centres `distance`
    /// radii apart (the default template).
    #[default]
    Line,
    /// 3 spheres on the corners of an equilateral triangle of edge
    /// `distance` radii.
    Triangle,
    /// 4 spheres on the corners of a regular tetrahedron of edge `distance`
    /// radii.
    Tetrahedron,
}

impl Shape {
    /// Every shape, in declaration order.
    pub const ALL: [Shape; 3] = [Shape::Line, Shape::Triangle, Shape::Tetrahedron];

    /// The sphere count the shape fixes (None: a line takes 1 to 4).
    pub fn spheres(self) -> Option<usize> {
        match self {
            Shape::Line => None,
            Shape::Triangle => Some(3),
            Shape::Tetrahedron => Some(4),
        }
    }

    /// Lower-case name, as the CLI takes it.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Line => "line",
            Shape::Triangle => "triangle",
            Shape::Tetrahedron => "tetrahedron",
        }
    }

    /// Parse a [`Shape::name`].
    pub fn parse(s: &str) -> Result<Shape, String> {
        Shape::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("shape = {s:?} must be one of line, triangle, tetrahedron"))
    }
}

/// Everything that shapes a bed.
///
/// Frame (docs/conventions.md): x ∈ [0, `length`] along the bin, y ∈ [−`width`/2,
/// `width`/2], floor at z = −`depth`, level surface at z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BedSpec {
    /// Bin length along x [m].
    pub length: f64,
    /// Bin width along y [m].
    pub width: f64,
    /// Soil depth [m]: the floor is at z = −depth.
    pub depth: f64,
    /// Identical blocks along x; one block (length/blocks long) is settled
    /// under periodic boundaries and replicated.
    pub blocks: usize,
    /// Particle template.
    pub template: TemplateSpec,
    /// Material, as `MaterialFile::resolve` takes it ("1311", "1111", a path).
    pub material: String,
    /// Seed of the insertion lattice's jitter and orientations.
    pub seed: u64,
    /// Time step as a fraction of the Rayleigh step, in (0, 1].
    pub dt_fraction: f64,
    /// Side walls at y = ±width/2 (the paper's bin). `false`: the bed is
    /// periodic along y instead (a strip of an infinitely wide bed).
    pub side_walls: bool,
    /// Size distribution of the clump scale about `template` ([`SizeSpec::mono`]:
    /// every particle the template). Part of the key only when not mono, so
    /// the monodisperse beds keep their keys.
    pub size: SizeSpec,
}

impl BedSpec {
    /// The paper's bed (Table 1): 3.015 × 0.48 m, 0.60 m of soil, five blocks
    /// of 0.603 m, material 1311, the default template.
    pub fn paper() -> Self {
        BedSpec {
            length: 3.015,
            width: 0.48,
            depth: 0.60,
            blocks: 5,
            template: TemplateSpec::default(),
            material: "1311".into(),
            seed: 1,
            dt_fraction: crate::dem::DT_FRACTION_DEFAULT,
            side_walls: true,
            size: SizeSpec::mono(),
        }
    }

    /// A CI-sized scene: 0.9 × 0.3 m, 0.12 m deep, three blocks, 15 mm
    /// spheres in the default clump shape (about 670 clumps, 1,340 spheres),
    /// made in seconds.
    pub fn small() -> Self {
        BedSpec {
            length: 0.9,
            width: 0.3,
            depth: 0.12,
            blocks: 3,
            template: TemplateSpec { radius: 0.015, ..TemplateSpec::default() },
            ..BedSpec::paper()
        }
    }

    /// Length of one block [m].
    pub fn block_length(&self) -> f64 {
        self.length / self.blocks as f64
    }

    /// The resolved material.
    pub fn material(&self) -> Result<Material, String> {
        Material::resolve(&self.material).map_err(|e| format!("bed: material = {:?}: {e}", self.material))
    }

    /// Check every field; the error names the field and value.
    pub fn validate(&self) -> Result<(), String> {
        for (f, v) in [("length", self.length), ("width", self.width), ("depth", self.depth)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("bed: {f} = {v} must be positive and finite"));
            }
        }
        if self.blocks == 0 {
            return Err("bed: blocks = 0 must be at least 1".into());
        }
        self.template.validate().map_err(|e| format!("bed: {e}"))?;
        self.size.validate().map_err(|e| format!("bed: {e}"))?;
        crate::dem::check_dt_fraction("bed: dt_fraction", self.dt_fraction)?;
        // A particle's extent: the bin must hold several across every side,
        // and a periodic block must exceed the engine's three cut-off lengths.
        let r = self.template.radius;
        let extent = 2.0 * r + (self.template.spheres as f64 - 1.0) * self.template.distance * r;
        let min_block = (3.0 * 2.4 * r).max(3.0 * extent);
        if self.block_length() < min_block {
            return Err(format!(
                "bed: blocks = {} makes blocks of {:.4} m (length = {} m), shorter than {:.4} m (3 particle lengths); \
                 use fewer blocks or a longer bed",
                self.blocks,
                self.block_length(),
                self.length,
                min_block
            ));
        }
        if self.width < 3.0 * extent {
            return Err(format!(
                "bed: width = {} m must be at least 3 particle lengths ({:.4} m)",
                self.width,
                3.0 * extent
            ));
        }
        if self.depth < 2.0 * extent {
            return Err(format!(
                "bed: depth = {} m must be at least 2 particle lengths ({:.4} m)",
                self.depth,
                2.0 * extent
            ));
        }
        self.material()?;
        Ok(())
    }

    /// Canonical text of every input that shapes the bed: the spec's fields
    /// (floats in shortest round-trip form, so any change shows), the resolved
    /// material's coefficients (so an edited material file invalidates the
    /// cache) and the factory version.
    pub fn key(&self) -> String {
        let t = &self.template;
        let mat = match self.material() {
            Ok(m) => format!(
                "poisson={:?},density={:?},shear_modulus={:?},restitution_pp={:?},friction_pp={:?},\
                 rolling_friction_pp={:?},surface_energy_pp={:?},restitution_pg={:?},friction_pg={:?},\
                 rolling_friction_pg={:?},surface_energy_pg={:?},wall_shear_modulus={:?},wall_poisson={:?}",
                m.poisson,
                m.density,
                m.shear_modulus,
                m.restitution_pp,
                m.friction_pp,
                m.rolling_friction_pp,
                m.surface_energy_pp,
                m.restitution_pg,
                m.friction_pg,
                m.rolling_friction_pg,
                m.surface_energy_pg,
                m.wall_shear_modulus,
                m.wall_poisson
            ),
            Err(e) => format!("unresolved({e})"),
        };
        format!(
            "wheelsoil-bed factory={FACTORY_VERSION}; length={:?}; width={:?}; depth={:?}; blocks={}; \
             template=spheres={},radius={:?},distance={:?}{}; material={:?}{{{mat}}}; seed={}; dt_fraction={:?}; side_walls={}{}",
            self.length,
            self.width,
            self.depth,
            self.blocks,
            t.spheres,
            t.radius,
            t.distance,
            // Only when the spheres differ, so the keys of equal-sphere beds
            // stay what they were.
            if t.radius_ratio == 1.0 { String::new() } else { format!(",radius_ratio={:?}", t.radius_ratio) },
            self.material,
            self.seed,
            self.dt_fraction,
            self.side_walls,
            self.size.key()
        )
    }
}
