//! Instances share nothing (README, "FMI behaviour"): four instances stepped
//! from four threads at once give bitwise the outputs of the same four runs
//! one after the other, for both soil models.

mod fmi_c;

use fmi_c::*;
use std::sync::{Arc, Barrier};
use std::time::Instant;

/// Four different Bekker/Janosi runs: a slip ramp, side slip, towed, and
/// self-propelled on the other material; 2,000 steps of 1 ms.
fn bekker_run(k: usize, start: Option<&Barrier>) -> Trace {
    let f = Fmu::new(&format!("bekker{k}"), false);
    f.setup(0.0);
    f.enter_init();
    f.set_integer(&[vr("soil_model"), vr("drive_mode")], &[1, [1, 1, 2, 3][k]]);
    f.set_string(&[vr("material")], &[["1311", "1311", "1311", "1111"][k]]);
    f.set_real(&[vr("output.filter_window")], &[[0.0, 0.01, 0.0, 0.005][k]]);
    f.exit_init();
    if let Some(b) = start {
        b.wait();
    }
    let vin = [vr("v_travel"), vr("omega"), vr("slip_angle")];
    let h = 1e-3;
    let mut trace = Vec::new();
    for s in 0..2000 {
        let x = s as f64 / 2000.0;
        let input = match k {
            0 => [0.365 * 0.26745 * (1.05 - 0.6 * x), 0.365, 0.0],
            1 => [0.08, 0.365, 0.2 * x],
            2 => [0.05 + 0.05 * x, 0.0, 0.05],
            _ => [0.0, 0.2 + 0.3 * x, -0.1],
        };
        f.set_real(&vin, &input);
        f.do_step(s as f64 * h, h);
        trace.push(outputs_bits(&f));
    }
    f.terminate();
    trace
}

/// Four DEM runs on the default scene, one DEM thread each, 0.05 s in steps
/// of 0.01 s. No settling and a short ramp, so that the wheel lands and the
/// inputs (different per instance) act within the run.
fn dem_run(k: usize, start: Option<&Barrier>) -> Trace {
    let f = Fmu::new(&format!("dem{k}"), false);
    f.setup(0.0);
    f.enter_init();
    f.set_integer(&[vr("soil_model"), vr("dem.threads")], &[2, 1]);
    f.set_real(&[vr("dem.settle_time"), vr("dem.ramp_time")], &[0.0, 0.01]);
    let input = [[0.2, 0.9, 0.0], [0.3, 0.9, 0.1], [0.1, 1.2, -0.2], [0.25, 0.5, 0.05]][k];
    f.set_real(&[vr("v_travel"), vr("omega"), vr("slip_angle")], &input);
    f.exit_init();
    if let Some(b) = start {
        b.wait();
    }
    let h = 0.01;
    let mut trace = Vec::new();
    for s in 0..5 {
        f.do_step(s as f64 * h, h);
        trace.push(outputs_bits(&f));
    }
    f.terminate();
    trace
}

fn sequential_then_parallel(run: fn(usize, Option<&Barrier>) -> Trace) -> (Vec<Trace>, Vec<Trace>, f64, f64) {
    let t0 = Instant::now();
    let seq: Vec<Trace> = (0..4).map(|k| run(k, None)).collect();
    let t_seq = t0.elapsed().as_secs_f64();
    let barrier = Arc::new(Barrier::new(4));
    let t0 = Instant::now();
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let b = barrier.clone();
            std::thread::Builder::new().name(format!("instance-{k}")).spawn(move || run(k, Some(&b))).unwrap()
        })
        .collect();
    let par: Vec<Trace> = handles.into_iter().map(|h| h.join().expect("an instance's thread panicked")).collect();
    (seq, par, t_seq, t0.elapsed().as_secs_f64())
}

fn assert_same(seq: &[Trace], par: &[Trace], what: &str) {
    // The four runs must differ from each other, or the comparison could not
    // see one instance's state leak into another's.
    for a in 0..4 {
        for b in a + 1..4 {
            assert_ne!(seq[a].last(), seq[b].last(), "{what}: runs {a} and {b} end with the same outputs");
        }
    }
    for k in 0..4 {
        assert_eq!(seq[k].len(), par[k].len());
        for (s, (x, y)) in seq[k].iter().zip(&par[k]).enumerate() {
            assert_eq!(x, y, "{what}: instance {k}, step {s}: threaded outputs differ from the sequential run");
        }
    }
}

#[test]
fn four_bekker_instances_on_four_threads_equal_sequential_runs() {
    let (seq, par, ts, tp) = sequential_then_parallel(bekker_run);
    assert_same(&seq, &par, "bekker");
    eprintln!("bekker: 4 x 2,000 steps, sequential {ts:.2} s, four threads {tp:.2} s");
}

#[test]
fn four_dem_instances_on_four_threads_equal_sequential_runs() {
    let (seq, par, ts, tp) = sequential_then_parallel(dem_run);
    // The wheel must be in the soil by the end, or the four runs compare
    // nothing but the start-up.
    let contacts_at = deterministic_real_outputs().len();
    for (k, t) in seq.iter().enumerate() {
        let contacts = t.last().unwrap()[contacts_at] as u32 as i32;
        assert!(contacts > 0, "dem instance {k}: no wheel contacts after 0.05 s");
    }
    assert_same(&seq, &par, "dem");
    eprintln!("dem: 4 x 0.05 s, sequential {ts:.2} s, four threads {tp:.2} s");
}
