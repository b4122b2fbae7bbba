//! Random fmi2Set* and fmi2Get* calls (valid and unknown references, NaN,
//! ±Inf, out-of-range values, NULL arrays) and fmi2DoStep.

use crate::fmi_c::*;
use crate::fuzzer::{nul, status_name, Fuzz};
use crate::model::{allowed, index_of, physics_safe, safe_reals, Mv, St, Want, F};
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use wheelsoil::fmi2::model::{Causality, Start, VarType};
use wheelsoil::soil::variables::{ENUMS, VARIABLES};

impl Fuzz {
    // ------------------------------------------------------------ values

    pub(crate) fn gen_vr(&mut self) -> u32 {
        if self.rng.chance(0.87) {
            self.rng.pick(VARIABLES).vr
        } else {
            self.rng.pick(&[0, 9, 31, 58, 99, 104, 216, 225, 300, 1 << 31, u32::MAX])
        }
    }

    pub(crate) fn gen_real(&mut self, vr: u32) -> f64 {
        let r = &mut self.rng;
        let v = index_of(vr).map(|i| &VARIABLES[i]);
        let lo = v.and_then(|v| v.min);
        let hi = v.and_then(|v| v.max);
        match r.below(20) {
            0..=7 => v.map_or(1.0, |v| r.pick(&safe_reals(v))),
            8..=12 => {
                let a = lo.unwrap_or(-100.0);
                let b = hi.unwrap_or(a.max(0.0) + 100.0);
                a + (b - a) * r.f()
            }
            13..=14 => match (lo, hi) {
                (Some(a), _) if r.chance(0.5) => a - 1e-9 * a.abs().max(1.0) - r.f(),
                (_, Some(b)) => b + 1e-9 * b.abs().max(1.0) + r.f(),
                (Some(a), None) => a - 1.0,
                (None, None) => r.f() * 1e3 - 500.0,
            },
            15 => f64::NAN,
            16 => r.pick(&[f64::INFINITY, f64::NEG_INFINITY]),
            _ => r.pick(&[0.0, -0.0, 1e300, -1e300, 5e-324, f64::MAX, f64::MIN_POSITIVE, -1.0]),
        }
    }

    pub(crate) fn gen_int(&mut self, vr: u32) -> i32 {
        let r = &mut self.rng;
        let v = index_of(vr).map(|i| &VARIABLES[i]);
        // soil_model = 2 (the DEM) is kept out: the fuzzer runs the fast Bekker/Janosi model.
        let x = match (v.map(|v| v.ty), r.below(10)) {
            (Some(VarType::Enumeration(e)), 0..=5) => {
                r.pick(&ENUMS.iter().find(|t| t.name == e).unwrap().items.iter().map(|it| it.1).collect::<Vec<_>>())
            }
            (Some(_), 0..=3) => match v.unwrap().start {
                Start::Integer(s) => s,
                _ => 1,
            },
            (_, 6..=7) => r.pick(&[i32::MIN, i32::MAX, -1, 0, 1025, 1_000_000]),
            _ => (r.f() * 2000.0) as i32 - 5,
        };
        if vr == 1 && x == 2 {
            1
        } else {
            x
        }
    }

    pub(crate) fn gen_string(&mut self) -> Option<Vec<u8>> {
        match self.rng.below(14) {
            0 => None,
            1 => Some(vec![]),
            2 => Some(b"nonsense".to_vec()),
            3 => Some(b"%s%s%n%x".to_vec()),
            4 => Some(b"resources/materials.txt#1311".to_vec()),
            5 => Some(vec![b'x'; 3000]),
            6 => Some(vec![0xff, 0xfe, b'1']),
            7 => Some(b"/nonexistent/file.txt#1311".to_vec()),
            8..=10 => Some(b"1311".to_vec()),
            _ => Some(b"1111".to_vec()),
        }
    }

    /// What the set call must do: Err(()) for a refusal, else the values to apply.
    pub(crate) fn predict_set(&self, i: usize, ty: VarType, vrs: &[u32], vals: &[Mv]) -> Result<Vec<(usize, Mv)>, ()> {
        let st = self.insts[i].m.st;
        let mut staged = Vec::new();
        for (vr, x) in vrs.iter().zip(vals) {
            let k = index_of(*vr).ok_or(())?;
            let v = &VARIABLES[k];
            let type_ok = match (ty, v.ty) {
                (VarType::Integer, VarType::Enumeration(_)) => true,
                (a, b) => a == b,
            };
            if !type_ok || v.causality == Causality::Output {
                return Err(());
            }
            if v.causality == Causality::Parameter && !matches!(st, St::Instantiated | St::Init) {
                return Err(());
            }
            let num = match x {
                Mv::R(x) => Some(*x),
                Mv::I(x) => Some(*x as f64),
                _ => None,
            };
            if let Some(x) = num {
                if !x.is_finite() || v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
                    return Err(());
                }
                if let VarType::Enumeration(e) = v.ty {
                    if !ENUMS.iter().find(|t| t.name == e).unwrap().items.iter().any(|it| it.1 as f64 == x) {
                        return Err(());
                    }
                }
            }
            staged.push((k, x.clone()));
        }
        Ok(staged)
    }

    pub(crate) fn op_set(&mut self, i: usize) {
        let kind = self.rng.pick(&[0, 0, 0, 1, 1, 2, 3, 3]);
        let n = self.rng.pick(&[0, 1, 1, 1, 2, 3, 4]);
        let vrs: Vec<u32> = (0..n).map(|_| self.gen_vr()).collect();
        let null_vr = n > 0 && self.rng.chance(0.04);
        let null_v = n > 0 && self.rng.chance(0.04);
        let empty_null = n == 0 && self.rng.chance(0.5);
        let vr_ptr = if null_vr || empty_null { std::ptr::null() } else { vrs.as_ptr() };
        let st = self.insts[i].m.st;
        let illegal = !allowed(F::Set, st);
        let en = self.insts[i].log_on;
        let (fname, ty, got, vals): (&'static str, VarType, Status, Result<Vec<Mv>, ()>);
        match kind {
            0 => {
                let v: Vec<f64> = vrs.iter().map(|vr| self.gen_real(*vr)).collect();
                self.begin(Some(i), format!("fmi2SetReal({vrs:?}{}, {v:?}{})", nul(null_vr), nul(null_v)));
                let p = if null_v || empty_null { std::ptr::null() } else { v.as_ptr() };
                fname = "fmi2SetReal";
                ty = VarType::Real;
                got = unsafe { fmi2SetReal(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(Mv::R).collect());
            }
            1 => {
                let v: Vec<i32> = vrs.iter().map(|vr| self.gen_int(*vr)).collect();
                self.begin(Some(i), format!("fmi2SetInteger({vrs:?}{}, {v:?}{})", nul(null_vr), nul(null_v)));
                let p = if null_v || empty_null { std::ptr::null() } else { v.as_ptr() };
                fname = "fmi2SetInteger";
                ty = VarType::Integer;
                got = unsafe { fmi2SetInteger(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(Mv::I).collect());
            }
            2 => {
                let v: Vec<c_int> = (0..n).map(|_| self.rng.pick(&[0, 1, 2, -1])).collect();
                self.begin(Some(i), format!("fmi2SetBoolean({vrs:?}{}, {v:?}{})", nul(null_vr), nul(null_v)));
                let p = if null_v || empty_null { std::ptr::null() } else { v.as_ptr() };
                fname = "fmi2SetBoolean";
                ty = VarType::Boolean;
                got = unsafe { fmi2SetBoolean(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(|b| Mv::B(b != 0)).collect());
            }
            _ => {
                let v: Vec<Option<Vec<u8>>> = (0..n).map(|_| self.gen_string()).collect();
                let owned: Vec<Option<CString>> =
                    v.iter().map(|b| b.as_ref().map(|b| CString::new(b.clone()).unwrap())).collect();
                let ptrs: Vec<*const c_char> =
                    owned.iter().map(|c| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr())).collect();
                let shown: Vec<Option<String>> = v
                    .iter()
                    .map(|b| b.as_ref().map(|b| String::from_utf8_lossy(&b[..b.len().min(40)]).into_owned()))
                    .collect();
                self.begin(Some(i), format!("fmi2SetString({vrs:?}{}, {shown:?}{})", nul(null_vr), nul(null_v)));
                let p = if null_v || empty_null { std::ptr::null() } else { ptrs.as_ptr() };
                fname = "fmi2SetString";
                ty = VarType::String;
                got = unsafe { fmi2SetString(self.c(i), vr_ptr, n, p) };
                vals = v
                    .into_iter()
                    .map(|b| b.ok_or(()).and_then(|b| String::from_utf8(b).map_err(|_| ())).map(Mv::S))
                    .collect();
            }
        }
        let predicted = if illegal || null_vr || null_v {
            Err(())
        } else {
            vals.and_then(|vals| self.predict_set(i, ty, &vrs, &vals))
        };
        let want = if predicted.is_ok() { Want::Ok } else { Want::Err };
        self.judge(i, fname, got, want, illegal, en);
        if let Ok(staged) = predicted {
            for (k, x) in staged {
                self.insts[i].m.vals[k] = x;
            }
        }
    }

    pub(crate) fn op_get(&mut self, i: usize) {
        let kind = self.rng.below(4);
        let n = self.rng.pick(&[0, 1, 1, 2, 3, 5, 8]);
        let vrs: Vec<u32> = (0..n).map(|_| self.gen_vr()).collect();
        let null_vr = n > 0 && self.rng.chance(0.04);
        let null_out = n > 0 && self.rng.chance(0.04);
        let vr_ptr = if null_vr { std::ptr::null() } else { vrs.as_ptr() };
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::Get, m.st);
        let en = self.insts[i].log_on;
        let want_ty = [VarType::Real, VarType::Integer, VarType::Boolean, VarType::String][kind];
        let idx: Option<Vec<usize>> = vrs
            .iter()
            .map(|vr| {
                index_of(*vr).filter(|k| match (want_ty, VARIABLES[*k].ty) {
                    (VarType::Integer, VarType::Enumeration(_)) => true,
                    (a, b) => a == b,
                })
            })
            .collect();
        let ok = !illegal && !null_vr && !null_out && idx.is_some();
        let want = if ok { Want::Ok } else { Want::Err };
        let fname = ["fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString"][kind];
        self.begin(Some(i), format!("{fname}({vrs:?}{}{})", nul(null_vr), if null_out { ", NULL out" } else { "" }));
        const SENTINEL: u64 = 0x7ff4_dead_beef_0001;
        let got: Status;
        let mut read: Vec<Mv> = Vec::new();
        let untouched;
        unsafe {
            match kind {
                0 => {
                    let mut out = vec![f64::from_bits(SENTINEL); n];
                    let p = if null_out { std::ptr::null_mut() } else { out.as_mut_ptr() };
                    got = fmi2GetReal(self.c(i), vr_ptr, n, p);
                    untouched = out.iter().all(|x| x.to_bits() == SENTINEL);
                    read = out.into_iter().map(Mv::R).collect();
                }
                1 | 2 => {
                    let mut out = vec![i32::MIN + 7; n];
                    let p = if null_out { std::ptr::null_mut() } else { out.as_mut_ptr() };
                    got = if kind == 1 {
                        fmi2GetInteger(self.c(i), vr_ptr, n, p)
                    } else {
                        fmi2GetBoolean(self.c(i), vr_ptr, n, p)
                    };
                    untouched = out.iter().all(|x| *x == i32::MIN + 7);
                    read = out.into_iter().map(Mv::I).collect();
                }
                _ => {
                    let marker = c"sentinel".as_ptr();
                    let mut out = vec![marker; n];
                    let p = if null_out { std::ptr::null_mut() } else { out.as_mut_ptr() };
                    got = fmi2GetString(self.c(i), vr_ptr, n, p);
                    untouched = out.iter().all(|x| *x == marker);
                    if got == OK {
                        for q in &out {
                            if q.is_null() {
                                self.fail("fmi2GetString returned a NULL string".into());
                            }
                            read.push(Mv::S(CStr::from_ptr(*q).to_str().unwrap_or("<not UTF-8>").to_string()));
                        }
                    }
                }
            }
        }
        self.judge(i, fname, got, want, illegal, en);
        if got != OK {
            if !untouched {
                self.fail(format!("{fname} returned an error but wrote into the output array"));
            }
            return;
        }
        for (k, x) in idx.unwrap().into_iter().zip(read) {
            let v = &VARIABLES[k];
            if v.causality == Causality::Output {
                if let Mv::R(x) = x {
                    if !x.is_finite() {
                        self.fail(format!("{fname}: output {} = {x}", v.name));
                    }
                }
                continue;
            }
            let expect = &m.vals[k];
            let same = match (expect, &x) {
                (Mv::R(a), Mv::R(b)) => a.to_bits() == b.to_bits(),
                (Mv::I(a), Mv::I(b)) => a == b,
                (Mv::S(a), Mv::S(b)) => a == b,
                _ => false,
            };
            if !same {
                self.fail(format!("{fname}: {} reads {x:?}, the model holds {expect:?}", v.name));
            }
        }
    }

    pub(crate) fn check_outputs_finite(&mut self, i: usize) {
        let vrs = real_outputs();
        let mut out = vec![0.0; vrs.len()];
        let st = unsafe { fmi2GetReal(self.c(i), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.insts[i].fmu.sink.clear();
        if st != OK {
            self.fail(format!("reading the outputs returned {}", status_name(st)));
        }
        if let Some((k, x)) = out.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            self.fail(format!("output vr {} = {x}", vrs[k]));
        }
    }

    pub(crate) fn raw_outputs(&mut self, i: usize) -> Vec<u64> {
        let vrs = real_outputs();
        let mut out = vec![0.0; vrs.len()];
        unsafe { fmi2GetReal(self.c(i), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.insts[i].fmu.sink.clear();
        out.iter().map(|x| x.to_bits()).collect()
    }

    pub(crate) fn op_do_step(&mut self, i: usize) {
        let m = self.insts[i].m.clone();
        let tol = 1e-9 * m.time.abs().max(1.0);
        let r = &mut self.rng;
        let t = match r.below(20) {
            0..=12 => m.time,
            13 => m.time + tol * r.pick(&[0.01, -0.01, 0.5]),
            14 => m.time + tol * r.pick(&[100.0, -100.0, 1e6]),
            15 => r.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            16 => 0.0,
            17 => m.time - 0.01,
            _ => r.f() * 3.0,
        };
        let h = match r.below(20) {
            0..=11 => r.pick(&[1e-3, 0.01, 0.01, 0.05]),
            12 => 0.0,
            13 => r.pick(&[-0.01, -0.0]),
            14 => r.pick(&[f64::NAN, f64::INFINITY]),
            15 => r.pick(&[1e-300, 5e-324]),
            16 => r.pick(&[1e9, f64::MAX]),
            _ => r.f(),
        };
        let no_prior = r.pick(&[0, 0, 1, 2]);
        let illegal = !allowed(F::DoStep, m.st);
        let args_ok = h.is_finite()
            && h > 0.0
            && t.is_finite()
            && (t - m.time).abs() <= tol
            && (t + h).is_finite()
            && m.stop.is_none_or(|stop| t + h <= stop + 1e-9 * stop.abs().max(1.0));
        let safe = physics_safe(&m.vals);
        let want = if illegal || !args_ok || !m.initialized {
            Want::Err
        } else if safe {
            Want::Ok
        } else {
            Want::OkOrErr
        };
        let before = (want == Want::OkOrErr).then(|| self.raw_outputs(i));
        self.begin(Some(i), format!("fmi2DoStep({t:e}, {h:e}, {no_prior}) at time {:e}, safe values: {safe}", m.time));
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2DoStep(self.c(i), t, h, no_prior) };
        self.judge(i, "fmi2DoStep", got, want, illegal, en);
        if got == OK {
            let inst = &mut self.insts[i];
            inst.m.time = t + h;
            inst.m.last_successful = t + h;
            if no_prior != 0 {
                inst.no_restore_before = t;
            }
            self.check_outputs_finite(i);
        } else if !illegal && args_ok && !m.initialized {
            // The model was never initialised (a state restored with its
            // call-sequence byte rewritten): the documented fatal step error.
            self.insts[i].m.st = St::Error;
        } else if let Some(before) = before {
            if self.raw_outputs(i) != before {
                self.fail("a refused step changed the outputs".into());
            }
        }
    }
}
