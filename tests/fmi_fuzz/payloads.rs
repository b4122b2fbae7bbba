//! Crafted state payloads: a real serialised state rewritten behind a valid
//! checksum, driven through every call that reads it.

use crate::calls::{layout, rechecksum};
use crate::common::Lcg;
use crate::driver::valid_sequence;
use crate::fmi_c::*;
use crate::fuzzer::Rng;
use std::os::raw::{c_char, c_void};
use wheelsoil::fmi2::model::{Causality, VarType, Variable};
use wheelsoil::soil::variables::{ENUMS, VARIABLES};

/// A serialised Bekker/Janosi state after a few filtered steps.
pub(crate) fn a_real_blob() -> Vec<u8> {
    let src = Fmu::new("source", false);
    src.setup(0.0);
    src.enter_init();
    src.set_real(&[vr("output.filter_window")], &[0.05]);
    src.exit_init();
    for k in 0..8 {
        src.do_step(k as f64 * 0.01, 0.01);
    }
    let mut s: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!(fmi2GetFMUstate(src.c, &mut s), OK);
        assert_eq!(fmi2SerializedFMUstateSize(src.c, s, &mut size), OK);
        let mut b = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(src.c, s, b.as_mut_ptr() as *mut c_char, size), OK);
        b
    }
}

/// Whether a parameter or input value is one the setters accept.
pub(crate) fn acceptable(v: &Variable, x: f64) -> bool {
    let in_enum = match v.ty {
        VarType::Enumeration(e) => ENUMS.iter().find(|t| t.name == e).unwrap().items.iter().any(|it| it.1 as f64 == x),
        _ => true,
    };
    x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m) && in_enum
}

/// Rewrites the payload of a real serialised state behind a fixed checksum,
/// 4000 times, and drives each one that decodes: deserialise, restore, read
/// every variable, step, exit initialization, terminate, free, reset. Returns
/// (decoded, restored, stepped) and, if `outputs_finite`, asserts that a
/// successful step gives finite outputs.
pub(crate) fn rewritten_payloads(outputs_finite: bool) -> (usize, usize, usize) {
    let blob = a_real_blob();
    let (at, plen) = layout(&blob);
    let mut rng = Rng(Lcg(0xb10b));
    let f = Fmu::new("target", true);
    let (mut decoded, mut restored, mut stepped) = (0, 0, 0);
    for iter in 0..4000 {
        let mut b = blob.clone();
        let what = match rng.below(4) {
            0 => {
                let k = at + rng.below(plen);
                b[k] = rng.byte();
                format!("byte {k} set to {}", b[k])
            }
            1 => {
                let k = at + rng.below(plen - 8);
                let x = rng.pick(&[f64::NAN, f64::INFINITY, -1e300, 1e300, -1.0, 0.0, 5e-324]);
                b[k..k + 8].copy_from_slice(&x.to_le_bytes());
                format!("bytes {k}.. set to {x:e}")
            }
            2 => {
                let k = at + rng.below(plen - 8);
                b[k..k + 8].copy_from_slice(&(u64::MAX - rng.below(4) as u64).to_le_bytes());
                format!("bytes {k}.. set to a huge length")
            }
            _ => {
                let n = 1 + rng.below(6);
                for _ in 0..n {
                    let k = at + rng.below(plen);
                    b[k] ^= 1 << rng.below(8);
                }
                format!("{n} bits flipped")
            }
        };
        rechecksum(&mut b);
        let ctx = format!("payload iteration {iter} ({what})");
        let mut st: *mut c_void = std::ptr::null_mut();
        let fatal = |name: &str, x: Status| {
            assert_ne!(x, FATAL, "{ctx}: {name} returned fmi2Fatal; log {:?}", f.sink.take());
            x
        };
        unsafe {
            let got = fmi2DeSerializeFMUstate(f.c, b.as_ptr() as *const c_char, b.len(), &mut st);
            if fatal("fmi2DeSerializeFMUstate", got) != OK {
                continue;
            }
            decoded += 1;
            if fatal("fmi2SetFMUstate", fmi2SetFMUstate(f.c, st)) == OK {
                restored += 1;
                for v in VARIABLES {
                    let (mut x, mut i, mut p) = (0.0, 0, std::ptr::null());
                    let r = fatal("fmi2GetReal", fmi2GetReal(f.c, &v.vr, 1, &mut x));
                    let n = fatal("fmi2GetInteger", fmi2GetInteger(f.c, &v.vr, 1, &mut i));
                    fatal("fmi2GetString", fmi2GetString(f.c, &v.vr, 1, &mut p));
                    let value = if r == OK { Some(x) } else { (n == OK).then_some(i as f64) };
                    if let (Some(x), false) = (value, v.causality == Causality::Output) {
                        assert!(acceptable(v, x), "{ctx}: restored {} = {x}, which fmi2Set* refuses", v.name);
                    }
                }
                let mut t = 0.0;
                if fatal("fmi2GetRealStatus", fmi2GetRealStatus(f.c, 2, &mut t)) == OK
                    && fatal("fmi2DoStep", fmi2DoStep(f.c, t, 0.01, 0)) == OK
                {
                    stepped += 1;
                    let outs = real_outputs();
                    let mut x = vec![0.0; outs.len()];
                    fatal("fmi2GetReal", fmi2GetReal(f.c, outs.as_ptr(), outs.len(), x.as_mut_ptr()));
                    if outputs_finite {
                        assert!(x.iter().all(|x| x.is_finite()), "{ctx}: outputs after a step {x:?}");
                    }
                }
                fatal("fmi2ExitInitializationMode", fmi2ExitInitializationMode(f.c));
                fatal("fmi2Terminate", fmi2Terminate(f.c));
            }
            fatal("fmi2FreeFMUstate", fmi2FreeFMUstate(f.c, &mut st));
            assert_eq!(fmi2Reset(f.c), OK, "{ctx}: fmi2Reset");
        }
        f.sink.clear();
    }
    f.sink.clear();
    assert!(
        valid_sequence(&f) == valid_sequence(&Fmu::new("reference", false)),
        "the valid sequence after the rewritten payloads differs"
    );
    (decoded, restored, stepped)
}
