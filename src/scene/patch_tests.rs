//! The moving soil patch and several wheels in one DEM soil, on a small
//! tile (0.48 × 0.48 × 0.15 m of 20 mm two-sphere clumps, 320 particles;
//! the preview fidelity's particles and depth) and the paper's wheel.

use super::patch_run::{circle, drive, line, PathPoint, RunLog};
use super::run::ar1_sem;
use super::wheel::{Bin, PatchConfig, SceneConfig, WheelScene, WheelStart};
use crate::bed::{tile, BedSpec, TemplateSpec};
use crate::dem::Material;
use std::sync::OnceLock;

fn tile_bed() -> &'static crate::bed::Bed {
    static TILE: OnceLock<crate::bed::Bed> = OnceLock::new();
    TILE.get_or_init(|| {
        let spec = BedSpec {
            length: 0.48,
            width: 0.48,
            depth: 0.15,
            blocks: 1,
            template: TemplateSpec { radius: 0.020, ..TemplateSpec::default() },
            side_walls: false,
            ..BedSpec::paper()
        };
        tile::make_tile(&spec, &mut |_, _| {}).unwrap()
    })
}

fn scene(starts: Vec<WheelStart>, size: f64) -> Result<WheelScene, String> {
    let (templates, bodies) = tile::tile_bodies(tile_bed());
    let cfg = SceneConfig {
        position_mode: true,
        dt_fraction: 0.3,
        active_zone: 2.0,
        threads: Some(1),
        settle_time: 0.2,
        ramp_time: 0.0,
        starts,
        patch: Some(PatchConfig { size, track_length: 3.0 }),
        ..SceneConfig::paper()
    };
    WheelScene::new(cfg, Material::resolve("1311")?, templates, &bodies, Bin { length: 0.48, width: 0.48, depth: 0.15 })
}

fn start(p: PathPoint) -> WheelStart {
    WheelStart { x: p.x, y: p.y, heading: p.heading, camber: 0.0 }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

const H: f64 = 0.005;
const SETTLE: f64 = 0.4;

fn steps(travel: f64, v: f64) -> usize {
    ((SETTLE + travel / v) / H).round() as usize
}

#[test]
fn the_tile_is_periodic_in_x_and_y_so_copies_join_without_gaps_or_overlap() {
    let b = tile_bed();
    let t = &b.templates;
    let (lx, ly) = (b.spec.length, b.spec.width);
    // four copies side by side: the largest overlap across the seams is the block's own
    let mut four = Vec::new();
    for (i, j) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
        four.extend(
            b.bodies
                .iter()
                .map(|q| crate::bed::BedBody { pos: [q.pos[0] + i * lx, q.pos[1] + j * ly, q.pos[2]], ..*q }),
        );
    }
    let walls = crate::bed::measure::Walls { floor: -b.spec.depth, side: None, ends: None };
    let own = crate::bed::measure::max_overlap(&b.bodies, t, [Some(lx), Some(ly)], &walls);
    let joined = crate::bed::measure::max_overlap(&four, t, [Some(2.0 * lx), Some(2.0 * ly)], &walls);
    assert!(joined <= own + 1e-12, "seams add overlap: {joined} against the block's {own}");
    assert!(own < 0.1, "{own}");
    // no gap: every body lies inside the footprint and the solid fraction is the block's
    assert!(b.bodies.iter().all(|q| (0.0..lx).contains(&q.pos[0]) && (-ly / 2.0..ly / 2.0).contains(&q.pos[1])));
    assert!(b.stats.solid_fraction > 0.55, "{:?}", b.stats);
}

#[test]
fn wheel_on_a_circle_in_the_moving_patch_carries_its_load_and_is_pushed_to_the_centre() {
    // 5 m radius, 1 m/s, heading 15° into the turn, 20 % slip; 5 m of travel
    // crosses ten tiles (examples/moving_patch.rs runs the full 20 m). The
    // force to the centre is about 65 N against a standard error of 25 N on
    // the second half of a 3 m run, under 3 standard errors after a change of
    // the contact law moved it by noise: 5 m, averaged after the first third,
    // resolves it.
    let (rc, v) = (5.0, 1.0);
    let path = circle(0.0, rc, rc, v, -std::f64::consts::FRAC_PI_2, 15f64.to_radians());
    let mut s = scene(vec![start(path(0.0))], 0.8).unwrap();
    let log = drive(&mut s, &[&path], 0.2, SETTLE, H, steps(5.0, v), None, &mut |_, _| {}).unwrap();
    let p = s.patch().unwrap();
    assert!(p.st.laid > 40 && p.st.dropped > 5, "the patch moved: laid {}, dropped {}", p.st.laid, p.st.dropped);
    let from = log.outs.len() / 3;
    let fz = log.series(0, from, |o| o.force_world[2]);
    let w = s.load();
    assert!(
        (mean(&fz) - w).abs() < 3.0 * ar1_sem(&fz) + 0.02 * w,
        "Fz {} ± {} against the load {w}",
        mean(&fz),
        ar1_sem(&fz)
    );
    let inward: Vec<f64> = log.outs[from..]
        .iter()
        .map(|o| {
            let (dx, dy) = (-o[0].x, rc - o[0].y);
            (o[0].force_world[0] * dx + o[0].force_world[1] * dy) / dx.hypot(dy)
        })
        .collect();
    assert!(mean(&inward) > 3.0 * ar1_sem(&inward), "force to the centre {} ± {}", mean(&inward), ar1_sem(&inward));
    // the soil under the wheel is soil: a steady sinkage, well under a radius
    let sink = log.series(0, from, |o| o.sinkage);
    assert!(mean(&sink) > 0.005 && mean(&sink) < 0.5 * s.radius(), "sinkage {}", mean(&sink));
}

/// Each step's deviation from the mean of its ±10 neighbours, split into
/// steps where the patch laid or dropped tiles and the others.
fn deviations(log: &RunLog, f: usize) -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = log.outs.iter().map(|o| o[0].force_world[f]).collect();
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for n in (log.outs.len() / 4).max(10)..x.len().saturating_sub(10) {
        let local = (mean(&x[n - 10..n]) + mean(&x[n + 1..n + 11])) / 2.0;
        let d = (x[n] - local).abs();
        if log.changed[n] {
            on.push(d)
        } else {
            off.push(d)
        }
    }
    (on, off)
}

#[test]
fn the_patch_moving_causes_no_force_jump_beyond_the_noise() {
    let path = line(0.0, 0.0, 0.3, 1.0, 0.2);
    let mut s = scene(vec![start(path(0.0))], 0.8).unwrap();
    let log = drive(&mut s, &[&path], 0.2, SETTLE, H, steps(2.0, 1.0), None, &mut |_, _| {}).unwrap();
    for (f, name) in [(0, "Fx"), (2, "Fz")] {
        let (on, off) = deviations(&log, f);
        assert!(on.len() >= 5, "{} steps with tile changes", on.len());
        let (m_on, m_off) = (mean(&on), mean(&off));
        let sem = ar1_sem(&on).hypot(ar1_sem(&off));
        assert!(
            m_on < m_off + 3.0 * sem,
            "{name}: deviation {m_on} N on tile changes against {m_off} N elsewhere (± {sem})"
        );
    }
}

/// Height of the highest body centre in the box 5 to 15 cm ahead of the
/// wheel's rim, across its width: the soil the wheel is about to meet.
fn ground_ahead(s: &WheelScene, k: usize) -> f64 {
    let wb = s.wheel_k(k);
    let (c, r, b) = (wb.centre, s.radius(), 0.1699);
    s.body_positions()
        .iter()
        .filter(|p| (p.y - c.y).abs() < b / 2.0 && p.x > c.x + r + 0.05 && p.x < c.x + r + 0.15)
        .map(|p| p.z)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Two wheels 1.2 m apart on one line, each carrying the load (the height
/// follows it): once past the front wheel's start, the rear wheel meets the
/// ground the front wheel left, lowered by its rut, and it sinks below the
/// original surface further than the front wheel does, each pass adding to
/// the rut (multi-pass sinkage). A rear wheel that met fresh soil would see
/// the front wheel's ground and sinkage.
#[test]
fn the_rear_wheel_of_two_in_line_runs_in_the_front_wheels_rut() {
    let gap = 1.2;
    let front = line(gap, 0.0, 0.0, 1.0, 0.2);
    let rear = line(0.0, 0.0, 0.0, 1.0, 0.2);
    let mut s = scene(vec![start(front(0.0)), start(rear(0.0))], 0.8).unwrap();
    // travel 1.5 .. 2.5 m: the rear wheel (and the soil ahead of it) well inside the rut
    let (a, b) = (((SETTLE + 1.5) / H) as usize, ((SETTLE + 2.5) / H) as usize);
    let mut ahead = [Vec::new(), Vec::new()];
    let mut watch = |n: usize, s: &WheelScene| {
        if n >= a && n.is_multiple_of(10) {
            for (k, v) in ahead.iter_mut().enumerate() {
                v.push(ground_ahead(s, k));
            }
        }
    };
    let log = drive(&mut s, &[&front, &rear], 0.2, SETTLE, H, b, None, &mut watch).unwrap();
    let (gf, gr) = (mean(&ahead[0]), mean(&ahead[1]));
    let e = ar1_sem(&ahead[0]).hypot(ar1_sem(&ahead[1]));
    assert!(gr < gf - 0.01 && gr < gf - 3.0 * e, "ground ahead: rear {gr} m, front {gf} m (± {e})");
    let sink = |k| log.series(k, a, |o| o.sinkage);
    let (f, r) = (mean(&sink(0)), mean(&sink(1)));
    eprintln!(
        "ground ahead: front {gf:.4}, rear {gr:.4} (± {e:.4}) m; sinkage: front {f:.4} ± {:.4}, rear {r:.4} ± {:.4} m",
        ar1_sem(&sink(0)),
        ar1_sem(&sink(1))
    );
    assert!(r > f, "sinkage below the original surface: rear {r} m, front {f} m");
}

#[test]
fn two_wheels_and_the_patch_save_and_restore_bitwise() {
    let a = line(0.0, 0.5, 0.0, 2.0, 0.0);
    let b = line(0.0, -0.5, 0.0, 2.0, 0.0);
    let mut s = scene(vec![start(a(0.0)), start(b(0.0))], 0.8).unwrap();
    drive(&mut s, &[&a, &b], 0.1, 0.0, H, 40, None, &mut |_, _| {}).unwrap();
    let saved = s.save();
    let laid = s.patch().unwrap().st.laid;
    let a2 = |t: f64| a(t + 40.0 * H);
    let b2 = |t: f64| b(t + 40.0 * H);
    let want = drive(&mut s, &[&a2, &b2], 0.1, 0.0, H, 40, None, &mut |_, _| {}).unwrap();
    assert!(s.patch().unwrap().st.laid > laid, "tiles were laid after the save");
    let mut r = WheelScene::from_bytes(&saved).unwrap();
    assert_eq!(r.wheel_count(), 2);
    let got = drive(&mut r, &[&a2, &b2], 0.1, 0.0, H, 40, None, &mut |_, _| {}).unwrap();
    let bits = |l: &RunLog| -> Vec<u64> {
        l.outs.iter().flatten().flat_map(|o| o.force_world.iter().chain(&o.moment_world).map(|x| x.to_bits())).collect()
    };
    assert!(bits(&got) == bits(&want), "the restored scene diverged");
    assert_eq!(r.patch().unwrap().st, s.patch().unwrap().st);
}

#[test]
fn wheels_that_overlap_at_the_start_are_refused() {
    let e = scene(
        vec![
            WheelStart { x: 0.0, y: 0.0, heading: 0.0, camber: 0.0 },
            WheelStart { x: 0.3, y: 0.05, heading: 0.0, camber: 0.0 },
        ],
        0.8,
    )
    .err()
    .unwrap();
    assert!(e.contains("wheels 0 and 1 overlap at the start"), "{e}");
    let mut s = scene(
        vec![
            WheelStart { x: 0.0, y: 0.0, heading: 0.0, camber: 0.0 },
            WheelStart { x: 0.0, y: 0.5, heading: 0.0, camber: 0.0 },
        ],
        0.8,
    )
    .unwrap();
    let e = s.advance_placed_many(H, &[]).unwrap_err();
    assert!(e.message.contains("0 wheel states for 2 wheels"), "{}", e.message);
}
