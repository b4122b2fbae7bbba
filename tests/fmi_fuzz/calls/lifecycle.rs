//! Random calls of the life of an instance: fmi2Instantiate and
//! fmi2FreeInstance (also without an instance), the mode changes,
//! and fmi2SetDebugLogging.

use crate::fmi_c::*;
use crate::fuzzer::Fuzz;
use crate::model::{allowed, physics_safe, Inst, Snap, St, Want, CATEGORIES, F};
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};

impl Fuzz {
    // ------------------------------------------------------------ instances

    pub(crate) fn op_instantiate(&mut self) {
        let r = &mut self.rng;
        let valid_name = format!("fuzz{}", self.created);
        let (name, name_ok): (Option<Vec<u8>>, bool) = match r.below(10) {
            0 => (None, false),
            1 => (Some(vec![]), false),
            2 => (Some(vec![0xff, 0xfe, b'x']), false),
            3 => (Some(format!("%s%n{}", self.created).into_bytes()), true),
            _ => (Some(valid_name.into_bytes()), true),
        };
        let guid = guid();
        let (guid_s, guid_ok): (Option<Vec<u8>>, bool) = match r.below(12) {
            0 => (None, false),
            1 => (Some(vec![]), false),
            2 => {
                let mut g = guid.as_bytes().to_vec();
                let k = 1 + r.below(g.len() - 2);
                g[k] = if g[k] == b'0' { b'1' } else { b'0' };
                (Some(g), false)
            }
            _ => (Some(guid.as_bytes().to_vec()), true),
        };
        let ty = if r.chance(0.85) { 1 } else { r.pick(&[0, 2, -1, 1 << 20]) };
        let resources_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/resources");
        let res: Option<Vec<u8>> = match r.below(10) {
            0 => None,
            1 => Some(vec![]),
            2 => Some(b"file:///nonexistent/wheelsoil".to_vec()),
            3 => Some(format!("file://{resources_dir}").into_bytes()),
            4 => Some(format!("file:{resources_dir}").into_bytes()),
            5 => Some(b"http://example.com/resources".to_vec()),
            6 => Some(b"file://hostonly".to_vec()),
            7 => Some(b"file:///%zz/%E2%82".to_vec()),
            8 => Some(vec![b'f', b'i', b'l', b'e', b':', 0xc3, 0x28]),
            _ => Some(b"file:relative/path%s%n".to_vec()),
        };
        let callbacks_kind = if r.chance(0.9) { 0 } else { 1 + r.below(2) };
        let visible = r.pick(&[0, 1, 7]);
        let logging_on = r.chance(0.5);

        let sink = Box::new(Sink::default());
        let callbacks = Box::new(Callbacks {
            logger: if callbacks_kind == 2 { None } else { Some(record_logger) },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let cs = |b: &Option<Vec<u8>>| b.as_ref().map(|b| CString::new(b.clone()).unwrap());
        let (name_c, guid_c, res_c) = (cs(&name), cs(&guid_s), cs(&res));
        let p = |c: &Option<CString>| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr());
        let cb_ptr: *const Callbacks = if callbacks_kind == 1 { std::ptr::null() } else { &*callbacks };
        let expect = callbacks_kind == 0 && name_ok && guid_ok && ty == 1;
        self.begin(
            None,
            format!(
                "fmi2Instantiate(name {:?}, type {ty}, guid {:?}, resources {:?}, callbacks {}, visible {visible}, loggingOn {logging_on})",
                name.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                guid_s.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                res.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                ["ok", "NULL", "no logger"][callbacks_kind]
            ),
        );
        let c = unsafe { fmi2Instantiate(p(&name_c), ty, p(&guid_c), p(&res_c), cb_ptr, visible, logging_on as c_int) };
        *self.stats.calls.entry(("fmi2Instantiate", if c.is_null() { ERROR } else { OK })).or_default() += 1;
        let recs = sink.take();
        if c.is_null() {
            if expect {
                self.fail(format!("fmi2Instantiate returned NULL; log {recs:?}"));
            }
            if callbacks_kind == 0 && !recs.iter().any(|r| r.status == ERROR) {
                self.fail(format!("fmi2Instantiate returned NULL without saying why: {recs:?}"));
            }
            return;
        }
        if !expect {
            unsafe { fmi2FreeInstance(c) };
            self.fail("fmi2Instantiate returned an instance where it must refuse".into());
        }
        if recs.iter().any(|r| r.status == ERROR) {
            self.fail(format!("fmi2Instantiate succeeded but logged errors: {recs:?}"));
        }
        if recs.iter().any(|r| r.format.as_deref() != Some("%s")) || (!logging_on && !recs.is_empty()) {
            self.fail(format!("fmi2Instantiate with loggingOn = {logging_on} logged {recs:?}"));
        }
        self.created += 1;
        let name = String::from_utf8(name.unwrap()).unwrap();
        self.insts.push(Inst {
            fmu: Fmu { c, sink, callbacks },
            name,
            m: Snap::fresh(),
            log_on: [true, logging_on, logging_on, logging_on],
            no_restore_before: f64::NEG_INFINITY,
            states: HashMap::new(),
        });
    }

    pub(crate) fn op_free_instance(&mut self, i: usize) {
        self.begin(Some(i), "fmi2FreeInstance()".into());
        let inst = self.insts.swap_remove(i);
        self.dead.extend(inst.states.keys());
        drop(inst);
    }

    /// Any function with a NULL component or with a block that is not an instance.
    pub(crate) fn op_no_instance(&mut self) {
        let c: Comp = if self.rng.chance(0.5) { std::ptr::null_mut() } else { self.fake.as_mut_ptr() as Comp };
        let which = self.rng.below(31);
        self.begin(None, format!("function {which} with component {c:?}"));
        let mut vr = [1u32];
        let mut r = [0.0f64];
        let mut k = [0 as c_int];
        let mut s: [*const c_char; 1] = [std::ptr::null()];
        let mut st: *mut c_void = std::ptr::null_mut();
        let mut size = 0usize;
        let mut buf = [0 as c_char; 16];
        let (name, got): (&'static str, Status) = unsafe {
            match which {
                0 => ("fmi2SetDebugLogging", fmi2SetDebugLogging(c, 1, 0, std::ptr::null())),
                1 => ("fmi2SetupExperiment", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)),
                2 => ("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c)),
                3 => ("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c)),
                4 => ("fmi2Terminate", fmi2Terminate(c)),
                5 => ("fmi2Reset", fmi2Reset(c)),
                6 => ("fmi2GetReal", fmi2GetReal(c, vr.as_ptr(), 1, r.as_mut_ptr())),
                7 => ("fmi2GetInteger", fmi2GetInteger(c, vr.as_ptr(), 1, k.as_mut_ptr())),
                8 => ("fmi2GetBoolean", fmi2GetBoolean(c, vr.as_ptr(), 1, k.as_mut_ptr())),
                9 => ("fmi2GetString", fmi2GetString(c, vr.as_ptr(), 1, s.as_mut_ptr())),
                10 => ("fmi2SetReal", fmi2SetReal(c, vr.as_ptr(), 1, r.as_ptr())),
                11 => ("fmi2SetInteger", fmi2SetInteger(c, vr.as_ptr(), 1, k.as_ptr())),
                12 => ("fmi2SetBoolean", fmi2SetBoolean(c, vr.as_ptr(), 1, k.as_ptr())),
                13 => ("fmi2SetString", fmi2SetString(c, vr.as_mut_ptr(), 1, s.as_ptr())),
                14 => ("fmi2GetFMUstate", fmi2GetFMUstate(c, &mut st)),
                15 => ("fmi2SetFMUstate", fmi2SetFMUstate(c, st)),
                16 => ("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &mut st)),
                17 => ("fmi2SerializedFMUstateSize", fmi2SerializedFMUstateSize(c, st, &mut size)),
                18 => ("fmi2SerializeFMUstate", fmi2SerializeFMUstate(c, st, buf.as_mut_ptr(), 16)),
                19 => ("fmi2DeSerializeFMUstate", fmi2DeSerializeFMUstate(c, buf.as_ptr(), 16, &mut st)),
                20 => (
                    "fmi2GetDirectionalDerivative",
                    fmi2GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, r.as_ptr(), r.as_mut_ptr()),
                ),
                21 => (
                    "fmi2SetRealInputDerivatives",
                    fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, k.as_ptr(), r.as_ptr()),
                ),
                22 => (
                    "fmi2GetRealOutputDerivatives",
                    fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, k.as_ptr(), r.as_mut_ptr()),
                ),
                23 => ("fmi2DoStep", fmi2DoStep(c, 0.0, 0.01, 0)),
                24 => ("fmi2CancelStep", fmi2CancelStep(c)),
                25 => ("fmi2GetStatus", fmi2GetStatus(c, 0, k.as_mut_ptr())),
                26 => ("fmi2GetRealStatus", fmi2GetRealStatus(c, 2, r.as_mut_ptr())),
                27 => ("fmi2GetIntegerStatus", fmi2GetIntegerStatus(c, 0, k.as_mut_ptr())),
                28 => ("fmi2GetBooleanStatus", fmi2GetBooleanStatus(c, 3, k.as_mut_ptr())),
                29 => ("fmi2GetStringStatus", fmi2GetStringStatus(c, 0, s.as_mut_ptr())),
                _ => {
                    fmi2FreeInstance(c);
                    ("fmi2FreeInstance", ERROR)
                }
            }
        };
        self.judge_no_instance(name, got);
        if self.fake.iter().any(|w| *w != 0) {
            self.fail(format!("{name} wrote into a block that is not an instance"));
        }
        if !st.is_null() || r[0] != 0.0 || k[0] != 0 || !s[0].is_null() || size != 0 {
            self.fail(format!("{name} without an instance wrote an output"));
        }
    }

    pub(crate) fn op_platform(&mut self) {
        self.begin(None, "fmi2GetTypesPlatform / fmi2GetVersion".into());
        let (p, v) = unsafe { (CStr::from_ptr(fmi2GetTypesPlatform()), CStr::from_ptr(fmi2GetVersion())) };
        if p.to_bytes() != b"default" || v.to_bytes() != b"2.0" {
            self.fail(format!("platform {p:?}, version {v:?}"));
        }
    }

    // ------------------------------------------------------------ lifecycle

    pub(crate) fn op_setup(&mut self, i: usize) {
        let r = &mut self.rng;
        let any = r.f() * 10.0;
        let start = if r.chance(0.6) { 0.0 } else { r.pick(&[1.5, -2.0, 1e6, -0.0, f64::NAN, f64::INFINITY, any]) };
        let stop_def = r.pick(&[0, 1, 1, 5]);
        let stop = r.pick(&[start + 100.0, start + 0.05, start, start - 1.0, f64::NAN, f64::INFINITY, start + 1e9]);
        let tol_def = r.pick(&[0, 1]);
        let tol = r.pick(&[1e-6, -1.0, f64::NAN]);
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::SetupExperiment, m.st);
        let valid = start.is_finite() && (stop_def == 0 || (stop.is_finite() && stop >= start));
        let want = if !illegal && valid { Want::Ok } else { Want::Err };
        self.begin(Some(i), format!("fmi2SetupExperiment(tol {tol_def} {tol}, start {start}, stop {stop_def} {stop})"));
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2SetupExperiment(self.c(i), tol_def, tol, start, stop_def, stop) };
        self.judge(i, "fmi2SetupExperiment", got, want, illegal, en);
        if got == OK {
            let m = &mut self.insts[i].m;
            m.start = start;
            m.time = start;
            m.last_successful = start;
            m.stop = (stop_def != 0).then_some(stop);
        }
    }

    pub(crate) fn op_enter_init(&mut self, i: usize) {
        let illegal = !allowed(F::EnterInit, self.insts[i].m.st);
        self.begin(Some(i), "fmi2EnterInitializationMode()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2EnterInitializationMode(self.c(i)) };
        self.judge(i, "fmi2EnterInitializationMode", got, if illegal { Want::Err } else { Want::Ok }, illegal, en);
        if got == OK {
            self.insts[i].m.st = St::Init;
        }
    }

    pub(crate) fn op_exit_init(&mut self, i: usize) {
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::ExitInit, m.st);
        let want = if illegal {
            Want::Err
        } else if physics_safe(&m.vals) {
            Want::Ok
        } else {
            Want::OkOrErr
        };
        self.begin(Some(i), format!("fmi2ExitInitializationMode() (safe values: {})", physics_safe(&m.vals)));
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2ExitInitializationMode(self.c(i)) };
        self.judge(i, "fmi2ExitInitializationMode", got, want, illegal, en);
        if got == OK {
            let m = &mut self.insts[i].m;
            m.st = St::StepComplete;
            m.time = m.start;
            m.last_successful = m.start;
            m.initialized = true;
            self.check_outputs_finite(i);
        }
    }

    pub(crate) fn op_terminate(&mut self, i: usize) {
        let illegal = !allowed(F::Terminate, self.insts[i].m.st);
        self.begin(Some(i), "fmi2Terminate()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2Terminate(self.c(i)) };
        self.judge(i, "fmi2Terminate", got, if illegal { Want::Err } else { Want::Ok }, illegal, en);
        if got == OK {
            self.insts[i].m.st = St::Terminated;
        }
    }

    pub(crate) fn op_reset(&mut self, i: usize) {
        let illegal = !allowed(F::Reset, self.insts[i].m.st);
        self.begin(Some(i), "fmi2Reset()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2Reset(self.c(i)) };
        self.judge(i, "fmi2Reset", got, if illegal { Want::Err } else { Want::Ok }, illegal, en);
        if got == OK {
            self.insts[i].m = Snap::fresh();
            self.insts[i].no_restore_before = f64::NEG_INFINITY;
        }
    }

    pub(crate) fn op_debug_logging(&mut self, i: usize) {
        let r = &mut self.rng;
        let on = r.pick(&[0, 1, 1, 3]);
        let n = if r.chance(0.3) { 0 } else { 1 + r.below(4) };
        let names: Vec<Option<Vec<u8>>> = (0..n)
            .map(|_| match r.below(12) {
                0 => None,
                1 => Some(b"bogus".to_vec()),
                2 => Some(b"logstatuserror".to_vec()),
                3 => Some(vec![0xff, b'l']),
                k => Some(CATEGORIES[k % 4].as_bytes().to_vec()),
            })
            .collect();
        let null_array = n > 0 && r.chance(0.1);
        let owned: Vec<Option<CString>> =
            names.iter().map(|b| b.as_ref().map(|b| CString::new(b.clone()).unwrap())).collect();
        let ptrs: Vec<*const c_char> =
            owned.iter().map(|c| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr())).collect();
        let inst = &self.insts[i];
        let illegal = !allowed(F::SetDebugLogging, inst.m.st);
        let idx: Vec<Option<usize>> = names
            .iter()
            .map(|b| b.as_ref().and_then(|b| CATEGORIES.iter().position(|c| c.as_bytes() == &b[..])))
            .collect();
        let valid = n == 0 || (!null_array && idx.iter().all(|x| x.is_some()));
        let want = if !illegal && valid { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2SetDebugLogging({on}, {n}, {})",
                if null_array {
                    "NULL".into()
                } else {
                    format!(
                        "{:?}",
                        names
                            .iter()
                            .map(|b| b.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()))
                            .collect::<Vec<_>>()
                    )
                }
            ),
        );
        let arr = if null_array || n == 0 && self.rng.chance(0.5) { std::ptr::null() } else { ptrs.as_ptr() };
        let got = unsafe { fmi2SetDebugLogging(self.c(i), on, n, arr) };
        self.judge(i, "fmi2SetDebugLogging", got, want, illegal, en);
        if got == OK {
            let l = &mut self.insts[i].log_on;
            if n == 0 {
                *l = [on != 0; 4];
            } else {
                for k in idx.into_iter().flatten() {
                    l[k] = on != 0;
                }
            }
        }
    }
}
