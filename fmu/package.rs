//! Builds the FMU: `cargo run --release --bin package-fmu`.
//!
//! Builds the library in release mode, writes `modelDescription.xml` from the
//! variable table (and refreshes `modelDescription/modelDescription.xml` with
//! `--write-model-description`), and zips `target/fmu/<modelIdentifier>.fmu`
//! with `binaries/linux64/<modelIdentifier>.so`, `modelDescription.xml`,
//! `resources/` and `documentation/`.

use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use wheelsoil::soil::variables::{INFO, MODEL_IDENTIFIER};

#[derive(Parser)]
#[command(about = "Build target/fmu/WheelSoil.fmu")]
struct Args {
    /// Only (re)write modelDescription/modelDescription.xml from the variable table.
    #[arg(long)]
    write_model_description: bool,
    /// Skip `cargo build --release --lib` (the library must already be built).
    #[arg(long)]
    no_build: bool,
    /// Where to write the FMU (default target/fmu/<modelIdentifier>.fmu).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("package-fmu: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let xml = wheelsoil::fmi2::model_description::generate(&INFO);
    if args.write_model_description {
        let p = root.join("modelDescription/modelDescription.xml");
        std::fs::write(&p, &xml).map_err(|e| format!("{}: {e}", p.display()))?;
        println!("wrote modelDescription/modelDescription.xml");
        return Ok(());
    }
    let committed = std::fs::read_to_string(root.join("modelDescription/modelDescription.xml")).unwrap_or_default();
    if committed != xml {
        return Err("modelDescription/modelDescription.xml differs from the variable table; run with --write-model-description and commit it".into());
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"));
    if !args.no_build {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let st = Command::new(cargo)
            .args(["build", "--release", "--lib"])
            .current_dir(&root)
            .status()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        if !st.success() {
            return Err("cargo build --release --lib failed".into());
        }
    }
    let so = target.join("release/libwheelsoil.so");
    let lib = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    let out = args.out.unwrap_or_else(|| target.join(format!("fmu/{MODEL_IDENTIFIER}.fmu")));
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    let file = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut add = |name: &str, data: &[u8]| -> Result<(), String> {
        zip.start_file(name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())
    };
    add("modelDescription.xml", xml.as_bytes())?;
    add(&format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &lib)?;
    add_dir(&mut add, &root.join("resources"), "resources")?;
    // The default scene's bed, prebuilt, so a default DEM instance needs no factory run.
    let values = wheelsoil::fmi2::model::Values::from_table(wheelsoil::soil::variables::VARIABLES);
    let spec = wheelsoil::soil::dem::bed_spec(&values)?;
    let cache = wheelsoil::bed::default_cache_dir();
    let (bed, _) = wheelsoil::bed::load_or_make(&spec, &cache, &mut |_, _| {})?;
    let name = wheelsoil::soil::dem::prebuilt_bed_name(&spec);
    let bytes = wheelsoil::io::container::encode(
        wheelsoil::bed::BED_KIND,
        wheelsoil::bed::BED_FORMAT_VERSION,
        &spec.key(),
        &bed,
    )?;
    add(&format!("resources/beds/{}", name.display()), &bytes)?;
    // And its tile for dem.patch = moving (src/bed/tile.rs).
    let tile = wheelsoil::soil::dem_patch::tile_spec(&spec);
    let (t, _) = wheelsoil::bed::tile::load_or_make_tile(&tile, &cache, &mut |_, _| {})?;
    let bytes = wheelsoil::io::container::encode(
        wheelsoil::bed::tile::TILE_KIND,
        wheelsoil::bed::BED_FORMAT_VERSION,
        &format!("tile; {}", tile.key()),
        &t,
    )?;
    add(&format!("resources/beds/{}", wheelsoil::soil::dem_patch::prebuilt_tile_name(&tile).display()), &bytes)?;
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap_or_default();
    let html = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{MODEL_IDENTIFIER}</title></head><body><pre>\n{}\n</pre></body></html>\n",
        readme.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
    );
    add("documentation/index.html", html.as_bytes())?;
    zip.finish().map_err(|e| e.to_string())?;
    println!("wrote {}", out.display());
    Ok(())
}

/// Adds one file (name inside the FMU, bytes) to the archive.
type AddFile<'a> = dyn FnMut(&str, &[u8]) -> Result<(), String> + 'a;

fn add_dir(add: &mut AddFile, dir: &Path, prefix: &str) -> Result<(), String> {
    let mut entries: Vec<_> =
        std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?.filter_map(|e| e.ok()).collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let p = e.path();
        let name = format!("{prefix}/{}", e.file_name().to_string_lossy());
        if p.is_dir() {
            add_dir(add, &p, &name)?;
        } else {
            let data = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            add(&name, &data)?;
        }
    }
    Ok(())
}
