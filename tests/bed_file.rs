//! Bed files and the bed cache: exact round trip, refusal of damaged files,
//! of other versions and of other inputs, and a cache that remakes a corrupt
//! file and says why.

use std::path::PathBuf;
use std::sync::OnceLock;
use wheelsoil::bed::{self, Bed, BedSpec, TemplateSpec};
use wheelsoil::io::container::{self, CacheOutcome};

fn tiny() -> BedSpec {
    BedSpec {
        length: 0.3,
        width: 0.2,
        depth: 0.1,
        blocks: 2,
        template: TemplateSpec { spheres: 2, radius: 0.015, distance: 0.7, radius_ratio: 1.0 },
        seed: 11,
        ..BedSpec::small()
    }
}

fn bed() -> &'static Bed {
    static B: OnceLock<Bed> = OnceLock::new();
    B.get_or_init(|| bed::make_bed(&tiny(), &mut |_, _| {}).unwrap())
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wheelsoil-bed-test-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bed_file_round_trips_bitwise() {
    let b = bed();
    let d = scratch("roundtrip");
    let p = d.join("bed.bin");
    bed::save(b, &p).unwrap();
    let c = bed::load(&p, Some(&b.spec)).unwrap();
    assert_eq!(b.bodies.len(), c.bodies.len());
    for (x, y) in b.bodies.iter().zip(&c.bodies) {
        for k in 0..3 {
            assert_eq!(x.pos[k].to_bits(), y.pos[k].to_bits());
        }
        for k in 0..4 {
            assert_eq!(x.orient[k].to_bits(), y.orient[k].to_bits());
        }
        assert_eq!(x.template, y.template);
    }
    assert_eq!(b.stats.solid_fraction.to_bits(), c.stats.solid_fraction.to_bits());
    assert!(*b == c);
    // Without an expected spec any bed file loads; with another spec it is refused.
    assert!(bed::load(&p, None).is_ok());
    let other = BedSpec { seed: 12, ..tiny() };
    let e = bed::load(&p, Some(&other)).unwrap_err();
    assert!(e.contains("other inputs") && e.contains("seed=12"), "{e}");
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn flipped_byte_or_other_version_is_refused() {
    let b = bed();
    let d = scratch("damage");
    let p = d.join("bed.bin");
    bed::save(b, &p).unwrap();
    let good = std::fs::read(&p).unwrap();
    // Flip one byte in the header, the key, the payload and the checksum.
    for at in [3, 17, 40, good.len() / 2, good.len() - 100, good.len() - 1] {
        let mut bad = good.clone();
        bad[at] ^= 0x10;
        let q = d.join(format!("flip{at}.bin"));
        std::fs::write(&q, &bad).unwrap();
        let e = bed::load(&q, Some(&b.spec)).unwrap_err();
        assert!(e.contains(&q.display().to_string()), "error names the file: {e}");
    }
    let mut trunc = good.clone();
    trunc.truncate(good.len() - 9);
    std::fs::write(d.join("trunc.bin"), &trunc).unwrap();
    assert!(bed::load(&d.join("trunc.bin"), None).unwrap_err().contains("corrupt"));
    // The same bed written by another format version.
    let v2 = container::encode(bed::BED_KIND, bed::BED_FORMAT_VERSION + 1, &b.spec.key(), b).unwrap();
    std::fs::write(d.join("v2.bin"), v2).unwrap();
    let e = bed::load(&d.join("v2.bin"), None).unwrap_err();
    assert!(e.contains(&format!("format version {}", bed::BED_FORMAT_VERSION + 1)), "{e}");
    // Another kind of container.
    let other = container::encode(b"OTHER\0\0\0", bed::BED_FORMAT_VERSION, &b.spec.key(), b).unwrap();
    std::fs::write(d.join("kind.bin"), other).unwrap();
    assert!(bed::load(&d.join("kind.bin"), None).unwrap_err().contains("not a file of this kind"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn cache_loads_then_remakes_a_corrupt_file_and_says_why() {
    let spec = BedSpec { seed: 5, ..tiny() };
    let d = scratch("cache");
    let (a, o) = bed::load_or_make(&spec, &d, &mut |_, _| {}).unwrap();
    let path = match o {
        CacheOutcome::Made(p, None) => p,
        o => panic!("first call must make: {o:?}"),
    };
    let t = std::time::Instant::now();
    let (b, o) = bed::load_or_make(&spec, &d, &mut |_, _| panic!("second call must not make")).unwrap();
    assert!(matches!(o, CacheOutcome::Loaded(_)), "{o:?}");
    assert!(t.elapsed().as_secs_f64() < 1.0);
    assert!(a == b);
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x01;
    std::fs::write(&path, bytes).unwrap();
    let mut made = false;
    let (c, o) = bed::load_or_make(&spec, &d, &mut |_, _| made = true).unwrap();
    assert!(made, "a corrupt file must be remade");
    match o {
        CacheOutcome::Made(p, Some(why)) => {
            assert_eq!(p, path);
            assert!(why.contains("checksum") || why.contains("corrupt"), "{why}");
        }
        o => panic!("expected a remake with a reason, got {o:?}"),
    }
    // Deterministic: the remade bed is the bed.
    assert!(a == Bed { stats: bed::BedStats { make_seconds: a.stats.make_seconds, ..c.stats }, ..c.clone() });
    let (_, o) = bed::load_or_make(&spec, &d, &mut |_, _| panic!("must load")).unwrap();
    assert!(matches!(o, CacheOutcome::Loaded(_)));
    std::fs::remove_dir_all(d).ok();
}
