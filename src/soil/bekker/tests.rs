//! Tests of the Bekker/Janosi model: hand-computed values, the equilibria of
//! the drive modes, and the refusals.

use super::*;

const DEG: f64 = std::f64::consts::PI / 180.0;
/// The paper's wheel (D = 0.5349 m, 165/60R13 width) and load.
const WHEEL: Wheel = Wheel { radius: 0.26745, width: 0.1699 };
const LOAD: f64 = 980.33;

fn p1311() -> BekkerParams {
    BekkerParams::preset("1311").unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn all_finite(o: &BekkerOutput) -> bool {
    o.fields().iter().all(|(_, v)| v.is_finite())
}

#[test]
fn presets_are_table4_with_kphi_in_newtons() {
    let a = p1311();
    assert_eq!(a.kc, 1.40);
    assert_eq!(a.kphi, 9_920.0e3);
    assert_eq!(a.n, 1.48);
    assert_eq!((a.kx, a.ky, a.d, a.e, a.mu_rr, a.alpha), (0.164, 0.00124, 0.703, 1.0, 0.207, 0.684));
    let b = BekkerParams::preset("1111").unwrap();
    assert_eq!(b.kphi, 31_500.0e3);
    assert_eq!((b.n, b.kx, b.ky, b.d, b.mu_rr, b.alpha), (2.0, 0.206, 0.00147, 0.240, 0.255, 0.869));
    assert_eq!(a.c, 0.0);
    assert!((a.phi - 34.0 * DEG).abs() < 1e-15);
    let e = BekkerParams::preset("9999").unwrap_err();
    assert!(e.contains("9999") && e.contains("1311"), "{e}");
}

#[test]
fn from_section_defaults_c_phi_and_names_missing_keys() {
    let mut s = MaterialFile::builtin().sections["1311"].clone();
    s.remove("bekker.c");
    s.remove("bekker.phi");
    let p = BekkerParams::from_section("mine", &s).unwrap();
    assert_eq!((p.c, p.phi), (DEFAULT_C, DEFAULT_PHI));
    s.remove("bekker.kx");
    let e = BekkerParams::from_section("mine", &s).unwrap_err();
    assert!(e.contains("mine") && e.contains("bekker.kx"), "{e}");
    let mut s = MaterialFile::builtin().sections["1111"].clone();
    s.insert("bekker.n".into(), -1.0);
    let e = BekkerParams::from_section("mine", &s).unwrap_err();
    assert!(e.contains("mine") && e.contains("n = -1"), "{e}");
}

#[test]
fn validate_names_the_fmu_variable_and_value() {
    let ok = p1311();
    let cases: Vec<(BekkerParams, &str)> = vec![
        (BekkerParams { n: 0.0, ..ok }, "bekker.n = 0"),
        (BekkerParams { kx: -0.1, ..ok }, "bekker.kx = -0.1"),
        (BekkerParams { ky: 0.0, ..ok }, "bekker.ky = 0"),
        (BekkerParams { c: -1.0, ..ok }, "bekker.c = -1"),
        (BekkerParams { phi: 1.6, ..ok }, "bekker.phi = 1.6"),
        (BekkerParams { phi: -0.1, ..ok }, "bekker.phi = -0.1"),
        (BekkerParams { alpha: -0.5, ..ok }, "bekker.alpha = -0.5"),
        (BekkerParams { mu_rr: -0.2, ..ok }, "bekker.mu_rr = -0.2"),
        (BekkerParams { kphi: -3.0, ..ok }, "bekker.kphi = -3"),
        (BekkerParams { kphi: 0.0, kc: 0.0, ..ok }, "bekker.kc = 0 and bekker.kphi = 0"),
        (BekkerParams { d: f64::NAN, ..ok }, "bekker.d = NaN"),
        (BekkerParams { e: f64::INFINITY, ..ok }, "bekker.e = inf"),
    ];
    for (p, want) in cases {
        let e = p.validate().unwrap_err();
        assert!(e.contains(want), "`{e}` should contain `{want}`");
        // every entry point refuses them too
        assert!(evaluate_load(&p, &WHEEL, LOAD, 0.2, 0.0).is_err());
        assert!(evaluate_sinkage(&p, &WHEEL, 0.03, 0.2, 0.0).is_err());
        assert!(solve_towed(&p, &WHEEL, LOAD, 0.0).is_err());
        assert!(solve_self_propelled(&p, &WHEEL, LOAD, 0.0).is_err());
    }
    ok.validate().unwrap();
    // negative kc allowed with kphi > 0, as long as kc/b + kphi > 0
    BekkerParams { kc: -10.0, ..ok }.validate().unwrap();
    let e = evaluate_load(&BekkerParams { kc: -1e7, ..ok }, &WHEEL, LOAD, 0.2, 0.0).unwrap_err();
    assert!(e.contains("kc/b + kphi"), "{e}");
}

#[test]
fn hand_computed_case_1311_12deg() {
    let p = p1311();
    let (i, beta) = (0.216, 12.0 * DEG);
    let o = evaluate_load(&p, &WHEEL, LOAD, i, beta).unwrap();
    let (r, b) = (WHEEL.radius, WHEEL.width);
    let z = o.sinkage;
    // Recompute from the formulas, arranged differently: the chord through the
    // entry angle (r·sin(theta1) = sqrt(2rz − z²)), stress through exp/ln,
    // shear factors through expm1.
    let theta1 = (1.0 - z / r).acos();
    assert!(rel(o.entry_angle, theta1) < 1e-14);
    let sigma = (p.kc / b + p.kphi) * (p.n * z.ln()).exp();
    let area = r * theta1.sin() * b * beta.cos() * ((1.0 - i).ln() * p.alpha).exp();
    let q = p.d * i * LOAD / (p.e * i).exp();
    assert!(rel(o.sigma, sigma) < 1e-12, "{} {}", o.sigma, sigma);
    assert!(rel(o.area, area) < 1e-12, "{} {}", o.area, area);
    assert!(rel(o.bulldozing, q) < 1e-14);
    // equilibrium W + Q = sigma·A at the returned z
    assert!((LOAD + q - sigma * area).abs() < 1e-9 * LOAD);
    let tx = -sigma * p.phi.tan() * (-r * i / p.kx).exp_m1();
    let ty = -sigma * p.phi.tan() * (-r * beta.tan() / p.ky).exp_m1();
    assert!(rel(o.tau_x, tx) < 1e-12 && rel(o.tau_y, ty) < 1e-12);
    // DBP and S as the rotation of the wheel-frame shear forces (A·tau_x, A·tau_y)
    let (fxw, fyw) = (area * tx, area * ty);
    let dbp = fxw * beta.cos() - fyw * beta.sin();
    let side = fxw * beta.sin() + fyw * beta.cos();
    assert!(rel(o.drawbar_pull, dbp) < 1e-11, "{} {}", o.drawbar_pull, dbp);
    assert!(rel(o.side_force, side) < 1e-11);
    assert!(rel(o.fx, fxw) < 1e-11 && rel(o.fy, fyw) < 1e-11);
    assert!(rel(o.rolling_resistance, 0.207 * LOAD) < 1e-15);
    assert!(rel(o.gross_traction, dbp + 0.207 * LOAD) < 1e-11);
    assert!(rel(o.my, -(dbp + 0.207 * LOAD) * r) < 1e-11);
    assert_eq!(o.fz, LOAD);
    // Literal values: tests/python/bekker_ref.py (scipy brentq on the residual,
    // numpy/math), evaluate_load(PRESETS["1311"], 0.26745, 0.1699, 980.33, 0.216, 12°):
    // sinkage 0.03221786626026903 m, DBP 61.22455177714109 N, S 771.7368987926434 N,
    // tau_x 12305.175827661142 Pa, tau_y 41446.007070805856 Pa.
    assert!(rel(z, 0.03221786626026903) < 1e-10, "{z}");
    assert!(rel(o.drawbar_pull, 61.22455177714109) < 1e-9, "{}", o.drawbar_pull);
    assert!(rel(o.side_force, 771.7368987926434) < 1e-9, "{}", o.side_force);
    assert!(rel(o.tau_x, 12305.175827661142) < 1e-9);
    assert!(rel(o.tau_y, 41446.007070805856) < 1e-9);
}

#[test]
fn residual_below_1e9_of_load_everywhere() {
    for m in ["1311", "1111"] {
        let p = BekkerParams::preset(m).unwrap();
        for &load in &[0.1, 1.0, 980.33, 1e4] {
            for &i in &[-0.5, -0.059, 0.0, 0.216, 0.548, 0.9] {
                for &bd in &[0.0, 3.0, 12.0, 45.0] {
                    if let Ok(o) = evaluate_load(&p, &WHEEL, load, i, bd * DEG) {
                        let res = load + o.bulldozing - o.sigma * o.area;
                        assert!(res.abs() < 1e-9 * load, "{m} W={load} i={i} b={bd}: {res}");
                        assert!(o.sinkage > 0.0 && o.sinkage <= WHEEL.radius);
                    }
                }
            }
        }
    }
    // and the paper's case must be Ok
    assert!(evaluate_load(&p1311(), &WHEEL, LOAD, 0.216, 12.0 * DEG).is_ok());
}

#[test]
fn drawbar_pull_rises_with_slip_at_zero_side_slip() {
    for m in ["1311", "1111"] {
        let p = BekkerParams::preset(m).unwrap();
        let mut prev = f64::NEG_INFINITY;
        for k in 0..=64 {
            let i = -0.3 + 1.29 * k as f64 / 64.0;
            let o = evaluate_load(&p, &WHEEL, LOAD, i, 0.0).unwrap();
            assert!(o.drawbar_pull > prev, "{m}: DBP not rising at i = {i}");
            assert_eq!(o.side_force, 0.0);
            prev = o.drawbar_pull;
        }
    }
}

#[test]
fn side_force_rises_with_small_side_slip() {
    // With c = 0, S = (W + Q)·tan(phi)·(tx·sin b + (1 − exp(−r·tan b/Ky))·cos b) with
    // tx = 1 − exp(−r·i/Kx): the Ky term saturates within a few degrees, after which
    // S keeps rising only up to b = atan(tx) (so only for driving slips). Check the
    // first degree at every slip and up to 12 deg for driving slips.
    let p = p1311();
    for &(i, max_deg) in &[(-0.5, 1.0), (-0.059, 1.0), (0.0, 1.0), (0.216, 12.0), (0.548, 12.0)] {
        let mut prev = 0.0;
        for k in 1..=40 {
            let beta = max_deg * k as f64 / 40.0 * DEG;
            let o = evaluate_load(&p, &WHEEL, LOAD, i, beta).unwrap();
            assert!(o.side_force.abs() > prev, "i = {i}: |S| not rising at {} deg", beta / DEG);
            prev = o.side_force.abs();
        }
    }
    // side slip costs drawbar pull
    let d0 = evaluate_load(&p, &WHEEL, LOAD, 0.216, 0.0).unwrap().drawbar_pull;
    let d12 = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG).unwrap().drawbar_pull;
    assert!(d12 < d0);
}

#[test]
fn symmetric_in_side_slip() {
    let p = p1311();
    for &i in &[-0.3, 0.0, 0.216, 0.9] {
        for &bd in &[1e-6, 3.0, 12.0, 60.0] {
            let a = evaluate_load(&p, &WHEEL, LOAD, i, bd * DEG).unwrap();
            let b = evaluate_load(&p, &WHEEL, LOAD, i, -bd * DEG).unwrap();
            assert_eq!(a.sinkage.to_bits(), b.sinkage.to_bits());
            assert_eq!(a.drawbar_pull.to_bits(), b.drawbar_pull.to_bits());
            assert_eq!(a.gross_traction.to_bits(), b.gross_traction.to_bits());
            assert_eq!(a.side_force, -b.side_force);
            if i >= 0.0 {
                assert!(a.side_force > 0.0, "S > 0 for beta > 0 (i = {i}, {bd} deg)");
            }
            assert!((a.fx - b.fx).abs() <= 1e-12 * a.fx.abs().max(1.0));
            assert!((a.fy + b.fy).abs() <= 1e-12 * a.fy.abs().max(1.0));
            assert_eq!(a.my.to_bits(), b.my.to_bits());
        }
    }
}

#[test]
fn towed_has_zero_gross_traction() {
    for m in ["1311", "1111"] {
        let p = BekkerParams::preset(m).unwrap();
        for &bd in &[0.0, 3.0, 12.0] {
            let o = solve_towed(&p, &WHEEL, LOAD, bd * DEG).unwrap();
            assert!(o.gross_traction.abs() < 1e-9 * LOAD, "{m} {bd}: {o:?}");
            assert!((o.drawbar_pull + o.rolling_resistance).abs() < 1e-9 * LOAD);
            assert!(o.slip < 0.0 && o.slip > -0.5, "{m} {bd}: towed slip {}", o.slip);
            assert!(o.my.abs() < 1e-9 * LOAD);
            // it is the operating point evaluate_load gives at that slip
            let e = evaluate_load(&p, &WHEEL, LOAD, o.slip, bd * DEG).unwrap();
            assert_eq!(e, o);
        }
    }
    // python reference (bekker_ref.solve_towed): 1311, beta 0 -> slip -0.19156261629825483
    let o = solve_towed(&p1311(), &WHEEL, LOAD, 0.0).unwrap();
    assert!((o.slip - -0.19156261629825483).abs() < 1e-9, "{}", o.slip);
}

#[test]
fn self_propelled_has_zero_drawbar_pull() {
    for m in ["1311", "1111"] {
        let p = BekkerParams::preset(m).unwrap();
        for &bd in &[0.0, 3.0, 12.0] {
            let o = solve_self_propelled(&p, &WHEEL, LOAD, bd * DEG).unwrap();
            assert!(o.drawbar_pull.abs() < 1e-9 * LOAD, "{m} {bd}: {o:?}");
            if bd == 0.0 {
                assert!(o.slip.abs() < 1e-12, "c = 0: free rolling at zero slip, got {}", o.slip);
            } else {
                assert!(o.slip > 0.0);
            }
        }
    }
    // python reference (bekker_ref.solve_self_propelled): 1311, 12 deg -> 0.14653225864114797
    let o = solve_self_propelled(&p1311(), &WHEEL, LOAD, 12.0 * DEG).unwrap();
    assert!((o.slip - 0.14653225864114797).abs() < 1e-9, "{}", o.slip);
    // at 45 deg side slip the drawbar pull is negative at every slip
    let e = solve_self_propelled(&p1311(), &WHEEL, LOAD, 45.0 * DEG).unwrap_err();
    assert!(e.contains("no sign change"), "{e}");
}

#[test]
fn position_mode_inverts_load_mode() {
    let p = p1311();
    for &i in &[-0.3, 0.0, 0.216, 0.548] {
        for &bd in &[0.0, 12.0] {
            let a = evaluate_load(&p, &WHEEL, LOAD, i, bd * DEG).unwrap();
            let b = evaluate_sinkage(&p, &WHEEL, a.sinkage, i, bd * DEG).unwrap();
            assert!(rel(b.fz, LOAD) < 1e-9, "{} vs {LOAD}", b.fz);
            assert!(rel(b.drawbar_pull, a.drawbar_pull) < 1e-9);
            assert!(rel(b.side_force.max(1e-300), a.side_force.max(1e-300)) < 1e-9);
        }
    }
    // out of contact: all zero
    for z in [0.0, -0.01] {
        let o = evaluate_sinkage(&p, &WHEEL, z, 0.2, 0.1).unwrap();
        assert_eq!((o.fz, o.fx, o.fy, o.my, o.area), (0.0, 0.0, 0.0, 0.0, 0.0));
    }
    let e = evaluate_sinkage(&p, &WHEEL, 0.3, 0.2, 0.0).unwrap_err();
    assert!(e.contains("radius"), "{e}");
    // strong braking: bulldozing exceeds the load
    let e = evaluate_sinkage(&p, &WHEEL, 0.03, -0.8, 0.0).unwrap_err();
    assert!(e.contains("1 + D"), "{e}");
    assert!(evaluate_sinkage(&p, &WHEEL, f64::NAN, 0.2, 0.0).is_err());
}

#[test]
fn extremes_grid_is_ok_and_finite_or_err() {
    let slips = [-1.0, -0.5, 0.0, 0.5, 0.9, 0.999];
    let betas = [0.0, 1e-6, 3.0 * DEG, 12.0 * DEG, 45.0 * DEG, 89.0 * DEG];
    let loads = [0.1, 1.0, 980.0, 1e4];
    let (mut ok, mut err) = (0, 0);
    for m in ["1311", "1111"] {
        let p = BekkerParams::preset(m).unwrap();
        for &i in &slips {
            for &b0 in &betas {
                for b in [b0, -b0] {
                    for &w in &loads {
                        for r in [
                            evaluate_load(&p, &WHEEL, w, i, b),
                            evaluate_sinkage(&p, &WHEEL, 0.001 + (w / 1e4) * 0.1, i, b),
                        ] {
                            match r {
                                Ok(o) => {
                                    assert!(all_finite(&o), "{m} i={i} b={b} W={w}: {o:?}");
                                    ok += 1;
                                }
                                Err(e) => {
                                    assert!(!e.is_empty());
                                    err += 1;
                                }
                            }
                        }
                    }
                    if i == slips[0] {
                        for &w in &loads {
                            for r in [solve_towed(&p, &WHEEL, w, b), solve_self_propelled(&p, &WHEEL, w, b)] {
                                match r {
                                    Ok(o) => assert!(all_finite(&o)),
                                    Err(e) => assert!(!e.is_empty()),
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    // most of the grid is inside the model
    assert!(ok > 4 * err, "ok {ok}, err {err}");
    // specific expectations
    let p = p1311();
    let e = evaluate_load(&p, &WHEEL, LOAD, -1.0, 0.0).unwrap_err();
    assert!(e.contains("W + Q"), "{e}");
    let e = evaluate_load(&p, &WHEEL, 1e4, 0.999, 89.0 * DEG).unwrap_err();
    assert!(e.contains("centre"), "{e}");
    assert!(evaluate_load(&p, &WHEEL, 0.1, 0.999, 89.0 * DEG).is_ok());
    assert!(evaluate_load(&p, &WHEEL, 1e4, 0.5, 45.0 * DEG).is_ok());
    assert!(evaluate_load(&p, &WHEEL, 0.1, -0.5, 1e-6).is_ok());
    assert!(evaluate_load(&BekkerParams::preset("1111").unwrap(), &WHEEL, LOAD, -1.0, 0.0).is_ok());
}

#[test]
fn out_of_range_inputs_are_refused() {
    let p = p1311();
    let nan = f64::NAN;
    for (slip, beta, load, want) in [
        (1.0, 0.0, LOAD, "slip = 1"),
        (1.5, 0.0, LOAD, "slip = 1.5"),
        (-1.0001, 0.0, LOAD, "slip = -1.0001"),
        (nan, 0.0, LOAD, "slip = NaN"),
        (0.2, std::f64::consts::FRAC_PI_2, LOAD, "beta"),
        (0.2, -std::f64::consts::FRAC_PI_2, LOAD, "beta"),
        (0.2, 100.0 * DEG, LOAD, "beta"),
        (0.2, nan, LOAD, "beta = NaN"),
        (0.2, f64::INFINITY, LOAD, "beta = inf"),
        (0.2, 0.0, 0.0, "load = 0"),
        (0.2, 0.0, -5.0, "load = -5"),
        (0.2, 0.0, nan, "load = NaN"),
        (0.2, 0.0, f64::INFINITY, "load = inf"),
    ] {
        let e = evaluate_load(&p, &WHEEL, load, slip, beta).unwrap_err();
        assert!(e.contains(want), "`{e}` should contain `{want}`");
    }
    for beta in [nan, 90.0 * DEG] {
        assert!(solve_towed(&p, &WHEEL, LOAD, beta).is_err());
        assert!(solve_self_propelled(&p, &WHEEL, LOAD, beta).is_err());
        assert!(evaluate_sinkage(&p, &WHEEL, 0.03, 0.2, beta).is_err());
    }
    assert!(solve_towed(&p, &WHEEL, 0.0, 0.0).is_err());
    for w in
        [Wheel { radius: 0.0, width: 0.17 }, Wheel { radius: 0.27, width: -1.0 }, Wheel { radius: nan, width: 0.17 }]
    {
        let e = evaluate_load(&p, &w, LOAD, 0.2, 0.0).unwrap_err();
        assert!(e.contains("wheel"), "{e}");
    }
    // tiny kx: exp overflows at braking slip -> Err, not inf
    let e = evaluate_load(&BekkerParams { kx: 1e-6, ..p }, &WHEEL, LOAD, -0.5, 0.0).unwrap_err();
    assert!(e.contains("not finite"), "{e}");
}

#[test]
fn deterministic_bits() {
    let p = p1311();
    let a = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG).unwrap();
    let b = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG).unwrap();
    assert_eq!(a.fields().map(|(_, v)| v.to_bits()), b.fields().map(|(_, v)| v.to_bits()));
    let a = solve_towed(&p, &WHEEL, LOAD, 0.1).unwrap();
    let b = solve_towed(&p, &WHEEL, LOAD, 0.1).unwrap();
    assert_eq!(a.slip.to_bits(), b.slip.to_bits());
}

#[test]
#[ignore = "prints the table of the report; run with --ignored --nocapture"]
fn print_table_1311() {
    let p = p1311();
    println!("beta_deg slip DBP GTE sinkage_m side_force");
    for bd in [0.0, 12.0] {
        for i in [-0.059, 0.216, 0.548] {
            let o = evaluate_load(&p, &WHEEL, LOAD, i, bd * DEG).unwrap();
            println!(
                "{bd} {i} {:.17e} {:.17e} {:.17e} {:.17e}",
                o.drawbar_pull, o.gross_traction, o.sinkage, o.side_force
            );
        }
    }
    for bd in [0.0, 12.0] {
        let t = solve_towed(&p, &WHEEL, LOAD, bd * DEG).unwrap();
        let s = solve_self_propelled(&p, &WHEEL, LOAD, bd * DEG).unwrap();
        println!("towed {bd}: slip {:.17e} DBP {} ; self-propelled slip {:.17e}", t.slip, t.drawbar_pull, s.slip);
    }
}

#[test]
fn range_errors_state_the_limit_the_inputs_must_meet() {
    // The extremes sweep: slip -1 and 5 kN at 99 % slip were refused with
    // "inputs inside the model's range" and no limit to meet.
    let p = p1311();
    let i0 = p.lowest_slip();
    assert!((1.0 + p.bulldozing_factor(i0)).abs() < 1e-12, "{i0}");
    let e = evaluate_load(&p, &WHEEL, LOAD, -1.0, 0.0).unwrap_err();
    assert!(e.contains(&format!("above {i0:.4}")) && e.contains("bekker.d = 0.703"), "{e}");
    assert!(evaluate_load(&p, &WHEEL, LOAD, i0 + 1e-3, 0.0).is_ok());
    assert!(evaluate_load(&p, &WHEEL, LOAD, i0 - 1e-3, 0.0).is_err());
    let e = evaluate_sinkage(&p, &WHEEL, 0.02, -1.0, 0.0).unwrap_err();
    assert!(e.contains(&format!("above {i0:.4}")), "{e}");
    // the largest load at 99 % slip: just below it carries, just above it does not
    let e = evaluate_load(&p, &WHEEL, 5000.0, 0.99, 0.0).unwrap_err();
    let w_max: f64 = e.split("at most wheel.load = ").nth(1).unwrap().trim_end_matches(" N").parse().unwrap();
    assert!(evaluate_load(&p, &WHEEL, 0.999 * w_max, 0.99, 0.0).is_ok(), "{e}");
    assert!(evaluate_load(&p, &WHEEL, 1.001 * w_max, 0.99, 0.0).is_err(), "{e}");
}
