//! A random-call fuzzer of the FMI layer, in process, deterministic.
//!
//! Each seed drives up to three instances with thousands of calls: any of the
//! 34 functions, in any state, with random value references (valid and not),
//! random values (NaN, ±Inf, out of range, unknown enumeration items), NULL
//! arrays, strings and components, FMU states got, set, freed, serialised and
//! deserialised from real, truncated, bit-flipped, re-checksummed and random
//! blobs. A reference model of the FMI 2.0 Co-Simulation state machine (the
//! standard's table of allowed calls per state) and of this FMU's documented
//! rules (README, "FMI behaviour") predicts every status, every value read
//! back, and what the logger must hear. After each seed, every instance left
//! is reset and must then run a valid sequence bitwise equal to a fresh
//! instance's, and so must a new instance.
//!
//! On a failure the message names the seed, the call number and the last
//! calls. `WHEELSOIL_FUZZ_SEEDS=a,b,..` picks seeds, `WHEELSOIL_FUZZ_CALLS=n`
//! the calls per seed, and `WHEELSOIL_FUZZ_TRACE=1` writes every call to
//! stderr before it is made (for a crash, which leaves no panic message).
//!
//! The tests are in this file, so that their names are those of the test
//! binary's root; what they use is in modules: `model` (the reference model),
//! `fuzzer` (its state, the checks, the loop), `calls` (the random calls),
//! `driver` (seeds, threads, the valid sequence), `payloads` (rewritten
//! state blobs).

mod calls;
#[path = "../common/mod.rs"]
mod common;
mod driver;
#[path = "../fmi_c/mod.rs"]
mod fmi_c;
mod fuzzer;
mod model;
mod payloads;

use driver::{calls, count, fuzz_seed, seeds, valid_sequence};
use fmi_c::*;
use fuzzer::status_name;
use model::{St, Stats};
use payloads::rewritten_payloads;
use std::sync::Arc;
use std::time::Instant;

#[test]
fn random_calls_agree_with_the_state_machine_and_a_valid_sequence_works_afterwards() {
    let reference = Arc::new(valid_sequence(&Fmu::new("reference", false)));
    let t0 = Instant::now();
    let mut total = Stats::default();
    let seeds = seeds();
    let n = calls();
    for &seed in &seeds {
        let s = fuzz_seed(seed, n, reference.clone());
        for (k, v) in s.calls {
            *total.calls.entry(k).or_default() += v;
        }
        for (k, v) in s.states {
            *total.states.entry(k).or_default() += v;
        }
        total.total += s.total;
    }
    eprintln!(
        "{} calls over {} seeds in {:.1} s; calls per state {:?}",
        total.total,
        seeds.len(),
        t0.elapsed().as_secs_f64(),
        total.states
    );
    for ((f, st), k) in &total.calls {
        eprintln!("  {f} {}: {k}", status_name(*st));
    }
    // The fuzzer must reach what it is meant to test; with the default seeds
    // and calls it does by a wide margin. A fuzzer that stopped reaching a
    // state or a path would otherwise pass vacuously.
    if seeds.len() * n >= 20_000 {
        for st in
            [St::Instantiated, St::Init, St::StepComplete, St::StepFailed, St::StepCanceled, St::Terminated, St::Error]
        {
            assert!(
                total.states.get(&st).copied().unwrap_or(0) >= 20,
                "only {:?} calls in {st:?}",
                total.states.get(&st)
            );
        }
        for (f, st, min) in [
            ("fmi2DoStep", OK, 1000),
            ("fmi2DoStep", ERROR, 500),
            ("fmi2ExitInitializationMode", OK, 100),
            ("fmi2ExitInitializationMode", ERROR, 50),
            ("fmi2SetReal", OK, 300),
            ("fmi2SetReal", ERROR, 300),
            ("fmi2SetInteger", OK, 50),
            ("fmi2SetString", OK, 50),
            ("fmi2GetReal", OK, 200),
            ("fmi2GetString", OK, 20),
            ("fmi2SetFMUstate", OK, 100),
            ("fmi2SerializeFMUstate", OK, 100),
            ("fmi2DeSerializeFMUstate", OK, 100),
            ("fmi2DeSerializeFMUstate", ERROR, 100),
            ("fmi2FreeFMUstate", OK, 50),
            ("fmi2Instantiate", OK, 20),
            ("fmi2Instantiate", ERROR, 10),
            ("fmi2GetRealStatus", OK, 20),
            ("fmi2Reset", OK, 50),
        ] {
            assert!(
                count(&total, f, st) >= min,
                "{f} returned {} only {} times",
                status_name(st),
                count(&total, f, st)
            );
        }
    }
}

/// A state payload changed behind a valid checksum reaches the decoder:
/// whatever it decodes to, no call returns fmi2Fatal, hangs or crashes; a
/// state restored holds only parameter and input values fmi2Set* accepts
/// (the FMI layer checks them, regression: a NaN bekker.c, a negative
/// wheel.load were restored as they came); and a valid sequence works after
/// fmi2Reset.
#[test]
fn state_payloads_rewritten_behind_a_valid_checksum_never_crash_or_restore_refused_values() {
    let t0 = Instant::now();
    let (decoded, restored, stepped) = rewritten_payloads(false);
    eprintln!(
        "4000 rewritten payloads in {:.1} s: {decoded} decoded, {restored} restored, {stepped} stepped",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        decoded > 500 && restored > 500 && stepped > 200,
        "{decoded} decoded, {restored} restored, {stepped} stepped"
    );
}

/// Regression (src/soil/mod.rs `restore_state` took any filter history and
/// scene that decoded, e.g. a NaN in the filter's history): NaN outputs after
/// restoring such a state and stepping. The model now checks what it restores.
#[test]
fn model_state_rewritten_behind_a_valid_checksum_gives_finite_outputs() {
    rewritten_payloads(true);
}

// ---------------------------------------------------------------- regressions

fn in_state(name: &str, st: St) -> Fmu {
    let f = Fmu::new(name, true);
    if st == St::Instantiated {
        return f;
    }
    f.setup(0.0);
    f.enter_init();
    if st == St::Init {
        return f;
    }
    f.exit_init();
    if st == St::Terminated {
        f.terminate();
    }
    f
}

fn errors(f: &Fmu) -> Vec<String> {
    f.sink.take().into_iter().filter(|r| r.status == ERROR).filter_map(|r| r.message).collect()
}

/// Regression: fmi2Set* with n > 0 and a NULL value array returned fmi2Error
/// before the state check and said nothing; now the wrong state is reported
/// as such, and in a right state the error names the NULL array.
#[test]
fn set_with_a_null_value_array_says_why() {
    let real = [vr("v_travel")];
    let int = [vr("drive_mode")];
    let string = [vr("material")];
    for st in [St::Init, St::StepComplete, St::Terminated] {
        let f = in_state("nullset", st);
        f.sink.clear();
        let calls: [(&str, Status); 4] = unsafe {
            [
                ("fmi2SetReal", fmi2SetReal(f.c, real.as_ptr(), 1, std::ptr::null())),
                ("fmi2SetInteger", fmi2SetInteger(f.c, int.as_ptr(), 1, std::ptr::null())),
                ("fmi2SetBoolean", fmi2SetBoolean(f.c, real.as_ptr(), 1, std::ptr::null())),
                ("fmi2SetString", fmi2SetString(f.c, string.as_ptr(), 1, std::ptr::null())),
            ]
        };
        let log = errors(&f);
        for (k, (name, got)) in calls.iter().enumerate() {
            assert_eq!(*got, ERROR, "{name} with NULL values in {st:?}");
            let want = if st == St::Terminated {
                format!("{name}: Illegal call sequence.")
            } else {
                format!("{name}: NULL array of values")
            };
            assert_eq!(log.get(k), Some(&want), "{name} in {st:?}: log {log:?}");
        }
        assert_eq!(log.len(), 4, "{log:?}");
        // Nothing changed: the next valid call works.
        if st != St::Terminated {
            f.set_real(&real, &[0.05]);
            assert_eq!(f.get_real(&real), [0.05]);
        }
    }
}

/// Regression: a step from a finite t by a finite h whose end overflowed to
/// +Inf was accepted; the FMU's time became infinite, and then every finite
/// communication point was "within the tolerance" of it.
#[test]
fn a_step_that_would_end_at_an_infinite_time_is_refused() {
    let f = in_state("overflow", St::StepComplete);
    f.do_step(0.0, f64::MAX);
    f.sink.clear();
    assert_eq!(unsafe { fmi2DoStep(f.c, f64::MAX, f64::MAX, 0) }, ERROR);
    let log = errors(&f);
    assert!(log.len() == 1 && log[0].contains("not a finite time"), "{log:?}");
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert_eq!(t, f64::MAX, "the refused step changed the time");
    assert_eq!(unsafe { fmi2DoStep(f.c, 1.0, 0.01, 0) }, ERROR, "a step from t = 1 at time {t}");
    // The instance is still usable at its time.
    f.do_step(f64::MAX, 1.0);
}

/// Regression (src/soil/mod.rs: `dem.wall_per_sim` = wall time / h): +Inf
/// after a step with a subnormal h, which is > 0 and so a valid step.
#[test]
fn wall_per_sim_is_finite_after_a_subnormal_step() {
    let f = in_state("subnormal", St::StepComplete);
    f.do_step(0.0, 5e-324);
    let x = f.get_real(&[vr("dem.wall_per_sim")])[0];
    assert!(x.is_finite(), "dem.wall_per_sim = {x}");
}

/// Regression (src/soil/mod.rs `Filter::push`): with a filter window, a
/// step ending at a time so large that end − window rounds to end dropped its
/// own sample and divided 0 by 0: NaN in the ten filtered outputs.
#[test]
fn filtered_outputs_are_finite_at_a_huge_time() {
    let f = Fmu::new("huge", true);
    f.setup(1e17);
    f.enter_init();
    f.set_real(&[vr("output.filter_window")], &[0.05]);
    f.exit_init();
    f.do_step(1e17, 0.01);
    let x = f.get_real(&deterministic_real_outputs());
    assert!(x.iter().all(|x| x.is_finite()), "outputs at t = 1e17 with a 0.05 s filter: {x:?}");
}
