//! The material file: named sections of `key = value` numbers.
//!
//! The format is deliberately tiny (see `resources/materials.txt`) so that a
//! user can write one by hand. This module only parses; the DEM and the
//! Bekker/Janosi model each turn a section into their own validated struct.

use std::collections::BTreeMap;

/// The built-in material file shipped in the FMU's `resources/`.
pub const BUILTIN: &str = include_str!("../resources/materials.txt");

/// One material section: key to value.
pub type Section = BTreeMap<String, f64>;

/// A parsed material file: section name to its keys.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MaterialFile {
    /// Sections in the order of their names.
    pub sections: BTreeMap<String, Section>,
}

impl MaterialFile {
    /// Parse the text of a material file; errors name the line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut out = MaterialFile::default();
        let mut current: Option<String> = None;
        for (no, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            if let Some(name) = line.strip_prefix('[') {
                let name = name
                    .strip_suffix(']')
                    .ok_or_else(|| format!("line {}: section header without ']'", no + 1))?
                    .trim();
                if name.is_empty() {
                    return Err(format!("line {}: empty section name", no + 1));
                }
                if out.sections.contains_key(name) {
                    return Err(format!("line {}: section [{name}] appears twice", no + 1));
                }
                out.sections.insert(name.to_string(), Section::new());
                current = Some(name.to_string());
                continue;
            }
            let (k, v) =
                line.split_once('=').ok_or_else(|| format!("line {}: expected `key = value`, got `{line}`", no + 1))?;
            let k = k.trim();
            let v: f64 = v.trim().parse().map_err(|_| format!("line {}: `{}` is not a number", no + 1, v.trim()))?;
            if !v.is_finite() {
                return Err(format!("line {}: {k} = {v} is not finite", no + 1));
            }
            let sec = current.as_ref().ok_or_else(|| format!("line {}: `{k}` before any [section]", no + 1))?;
            let s = out.sections.get_mut(sec).expect("section exists");
            if s.insert(k.to_string(), v).is_some() {
                return Err(format!("line {}: key `{k}` appears twice in [{sec}]", no + 1));
            }
        }
        Ok(out)
    }

    /// The built-in file, parsed.
    pub fn builtin() -> Self {
        Self::parse(BUILTIN).expect("built-in material file parses")
    }

    /// Resolve the `material` parameter: a built-in section name, `path#name`, or
    /// a path to a file with exactly one section.
    ///
    /// `NAME-lit` of a built-in `NAME` ([`literal_base`]) resolves to the
    /// same section: the coefficients are one, only the particle differs.
    /// A name that is not built in is looked up next as a calibrated preset,
    /// `NAME.txt` in [`preset_dir`] (section `[NAME]`), written by
    /// `wheelsoil calibrate --save-preset NAME`; the built-in (Table 2)
    /// names always win, so a preset can never shadow them.
    pub fn resolve(spec: &str) -> Result<(String, Section), String> {
        Self::resolve_in(spec, &preset_dir())
    }

    /// [`MaterialFile::resolve`] with the presets in `presets`.
    pub fn resolve_in(spec: &str, presets: &std::path::Path) -> Result<(String, Section), String> {
        let builtin = Self::builtin();
        if let Some(s) = builtin.sections.get(spec) {
            return Ok((spec.to_string(), s.clone()));
        }
        if let Some(s) = spec.strip_suffix(LITERAL_SUFFIX).and_then(|base| builtin.sections.get(base)) {
            return Ok((spec.to_string(), s.clone()));
        }
        if is_preset_name(spec) {
            let path = presets.join(format!("{spec}.txt"));
            if let Ok(text) = std::fs::read_to_string(&path) {
                let file = Self::parse(&text).map_err(|e| format!("preset file {}: {e}", path.display()))?;
                return file
                    .sections
                    .get(spec)
                    .map(|s| (spec.to_string(), s.clone()))
                    .ok_or_else(|| format!("preset file {} has no section [{spec}]", path.display()));
            }
        }
        let (path, name) = match spec.rsplit_once('#') {
            Some((p, n)) => (p, Some(n)),
            None => (spec, None),
        };
        let text = std::fs::read_to_string(path).map_err(|e| {
            format!(
                "material `{spec}` is neither a built-in material ({}) nor a readable file: {e}",
                builtin.sections.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })?;
        let file = Self::parse(&text).map_err(|e| format!("material file {path}: {e}"))?;
        match name {
            Some(n) => file
                .sections
                .get(n)
                .map(|s| (n.to_string(), s.clone()))
                .ok_or_else(|| format!("material file {path} has no section [{n}]")),
            None if file.sections.len() == 1 => {
                let (n, s) = file.sections.into_iter().next().expect("one section");
                Ok((n, s))
            }
            None => {
                Err(format!("material file {path} has {} sections; name one as `{path}#name`", file.sections.len()))
            }
        }
    }
}

/// Suffix of the literal particle's names, `1311-lit` and `1111-lit`.
pub const LITERAL_SUFFIX: &str = "-lit";

/// The built-in material that `name` is the literal form of: `1311` for
/// `1311-lit`. The built-in names make the calibrated particle of their
/// preset `NAME-cal` (since 2026-12-17; [`crate::calibrate::preset::particle_preset_of`]);
/// `NAME-lit` has the same Table 2 coefficients and makes the particle of the
/// `dem.clump_*` knobs (equal spheres, one size), the default before.
pub fn literal_base(name: &str) -> Option<&str> {
    let base = name.strip_suffix(LITERAL_SUFFIX)?;
    MaterialFile::builtin().sections.contains_key(base).then_some(base)
}

/// The coefficient material of `name`: the built-in section for `NAME-lit`,
/// else `name` itself. Beds are keyed by it, so the literal particle's beds
/// keep the keys they had when `1311` was the literal particle.
pub fn coefficient_name(name: &str) -> &str {
    literal_base(name).unwrap_or(name)
}

/// Whether `name` can be a preset: letters, digits, `-`, `_` and `.` only
/// (no path), not starting with `.`.
pub fn is_preset_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// The presets folder of the FMU's unpacked resources, once an instance has
/// been given one ([`use_fmu_presets`]).
static FMU_PRESETS: std::sync::RwLock<Option<std::path::PathBuf>> = std::sync::RwLock::new(None);

/// Take calibrated presets from `dir` (the FMU's `resources/presets`, which
/// the packager fills from the repo's) when `$WHEELSOIL_PRESETS` is not set:
/// on a machine without this source tree the crate's folder does not exist.
/// Every instance of one FMU has the same resources, so the last call wins.
pub fn use_fmu_presets(dir: std::path::PathBuf) {
    if dir.is_dir() {
        *FMU_PRESETS.write().unwrap_or_else(|e| e.into_inner()) = Some(dir);
    }
}

/// The folder of calibrated presets: `$WHEELSOIL_PRESETS`, else the FMU's
/// (see [`use_fmu_presets`]), else the crate's `resources/presets` (where
/// `wheelsoil calibrate --save-preset` writes by default).
pub fn preset_dir() -> std::path::PathBuf {
    if let Some(d) = std::env::var_os("WHEELSOIL_PRESETS").filter(|v| !v.is_empty()) {
        return d.into();
    }
    if let Some(d) = FMU_PRESETS.read().unwrap_or_else(|e| e.into_inner()).clone() {
        return d;
    }
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources").join("presets")
}

/// Read a required key of a section, naming the material and key when missing.
pub fn get(section: &Section, material: &str, key: &str) -> Result<f64, String> {
    section.get(key).copied().ok_or_else(|| format!("material `{material}` has no `{key}`"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_has_both_paper_materials_with_table2_values() {
        let f = MaterialFile::builtin();
        let a = &f.sections["1311"];
        let b = &f.sections["1111"];
        assert_eq!(a["friction_pp"], 0.68);
        assert_eq!(b["friction_pp"], 0.44);
        assert_eq!(a["shear_modulus"], 1.0e7);
        assert_eq!(b["bekker.kphi"], 3.15e7);
    }

    #[test]
    fn parse_errors_name_the_line() {
        let e = MaterialFile::parse("[a]\nx = 1\ny = nope\n").unwrap_err();
        assert!(e.contains("line 3"), "{e}");
        let e = MaterialFile::parse("x = 1\n").unwrap_err();
        assert!(e.contains("before any"), "{e}");
        let e = MaterialFile::parse("[a]\nx = 1\nx = 2\n").unwrap_err();
        assert!(e.contains("twice"), "{e}");
    }

    #[test]
    fn literal_names_resolve_to_the_builtin_coefficients() {
        let f = MaterialFile::builtin();
        assert_eq!(f.sections.keys().map(String::as_str).collect::<Vec<_>>(), ["1111", "1311"]);
        for m in f.sections.keys().map(String::as_str) {
            let lit = format!("{m}{LITERAL_SUFFIX}");
            let (name, s) = MaterialFile::resolve(&lit).unwrap();
            assert_eq!((name.as_str(), &s), (lit.as_str(), &f.sections[m]));
            assert_eq!(coefficient_name(&lit), m);
        }
        assert_eq!(literal_base("9999-lit"), None);
        assert_eq!(literal_base("1311"), None);
        assert_eq!(coefficient_name("1311-cal"), "1311-cal");
        assert!(MaterialFile::resolve("9999-lit").is_err());
    }

    #[test]
    fn resolve_unknown_material_lists_builtins() {
        let e = MaterialFile::resolve("nonexistent-material").unwrap_err();
        assert!(e.contains("1311") && e.contains("1111"), "{e}");
    }
}
