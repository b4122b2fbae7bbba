//! Polydisperse beds: a spread of the clump scale about the median template.
//!
//! GEMM's materials come with a size distribution about a median; the paper
//! prints none. A [`SizeSpec`] scales the whole clump (sphere radii and centre
//! offsets alike, so the shape is kept) by a factor `s` drawn from a named
//! distribution with median 1 and width `spread`:
//! - [`SizeDistribution::Uniform`]: `s` uniform in [1 − spread, 1 + spread];
//! - [`SizeDistribution::Lognormal`]: ln `s` normal with mean 0 and standard
//!   deviation `spread`.
//!
//! The distribution is discretised into `classes` (odd) equally likely size
//! classes at the quantiles (k + ½)/classes, spread so that their standard
//! deviation is the distribution's ([`SizeSpec::scales`]); the middle class
//! is the median template itself, and each particle is given a class by number (equal
//! counts in expectation) from its own SplitMix64 stream of the bed's seed,
//! separate from the stream of positions and orientations: a polydisperse bed
//! starts from the same lattice draws as the monodisperse one. A spread of 0
//! makes one class and draws nothing, so it is today's monodisperse bed
//! bitwise.

use super::factory::Rng;
use super::spec::{Shape, TemplateSpec};
use super::BedBody;
use crate::dem::ClumpTemplate;
use serde::{Deserialize, Serialize};

/// Largest spread accepted (uniform scales then stay above 0.3 for any
/// class count; lognormal ones within a factor of about 2.3 at 7 classes).
pub const MAX_SPREAD: f64 = 0.5;
/// Most size classes accepted (each is a template of the world).
pub const MAX_CLASSES: usize = 31;
/// Size classes when a spread is given and no count.
pub const DEFAULT_CLASSES: usize = 7;

/// Salt of the class stream, so it is independent of the lattice stream.
const CLASS_SALT: u64 = 0x5123_c1a5_5e50_0001;

/// The shape of the scale distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SizeDistribution {
    /// Scale uniform in [1 − spread, 1 + spread].
    #[default]
    Uniform,
    /// ln(scale) normal, standard deviation spread.
    Lognormal,
}

impl SizeDistribution {
    /// Lower-case name, as the CLI and the calibration files take it.
    pub fn name(self) -> &'static str {
        match self {
            SizeDistribution::Uniform => "uniform",
            SizeDistribution::Lognormal => "lognormal",
        }
    }

    /// Parse a [`SizeDistribution::name`].
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "uniform" => Ok(SizeDistribution::Uniform),
            "lognormal" => Ok(SizeDistribution::Lognormal),
            _ => Err(format!("size_distribution = {s:?} must be uniform or lognormal")),
        }
    }
}

/// A size distribution of the clump scale about the median template.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SizeSpec {
    /// Shape of the distribution.
    pub distribution: SizeDistribution,
    /// Width: half-width of the uniform scale, or σ of ln(scale); 0 = monodisperse.
    pub spread: f64,
    /// Number of size classes (odd, 1 to [`MAX_CLASSES`]); ignored at spread 0.
    pub classes: usize,
}

impl Default for SizeSpec {
    fn default() -> Self {
        SizeSpec::mono()
    }
}

impl SizeSpec {
    /// One size: today's beds.
    pub fn mono() -> Self {
        SizeSpec { distribution: SizeDistribution::Uniform, spread: 0.0, classes: DEFAULT_CLASSES }
    }

    /// Whether every particle has the median size.
    pub fn is_mono(&self) -> bool {
        self.spread == 0.0
    }

    /// Check the fields; the error names the field, its value and the limit.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.spread >= 0.0 && self.spread <= MAX_SPREAD) {
            return Err(format!(
                "size_spread = {} must lie in [0, {MAX_SPREAD}] (0: one size; {} width of the clump scale)",
                self.spread,
                self.distribution.name()
            ));
        }
        if !self.is_mono() && (self.classes == 0 || self.classes.is_multiple_of(2) || self.classes > MAX_CLASSES) {
            return Err(format!(
                "size_classes = {} must be odd and in 1..={MAX_CLASSES} (the middle class is the median)",
                self.classes
            ));
        }
        Ok(())
    }

    /// The classes' scale factors, smallest first: [1] at spread 0, else the
    /// standardised distribution's quantiles z_k at (k + ½)/classes (normal
    /// for lognormal, uniform on [−1, 1] for uniform), rescaled so that the
    /// classes' standard deviation is exactly the continuous distribution's
    /// (the quantile midpoints alone under-represent the tails: by 9 % for 7
    /// lognormal classes): ln s_k = spread · z_k / rms(z) for lognormal,
    /// s_k = 1 + spread · z_k / (√3 rms(z)) for uniform. The middle class is
    /// exactly 1, the median.
    pub fn scales(&self) -> Vec<f64> {
        if self.is_mono() {
            return vec![1.0];
        }
        let n = self.classes;
        let z: Vec<f64> = (0..n)
            .map(|k| {
                if 2 * k + 1 == n {
                    return 0.0;
                }
                let p = (k as f64 + 0.5) / n as f64;
                match self.distribution {
                    SizeDistribution::Uniform => 2.0 * p - 1.0,
                    SizeDistribution::Lognormal => normal_quantile(p),
                }
            })
            .collect();
        if n == 1 {
            return vec![1.0];
        }
        let rms = (z.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        z.iter()
            .map(|&v| match self.distribution {
                _ if v == 0.0 => 1.0,
                SizeDistribution::Uniform => 1.0 + self.spread * v / (3f64.sqrt() * rms),
                SizeDistribution::Lognormal => (self.spread * v / rms).exp(),
            })
            .collect()
    }

    /// Index of the median class in [`SizeSpec::scales`].
    pub fn median_class(&self) -> u32 {
        (self.scales().len() / 2) as u32
    }

    /// The templates of the classes (the median template scaled), at solid `density`.
    pub fn templates(&self, t: &TemplateSpec, shape: Shape, density: f64) -> Result<Vec<ClumpTemplate>, String> {
        self.validate()?;
        self.scales()
            .into_iter()
            .map(|s| TemplateSpec { radius: t.radius * s, ..t.clone() }.template_shaped(shape, density))
            .collect()
    }

    /// Give each body a size class from the class stream of `seed` (nothing
    /// is drawn, and nothing changes, at spread 0).
    pub fn assign(&self, bodies: &mut [BedBody], seed: u64) {
        assign_classes(bodies, self.scales().len(), seed);
    }

    /// Key text (empty for one size, so monodisperse keys are unchanged).
    pub fn key(&self) -> String {
        if self.is_mono() {
            String::new()
        } else {
            format!("; size={},spread={:?},classes={}", self.distribution.name(), self.spread, self.classes)
        }
    }
}

/// Give each body one of `n` equally likely classes from the class stream of
/// `seed`; nothing is drawn for one class.
pub(crate) fn assign_classes(bodies: &mut [BedBody], n: usize, seed: u64) {
    if n <= 1 {
        return;
    }
    let mut rng = Rng::new(seed ^ CLASS_SALT);
    for b in bodies {
        b.template = ((rng.uniform() * n as f64) as usize).min(n - 1) as u32;
    }
}

/// Largest bounding radius and mean volume over equally likely classes: the
/// lattice spacing (no two inserted particles touch) and the count.
pub(crate) fn lattice_figures(templates: &[ClumpTemplate]) -> (f64, f64) {
    let rb = templates.iter().map(|t| t.bounding_radius).fold(0.0, f64::max);
    let vol = templates.iter().map(|t| t.volume).sum::<f64>() / templates.len() as f64;
    (rb, vol)
}

/// The standard normal CDF, Φ(x) = ½ erfc(−x/√2), with erfc from the
/// Numerical Recipes Chebyshev fit (relative error below 1.2e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = -x / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z.abs());
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98 + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    let erfc = if z >= 0.0 { erfc } else { 2.0 - erfc };
    0.5 * erfc
}

/// The standard normal quantile Φ⁻¹(p), by bisection of [`normal_cdf`] (the
/// classes need a handful, once per bed).
pub fn normal_quantile(p: f64) -> f64 {
    let (mut lo, mut hi) = (-10.0, 10.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantiles_match_tables() {
        // Tabulated: Φ⁻¹(0.975) = 1.959964, Φ⁻¹(0.8413447) = 1, Φ⁻¹(0.5) = 0.
        assert!((normal_quantile(0.975) - 1.959_964).abs() < 1e-5);
        assert!((normal_quantile(0.841_344_75) - 1.0).abs() < 1e-5);
        assert!(normal_quantile(0.5).abs() < 1e-6);
    }

    #[test]
    fn classes_are_symmetric_about_the_median() {
        // Five uniform classes at z = ±0.8, ±0.4, 0: rms(z) = √(1.6/5), so
        // s = 1 ± 0.2 · z / (√0.32 √3), a standard deviation of 0.2/√3.
        let u = SizeSpec { distribution: SizeDistribution::Uniform, spread: 0.2, classes: 5 };
        let k = 0.2 / (0.32f64.sqrt() * 3f64.sqrt());
        for (a, b) in u.scales().iter().zip([1.0 - 0.8 * k, 1.0 - 0.4 * k, 1.0, 1.0 + 0.4 * k, 1.0 + 0.8 * k]) {
            assert!((a - b).abs() < 1e-12, "{a} against {b}");
        }
        let l = SizeSpec { distribution: SizeDistribution::Lognormal, spread: 0.3, classes: 7 };
        let s = l.scales();
        assert_eq!(s[3], 1.0);
        for k in 0..3 {
            assert!((s[k].ln() + s[6 - k].ln()).abs() < 1e-9, "{s:?}");
        }
    }

    #[test]
    fn bad_sizes_name_the_field_and_limit() {
        let e = SizeSpec { spread: 0.7, ..SizeSpec::mono() }.validate().unwrap_err();
        assert!(e.contains("size_spread = 0.7") && e.contains("[0, 0.5]"), "{e}");
        let e = SizeSpec { spread: 0.1, classes: 4, ..SizeSpec::mono() }.validate().unwrap_err();
        assert!(e.contains("size_classes = 4") && e.contains("odd"), "{e}");
    }
}
