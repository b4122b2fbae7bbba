//! Bed factory tests on tiny beds: seams, determinism (seed, threads), the
//! level surface at z = 0, and refused specs.

use std::sync::OnceLock;
use wheelsoil::bed::measure::{self, Walls};
use wheelsoil::bed::{self, Bed, BedBody, BedSpec, MakeOptions, TemplateSpec};

/// A bed of a few hundred clumps: 0.45 × 0.2 m, 0.1 m deep, three blocks.
fn tiny(seed: u64) -> BedSpec {
    BedSpec {
        length: 0.45,
        width: 0.2,
        depth: 0.1,
        blocks: 3,
        template: TemplateSpec { spheres: 2, radius: 0.015, distance: 0.7, radius_ratio: 1.0 },
        seed,
        ..BedSpec::small()
    }
}

fn make(spec: &BedSpec, threads: usize) -> Bed {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| bed::make_bed(spec, &mut |_, _| {}).unwrap())
}

/// The seed-1 bed, made once on one thread and shared by the tests of this file.
fn bed1() -> &'static Bed {
    static B: OnceLock<Bed> = OnceLock::new();
    B.get_or_init(|| make(&tiny(1), 1))
}

fn bits(b: &Bed) -> Vec<u64> {
    b.bodies.iter().flat_map(|x| x.pos.iter().chain(x.orient.iter()).map(|v| v.to_bits()).collect::<Vec<_>>()).collect()
}

#[test]
fn replicated_block_adds_no_overlap_at_the_seams() {
    let spec = tiny(3);
    let tpl = vec![spec.template.template(3300.0).unwrap()];
    let (block, rep) = bed::settle_block(&spec, &tpl, &mut MakeOptions::default(), &mut |_, _| {}).unwrap();
    let lb = spec.block_length();
    let walls = Walls { floor: -spec.depth, side: Some(0.5 * spec.width), ends: None };
    // The block's own largest overlap, through its periodic boundary.
    assert!(rep.max_overlap > 0.0 && rep.max_overlap < 0.1, "block overlap {}", rep.max_overlap);
    // Bodies that straddle the periodic boundary: the seams are not trivially empty.
    let straddling =
        block.iter().filter(|b| b.spheres(&tpl).iter().any(|(c, r)| c.x - r < 0.0 || c.x + r > lb)).count();
    assert!(straddling > 5, "only {straddling} bodies cross the periodic boundary");
    let all = bed::replicate(&block, lb, spec.blocks);
    assert_eq!(all.len(), 3 * block.len());
    let seam = measure::max_overlap(&all, &tpl, [None, None], &walls);
    assert!(seam <= rep.max_overlap * (1.0 + 1e-9) + 1e-12, "seam overlap {seam} > block's own {}", rep.max_overlap);
    // The check has teeth: copies 1 % too close overlap at the seams.
    let bad = bed::replicate(&block, 0.99 * lb, spec.blocks);
    let worse = measure::max_overlap(&bad, &tpl, [None, None], &walls);
    assert!(worse > 2.0 * rep.max_overlap, "shifted copies gave only {worse}");
}

#[test]
fn same_seed_same_bed_bitwise_and_other_seed_differs() {
    let a = bed1();
    let b = make(&tiny(1), 1);
    assert_eq!(a.bodies.len(), b.bodies.len());
    assert!(bits(a) == bits(&b), "same seed gave different beds");
    let c = make(&tiny(2), 1);
    assert!(bits(a) != bits(&c), "another seed gave the same bed");
}

#[test]
fn one_and_two_threads_make_the_same_bed() {
    let a = bed1();
    let b = make(&tiny(1), 2);
    assert!(a.bodies.len() > 150, "bed too small to split work: {}", a.bodies.len());
    assert!(bits(a) == bits(&b), "1 and 2 threads made different beds");
    assert_eq!(a.stats.particles, b.stats.particles);
}

#[test]
fn surface_is_level_at_zero() {
    let b = bed1();
    let r = b.spec.template.radius;
    let top = b.bodies.iter().map(|x| x.top(&b.templates)).fold(f64::NEG_INFINITY, f64::max);
    assert!(top <= 0.0, "a body reaches z = {top} > 0");
    assert!(
        b.stats.surface_mean <= 0.0 && b.stats.surface_mean > -r,
        "mean column top {} m (radius {r})",
        b.stats.surface_mean
    );
    // Level: the column tops scatter by less than a particle length.
    assert!(b.stats.surface_std < 2.0 * r, "surface std {}", b.stats.surface_std);
    // Everything inside the bin.
    for x in &b.bodies {
        for (c, rs) in x.spheres(&b.templates) {
            assert!(
                c.z - rs > -b.spec.depth - 0.1 * rs
                    && c.x > -rs
                    && c.x < b.spec.length + rs
                    && c.y.abs() < 0.5 * b.spec.width + 0.1 * rs
            );
        }
    }
    assert!(b.stats.max_overlap_ratio < 0.1, "overlap {}", b.stats.max_overlap_ratio);
    // A granular packing (loose bounds: in a bed three particles deep the
    // central box is barely larger than a particle).
    assert!(b.stats.solid_fraction > 0.3 && b.stats.solid_fraction < 0.7, "solid fraction {}", b.stats.solid_fraction);
}

#[test]
fn bad_specs_are_refused_naming_the_field() {
    let ok = tiny(1);
    assert!(ok.validate().is_ok());
    type Case = (fn(&mut BedSpec), &'static str);
    let cases: Vec<Case> = vec![
        (|s| s.length = -1.0, "length = -1"),
        (|s| s.width = 0.0, "width = 0"),
        (|s| s.depth = f64::NAN, "depth = NaN"),
        (|s| s.blocks = 0, "blocks = 0"),
        (|s| s.blocks = 40, "blocks = 40"),
        (|s| s.template.spheres = 5, "template.spheres = 5"),
        (|s| s.template.radius = -0.01, "template.radius = -0.01"),
        (|s| s.template.distance = 2.5, "template.distance = 2.5"),
        (|s| s.dt_fraction = 1.5, "dt_fraction = 1.5"),
        (|s| s.material = "no-such-material".into(), "material = \"no-such-material\""),
        (|s| s.width = 0.05, "width = 0.05"),
    ];
    for (f, want) in cases {
        let mut s = ok.clone();
        f(&mut s);
        let e = s.validate().unwrap_err();
        assert!(e.contains(want), "error `{e}` should name `{want}`");
        let e = bed::make_bed(&s, &mut |_, _| {}).unwrap_err();
        assert!(e.contains(want), "make_bed: `{e}` should name `{want}`");
    }
}

#[test]
fn key_names_every_input() {
    let base = tiny(1);
    let k = base.key();
    let variants: Vec<fn(&mut BedSpec)> = vec![
        |s| s.length = 0.451,
        |s| s.width = 0.201,
        |s| s.depth = 0.1001,
        |s| s.blocks = 2,
        |s| s.template.spheres = 3,
        |s| s.template.radius = 0.0151,
        |s| s.template.distance = 0.71,
        |s| s.material = "1111".into(),
        |s| s.seed = 7,
        |s| s.dt_fraction = 0.1,
        |s| s.side_walls = false,
    ];
    for (i, f) in variants.into_iter().enumerate() {
        let mut s = base.clone();
        f(&mut s);
        assert_ne!(s.key(), k, "variant {i} did not change the key");
    }
    assert!(k.contains("friction_pp=0.68"), "the key holds the material's coefficients: {k}");
}

#[test]
fn bed_world_holds_the_bed_at_rest() {
    let b = bed1();
    let mut w = b.build_world(Some(1)).unwrap();
    assert_eq!(w.particles().n_bodies(), b.bodies.len());
    let t0: Vec<BedBody> = (0..b.bodies.len() as u32)
        .map(|t| {
            let k = w.body(t);
            BedBody {
                template: 0,
                pos: [k.pos.x, k.pos.y, k.pos.z],
                orient: [k.orient.w, k.orient.i, k.orient.j, k.orient.k],
            }
        })
        .collect();
    assert!(t0 == b.bodies, "the world does not hold the bed's bodies bitwise");
    w.step_n(200);
    let ke = w.kinetic_energy() / b.bodies.len() as f64;
    let m = b.templates[0].mass;
    // Mean speed well under 5 cm/s: the bed is at rest, not exploding.
    assert!(ke < 0.5 * m * 0.05f64.powi(2), "KE per particle {ke}");
}
