//! Imports the packaged FMU with the `fmi` crate (an importer we did not write):
//! instantiate, 1 s at 1 ms steps with a slip ramp and a side-slip step, check
//! the forces against the Bekker/Janosi model in-process, and round-trip the FMU
//! state (get/set and serialize/deserialize into a second instance).
//!
//! The test builds the FMU itself by running the packager (`cargo run --release
//! --bin package-fmu`, honouring `CARGO_TARGET_DIR`); set `WHEELSOIL_FMU` to the
//! path of an already packaged FMU to skip that.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::Fmi2Error;
use fmi::traits::{FmiImport, FmiInstance, FmiStatus};
use std::ffi::CString;
use std::path::PathBuf;
use std::sync::OnceLock;
use wheelsoil::soil::bekker::{evaluate_load, BekkerParams, Wheel};

fn packaged_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        if let Some(p) = std::env::var_os("WHEELSOIL_FMU") {
            return PathBuf::from(p);
        }
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let st = std::process::Command::new(cargo)
            .args(["run", "--release", "--bin", "package-fmu"])
            .current_dir(&root)
            .status()
            .expect("cannot run cargo");
        assert!(st.success(), "the packager failed");
        let target = std::env::var_os("CARGO_TARGET_DIR").map(|t| root.join(t)).unwrap_or_else(|| root.join("target"));
        let p = target.join("fmu").join("WheelSoil.fmu");
        assert!(p.is_file(), "{} was not written", p.display());
        p
    })
    .clone()
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variable_by_name(name)
        .unwrap_or_else(|_| panic!("no variable {name} in modelDescription.xml"))
        .value_reference
}

const R: f64 = 0.5349 / 2.0;
const B: f64 = 0.1699;
const LOAD: f64 = 980.33;

/// Outputs compared with the model.
const OUTPUTS: [&str; 9] =
    ["Fx", "Fy", "Fz", "My", "drawbar_pull", "side_force", "sinkage", "slip_ratio", "gross_traction"];

/// Inputs at step k of 1000: omega fixed, v_travel ramping slip from -5.9 % to 54.8 %,
/// side slip 0 for the first half second, 6 deg after.
fn inputs(k: usize) -> (f64, f64, f64) {
    let omega = 0.0976 / R;
    let beta = if k < 500 { 0.0 } else { 6f64.to_radians() };
    let i = -0.059 + (0.548 + 0.059) * (k as f64) / 999.0;
    let v = (1.0 - i) * omega * R / beta.cos();
    (v, omega, beta)
}

fn expected(v: f64, omega: f64, beta: f64) -> [f64; 9] {
    let p = BekkerParams::preset("1311").unwrap();
    let i = 1.0 - v * beta.cos() / (omega * R);
    let o = evaluate_load(&p, &Wheel { radius: R, width: B }, LOAD, i, beta).unwrap();
    [o.fx, o.fy, o.fz, o.my, o.drawbar_pull, o.side_force, o.sinkage, o.slip, o.gross_traction]
}

fn get(inst: &mut InstanceCS, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    inst.get_real(vrs, &mut out).expect("fmi2GetReal");
    out
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(scale)
}

#[test]
fn packaged_fmu_runs_under_the_fmi_crate_and_matches_the_bekker_model() {
    let import: Fmi2Import = fmi::import::from_path(packaged_fmu()).expect("import the FMU");
    let md = import.model_description();
    let cs = md.co_simulation.as_ref().expect("Co-Simulation interface");
    assert_eq!(cs.model_identifier, "WheelSoil");
    assert!(md.model_exchange.is_none());

    let out_vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(&import, n)).collect();
    let in_vrs = [vr(&import, "v_travel"), vr(&import, "omega"), vr(&import, "slip_angle")];
    let material = vr(&import, "material");

    let mut inst = import.instantiate_cs("wheel", false, true).expect("fmi2Instantiate");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(1.0)).expect("enter init");
    inst.set_string(&[material], &[CString::new("1311").unwrap()]).expect("set material");
    let (v, w, b) = inputs(0);
    inst.set_real(&in_vrs, &[v, w, b]).expect("set inputs");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");

    let h = 1e-3;
    let mut worst = 0.0f64;
    let mut saved = None;
    let mut after_save = Vec::new();
    for k in 0..1000 {
        let t = k as f64 * h;
        if k == 700 {
            saved = Some(inst.get_fmu_state().expect("fmi2GetFMUstate"));
        }
        let (v, w, b) = inputs(k);
        inst.set_real(&in_vrs, &[v, w, b]).expect("set inputs");
        inst.do_step(t, h, false).unwrap_or_else(|e| panic!("fmi2DoStep at t = {t}: {e:?}"));
        let got = get(&mut inst, &out_vrs);
        let want = expected(v, w, b);
        for (n, (g, e)) in OUTPUTS.iter().zip(got.iter().zip(want)) {
            let scale = if *n == "sinkage" || *n == "slip_ratio" { 1e-3 } else { 1.0 };
            assert!(close(*g, e, scale), "step {k}: {n} = {g}, the Bekker model gives {e}");
            worst = worst.max((g - e).abs() / e.abs().max(scale));
        }
        if k >= 700 {
            after_save.push(got);
        }
    }
    assert!(worst <= 1e-9, "largest relative difference {worst}");
    let t_end = inst.last_successful_time().expect("fmi2GetRealStatus");
    assert!((t_end - 1.0).abs() < 1e-12, "last successful time {t_end}");

    // A communication point that is not the FMU's time is an error, and the
    // instance keeps its time.
    assert!(matches!(inst.do_step(0.5, h, false), Err(Fmi2Error::Error)));
    assert!(matches!(inst.do_step(t_end, 0.0, false), Err(Fmi2Error::Error)));

    // Roll back to t = 0.7 and replay: bitwise the same outputs.
    let saved = saved.unwrap();
    inst.set_fmu_state(&saved).ok().expect("fmi2SetFMUstate");
    // The state was taken after the step from t = 0.699: its time is t + h.
    assert_eq!(inst.last_successful_time().unwrap().to_bits(), (699.0 * h + h).to_bits());
    for (j, k) in (700..1000).enumerate() {
        let (v, w, b) = inputs(k);
        inst.set_real(&in_vrs, &[v, w, b]).unwrap();
        inst.do_step(k as f64 * h, h, false).expect("replay step");
        let got = get(&mut inst, &out_vrs);
        for (n, (g, e)) in OUTPUTS.iter().zip(got.iter().zip(&after_save[j])) {
            assert_eq!(g.to_bits(), e.to_bits(), "replay step {k}: {n} = {g}, first run {e}");
        }
    }

    // Serialize, deserialize into a fresh instance, replay there.
    let blob = inst.serialize_fmu_state(&saved).expect("fmi2SerializeFMUstate");
    let mut fresh = import.instantiate_cs("wheel2", false, true).expect("second instance");
    let st = fresh.deserialize_fmu_state(&blob).expect("fmi2DeSerializeFMUstate");
    fresh.set_fmu_state(&st).ok().expect("set the deserialized state");
    for (j, k) in (700..1000).enumerate() {
        let (v, w, b) = inputs(k);
        fresh.set_real(&in_vrs, &[v, w, b]).unwrap();
        fresh.do_step(k as f64 * h, h, false).expect("step of the fresh instance");
        let got = get(&mut fresh, &out_vrs);
        for (n, (g, e)) in OUTPUTS.iter().zip(got.iter().zip(&after_save[j])) {
            assert_eq!(g.to_bits(), e.to_bits(), "fresh instance step {k}: {n} = {g}, first run {e}");
        }
    }

    // A corrupted blob is refused, not a crash.
    let mut bad = blob.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x5a;
    assert!(matches!(fresh.deserialize_fmu_state(&bad), Err(Fmi2Error::Error)));
    assert!(matches!(fresh.deserialize_fmu_state(&blob[..blob.len() - 3]), Err(Fmi2Error::Error)));

    FmiInstance::terminate(&mut inst).expect("fmi2Terminate");
    FmiInstance::terminate(&mut fresh).expect("fmi2Terminate");
}
