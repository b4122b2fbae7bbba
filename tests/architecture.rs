//! The layering the README's "Layout" section promises, checked on the
//! sources: data flows one way between the top-level modules (no import
//! cycle), the DEM engine and its scenes know nothing of FMI, the FMI layer
//! knows no physics, no source file outgrows a newcomer's reading, and the
//! README names every folder of `src/`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Largest source file, in lines.
const MAX_LINES: usize = 700;

fn src_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            src_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Top-level module of a file under `src/` (None for lib.rs and main.rs).
fn top_module(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(root().join("src")).unwrap();
    let first = rel.components().next()?.as_os_str().to_string_lossy().to_string();
    match first.as_str() {
        "lib.rs" | "main.rs" => None,
        f => Some(f.trim_end_matches(".rs").to_string()),
    }
}

/// The code of a file without its comments (so docs may mention any module).
fn code_of(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// Top-level modules a file's code names through `crate::`. Macros exported
/// at the crate root count for the module that defines them.
fn uses(code: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let macros: BTreeMap<&str, &str> = [("export_fmi2", "fmi2")].into_iter().collect();
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + 7..];
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let m = macros.get(name.as_str()).map(|s| s.to_string()).unwrap_or(name);
        if modules.contains(&m) {
            out.insert(m);
        }
    }
    out
}

/// Module → the modules it uses, over all of `src/` except lib.rs and main.rs.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    src_files(&root().join("src"), &mut files);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| top_module(f)).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let Some(m) = top_module(f) else { continue };
        let code = code_of(&std::fs::read_to_string(f).unwrap());
        let e = g.entry(m.clone()).or_default();
        e.extend(uses(&code, &modules));
        e.remove(&m);
    }
    g
}

fn reaches(g: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut stack = vec![from.to_string()];
    let mut seen = BTreeSet::new();
    while let Some(n) = stack.pop() {
        for m in g.get(&n).into_iter().flatten() {
            if m == to {
                return true;
            }
            if seen.insert(m.clone()) {
                stack.push(m.clone());
            }
        }
    }
    false
}

#[test]
fn top_level_modules_import_each_other_one_way() {
    let g = graph();
    for (m, deps) in &g {
        for d in deps {
            assert!(!reaches(&g, d, m), "import cycle: {m} uses {d}, which leads back to {m} (graph {g:?})");
        }
    }
}

#[test]
fn the_engine_and_its_scenes_know_nothing_of_fmi() {
    let g = graph();
    for engine in ["dem", "geom", "bed", "scene", "io", "materials", "calibrate"] {
        for fmi in ["fmi2", "soil"] {
            assert!(!reaches(&g, engine, fmi), "{engine} reaches {fmi} (graph {g:?})");
        }
    }
}

#[test]
fn the_fmi_layer_knows_no_physics() {
    let g = graph();
    for physics in ["dem", "geom", "bed", "scene", "soil", "materials", "calibrate"] {
        assert!(!reaches(&g, "fmi2", physics), "fmi2 reaches {physics} (graph {g:?})");
    }
}

#[test]
fn no_source_file_is_longer_than_a_newcomer_reads() {
    let mut files = Vec::new();
    for d in ["src", "tests", "examples", "fmu", "benches"] {
        if root().join(d).is_dir() {
            src_files(&root().join(d), &mut files);
        }
    }
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", f.strip_prefix(root()).unwrap().display()))
        })
        .collect();
    assert!(long.is_empty(), "files over {MAX_LINES} lines: {long:?}");
}

#[test]
fn readme_layout_names_every_folder_of_src() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let layout = readme.split("## Layout").nth(1).expect("README has a Layout section");
    let layout = layout.split("\n## ").next().unwrap();
    for e in std::fs::read_dir(root().join("src")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let shown = if p.is_dir() { format!("src/{name}/") } else { format!("src/{name}") };
        assert!(layout.contains(&shown), "the README's Layout section does not name {shown}");
    }
    for d in ["docs/", "tests/", "examples/", "benches/", "fmu/", "scripts/", "resources/"] {
        assert!(layout.contains(d), "the README's Layout section does not name {d}");
    }
}
