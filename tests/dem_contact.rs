//! Contact-law verification: Chung & Ooi (2011) tests T1–T4 against Hertz
//! theory, rolling friction against the analytic rolling-sphere deceleration
//! and against each object's own spin (eq. 11),
//! and the JKR pull-off.

use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;
use wheelsoil::dem::contact::{interact, ContactData, History};
use wheelsoil::dem::{ClumpTemplate, Material, PlaneWall, World, WorldConfig};

fn zero() -> Vector3<f64> {
    Vector3::zeros()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

struct Hertz {
    dmax: f64,
    fmax: f64,
    tc: f64,
}

fn hertz(m_star: f64, r_star: f64, e_star: f64, v: f64) -> Hertz {
    let dmax = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    Hertz {
        dmax,
        fmax: 4.0 / 3.0 * e_star * r_star.sqrt() * dmax.powf(1.5),
        tc: 2.87 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2),
    }
}

/// Two equal spheres approaching head-on with relative speed `v`; returns
/// (max overlap, max force, contact time, restitution).
fn sphere_pair(mat: Material, r: f64, v: f64, dt: f64) -> (f64, f64, f64, f64) {
    sphere_pair_in(mat, r, v, dt, true)
}

/// [`sphere_pair`] with the pair law in single (the default) or double precision.
fn sphere_pair_in(mat: Material, r: f64, v: f64, dt: f64, single: bool) -> (f64, f64, f64, f64) {
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.gravity = zero();
    cfg.dt = Some(dt);
    let mut w = World::new(cfg).unwrap();
    w.set_single_precision_law(single);
    let gap = 0.5 * v * dt * 10.0;
    let a = w
        .add_body(
            0,
            Vector3::new(-r - gap, 0.0, 0.0),
            Vector3::new(0.5 * v, 0.0, 0.0),
            UnitQuaternion::identity(),
            zero(),
        )
        .unwrap();
    let b = w
        .add_body(
            0,
            Vector3::new(r + gap, 0.0, 0.0),
            Vector3::new(-0.5 * v, 0.0, 0.0),
            UnitQuaternion::identity(),
            zero(),
        )
        .unwrap();
    let sep = |w: &World| w.body(b).pos.x - w.body(a).pos.x;
    let (mut dmax, mut fmax) = (0.0f64, 0.0f64);
    let (mut t_in, mut t_out) = (None, None);
    let mut prev = sep(&w);
    for _ in 0..200_000 {
        w.step();
        let s = sep(&w);
        dmax = dmax.max(2.0 * r - s);
        for (_, _, f, _) in w.pair_contacts() {
            fmax = fmax.max(f.norm());
        }
        let t = w.time();
        if t_in.is_none() && s < 2.0 * r {
            t_in = Some(t - dt * (2.0 * r - s) / (prev - s));
        }
        if t_in.is_some() && s >= 2.0 * r {
            t_out = Some(t - dt * (s - 2.0 * r) / (s - prev));
            break;
        }
        prev = s;
    }
    let vr = w.body(b).vel.x - w.body(a).vel.x;
    (dmax, fmax, t_out.expect("spheres separated") - t_in.unwrap(), vr / v)
}

/// A sphere hitting a plane wall at z = 0 with velocity `vel`; returns
/// (max overlap, max normal force, contact time, rebound velocity, rebound spin).
fn sphere_wall(mat: Material, r: f64, vel: Vector3<f64>, dt: f64) -> (f64, f64, f64, Vector3<f64>, Vector3<f64>) {
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.gravity = zero();
    cfg.dt = Some(dt);
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(zero(), Vector3::z())));
    let gap = -vel.z * dt * 5.0;
    let a = w.add_body(0, Vector3::new(0.0, 0.0, r + gap), vel, UnitQuaternion::identity(), zero()).unwrap();
    let (mut dmax, mut fmax) = (0.0f64, 0.0f64);
    let (mut t_in, mut t_out) = (None, None);
    let mut prev = w.body(a).pos.z;
    for _ in 0..200_000 {
        w.step();
        let z = w.body(a).pos.z;
        dmax = dmax.max(r - z);
        for c in w.geometry_contacts() {
            fmax = fmax.max(c.f_normal.norm());
        }
        let t = w.time();
        if t_in.is_none() && z < r {
            t_in = Some(t - dt * (r - z) / (prev - z));
        }
        if t_in.is_some() && z >= r {
            t_out = Some(t - dt * (z - r) / (z - prev));
            break;
        }
        prev = z;
    }
    let k = w.body(a);
    (dmax, fmax, t_out.expect("sphere rebounded") - t_in.unwrap(), k.vel, k.omega)
}

#[test]
fn chung_ooi_t1_two_spheres_glass_and_limestone() {
    for (name, e, nu, rho) in [("glass", 4.8e10, 0.20, 2800.0), ("limestone", 2.0e10, 0.25, 2500.0)] {
        let r: f64 = 0.010;
        let mat = Material::elastic(name, e, nu, rho);
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let th = hertz(m / 2.0, r / 2.0, e / (2.0 * (1.0 - nu * nu)), 20.0);
        if name == "glass" {
            // The figures docs/modelling.md quotes (Chung & Ooi 2011).
            assert!(rel(th.dmax, 274e-6) < 0.01 && rel(th.fmax, 10.7e3) < 0.01 && rel(th.tc, 40.3e-6) < 0.01);
        }
        let (dmax, fmax, tc, e_out) = sphere_pair(mat, r, 20.0, th.tc / 500.0);
        assert!(rel(dmax, th.dmax) < 0.01, "{name}: delta_max {dmax} vs {}", th.dmax);
        assert!(rel(fmax, th.fmax) < 0.01, "{name}: F_max {fmax} vs {}", th.fmax);
        assert!(rel(tc, th.tc) < 0.01, "{name}: t_c {tc} vs {}", th.tc);
        assert!(rel(e_out, 1.0) < 1e-3, "{name}: elastic rebound {e_out}");
    }
}

#[test]
fn chung_ooi_t2_sphere_on_rigid_wall_al_and_mg() {
    for (name, e, nu, rho) in [("Al alloy", 7.0e10, 0.33, 2700.0), ("Mg alloy", 4.5e10, 0.35, 1800.0)] {
        let r: f64 = 0.1;
        let mut mat = Material::elastic(name, e, nu, rho);
        mat.wall_shear_modulus = f64::INFINITY;
        let m = rho * 4.0 / 3.0 * PI * r.powi(3);
        let th = hertz(m, r, e / (1.0 - nu * nu), 0.2);
        if name == "Al alloy" {
            assert!(rel(th.dmax, 49.3e-6) < 0.01 && rel(th.fmax, 11.5e3) < 0.01 && rel(th.tc, 726e-6) < 0.01);
        }
        let (dmax, fmax, tc, v, _) = sphere_wall(mat, r, Vector3::new(0.0, 0.0, -0.2), th.tc / 500.0);
        assert!(rel(dmax, th.dmax) < 0.01, "{name}: delta_max {dmax} vs {}", th.dmax);
        assert!(rel(fmax, th.fmax) < 0.01, "{name}: F_max {fmax} vs {}", th.fmax);
        assert!(rel(tc, th.tc) < 0.01, "{name}: t_c {tc} vs {}", th.tc);
        assert!(rel(v.z, 0.2) < 1e-3, "{name}: rebound {}", v.z);
    }
}

#[test]
fn chung_ooi_t3_restitution_comes_out_as_input() {
    for e in [0.1, 0.5, 0.9] {
        let mut mat = Material::elastic("glass", 4.8e10, 0.20, 2800.0);
        mat.restitution_pp = e;
        mat.restitution_pg = e;
        let r: f64 = 0.01;
        let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
        let tc = hertz(m / 2.0, r / 2.0, 2.5e10, 10.0).tc;
        let (_, _, _, e_pp) = sphere_pair(mat.clone(), r, 10.0, tc / 500.0);
        assert!(rel(e_pp, e) < 0.01, "pp: e = {e} came out {}", e_pp);
        let (_, _, _, v, _) = sphere_wall(mat, r, Vector3::new(0.0, 0.0, -3.0), tc / 500.0);
        assert!(rel(v.z / 3.0, e) < 0.01, "pg: e = {e} came out {}", v.z / 3.0);
    }
}

/// issue 10: the pair law in single precision against the same law in
/// double, on T1 (elastic, glass) and T3 (restitution 0.1, 0.5, 0.9): every
/// figure within 5e-7 of the double law's (measured: 1.4e-7 at most), far
/// inside the 1 % the tests above hold both to. The overlap comes from
/// double-precision positions; computed from single-precision ones it put
/// T1's maximum force 1.0e-6 off (checked once).
#[test]
fn single_precision_pair_law_keeps_chung_ooi_t1_and_t3() {
    let mut cases = vec![(Material::elastic("glass", 4.8e10, 0.20, 2800.0), 20.0)];
    for e in [0.1, 0.5, 0.9] {
        let mut mat = Material::elastic("glass", 4.8e10, 0.20, 2800.0);
        mat.restitution_pp = e;
        cases.push((mat, 10.0));
    }
    for (mat, v) in cases {
        let r: f64 = 0.01;
        let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
        let tc = hertz(m / 2.0, r / 2.0, 2.5e10, v).tc;
        let s = sphere_pair_in(mat.clone(), r, v, tc / 500.0, true);
        let d = sphere_pair_in(mat.clone(), r, v, tc / 500.0, false);
        eprintln!("e = {}: single {s:?}, double {d:?}", mat.restitution_pp);
        for (what, a, b) in [("delta_max", s.0, d.0), ("F_max", s.1, d.1), ("t_c", s.2, d.2), ("e", s.3, d.3)] {
            assert!(rel(a, b) < 5e-7, "e = {}: {what} {a} in single, {b} in double", mat.restitution_pp);
        }
    }
}

#[test]
fn chung_ooi_t4_oblique_impact_gross_sliding() {
    // Alumina sphere on a rigid plane, 3.9 m/s, mu = 0.092, e = 0.98.
    let (r, e, mu, speed): (f64, f64, f64, f64) = (2.55e-3, 0.98, 0.092, 3.9);
    let mut mat = Material::elastic("alumina", 3.8e11, 0.23, 4000.0);
    mat.wall_shear_modulus = f64::INFINITY;
    mat.restitution_pg = e;
    mat.friction_pg = mu;
    let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
    let tc = hertz(m, r, 3.8e11 / (1.0 - 0.23f64.powi(2)), 2.0).tc;
    let limit = (3.5 * mu * (1.0 + e)).atan();
    for deg in [40.0f64, 55.0, 70.0, 85.0] {
        let th = deg.to_radians();
        assert!(th > limit);
        let (vt, vn) = (speed * th.sin(), speed * th.cos());
        let (_, _, _, v, w) = sphere_wall(mat.clone(), r, Vector3::new(vt, 0.0, -vn), tc / 400.0);
        let et_theory = 1.0 - mu * (1.0 + e) / th.tan();
        let spin_theory = 2.5 * mu * (1.0 + e) * vn / r;
        // Measured normal restitution first: the theory is in terms of it.
        assert!(rel(v.z / vn, e) < 0.005, "{deg} deg: e_n {}", v.z / vn);
        assert!(rel(v.x / vt, et_theory) < 0.01, "{deg} deg: e_t {} vs {et_theory}", v.x / vt);
        // Rolling forward along +x means spin about +y.
        assert!(rel(w.y, spin_theory) < 0.01, "{deg} deg: spin {} vs {spin_theory}", w.y);
    }
}

#[test]
fn rolling_friction_decelerates_as_type_a_predicts() {
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pg = 0.5;
    let mu_r = mat.rolling_friction_pg;
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(zero(), Vector3::z())));
    let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
    let e_star = mat.pair_pg().e_star;
    let d_eq = (m * 9.81 / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let a = r - d_eq;
    let v0 = 1.0;
    let s = w
        .add_body(
            0,
            Vector3::new(0.0, 0.0, a),
            Vector3::new(v0, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::new(0.0, v0 / a, 0.0),
        )
        .unwrap();
    let dt = w.dt();
    let vel_at = |w: &mut World, t: f64| {
        while w.time() < t - 0.5 * dt {
            w.step();
        }
        w.body(s).vel.x
    };
    let (t1, t2) = (0.2, 0.6);
    let v1 = vel_at(&mut w, t1);
    let v2 = vel_at(&mut w, t2);
    let decel = (v1 - v2) / (t2 - t1);
    // m v' = F, I w' = -F a - mu_r F_n a, v = w a  =>  v' = -mu_r g / (1 + I/(m a^2)).
    let i = 0.4 * m * r * r;
    let want = mu_r * 9.81 / (1.0 + i / (m * a * a));
    assert!(rel(decel, want) < 0.01, "deceleration {decel} vs type-A {want}");
    // The limiter lets it come to rest instead of chattering about zero spin.
    let _ = vel_at(&mut w, 1.3);
    let k = w.body(s);
    assert!(k.vel.norm() < 1e-3 && k.omega.norm() < 0.1, "at rest: v {} w {}", k.vel.norm(), k.omega.norm());
    for _ in 0..200 {
        w.step();
        assert!(w.body(s).omega.norm() < 0.1 && w.body(s).vel.norm() < 1e-3);
    }
}

#[test]
fn jkr_pull_off_and_break_distance() {
    let mut mat = Material::elastic("sticky", 1e7, 0.3, 1000.0);
    mat.surface_energy_pp = 0.5;
    let pc = mat.pair_pp();
    assert!(pc.parts.jkr);
    let r_star = 0.005;
    let mut h = History::default();
    let data = |delta: f64| ContactData { n: Vector3::z(), delta, r_star, m_star: 1e-3, v_rel: zero() };
    // Not yet touching at negative overlap: no force.
    assert!(interact::<false, false, true>(&pc, &data(-1e-7), &mut h, 1e-6).is_none());
    // Press in, then withdraw quasi-statically (displacement control).
    let d0 = 2e-5;
    assert!(interact::<false, false, true>(&pc, &data(d0), &mut h, 1e-6).is_some());
    let brk = pc.jkr_break_overlap(r_star);
    let (mut fmin, mut last_delta, mut last_f) = (0.0f64, 0.0, 0.0);
    let n = 200_000;
    for k in 0..=n {
        let delta = d0 - (d0 - 1.5 * brk) * k as f64 / n as f64;
        match interact::<false, false, true>(&pc, &data(delta), &mut h, 1e-6) {
            Some(f) => {
                fmin = fmin.min(f.f_n);
                last_delta = delta;
                last_f = f.f_n;
            }
            None => break,
        }
    }
    // Eq. 12's own minimum: -3 pi gamma R* = -1.5 pi w R* with w = 2 gamma the work of adhesion.
    let pull_off = 3.0 * PI * mat.surface_energy_pp * r_star;
    assert!(rel(-fmin, pull_off) < 0.01, "pull-off {} vs {pull_off}", -fmin);
    // The contact breaks at the JKR break distance, where F = -5/3 pi gamma R*.
    assert!(rel(last_delta, brk) < 1e-3, "broke at {last_delta}, expected {brk}");
    assert!(rel(-last_f, 5.0 / 3.0 * PI * mat.surface_energy_pp * r_star) < 0.01);
    assert!(!h.touching);
}

/// A sphere standing on a turntable (a plane spinning about its normal at
/// `table` rad/s, the sphere on the axis), starting with spin `w0` about z;
/// returns the z spin after each step for `steps` steps, and the rolling
/// deceleration eq. 11 predicts, μ_r m g d / I with d the contact lever.
fn on_turntable(table: f64, w0: f64, steps: usize) -> (Vec<f64>, f64, f64) {
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pg = 0.5;
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut w = World::new(cfg).unwrap();
    let mut plane = PlaneWall::new(zero(), Vector3::z());
    plane.motion.angular_velocity = Vector3::new(0.0, 0.0, table);
    w.add_geometry(Box::new(plane));
    let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
    let e_star = mat.pair_pg().e_star;
    let d_eq = (m * 9.81 / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let a = r - d_eq;
    let s = w
        .add_body(0, Vector3::new(0.0, 0.0, a), zero(), UnitQuaternion::identity(), Vector3::new(0.0, 0.0, w0))
        .unwrap();
    let spins = (0..steps)
        .map(|_| {
            w.step();
            w.body(s).omega.z
        })
        .collect();
    let alpha = mat.rolling_friction_pg * m * 9.81 * a / (0.4 * m * r * r);
    (spins, alpha, w.dt())
}

/// Eq. 11 acts against each object's own spin Ω_i, not the pair's relative
/// spin: a sphere at rest on a spinning turntable gets no couple (the old,
/// relative law spun it up towards the table's rate), and a sphere turning
/// with the table is braked at μ_r F_n d / I (the old law left it alone).
#[test]
fn rolling_friction_acts_against_own_spin_not_the_walls() {
    let table = 20.0;
    let (at_rest, alpha, dt) = on_turntable(table, 0.0, 400);
    assert!(alpha > 100.0, "test needs a clear signal: alpha = {alpha}");
    // The relative law would reach alpha * t = several rad/s here.
    assert!(at_rest.iter().all(|w| w.abs() < 1e-9), "sphere at rest was spun: {}", at_rest.last().unwrap());
    let (co, alpha, _) = on_turntable(table, table, 2000);
    // Constant deceleration while it turns (after the contact has formed) ...
    let (k1, k2) = (50, 400);
    let decel = (co[k1] - co[k2]) / ((k2 - k1) as f64 * dt);
    assert!(rel(decel, alpha) < 0.01, "deceleration {decel} vs eq. 11 {alpha}");
    // ... it comes to rest at table / alpha, and the limiter keeps it there
    // instead of reversing the spin every step (|w| stays below alpha dt).
    let stop = table / alpha;
    assert!(stop < 0.8 * 2000.0 * dt, "should have stopped: {stop} s");
    let tail = &co[(1.2 * stop / dt) as usize..];
    assert!(tail.iter().all(|w| w.abs() <= alpha * dt), "spin after stop: {:?}", &tail[..3]);
}

/// Two spheres turning together (relative spin zero, own spin not): eq. 11
/// gives each a couple against its own spin, so both are braked at
/// μ_r F_n d / I (the relative law gave none), and the contact law's couple
/// magnitude is μ_r F_n.
#[test]
fn rolling_couple_with_equal_spins_is_not_zero() {
    let mut mat = Material::resolve("1311").unwrap();
    mat.rolling_friction_pp = 0.2;
    let pc = mat.pair_pp();
    assert!(pc.parts.rolling);
    let c = ContactData { n: Vector3::z(), delta: 1e-5, r_star: 0.005, m_star: 1e-3, v_rel: zero() };
    let mut h = History::default();
    let cf = interact::<true, true, false>(&pc, &c, &mut h, 1e-6).unwrap();
    assert!(cf.f_n > 0.0 && cf.roll == pc.mu_r * cf.f_n, "roll {} vs mu_r f_n {}", cf.roll, pc.mu_r * cf.f_n);
    // In a world: two spheres side by side along x, slightly pressed, both
    // spinning about x (their common axis) at the same rate: the contact
    // point does not slide and no tangential force acts.
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.gravity = zero();
    let mut w = World::new(cfg).unwrap();
    let (delta, spin) = (2e-5, Vector3::new(3.0, 0.0, 0.0));
    let a = w.add_body(0, Vector3::new(0.0, 0.0, 0.0), zero(), UnitQuaternion::identity(), spin).unwrap();
    let b = w.add_body(0, Vector3::new(2.0 * r - delta, 0.0, 0.0), zero(), UnitQuaternion::identity(), spin).unwrap();
    w.step();
    let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
    let e_star = mat.pair_pp().e_star;
    let f_n = 4.0 / 3.0 * e_star * (0.5 * r * delta).sqrt() * delta;
    let want = 0.2 * f_n * (r - 0.5 * delta) / (0.4 * m * r * r) * w.dt();
    for (s, who) in [(a, "first"), (b, "second")] {
        let dw = spin.norm() - w.body(s).omega.norm();
        assert!(rel(dw, want) < 0.05, "{who} sphere braked by {dw} rad/s in one step, eq. 11 gives {want}");
    }
}

/// A sphere pressed into a corner by gravity touches three walls, so three
/// rolling couples act on it at once, and without wall friction nothing else
/// holds its spin. Eq. 11's friction may only slow a spin. With the guard per
/// contact (each couple alone could not reverse the spin in a step) the three
/// together changed the spin by three times its size each step: it reversed
/// and doubled every step up to the guard's scale and chattered there, and a
/// bed of clumps with particle rolling friction never came to rest. The guard
/// acts on the sum of a body's couples now.
#[test]
fn rolling_couples_of_several_contacts_do_not_pump_the_spin() {
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pg = 0.0;
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    let g = 9.81;
    cfg.gravity = Vector3::new(-1.0, -1.0, -1.0) * (g / 3f64.sqrt());
    let mut w = World::new(cfg).unwrap();
    for n in [Vector3::x(), Vector3::y(), Vector3::z()] {
        w.add_geometry(Box::new(PlaneWall::new(zero(), n)));
    }
    let m = mat.density * 4.0 / 3.0 * PI * r.powi(3);
    let e_star = mat.pair_pg().e_star;
    // Each wall carries m g / sqrt(3).
    let d_eq = (m * g / 3f64.sqrt() / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let a = r - d_eq;
    let w0 = Vector3::new(1e-4, -2e-4, 1.5e-4);
    let s = w.add_body(0, Vector3::repeat(a), zero(), UnitQuaternion::identity(), w0).unwrap();
    let mut peak: f64 = 0.0;
    for k in 0..4000 {
        w.step();
        if k >= 20 {
            peak = peak.max(w.body(s).omega.norm());
        }
    }
    let last = w.body(s).omega.norm();
    assert!(peak <= w0.norm(), "the spin grew from {} to {peak} rad/s", w0.norm());
    assert!(last < 1e-6, "not at rest: spin {last} rad/s after 4000 steps");
}
