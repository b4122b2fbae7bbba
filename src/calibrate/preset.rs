//! Calibrated presets: a best candidate written as a new named material
//! beside the literal Table 2 ones, never over them.
//!
//! `--save-preset NAME` writes two files into the preset folder
//! (`resources/presets/` by default, [`crate::materials::preset_dir`]):
//! - `NAME.txt`: a material file of one section `[NAME]`, the base
//!   material's section (Table 2 and Table 4 keys) with the candidate's
//!   particle–particle rolling friction; `--material NAME` resolves it
//!   wherever a material is taken (bed factory, repose, scenes);
//! - `NAME.toml`: the particle choices (shape, spheres, distance, radius ratio, size
//!   distribution) that `wheelsoil bed` and `wheelsoil repose` apply with
//!   `--material NAME`, and the provenance: base material, targets with the
//!   result, protocol, seeds, score, the command line, the date and the
//!   calibration file's text.
//!
//! The built-in names (`1311`, `1111`) cannot be used, and an existing preset
//! is only replaced with `--force`.

use super::table::SURROGATE_NOTE;
use super::{section_text, Plan, Row};
use crate::bed::{Shape, SizeDistribution, SizeSpec, TemplateSpec};
use crate::dem::Material;
use crate::materials::{is_preset_name, MaterialFile};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The particle choices of a preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PresetTemplate {
    /// Arrangement: line, triangle, tetrahedron.
    pub shape: String,
    /// Spheres per particle.
    pub spheres: usize,
    /// Median sphere radius [m] of the calibration.
    pub radius: f64,
    /// Centre distance [sphere radii].
    pub distance: f64,
    /// Radius of the last sphere over `radius` (1: equal spheres; absent in
    /// presets written before 2026-12-17, which all have equal spheres).
    #[serde(default = "one")]
    pub radius_ratio: f64,
    /// uniform or lognormal.
    pub size_distribution: String,
    /// Width of the clump-scale distribution (0: one size).
    pub size_spread: f64,
    /// Size classes.
    pub size_classes: usize,
}

fn one() -> f64 {
    1.0
}

impl PresetTemplate {
    /// The shape, template and size distribution.
    pub fn choices(&self) -> Result<(Shape, TemplateSpec, SizeSpec), String> {
        let shape = Shape::parse(&self.shape)?;
        let t = TemplateSpec {
            spheres: self.spheres,
            radius: self.radius,
            distance: self.distance,
            radius_ratio: self.radius_ratio,
        };
        t.validate_shaped(shape)?;
        let size = SizeSpec {
            distribution: SizeDistribution::parse(&self.size_distribution)?,
            spread: self.size_spread,
            classes: self.size_classes,
        };
        size.validate()?;
        Ok((shape, t, size))
    }
}

/// One target with the preset's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetRecord {
    /// Column name (as the table).
    pub name: String,
    /// Target value.
    pub value: f64,
    /// Tolerance that applied.
    pub tolerance: f64,
    /// Mean over the seeds.
    pub mean: f64,
    /// Standard error over the seeds (absent for one seed).
    pub sem: Option<f64>,
    /// |mean − value| / tolerance.
    pub miss: f64,
}

/// Where a preset came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The command line.
    pub command: String,
    /// UTC date, YYYY-MM-DD.
    pub date: String,
    /// Repose protocol of the density and repose targets.
    pub protocol: Option<String>,
    /// Bed seeds.
    pub seeds: Vec<u64>,
    /// The candidate's score and pass.
    pub score: f64,
    /// Every target within tolerance.
    pub pass: bool,
    /// Per target.
    pub targets: Vec<TargetRecord>,
    /// The calibration file as given.
    pub config_text: String,
}

/// The `NAME.toml` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PresetFile {
    /// Preset name.
    pub name: String,
    /// The literal material it starts from.
    pub base_material: String,
    /// Particle–particle rolling friction of the preset (the only coefficient
    /// that differs from the base): a surrogate for shape.
    pub rolling_friction_pp: f64,
    /// What the surrogate is.
    pub surrogate_note: String,
    /// Particle choices.
    pub template: PresetTemplate,
    /// Where it came from.
    pub provenance: Provenance,
}

/// UTC date of `secs` since the Unix epoch (civil-from-days, proleptic Gregorian).
pub fn utc_date(secs: u64) -> String {
    let z = (secs / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!("{y:04}-{m:02}-{d:02}")
}

/// Today's UTC date.
pub fn today() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    utc_date(secs)
}

/// Check that `name` may be a new preset in `dir`.
pub fn check_name(name: &str, dir: &Path, force: bool) -> Result<(), String> {
    if MaterialFile::builtin().sections.contains_key(name) {
        return Err(format!(
            "--save-preset {name}: {name} is a literal Table 2 material and is never overwritten; \
             choose a new name such as {name}-cal"
        ));
    }
    if !is_preset_name(name) {
        return Err(format!("--save-preset {name:?}: use letters, digits, '-', '_' and '.' only (no path)"));
    }
    let p = dir.join(format!("{name}.toml"));
    if p.exists() && !force {
        return Err(format!("--save-preset {name}: {} exists; give --force to replace it", p.display()));
    }
    Ok(())
}

/// Write the preset `name` of `row` into `dir`; returns the two paths.
pub fn save(
    dir: &Path,
    name: &str,
    plan: &Plan,
    row: &Row,
    command: &str,
    config_text: &str,
    force: bool,
) -> Result<(PathBuf, PathBuf), String> {
    check_name(name, dir, force)?;
    let c = &row.candidate;
    let mut section = plan.base_section.clone();
    section.insert("rolling_friction_pp".into(), c.rolling_friction_pp);
    let txt = format!(
        "# Calibrated preset `{name}` from `{}` (wheelsoil calibrate); provenance in {name}.toml.\n\
         # Only rolling_friction_pp differs from the base: {SURROGATE_NOTE}.\n{}",
        plan.config.material,
        section_text(name, &section)
    );
    let file = PresetFile {
        name: name.to_string(),
        base_material: plan.config.material.clone(),
        rolling_friction_pp: c.rolling_friction_pp,
        surrogate_note: SURROGATE_NOTE.to_string(),
        template: PresetTemplate {
            shape: c.shape.name().to_string(),
            spheres: c.template.spheres,
            radius: c.template.radius,
            distance: c.template.distance,
            radius_ratio: c.template.radius_ratio,
            size_distribution: c.size.distribution.name().to_string(),
            size_spread: c.size.spread,
            size_classes: c.size.classes,
        },
        provenance: Provenance {
            command: command.to_string(),
            date: today(),
            protocol: plan.config.repose.protocol.map(|p| p.name().to_string()),
            seeds: plan.config.seeds.clone(),
            score: row.score.score,
            pass: row.score.pass,
            targets: row
                .score
                .misses
                .iter()
                .map(|m| TargetRecord {
                    name: m.name.clone(),
                    value: m.target.value,
                    tolerance: m.target.tol(),
                    mean: m.stat.mean,
                    sem: m.stat.sem.is_finite().then_some(m.stat.sem),
                    miss: m.miss,
                })
                .collect(),
            config_text: config_text.to_string(),
        },
    };
    let toml_text = format!(
        "# Calibrated preset written by `wheelsoil calibrate --save-preset {name}`.\n{}",
        toml::to_string(&file).map_err(|e| format!("calibrate: preset {name}: {e}"))?
    );
    std::fs::create_dir_all(dir).map_err(|e| format!("--save-preset: cannot create {}: {e}", dir.display()))?;
    let (pt, pm) = (dir.join(format!("{name}.txt")), dir.join(format!("{name}.toml")));
    crate::io::container::write_atomic(&pt, txt.as_bytes())?;
    crate::io::container::write_atomic(&pm, toml_text.as_bytes())?;
    Ok((pt, pm))
}

/// Read the preset `name` from `dir`: its material (resolved as
/// `--material NAME` resolves it) and its `NAME.toml`.
pub fn load(dir: &Path, name: &str) -> Result<(Material, PresetFile), String> {
    let (n, s) = MaterialFile::resolve_in(name, dir)?;
    let m = Material::from_section(&n, &s)?;
    let p = dir.join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&p).map_err(|e| format!("preset {name}: {}: {e}", p.display()))?;
    let f: PresetFile = toml::from_str(&text).map_err(|e| format!("preset {name}: {}: {e}", p.display()))?;
    if f.name != name {
        return Err(format!("preset {name}: {} names itself {:?}", p.display(), f.name));
    }
    Ok((m, f))
}

/// The preset whose particle `material` makes, in the default folder: the
/// preset itself, or for a built-in name (`1311`, `1111`) its calibrated
/// preset `NAME-cal` (the FMU's default particle since 2026-12-17, issue 9).
/// None for `NAME-lit` (the `dem.clump_*` knobs' particle), a material file,
/// or a built-in name whose `NAME-cal` is not in the folder.
pub fn particle_preset_of(material: &str) -> Option<String> {
    let dir = crate::materials::preset_dir();
    let name = match MaterialFile::builtin().sections.contains_key(material) {
        true => format!("{material}-cal"),
        false => material.to_string(),
    };
    (is_preset_name(&name) && dir.join(format!("{name}.toml")).exists()).then_some(name)
}

/// The particle choices of `material` ([`particle_preset_of`]; None for a
/// literal material or a material file).
pub fn choices_of(material: &str) -> Result<Option<(Shape, TemplateSpec, SizeSpec)>, String> {
    let Some(name) = particle_preset_of(material) else {
        return Ok(None);
    };
    let (_, f) = load(&crate::materials::preset_dir(), &name)?;
    f.template.choices().map(Some).map_err(|e| format!("preset {name}: {e}"))
}

/// The literal material a preset in the default folder starts from (None
/// when `material` is no readable preset).
pub fn base_of(material: &str) -> Option<String> {
    load(&crate::materials::preset_dir(), material).ok().map(|(_, f)| f.base_material)
}

#[cfg(test)]
mod tests {
    use super::{utc_date, PresetFile};

    #[test]
    fn presets_written_before_the_radius_ratio_load_with_equal_spheres() {
        // A shipped preset with the field taken out, as presets were written
        // before 2026-12-17: equal spheres.
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources").join("presets");
        let text = std::fs::read_to_string(dir.join("1311-cal.toml")).unwrap();
        let mut v: toml::Table = toml::from_str(&text).unwrap();
        v["template"].as_table_mut().unwrap().remove("radius_ratio");
        let f: PresetFile = toml::from_str(&toml::to_string(&v).unwrap()).unwrap();
        assert_eq!(f.template.radius_ratio, 1.0);
        // (Any distance in (0, 2) radii is valid for an equal pair.)
        let (_, t, _) = f.template.choices().unwrap();
        assert_eq!(t.radius_ratio, 1.0);
        // Written with one, it comes back.
        let mut g = f.clone();
        g.template.radius_ratio = 0.9;
        g.template.distance = 1.2;
        let back: PresetFile = toml::from_str(&toml::to_string(&g).unwrap()).unwrap();
        assert_eq!(back.template.choices().unwrap().1.radius_ratio, 0.9);
    }

    #[test]
    fn builtin_names_take_their_presets_particle_and_lit_names_none() {
        // issue 9 item 6: `wheelsoil bed`/`repose` and the FMU read the
        // particle through choices_of, so this is what `--material 1311` makes.
        use super::{choices_of, particle_preset_of};
        for m in ["1311", "1111"] {
            let cal = format!("{m}-cal");
            assert_eq!(particle_preset_of(m), Some(cal.clone()));
            assert_eq!(particle_preset_of(&cal), Some(cal.clone()));
            assert_eq!(particle_preset_of(&format!("{m}-lit")), None);
            assert_eq!(choices_of(&format!("{m}-lit")).unwrap(), None);
            let got = choices_of(m).unwrap().unwrap();
            assert!(got.1.radius_ratio < 1.0, "{m}: the calibrated pair has unequal spheres");
            assert_eq!(Some(got), choices_of(&cal).unwrap());
        }
        assert_eq!(particle_preset_of("resources/materials.txt#1311"), None);
    }

    #[test]
    fn dates_of_known_days() {
        assert_eq!(utc_date(0), "1970-01-01");
        assert_eq!(utc_date(951_782_400), "2000-02-29");
        assert_eq!(utc_date(1_798_675_200), "2026-12-31");
    }
}
