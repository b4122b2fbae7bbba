//! Running the fuzzer: a valid sequence every instance must still run
//! afterwards, the seeds and calls to run, one seed on its own thread.

use crate::fmi_c::*;
use crate::fuzzer::Fuzz;
use crate::model::Stats;
use std::os::raw::c_void;
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

const DEFAULT_SEEDS: [u64; 16] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16];
const DEFAULT_CALLS: usize = 40_000;
/// A seed that takes longer than this is reported as a hang.
const HANG: Duration = Duration::from_secs(120);

/// Instantiated instance → setup, init with the Bekker/Janosi model, 30 steps
/// with varying slip and side slip, a rollback to step 10 and a replay;
/// returns every output after every step.
pub(crate) fn valid_sequence(f: &Fmu) -> Trace {
    let vin = [vr("v_travel"), vr("omega"), vr("slip_angle")];
    f.setup(0.0);
    f.enter_init();
    f.set_integer(&[vr("soil_model"), vr("drive_mode")], &[1, 1]);
    f.set_string(&[vr("material")], &["1311"]);
    f.set_real(&vin, &[0.08, 0.365, 0.0]);
    f.exit_init();
    let h = 0.01;
    let mut trace = Vec::new();
    let mut state: *mut c_void = std::ptr::null_mut();
    let input = |k: usize| [0.09 - 0.002 * k as f64, 0.365, 0.01 * (k % 7) as f64];
    for k in 0..30 {
        if k == 10 {
            assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
        }
        f.set_real(&vin, &input(k));
        f.do_step(k as f64 * h, h);
        let out = outputs_bits(f);
        for x in f.get_real(&real_outputs()) {
            assert!(x.is_finite(), "valid sequence: output {x}");
        }
        trace.push(out);
    }
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, state) }, OK, "{:?}", f.sink.take());
    for (k, want) in trace.iter().enumerate().skip(10) {
        f.set_real(&vin, &input(k));
        f.do_step(k as f64 * h, h);
        assert_eq!(outputs_bits(f), *want, "replay after a rollback differs at step {k}");
    }
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, OK);
    f.terminate();
    trace
}

pub(crate) fn seeds() -> Vec<u64> {
    match std::env::var("WHEELSOIL_FUZZ_SEEDS") {
        Ok(s) => {
            s.split(',').map(|x| x.trim().parse().expect("WHEELSOIL_FUZZ_SEEDS: comma-separated integers")).collect()
        }
        Err(_) => DEFAULT_SEEDS.to_vec(),
    }
}

pub(crate) fn calls() -> usize {
    std::env::var("WHEELSOIL_FUZZ_CALLS")
        .map_or(DEFAULT_CALLS, |s| s.parse().expect("WHEELSOIL_FUZZ_CALLS: an integer"))
}

/// One seed on its own thread, so that a hang is reported (with the call it
/// hangs in) instead of stalling the test run.
pub(crate) fn fuzz_seed(seed: u64, calls: usize, reference: Arc<Trace>) -> Stats {
    let progress = Arc::new(Mutex::new(String::new()));
    let (tx, rx) = mpsc::channel();
    let p = progress.clone();
    let worker = std::thread::Builder::new()
        .name(format!("fuzz-seed-{seed}"))
        .spawn(move || {
            let mut fz = Fuzz::new(seed, p);
            fz.run(calls);
            let seed = fz.seed;
            let (insts, stats) = fz.into_instances();
            // A valid sequence works afterwards, on every fuzzed instance once
            // reset (whatever state it was left in) and on a new one.
            for inst in insts {
                let st = unsafe { fmi2Reset(inst.fmu.c) };
                assert_eq!(st, OK, "seed {seed}: fmi2Reset of {} left in {:?}", inst.name, inst.m.st);
                inst.fmu.sink.clear();
                let trace = valid_sequence(&inst.fmu);
                assert!(
                    trace == *reference,
                    "seed {seed}: the valid sequence on the reset {} differs from a fresh instance",
                    inst.name
                );
            }
            let fresh = Fmu::new("after", false);
            assert!(valid_sequence(&fresh) == *reference, "seed {seed}: the valid sequence on a new instance differs");
            let _ = tx.send(stats);
        })
        .unwrap();
    match rx.recv_timeout(HANG) {
        Ok(stats) => {
            worker.join().unwrap();
            stats
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Err(e) => std::panic::resume_unwind(e),
            Ok(()) => unreachable!(),
        },
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("fuzz seed {seed} hangs (over {HANG:?}) in: {}", progress.lock().unwrap())
        }
    }
}

pub(crate) fn count(stats: &Stats, f: &str, st: Status) -> usize {
    stats.calls.get(&(f, st)).copied().unwrap_or(0)
}
