//! Make the CI-sized bed (`BedSpec::small()`) through the cache and print its
//! figures; `--paper` for the paper's bed (minutes to make once, then loaded
//! in well under a second).
//!
//!     cargo run --release --example bed_small
//!     cargo run --release --example bed_small -- --paper

use wheelsoil::bed::{self, BedSpec};

fn main() {
    let spec = if std::env::args().any(|a| a == "--paper") { BedSpec::paper() } else { BedSpec::small() };
    let dir = bed::default_cache_dir();
    let t = std::time::Instant::now();
    let (b, outcome) = bed::load_or_make(&spec, &dir, &mut |msg, f| {
        if f == 0.0 || f == 1.0 {
            eprintln!("{msg}");
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let s = &b.stats;
    println!("{outcome:?} in {:.3} s", t.elapsed().as_secs_f64());
    println!(
        "{} particles, {} spheres; bulk density {:.0} kg/m3, solid fraction {:.3}; surface {:.4} ± {:.4} m; largest overlap {:.3} r",
        s.particles, s.spheres, s.bulk_density, s.solid_fraction, s.surface_mean, s.surface_std, s.max_overlap_ratio
    );
}
