//! DEM material: the paper's Table 2 parameters, validated, and the per-pair
//! coefficients (particle–particle and particle–geometry) the contact laws use.

use crate::materials::{self, Section};
use serde::{Deserialize, Serialize};

/// A validated DEM material (one soil material per world; the geometry side of a
/// particle–geometry pair is described by `wall_*`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Name (section of the material file, or free text).
    pub name: String,
    /// Poisson ratio of the particles, in (−1, 0.5).
    pub poisson: f64,
    /// Particle solid density [kg/m³].
    pub density: f64,
    /// Particle shear modulus G [Pa].
    pub shear_modulus: f64,
    /// Particle–particle coefficient of restitution, in (0, 1].
    pub restitution_pp: f64,
    /// Particle–particle static friction coefficient μ_s.
    pub friction_pp: f64,
    /// Particle–particle rolling friction coefficient μ_r (type A, eq. 11).
    pub rolling_friction_pp: f64,
    /// Particle–particle JKR surface energy γ [J/m²] (eqs. 12–13).
    pub surface_energy_pp: f64,
    /// Particle–geometry coefficient of restitution, in (0, 1].
    pub restitution_pg: f64,
    /// Particle–geometry static friction coefficient.
    pub friction_pg: f64,
    /// Particle–geometry rolling friction coefficient.
    pub rolling_friction_pg: f64,
    /// Particle–geometry JKR surface energy [J/m²].
    pub surface_energy_pg: f64,
    /// Shear modulus of the geometry [Pa]; `f64::INFINITY` makes it rigid.
    pub wall_shear_modulus: f64,
    /// Poisson ratio of the geometry.
    pub wall_poisson: f64,
}

impl Material {
    /// A frictionless, perfectly elastic material, a starting point for tests and
    /// for building a material in code: set the fields you need, then
    /// [`Material::validate`].
    pub fn elastic(name: &str, youngs_modulus: f64, poisson: f64, density: f64) -> Self {
        Material {
            name: name.to_string(),
            poisson,
            density,
            shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson)),
            restitution_pp: 1.0,
            friction_pp: 0.0,
            rolling_friction_pp: 0.0,
            surface_energy_pp: 0.0,
            restitution_pg: 1.0,
            friction_pg: 0.0,
            rolling_friction_pg: 0.0,
            surface_energy_pg: 0.0,
            wall_shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson)),
            wall_poisson: poisson,
        }
    }

    /// Build from a material-file section; every DEM key is required except the
    /// optional `wall_shear_modulus` and `wall_poisson` (default: the particle's own).
    pub fn from_section(name: &str, s: &Section) -> Result<Self, String> {
        let g = |k: &str| materials::get(s, name, k);
        let shear_modulus = g("shear_modulus")?;
        let poisson = g("poisson")?;
        let m = Material {
            name: name.to_string(),
            poisson,
            density: g("density")?,
            shear_modulus,
            restitution_pp: g("restitution_pp")?,
            friction_pp: g("friction_pp")?,
            rolling_friction_pp: g("rolling_friction_pp")?,
            surface_energy_pp: g("surface_energy_pp")?,
            restitution_pg: g("restitution_pg")?,
            friction_pg: g("friction_pg")?,
            rolling_friction_pg: g("rolling_friction_pg")?,
            surface_energy_pg: g("surface_energy_pg")?,
            wall_shear_modulus: s.get("wall_shear_modulus").copied().unwrap_or(shear_modulus),
            wall_poisson: s.get("wall_poisson").copied().unwrap_or(poisson),
        };
        m.validate()?;
        Ok(m)
    }

    /// Resolve the FMU's `material` parameter (built-in name or file) and validate.
    pub fn resolve(spec: &str) -> Result<Self, String> {
        let (name, s) = materials::MaterialFile::resolve(spec)?;
        Self::from_section(&name, &s)
    }

    /// Check every field's range; the error names the material, field and value.
    pub fn validate(&self) -> Result<(), String> {
        let bad = |field: &str, v: f64, why: &str| Err(format!("material `{}`: {field} = {v} {why}", self.name));
        let pos = [
            ("shear_modulus", self.shear_modulus),
            ("density", self.density),
            ("wall_shear_modulus", self.wall_shear_modulus),
        ];
        for (f, v) in pos {
            // NaN fails `v > 0`, so it is refused here too.
            if !(v > 0.0) {
                return bad(f, v, "must be positive");
            }
        }
        for (f, v) in [("poisson", self.poisson), ("wall_poisson", self.wall_poisson)] {
            if !(v > -1.0 && v < 0.5) {
                return bad(f, v, "must lie in (-1, 0.5)");
            }
        }
        for (f, v) in [("restitution_pp", self.restitution_pp), ("restitution_pg", self.restitution_pg)] {
            if !(v > 0.0 && v <= 1.0) {
                return bad(f, v, "must lie in (0, 1]");
            }
        }
        let nonneg = [
            ("friction_pp", self.friction_pp),
            ("friction_pg", self.friction_pg),
            ("rolling_friction_pp", self.rolling_friction_pp),
            ("rolling_friction_pg", self.rolling_friction_pg),
            ("surface_energy_pp", self.surface_energy_pp),
            ("surface_energy_pg", self.surface_energy_pg),
        ];
        for (f, v) in nonneg {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(f, v, "must be non-negative and finite");
            }
        }
        Ok(())
    }

    /// Young's modulus of the particles, E = 2G(1 + ν).
    pub fn youngs_modulus(&self) -> f64 {
        2.0 * self.shear_modulus * (1.0 + self.poisson)
    }

    /// Rayleigh time step for a sphere of `radius`:
    /// dt_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766).
    pub fn rayleigh_dt(&self, radius: f64) -> f64 {
        std::f64::consts::PI * radius * (self.density / self.shear_modulus).sqrt() / (0.1631 * self.poisson + 0.8766)
    }

    /// Coefficients of a particle–particle pair (same material on both sides).
    pub fn pair_pp(&self) -> PairCoeffs {
        let e = self.youngs_modulus();
        let e_star = 1.0 / (2.0 * (1.0 - self.poisson * self.poisson) / e);
        let g_star = 1.0 / (2.0 * (2.0 - self.poisson) / self.shear_modulus);
        PairCoeffs::new(
            e_star,
            g_star,
            self.restitution_pp,
            self.friction_pp,
            self.rolling_friction_pp,
            self.surface_energy_pp,
        )
    }

    /// Coefficients of a particle–geometry pair (eq. 3 with the wall's elastic
    /// properties; a rigid wall contributes nothing to 1/E* and 1/G*).
    pub fn pair_pg(&self) -> PairCoeffs {
        let e = self.youngs_modulus();
        let ew = 2.0 * self.wall_shear_modulus * (1.0 + self.wall_poisson);
        let inv_e = (1.0 - self.poisson * self.poisson) / e + (1.0 - self.wall_poisson * self.wall_poisson) / ew;
        let inv_g = (2.0 - self.poisson) / self.shear_modulus + (2.0 - self.wall_poisson) / self.wall_shear_modulus;
        PairCoeffs::new(
            1.0 / inv_e,
            1.0 / inv_g,
            self.restitution_pg,
            self.friction_pg,
            self.rolling_friction_pg,
            self.surface_energy_pg,
        )
    }
}

/// Which optional parts of the contact law are non-zero for a pair type; the
/// force kernels are monomorphised per combination so that absent parts cost
/// nothing in the inner loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LawParts {
    /// Viscous damping (eqs. 4, 10): restitution < 1.
    pub damping: bool,
    /// Type-A rolling friction (eq. 11): μ_r > 0.
    pub rolling: bool,
    /// JKR cohesion (eqs. 12–13): γ > 0.
    pub jkr: bool,
}

/// Material-pair coefficients, derived once per pair type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairCoeffs {
    /// Equivalent Young's modulus E* (eq. 3).
    pub e_star: f64,
    /// Equivalent shear modulus G*, 1/G* = (2−ν_i)/G_i + (2−ν_j)/G_j.
    pub g_star: f64,
    /// Restitution coefficient e.
    pub restitution: f64,
    /// 2·sqrt(5/6)·β with β from eq. 6: the prefactor of eqs. 4 and 10. For a
    /// Hertz spring this choice returns the requested e exactly (checked in tests).
    pub damp: f64,
    /// Static friction μ_s.
    pub mu_s: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// JKR surface energy γ.
    pub gamma: f64,
    /// sqrt(4πγ/E*), the coefficient of eq. 13.
    pub jkr_c: f64,
    /// The non-zero parts.
    pub parts: LawParts,
}

impl PairCoeffs {
    /// Derive the pair coefficients from the equivalent moduli and the pair's
    /// restitution, friction, rolling friction and surface energy.
    pub fn new(e_star: f64, g_star: f64, e: f64, mu_s: f64, mu_r: f64, gamma: f64) -> Self {
        let le = e.ln();
        let beta = -le / (le * le + std::f64::consts::PI.powi(2)).sqrt();
        PairCoeffs {
            e_star,
            g_star,
            restitution: e,
            damp: 2.0 * (5.0f64 / 6.0).sqrt() * beta,
            mu_s,
            mu_r,
            gamma,
            jkr_c: (4.0 * std::f64::consts::PI * gamma / e_star).sqrt(),
            parts: LawParts { damping: e < 1.0, rolling: mu_r > 0.0, jkr: gamma > 0.0 },
        }
    }

    /// JKR contact radius at which the overlap of eq. 13 is smallest; the contact
    /// breaks there (displacement-controlled separation).
    pub fn jkr_break_radius(&self, r_star: f64) -> f64 {
        // d(delta)/da = 2a/R* - c/(2 sqrt a) = 0.
        (self.jkr_c * r_star / 4.0).powf(2.0 / 3.0)
    }

    /// The (negative) overlap at which a JKR contact of equivalent radius `r_star` breaks.
    pub fn jkr_break_overlap(&self, r_star: f64) -> f64 {
        let a = self.jkr_break_radius(r_star);
        a * a / r_star - self.jkr_c * a.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_1311_rayleigh_matches_design() {
        let m = Material::resolve("1311").unwrap();
        assert!((m.youngs_modulus() - 2.5e7).abs() < 1.0);
        let dt = m.rayleigh_dt(0.0095);
        assert!((dt - 5.9e-4).abs() < 0.05e-4, "{dt}");
        assert!(m.pair_pg().parts.rolling && !m.pair_pp().parts.rolling);
    }

    #[test]
    fn bad_fields_are_named() {
        let base = Material::resolve("1111").unwrap();
        type Case = (fn(&mut Material), &'static str);
        let cases: Vec<Case> = vec![
            (|m| m.shear_modulus = -1.0, "shear_modulus = -1"),
            (|m| m.poisson = 0.5, "poisson = 0.5"),
            (|m| m.poisson = -1.2, "poisson = -1.2"),
            (|m| m.restitution_pp = 0.0, "restitution_pp = 0"),
            (|m| m.restitution_pg = 1.5, "restitution_pg = 1.5"),
            (|m| m.friction_pp = -0.1, "friction_pp = -0.1"),
            (|m| m.density = -3.0, "density = -3"),
        ];
        for (f, want) in cases {
            let mut m = base.clone();
            f(&mut m);
            let e = m.validate().unwrap_err();
            assert!(e.contains(want), "{e} should contain {want}");
        }
    }
}
