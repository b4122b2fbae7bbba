//! Candidates: points of the search space, by grid or Latin hypercube, each
//! checked against the volume bound.

use super::config::{Geometry, Method, Search};
use crate::bed::factory::Rng;
use crate::bed::{Shape, SizeDistribution, SizeSpec, TemplateSpec};
use serde::{Deserialize, Serialize};

/// One point of the search space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Position in the list (1-based, as the table prints it).
    pub index: usize,
    /// Arrangement.
    pub shape: Shape,
    /// The median template (the base radius).
    pub template: TemplateSpec,
    /// Size distribution.
    pub size: SizeSpec,
    /// Particle–particle rolling friction: a declared surrogate for shape.
    pub rolling_friction_pp: f64,
    /// Union volume of the median template over one median sphere's volume.
    pub volume_ratio: f64,
    /// Mean particle volume over the classes, in median-sphere volumes (what
    /// fixes the particle count of a bin at a given solid fraction).
    pub mean_volume_ratio: f64,
}

impl Candidate {
    /// Short description, as the progress and the table print it.
    pub fn describe(&self) -> String {
        let t = &self.template;
        let size = if self.size.is_mono() {
            "mono".to_string()
        } else {
            format!("{} {} ({} classes)", self.size.distribution.name(), self.size.spread, self.size.classes)
        };
        let ratio = if t.radius_ratio == 1.0 { String::new() } else { format!(", last sphere {} r", t.radius_ratio) };
        format!(
            "#{} {} {} x r {} d {:.4} r{ratio}, size {size}, rolling_friction_pp {} (surrogate)",
            self.index,
            self.shape.name(),
            t.spheres,
            t.radius,
            t.distance,
            self.rolling_friction_pp
        )
    }

    /// Canonical text of the candidate's choices (for the cache keys).
    pub fn key(&self) -> String {
        let t = &self.template;
        // The ratio only when the spheres differ, so that the cached results
        // of equal-sphere candidates keep their keys.
        let ratio = if t.radius_ratio == 1.0 { String::new() } else { format!(";radius_ratio={:?}", t.radius_ratio) };
        format!(
            "shape={};spheres={};radius={:?};distance={:?}{ratio}{};rolling_friction_pp={:?}",
            self.shape.name(),
            t.spheres,
            t.radius,
            t.distance,
            self.size.key(),
            self.rolling_friction_pp
        )
    }
}

/// A point before its geometry is resolved.
struct Raw {
    shape: Shape,
    spheres: usize,
    geometry: f64,
    ratio: f64,
    distribution: SizeDistribution,
    spread: f64,
    rolling: f64,
}

/// (shape, spheres) pairs: a line takes every listed count, the others their own.
fn arrangements(s: &Search) -> Vec<(Shape, usize)> {
    let mut out = Vec::new();
    for &shape in &s.shapes {
        match shape.spheres() {
            Some(n) => out.push((shape, n)),
            None => out.extend(s.spheres.iter().map(|&n| (shape, n))),
        }
    }
    out.dedup();
    out
}

fn geometry_values(s: &Search) -> &[f64] {
    match &s.geometry {
        Geometry::Distance(v) | Geometry::VolumeRatio(v) => v,
    }
}

/// The candidates of `search` at median sphere radius `radius`.
pub fn candidates(search: &Search, radius: f64, density: f64) -> Result<Vec<Candidate>, String> {
    let arr = arrangements(search);
    let mut raw = Vec::new();
    match search.method {
        Method::Grid => {
            for &(shape, spheres) in &arr {
                // One sphere has no last sphere to shrink: one ratio.
                let ratios: &[f64] = if spheres == 1 { &[1.0] } else { &search.radius_ratio };
                for &geometry in geometry_values(search) {
                    for &ratio in ratios {
                        for &spread in &search.size_spread {
                            // At spread 0 the distribution does not matter: one candidate.
                            let dists: &[SizeDistribution] = if spread == 0.0 {
                                &search.size_distributions[..1]
                            } else {
                                &search.size_distributions
                            };
                            for &distribution in dists {
                                for &rolling in &search.rolling_friction_pp {
                                    raw.push(Raw { shape, spheres, geometry, ratio, distribution, spread, rolling });
                                }
                            }
                        }
                    }
                }
            }
        }
        Method::Lhs { samples, seed } => {
            let mut rng = Rng::new(seed ^ 0x1a7e_c0de_0000_0001);
            // One stratified coordinate per dimension: a random permutation of
            // the strata, a uniform draw inside each.
            let mut coord = || -> Vec<f64> {
                let mut perm: Vec<usize> = (0..samples).collect();
                for i in (1..samples).rev() {
                    let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
                    perm.swap(i, j);
                }
                perm.iter().map(|&k| (k as f64 + rng.uniform()) / samples as f64).collect()
            };
            let (ua, ug, ud, us, ur) = (coord(), coord(), coord(), coord(), coord());
            // Drawn last, so that samples without a ratio range stay those of before.
            let uq = coord();
            let pick = |v: &[f64], u: f64| if v.len() == 2 { v[0] + u * (v[1] - v[0]) } else { v[0] };
            let cat = |n: usize, u: f64| ((u * n as f64) as usize).min(n - 1);
            for i in 0..samples {
                let (shape, spheres) = arr[cat(arr.len(), ua[i])];
                raw.push(Raw {
                    shape,
                    spheres,
                    geometry: pick(geometry_values(search), ug[i]),
                    ratio: if spheres == 1 { 1.0 } else { pick(&search.radius_ratio, uq[i]) },
                    distribution: search.size_distributions[cat(search.size_distributions.len(), ud[i])],
                    spread: pick(&search.size_spread, us[i]),
                    rolling: pick(&search.rolling_friction_pp, ur[i]),
                });
            }
        }
    }
    let sphere_volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let mut out = Vec::with_capacity(raw.len());
    for (k, r) in raw.into_iter().enumerate() {
        let base = TemplateSpec {
            spheres: r.spheres,
            radius,
            distance: TemplateSpec::default().distance,
            radius_ratio: r.ratio,
        };
        let template = match search.geometry {
            Geometry::Distance(_) => TemplateSpec { distance: r.geometry, ..base },
            Geometry::VolumeRatio(_) if r.spheres == 1 => {
                return Err("calibrate: search.spheres = 1 has no volume_ratio to search (one sphere is 1.0); \
                            use 2 to 4 spheres or search.distance"
                    .into())
            }
            Geometry::VolumeRatio(_) => base
                .with_volume(r.shape, r.geometry * sphere_volume)
                .map_err(|e| format!("calibrate: search.volume_ratio = {}: {e}", r.geometry))?,
        };
        template.validate_shaped(r.shape).map_err(|e| format!("calibrate: search: {e}"))?;
        let size = SizeSpec { distribution: r.distribution, spread: r.spread, classes: search.size_classes };
        size.validate().map_err(|e| format!("calibrate: search.{e}"))?;
        let classes = size.templates(&template, r.shape, density)?;
        let volume_ratio = template.template_shaped(r.shape, density)?.volume / sphere_volume;
        let mean_volume_ratio = crate::bed::size::lattice_figures(&classes).1 / sphere_volume;
        let (lo, hi) = search.volume_bound;
        if !(mean_volume_ratio >= lo && mean_volume_ratio <= hi) {
            return Err(format!(
                "calibrate: candidate {} ({} {} spheres, distance {:.4} r, radius ratio {}, size spread {}) has a mean particle \
                 volume of {mean_volume_ratio:.3} sphere volumes, outside search.volume_bound = [{lo}, {hi}] \
                 (the paper's particle count at 1,500-2,000 kg/m3); narrow the distance/volume_ratio or spread range, \
                 or widen volume_bound deliberately",
                k + 1,
                r.shape.name(),
                r.spheres,
                template.distance,
                template.radius_ratio,
                r.spread
            ));
        }
        if r.rolling < 0.0 {
            return Err(format!("calibrate: search.rolling_friction_pp = {} must be non-negative", r.rolling));
        }
        out.push(Candidate {
            index: k + 1,
            shape: r.shape,
            template,
            size,
            rolling_friction_pp: r.rolling,
            volume_ratio,
            mean_volume_ratio,
        });
    }
    Ok(out)
}
