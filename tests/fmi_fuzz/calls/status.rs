//! Random calls of the status functions and of those this FMU does not
//! support.

use crate::fmi_c::*;
use crate::fuzzer::Fuzz;
use crate::model::{allowed, Want, F};
use std::os::raw::{c_char, c_int};

impl Fuzz {
    pub(crate) fn op_unsupported(&mut self, i: usize) {
        let which = self.rng.below(4);
        let st = self.insts[i].m.st;
        let en = self.insts[i].log_on;
        let (f, name) = [
            (F::GetDirectionalDerivative, "fmi2GetDirectionalDerivative"),
            (F::SetRealInputDerivatives, "fmi2SetRealInputDerivatives"),
            (F::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives"),
            (F::CancelStep, "fmi2CancelStep"),
        ][which];
        let illegal = !allowed(f, st);
        let vr = [self.gen_vr(), self.gen_vr()];
        let order = [1 as c_int, 0];
        let mut r = [1.0f64, 2.0];
        let null = self.rng.chance(0.5);
        let (pv, po, pr) = if null {
            (std::ptr::null(), std::ptr::null(), std::ptr::null_mut())
        } else {
            (vr.as_ptr(), order.as_ptr(), r.as_mut_ptr())
        };
        self.begin(Some(i), format!("{name}({vr:?}{})", if null { " as NULL" } else { "" }));
        let got = unsafe {
            match which {
                0 => fmi2GetDirectionalDerivative(self.c(i), pv, 2, pv, 2, pr, pr),
                1 => fmi2SetRealInputDerivatives(self.c(i), pv, 2, po, pr),
                2 => fmi2GetRealOutputDerivatives(self.c(i), pv, 2, po, pr),
                _ => fmi2CancelStep(self.c(i)),
            }
        };
        self.judge(i, name, got, Want::Err, illegal, en);
        if r != [1.0, 2.0] {
            self.fail(format!("{name} wrote into its arguments"));
        }
    }

    pub(crate) fn op_status(&mut self, i: usize) {
        let which = self.rng.below(5);
        let kind = self.rng.pick(&[0, 1, 2, 3, 2, 3, -1, 99]);
        let null = self.rng.chance(0.1);
        let m = self.insts[i].m.clone();
        let en = self.insts[i].log_on;
        let illegal = !allowed(F::GetStatus, m.st);
        let name = [
            "fmi2GetStatus",
            "fmi2GetRealStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetBooleanStatus",
            "fmi2GetStringStatus",
        ][which];
        let ok = !illegal && !null && ((which == 1 && kind == 2) || (which == 3 && kind == 3));
        self.begin(Some(i), format!("{name}({kind}{})", if null { ", NULL" } else { "" }));
        let mut k: c_int = -77;
        let mut x = -77.0f64;
        let mut s: *const c_char = std::ptr::null();
        let got = unsafe {
            let c = self.c(i);
            match which {
                0 => fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k }),
                1 => fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut x }),
                2 => fmi2GetIntegerStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k }),
                3 => fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k }),
                _ => fmi2GetStringStatus(c, kind, if null { std::ptr::null_mut() } else { &mut s }),
            }
        };
        self.judge(i, name, got, if ok { Want::Ok } else { Want::Err }, illegal, en);
        match (got, which) {
            (OK, 1) if x.to_bits() != m.last_successful.to_bits() => {
                self.fail(format!("fmi2LastSuccessfulTime = {x}, the model says {}", m.last_successful))
            }
            (OK, 3) if k != 0 => self.fail(format!("fmi2Terminated = {k}: this FMU never asks to terminate")),
            (OK, _) => {}
            _ if k != -77 || x != -77.0 || !s.is_null() => self.fail(format!("a refused {name} wrote its output")),
            _ => {}
        }
    }
}
