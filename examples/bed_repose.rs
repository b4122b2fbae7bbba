//! Angle of repose of materials 1311 and 1111 with the default particle
//! template, by the lifted-cylinder test and the draw-down box of
//! `wheelsoil::bed::repose`.
//!
//!     cargo run --release --example bed_repose            # both materials
//!     cargo run --release --example bed_repose -- 1111    # one

use wheelsoil::bed::repose::{run, Protocol, ReposeSpec};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let materials = if args.is_empty() { vec!["1311".to_string(), "1111".to_string()] } else { args };
    for m in materials {
        for protocol in Protocol::ALL {
            let spec = ReposeSpec { protocol, ..ReposeSpec::standard(&m) };
            match run(&spec, &mut |_, _| {}) {
                Ok(r) => println!(
                    "material {m}, {}: angle of repose {:.1} deg, bulk density {:.0} kg/m3 ({} particles, heap {:.3} m high, {} points fitted; {:.2} s simulated in {:.1} s)",
                    protocol.name(), r.angle_deg, r.bulk_density, r.particles, r.fit.height, r.fit.points, r.simulated, r.seconds
                ),
                Err(e) => {
                    eprintln!("material {m}: {e}");
                    std::process::exit(1);
                }
            }
        }
    }
}
