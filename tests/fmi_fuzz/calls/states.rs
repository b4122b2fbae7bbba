//! Random FMU-state calls: states got, restored, freed, sized, serialised,
//! and deserialised from real, truncated, bit-flipped, re-checksummed and
//! random blobs.

use crate::fmi_c::*;
use crate::fuzzer::{status_name, Fuzz};
use crate::model::{allowed, Snap, St, Want, F};
use std::os::raw::{c_char, c_void};

pub(crate) const MAGIC: &[u8; 8] = b"WSOILBIN";
pub(crate) const KIND: &[u8; 8] = b"FMUSTATE";

/// (offset of the payload, payload length) of a serialised state, from the
/// container layout (src/io/container.rs).
pub(crate) fn layout(b: &[u8]) -> (usize, usize) {
    let klen = u32::from_le_bytes(b[20..24].try_into().unwrap()) as usize;
    let at = 24 + klen;
    let plen = u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
    (at + 8, plen)
}

/// Offset of the call-sequence byte: the payload is bincode of the Snapshot,
/// whose first field is the time (8 bytes), then the state index (1 byte).
pub(crate) fn machine_offset(b: &[u8]) -> usize {
    layout(b).0 + 8
}

pub(crate) fn rechecksum(b: &mut [u8]) {
    let end = b.len() - 8;
    let mut h = wheelsoil::io::checksum::Fnv::new();
    h.write(&b[..end]);
    b[end..].copy_from_slice(&h.finish().to_le_bytes());
}

impl Fuzz {
    /// A state pointer for a call: one of this instance's (most often), NULL,
    /// a freed one, another instance's, or an address that is no state at all.
    pub(crate) fn gen_handle(&mut self, i: usize, p_own: f64) -> *mut c_void {
        let own: Vec<usize> = self.insts[i].states.keys().copied().collect();
        if !own.is_empty() && self.rng.chance(p_own) {
            let mut own = own;
            own.sort_unstable();
            return self.rng.pick(&own) as *mut c_void;
        }
        match self.rng.below(4) {
            0 => std::ptr::null_mut(),
            1 if !self.dead.is_empty() => self.rng.pick(&self.dead) as *mut c_void,
            2 => {
                let mut others: Vec<usize> = self
                    .insts
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i)
                    .flat_map(|(_, x)| x.states.keys().copied())
                    .collect();
                others.sort_unstable();
                if others.is_empty() {
                    std::ptr::null_mut()
                } else {
                    self.rng.pick(&others) as *mut c_void
                }
            }
            _ => self.fake.as_mut_ptr() as *mut c_void,
        }
    }

    pub(crate) fn op_get_state(&mut self, i: usize) {
        let null_s = self.rng.chance(0.05);
        let init = if self.rng.chance(0.5) { std::ptr::null_mut() } else { self.gen_handle(i, 0.6) };
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::FmuState, m.st);
        let want = if illegal || null_s { Want::Err } else { Want::Ok };
        self.begin(Some(i), format!("fmi2GetFMUstate({})", if null_s { "NULL".into() } else { format!("&{init:?}") }));
        let en = self.insts[i].log_on;
        let mut s = init;
        let got = unsafe { fmi2GetFMUstate(self.c(i), if null_s { std::ptr::null_mut() } else { &mut s }) };
        self.judge(i, "fmi2GetFMUstate", got, want, illegal, en);
        if got != OK {
            if s != init {
                self.fail("a refused fmi2GetFMUstate changed the state pointer".into());
            }
            return;
        }
        let owned = self.insts[i].states.contains_key(&(init as usize));
        if owned && s != init {
            self.fail("fmi2GetFMUstate with one of its own states did not update it in place".into());
        }
        if !owned && (s.is_null() || self.insts[i].states.contains_key(&(s as usize))) {
            self.fail(format!("fmi2GetFMUstate gave {s:?}, which is NULL or already a live state"));
        }
        self.insts[i].states.insert(s as usize, m);
    }

    pub(crate) fn op_set_state(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.85);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let snap = inst.states.get(&(s as usize)).cloned();
        let want = if !illegal && snap.is_some() { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        let nrb = inst.no_restore_before;
        self.begin(Some(i), format!("fmi2SetFMUstate({s:?}) -> {:?}", snap.as_ref().map(|s| (s.st, s.time))));
        let got = unsafe { fmi2SetFMUstate(self.c(i), s) };
        let recs = self.insts[i].fmu.sink.take();
        let warned = recs.iter().any(|r| {
            r.status == WARNING && r.message.as_deref().unwrap_or("").contains("noSetFMUStatePriorToCurrentPoint")
        });
        self.insts[i].fmu.sink.records.lock().unwrap().extend(recs);
        self.judge(i, "fmi2SetFMUstate", got, want, illegal, en);
        if let (OK, Some(snap)) = (got, snap) {
            let older = snap.time < nrb;
            if warned != (older && en[1]) {
                self.fail(format!(
                    "restoring t = {} after a promise at t = {nrb}: warning logged {warned}, expected {}",
                    snap.time,
                    older && en[1]
                ));
            }
            self.insts[i].m = snap;
            self.insts[i].no_restore_before = f64::NEG_INFINITY;
        }
    }

    pub(crate) fn op_free_state(&mut self, i: usize) {
        let null_s = self.rng.chance(0.05);
        let init = self.gen_handle(i, 0.8);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let owned = inst.states.contains_key(&(init as usize));
        let want = if illegal || !(null_s || init.is_null() || owned) { Want::Err } else { Want::Ok };
        let en = inst.log_on;
        self.begin(Some(i), format!("fmi2FreeFMUstate({})", if null_s { "NULL".into() } else { format!("&{init:?}") }));
        let mut s = init;
        let got = unsafe { fmi2FreeFMUstate(self.c(i), if null_s { std::ptr::null_mut() } else { &mut s }) };
        self.judge(i, "fmi2FreeFMUstate", got, want, illegal, en);
        if got == OK && owned && !null_s {
            if !s.is_null() {
                self.fail("fmi2FreeFMUstate did not set the pointer to NULL".into());
            }
            self.insts[i].states.remove(&(init as usize));
            self.dead.push(init as usize);
        } else if s != init {
            self.fail("fmi2FreeFMUstate changed a pointer it did not free".into());
        }
    }

    /// The serialised size of one of our states, asked quietly.
    pub(crate) fn true_size(&mut self, i: usize, s: *mut c_void) -> Option<usize> {
        let inst = &self.insts[i];
        if !inst.states.contains_key(&(s as usize)) {
            return None;
        }
        let mut n = 0usize;
        let st = unsafe { fmi2SerializedFMUstateSize(inst.fmu.c, s, &mut n) };
        inst.fmu.sink.clear();
        if st != OK || n == 0 {
            self.fail(format!("fmi2SerializedFMUstateSize of a live state returned {} and {n}", status_name(st)));
        }
        Some(n)
    }

    pub(crate) fn op_size(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.8);
        let null_size = self.rng.chance(0.1);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let owned = inst.states.contains_key(&(s as usize));
        let want = if !illegal && owned && !null_size { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        self.begin(Some(i), format!("fmi2SerializedFMUstateSize({s:?}, {})", if null_size { "NULL" } else { "&n" }));
        let mut n = usize::MAX;
        let got =
            unsafe { fmi2SerializedFMUstateSize(self.c(i), s, if null_size { std::ptr::null_mut() } else { &mut n }) };
        self.judge(i, "fmi2SerializedFMUstateSize", got, want, illegal, en);
        if (got == OK) != (n != usize::MAX) || (got == OK && n < 48) {
            self.fail(format!("fmi2SerializedFMUstateSize returned {} with size {n}", status_name(got)));
        }
    }

    pub(crate) fn op_serialize(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.85);
        let size = self.true_size(i, s);
        let n = size.unwrap_or(64);
        let (len, null_buf) = match self.rng.below(10) {
            0 => (n + 1, false),
            1 => (n - 1, false),
            2 => (0, true),
            3 => (n, true),
            _ => (n, false),
        };
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let snap = inst.states.get(&(s as usize)).cloned();
        let want = if !illegal && snap.is_some() && !null_buf && len == n { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!("fmi2SerializeFMUstate({s:?}, {}, {len}) (needs {size:?})", if null_buf { "NULL" } else { "buf" }),
        );
        let mut buf = vec![0xa5u8; len.max(1)];
        let p = if null_buf { std::ptr::null_mut() } else { buf.as_mut_ptr() as *mut c_char };
        let got = unsafe { fmi2SerializeFMUstate(self.c(i), s, p, len) };
        self.judge(i, "fmi2SerializeFMUstate", got, want, illegal, en);
        if got != OK {
            if buf.iter().any(|b| *b != 0xa5) {
                self.fail("a refused fmi2SerializeFMUstate wrote into the buffer".into());
            }
            return;
        }
        let snap = snap.unwrap();
        buf.truncate(len);
        if &buf[..8] != MAGIC || &buf[8..16] != KIND {
            self.fail(format!("serialised state starts with {:?}", &buf[..16]));
        }
        let (at, plen) = layout(&buf);
        if at + plen + 8 != buf.len() || buf[machine_offset(&buf)] != snap.st.index() {
            self.fail("serialised state does not have the layout this fuzzer rewrites".into());
        }
        self.blobs.push((buf, snap));
        if self.blobs.len() > 12 {
            let k = self.rng.below(self.blobs.len());
            self.blobs.swap_remove(k);
        }
    }

    /// A blob for fmi2DeSerializeFMUstate and the snapshot it must give (None:
    /// it must be refused).
    pub(crate) fn gen_blob(&mut self) -> (String, Vec<u8>, Option<Snap>) {
        let r = &mut self.rng;
        if self.blobs.is_empty() || r.chance(0.1) {
            let n = r.pick(&[0, 1, 7, 24, 100, 1000]);
            let mut b = r.bytes(n);
            if n >= 16 && r.chance(0.5) {
                b[..8].copy_from_slice(MAGIC);
                b[8..16].copy_from_slice(KIND);
            }
            return (format!("{n} random bytes"), b, None);
        }
        let (blob, snap) = r.pick(&self.blobs);
        let mut b = blob.clone();
        let (at, plen) = layout(&b);
        match r.below(16) {
            0..=4 => ("a real blob".into(), b, Some(snap)),
            5 => {
                let k = r.below(b.len());
                b.truncate(k);
                (format!("truncated to {k}"), b, None)
            }
            6 => {
                let k = r.below(b.len());
                let bit = r.below(8);
                b[k] ^= 1 << bit;
                (format!("bit {bit} of byte {k} flipped"), b, None)
            }
            7 => {
                b.push(r.byte());
                ("one byte appended".into(), b, None)
            }
            // Reaches the states no call sequence of this FMU leads to
            // (StepFailed, StepCanceled, Error) and pairs a state with a model
            // that does not match it (StepComplete, never initialised).
            8..=11 => {
                let x = if r.chance(0.6) { r.pick(&[1, 2, 5, 7, 8, 9, 10]) } else { r.below(256) as u8 };
                let k = machine_offset(&b);
                b[k] = x;
                rechecksum(&mut b);
                let st = St::from_index(x);
                let snap = st.map(|st| Snap { st, ..snap });
                (format!("call-sequence byte set to {x}, checksum fixed"), b, snap)
            }
            12 => {
                b[16] = b[16].wrapping_add(1);
                rechecksum(&mut b);
                ("format version changed, checksum fixed".into(), b, None)
            }
            13 => {
                let k = 24 + r.below(at - 8 - 24);
                b[k] = if b[k] == b'a' { b'b' } else { b'a' };
                rechecksum(&mut b);
                ("another FMU's GUID, checksum fixed".into(), b, None)
            }
            14 => {
                b[8] = b'X';
                rechecksum(&mut b);
                ("another kind, checksum fixed".into(), b, None)
            }
            _ => {
                let k = at - 8;
                let wrong = (plen as u64).wrapping_add(r.pick(&[1u64, u64::MAX, 1 << 40]));
                b[k..k + 8].copy_from_slice(&wrong.to_le_bytes());
                rechecksum(&mut b);
                ("payload length changed, checksum fixed".into(), b, None)
            }
        }
    }

    pub(crate) fn op_deserialize(&mut self, i: usize) {
        let (what, blob, snap) = self.gen_blob();
        let null_s = self.rng.chance(0.04);
        let null_bytes = self.rng.chance(0.04);
        let init = if self.rng.chance(0.5) { std::ptr::null_mut() } else { self.gen_handle(i, 0.6) };
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let ok = !illegal && !null_s && !null_bytes && snap.is_some();
        let want = if ok { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2DeSerializeFMUstate({what}{}, {} bytes, {})",
                if null_bytes { " as NULL" } else { "" },
                blob.len(),
                if null_s { "NULL".into() } else { format!("&{init:?}") }
            ),
        );
        let mut s = init;
        let bp = if null_bytes || blob.is_empty() && self.rng.chance(0.5) {
            std::ptr::null()
        } else {
            blob.as_ptr() as *const c_char
        };
        let got = unsafe {
            fmi2DeSerializeFMUstate(self.c(i), bp, blob.len(), if null_s { std::ptr::null_mut() } else { &mut s })
        };
        self.judge(i, "fmi2DeSerializeFMUstate", got, want, illegal, en);
        if got != OK {
            if s != init {
                self.fail("a refused fmi2DeSerializeFMUstate changed the state pointer".into());
            }
            return;
        }
        let owned = self.insts[i].states.contains_key(&(init as usize));
        if owned && s != init {
            self.fail("fmi2DeSerializeFMUstate into one of its own states did not update it in place".into());
        }
        if !owned && (s.is_null() || self.insts[i].states.contains_key(&(s as usize))) {
            self.fail(format!("fmi2DeSerializeFMUstate gave {s:?}, which is NULL or already a live state"));
        }
        self.insts[i].states.insert(s as usize, snap.unwrap());
    }
}
