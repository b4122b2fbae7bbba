//! The analytical Bekker/Janosi model with side slip (paper section 5, eqs. 19–27).
//!
//! The printed equations of the paper are garbled in places; this module
//! implements the following reading (SI units, angles in radians, slip ratio
//! `i` as in docs/conventions.md, side slip `beta` positive when the wheel heading is
//! turned to the left of the direction of travel).
//!
//! # Equations
//!
//! With wheel radius `r = D/2`, width `b`, load `W` \[N\]:
//!
//! - normal stress (eq. 19): `sigma(z) = (kc/b + kphi)·|z|^n`
//!   (the paper's `h` read as the wheel width `b`, Bekker's smaller contact dimension);
//! - contact area (eq. 21): `A(z) = sqrt(2 r z − z²)·b·cos(beta)·(1 − i)^alpha`,
//!   the horizontal contact length `r·sin(theta1)` (bottom-dead-centre to entry point)
//!   times the width, shrunk by side slip and slip;
//! - bulldozing load (eq. 22): `Q = D·i·exp(−E·i)·W` (negative when braking, `i < 0`);
//!   the paper's `P` (printed "\[Pa\]") is read as the load `W` in newtons;
//! - sinkage (eq. 20, an equation, not an assignment): `z` solves `W + Q = sigma(z)·A(z)`;
//! - shear (eqs. 23, 24): `tau_x = (c + sigma·tan phi)·(1 − exp(−r·i/Kx))`
//!   (negative when braking), `tau_y = (c + sigma·tan phi)·(1 − exp(−|r·tan beta|/Ky))`
//!   (a magnitude, `≥ 0`);
//! - drawbar pull (eq. 25), along the travel direction:
//!   `DBP = A·(tau_x·cos|beta| − tau_y·sin|beta|)`;
//! - side force, along travel-frame `+y` (left): `S = sign(beta)·A·(tau_x·sin|beta| + tau_y·cos|beta|)`,
//!   so `DBP` is even and `S` odd in `beta`;
//! - running resistance and gross traction (eqs. 26, 27): `RR = mu_rr·W`, `GTE = DBP + RR`.
//!
//! `(DBP, S)` is the rotation into the travel frame of the wheel-frame shear
//! force `(A·tau_x, sign(beta)·A·tau_y)`; the wheel-frame forces (soil on
//! wheel, TYDEX C axes) are therefore
//! `Fx = DBP·cos beta + S·sin beta` (`= A·tau_x`),
//! `Fy = −DBP·sin beta + S·cos beta` (`= sign(beta)·A·tau_y`) and `Fz = W`.
//! The moment about the spin axis is `My = −GTE·r` (it opposes a driving wheel),
//! so `gross_traction = −My/r = GTE`. **`Mx` (overturning) and `Mz` (self-aligning)
//! are not modelled** by these equations; the FMU reports them as 0.
//! The entry angle is `theta1 = acos(1 − z/r)`; the exit angle of this model is 0
//! (the rear of the rim leaves the soil at the bottom-dead-centre).
//!
//! With `c = 0` (the presets) `A·sigma = W + Q`, so the forces do not depend on the
//! sinkage at all: `DBP = (W + Q)·tan(phi)·(tx·cos|beta| − ty·sin|beta|)` with the
//! shear factors `tx = 1 − exp(−r·i/Kx)`, `ty = 1 − exp(−|r·tan beta|/Ky)`.
//!
//! # Choices
//!
//! - **Sinkage domain.** `sigma·A` increases monotonically on `0 ≤ z ≤ r`, so
//!   the root is unique there and found by bisection to the last bit (deterministic).
//!   A wheel sunk past its centre (`z > r`) is outside the model: when
//!   `sigma(r)·A(r) < W + Q` the solve is **refused** (Err), not clamped.
//! - `W + Q ≤ 0` (bulldozing term cancelling the load, e.g. strong braking with a
//!   large `D`) has no sinkage: Err.
//! - **Position mode** ([`evaluate_sinkage`]): `Fz = sigma(z)·A(z)/(1 + D·i·exp(−E·i))`
//!   (Err when the denominator is `≤ 0`); `z ≤ 0` means the wheel is out of the
//!   soil: every force is zero (Ok); `z > r` is Err.
//! - **Towed** ([`solve_towed`]): slip with `GTE = 0`; **self-propelled**
//!   ([`solve_self_propelled`]): slip with `DBP = 0`. Both scan
//!   `i ∈ [−1, 0.999]` on a fixed grid, skipping slips where the load solve fails,
//!   take the sign change at the **largest** slip (the branch next to free rolling)
//!   and bisect it to adjacent floats. No sign change is an Err. (For 1311 the towed
//!   residual has a second root near `i ≈ −0.65`, where `W + Q` nearly vanishes;
//!   it is not the one returned.)
//! - **Ranges.** `−1 ≤ i < 1` (at `i = 1` the area vanishes), `|beta| < pi/2`,
//!   load `> 0`; everything finite. An Ok result never holds a NaN or infinity:
//!   every field is checked before returning.
//! - `c` and `phi` are not in the paper's Table 4; when a material section
//!   omits them they default to [`DEFAULT_C`] and [`DEFAULT_PHI`].

use crate::materials::{self, MaterialFile, Section};

/// Default soil cohesion \[Pa\] when a material omits `bekker.c`: dry, cohesionless sand.
pub const DEFAULT_C: f64 = 0.0;
/// Default internal friction angle \[rad\] when a material omits `bekker.phi`:
/// 34°, the angle of repose GEMM 1311/1111 were selected for.
pub const DEFAULT_PHI: f64 = 34.0 * std::f64::consts::PI / 180.0;

/// Largest slip the towed/self-propelled solves scan.
pub const SLIP_MAX_SCAN: f64 = 0.999;
/// Number of grid intervals of the towed/self-propelled slip scan over `[−1, 0.999]`.
pub const SLIP_SCAN_INTERVALS: usize = 160;

/// Bekker/Janosi soil parameters (paper Table 3/4), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BekkerParams {
    /// Cohesive modulus kc \[N/m^(n+1)\].
    pub kc: f64,
    /// Frictional modulus kphi \[N/m^(n+2)\] (Table 4 prints kN/m^(n+2)).
    pub kphi: f64,
    /// Sinkage exponent n \[-\].
    pub n: f64,
    /// Cohesion c \[Pa\].
    pub c: f64,
    /// Internal friction angle phi \[rad\].
    pub phi: f64,
    /// Longitudinal shear deformation modulus Kx \[m\].
    pub kx: f64,
    /// Lateral shear deformation modulus Ky \[m\].
    pub ky: f64,
    /// Bulldozing load scaling D \[-\].
    pub d: f64,
    /// Bulldozing slip scaling E \[-\].
    pub e: f64,
    /// Running resistance coefficient mu_rr \[-\].
    pub mu_rr: f64,
    /// Slip exponent of the contact area alpha \[-\].
    pub alpha: f64,
}

impl BekkerParams {
    /// Read `bekker.*` keys of a material section (`bekker.c` and `bekker.phi`
    /// optional, see [`DEFAULT_C`], [`DEFAULT_PHI`]) and validate them.
    pub fn from_section(material: &str, s: &Section) -> Result<Self, String> {
        let g = |k: &str| materials::get(s, material, &format!("bekker.{k}"));
        let p = BekkerParams {
            kc: g("kc")?,
            kphi: g("kphi")?,
            n: g("n")?,
            c: s.get("bekker.c").copied().unwrap_or(DEFAULT_C),
            phi: s.get("bekker.phi").copied().unwrap_or(DEFAULT_PHI),
            kx: g("kx")?,
            ky: g("ky")?,
            d: g("d")?,
            e: g("e")?,
            mu_rr: g("mu_rr")?,
            alpha: g("alpha")?,
        };
        p.validate().map_err(|e| format!("material `{material}`: {e}"))?;
        Ok(p)
    }

    /// The paper's Table 4 preset of a built-in material (`"1311"` or `"1111"`).
    pub fn preset(material: &str) -> Result<Self, String> {
        let f = MaterialFile::builtin();
        let s = f.sections.get(material).ok_or_else(|| {
            format!(
                "no built-in Bekker/Janosi preset `{material}` (have: {})",
                f.sections.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })?;
        Self::from_section(material, s)
    }

    /// Check every parameter is finite and in range; the error names the field and value.
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("kc", self.kc),
            ("kphi", self.kphi),
            ("n", self.n),
            ("c", self.c),
            ("phi", self.phi),
            ("kx", self.kx),
            ("ky", self.ky),
            ("d", self.d),
            ("e", self.e),
            ("mu_rr", self.mu_rr),
            ("alpha", self.alpha),
        ];
        for (k, v) in fields {
            if !v.is_finite() {
                return Err(format!("bekker.{k} = {v} is not finite"));
            }
        }
        if self.kphi < 0.0 {
            return Err(format!("bekker.kphi = {} must be >= 0", self.kphi));
        }
        if !(self.kphi > 0.0 || self.kc > 0.0) {
            return Err(format!("bekker.kc = {} and bekker.kphi = {}: one of them must be > 0", self.kc, self.kphi));
        }
        let positive = [("n", self.n), ("kx", self.kx), ("ky", self.ky)];
        for (k, v) in positive {
            if v <= 0.0 {
                return Err(format!("bekker.{k} = {v} must be > 0"));
            }
        }
        let nonneg = [("c", self.c), ("mu_rr", self.mu_rr), ("alpha", self.alpha)];
        for (k, v) in nonneg {
            if v < 0.0 {
                return Err(format!("bekker.{k} = {v} must be >= 0"));
            }
        }
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&self.phi) {
            return Err(format!("bekker.phi = {} rad must be in [0, pi/2)", self.phi));
        }
        Ok(())
    }

    /// `Q/W = D·i·exp(−E·i)` (eq. 22).
    fn bulldozing_factor(&self, slip: f64) -> f64 {
        self.d * slip * (-self.e * slip).exp()
    }

    /// The slip ratio in [−1, 0] below which the bulldozing term cancels any
    /// load (1 + D·i·exp(−E·i) <= 0), by bisection; −1 when it never does there.
    fn lowest_slip(&self) -> f64 {
        let g = |i: f64| 1.0 + self.bulldozing_factor(i);
        if !(g(-1.0) <= 0.0) {
            return -1.0;
        }
        let (mut lo, mut hi) = (-1.0_f64, 0.0_f64);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if g(mid) <= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

/// The rigid wheel's geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Radius r = D/2 \[m\].
    pub radius: f64,
    /// Width b \[m\].
    pub width: f64,
}

impl Wheel {
    fn validate(&self) -> Result<(), String> {
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(format!("wheel radius = {} must be finite and > 0", self.radius));
        }
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(format!("wheel width = {} must be finite and > 0", self.width));
        }
        Ok(())
    }
}

/// Everything the model gives for one operating point (SI units; forces of the soil on the wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BekkerOutput {
    /// Slip ratio i used (given, or solved in towed/self-propelled mode).
    pub slip: f64,
    /// Sinkage z \[m\], positive down.
    pub sinkage: f64,
    /// Bekker normal stress sigma(z) \[Pa\].
    pub sigma: f64,
    /// Modified contact area A \[m²\].
    pub area: f64,
    /// Bulldozing load Q \[N\].
    pub bulldozing: f64,
    /// Longitudinal shear stress tau_x \[Pa\] (negative when braking).
    pub tau_x: f64,
    /// Lateral shear stress magnitude tau_y \[Pa\] (≥ 0; the side force carries the sign of beta).
    pub tau_y: f64,
    /// Drawbar pull DBP \[N\], along the direction of travel.
    pub drawbar_pull: f64,
    /// Side force S \[N\], travel frame, +y left.
    pub side_force: f64,
    /// Running resistance RR = mu_rr·W \[N\].
    pub rolling_resistance: f64,
    /// Gross tractive effort GTE = DBP + RR \[N\] (= −My/r).
    pub gross_traction: f64,
    /// Wheel-frame longitudinal force Fx \[N\].
    pub fx: f64,
    /// Wheel-frame lateral force Fy \[N\].
    pub fy: f64,
    /// Vertical force Fz \[N\] (= the load in load mode).
    pub fz: f64,
    /// Moment about the spin axis My = −GTE·r \[N·m\].
    pub my: f64,
    /// Entry angle theta1 = acos(1 − z/r) \[rad\] (the exit angle is 0).
    pub entry_angle: f64,
}

impl BekkerOutput {
    fn fields(&self) -> [(&'static str, f64); 16] {
        [
            ("slip", self.slip),
            ("sinkage", self.sinkage),
            ("sigma", self.sigma),
            ("area", self.area),
            ("bulldozing", self.bulldozing),
            ("tau_x", self.tau_x),
            ("tau_y", self.tau_y),
            ("drawbar_pull", self.drawbar_pull),
            ("side_force", self.side_force),
            ("rolling_resistance", self.rolling_resistance),
            ("gross_traction", self.gross_traction),
            ("fx", self.fx),
            ("fy", self.fy),
            ("fz", self.fz),
            ("my", self.my),
            ("entry_angle", self.entry_angle),
        ]
    }

    fn check_finite(self) -> Result<Self, String> {
        for (k, v) in self.fields() {
            if !v.is_finite() {
                return Err(format!(
                    "Bekker/Janosi: {k} = {v} is not finite at slip {}, sinkage {} m (inputs outside the model)",
                    self.slip, self.sinkage
                ));
            }
        }
        Ok(self)
    }
}

/// Common input checks; returns `kc/b + kphi`.
fn check(p: &BekkerParams, w: &Wheel, slip: f64, beta: f64) -> Result<f64, String> {
    p.validate()?;
    w.validate()?;
    if !slip.is_finite() {
        return Err(format!("slip = {slip} is not finite"));
    }
    if !(-1.0..1.0).contains(&slip) {
        return Err(format!("slip = {slip} outside [-1, 1): at i >= 1 the contact area (1 - i)^alpha vanishes"));
    }
    if !beta.is_finite() {
        return Err(format!("side slip angle beta = {beta} is not finite"));
    }
    if beta.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(format!("side slip angle beta = {beta} rad: |beta| must be < pi/2 (90 deg)"));
    }
    let k = p.kc / w.width + p.kphi;
    if !(k > 0.0 && k.is_finite()) {
        return Err(format!("kc/b + kphi = {k} must be > 0 (kc = {}, b = {}, kphi = {})", p.kc, w.width, p.kphi));
    }
    Ok(k)
}

/// `sigma(z)·A(z)` with `k = kc/b + kphi` and `a0 = b·cos(beta)·(1 − i)^alpha`, for `0 ≤ z ≤ r`.
fn support(k: f64, n: f64, r: f64, a0: f64, z: f64) -> f64 {
    k * z.powf(n) * (z * (2.0 * r - z)).max(0.0).sqrt() * a0
}

/// Everything downstream of the sinkage: stresses, forces, moments.
fn forces(
    p: &BekkerParams,
    w: &Wheel,
    k: f64,
    load: f64,
    z: f64,
    slip: f64,
    beta: f64,
) -> Result<BekkerOutput, String> {
    let r = w.radius;
    let ab = beta.abs();
    let sgn = if beta < 0.0 { -1.0 } else { 1.0 };
    let sigma = k * z.powf(p.n);
    let area = (z * (2.0 * r - z)).max(0.0).sqrt() * w.width * ab.cos() * (1.0 - slip).powf(p.alpha);
    let shear = p.c + sigma * p.phi.tan();
    let tau_x = shear * (1.0 - (-r * slip / p.kx).exp());
    let tau_y = shear * (1.0 - (-(r * ab.tan()).abs() / p.ky).exp());
    let (sb, cb) = ab.sin_cos();
    let drawbar_pull = area * (tau_x * cb - tau_y * sb);
    let side_force = sgn * area * (tau_x * sb + tau_y * cb);
    let rolling_resistance = p.mu_rr * load;
    let gross_traction = drawbar_pull + rolling_resistance;
    let (s, c) = beta.sin_cos();
    BekkerOutput {
        slip,
        sinkage: z,
        sigma,
        area,
        bulldozing: p.bulldozing_factor(slip) * load,
        tau_x,
        tau_y,
        drawbar_pull,
        side_force,
        rolling_resistance,
        gross_traction,
        fx: drawbar_pull * c + side_force * s,
        fy: -drawbar_pull * s + side_force * c,
        fz: load,
        my: -gross_traction * r,
        entry_angle: (1.0 - z / r).clamp(-1.0, 1.0).acos(),
    }
    .check_finite()
}

/// Load mode: the wheel carries `load` \[N\] at slip ratio `slip` and side slip `beta` \[rad\];
/// the sinkage solves `W + Q = sigma(z)·A(z)` on `[0, r]`.
pub fn evaluate_load(p: &BekkerParams, w: &Wheel, load: f64, slip: f64, beta: f64) -> Result<BekkerOutput, String> {
    let k = check(p, w, slip, beta)?;
    if !(load.is_finite() && load > 0.0) {
        return Err(format!("wheel load = {load} N must be finite and > 0"));
    }
    let q = p.bulldozing_factor(slip) * load;
    let target = load + q;
    if !target.is_finite() {
        return Err(format!("bulldozing load Q = {q} N is not finite at slip {slip}"));
    }
    if target <= 0.0 {
        return Err(format!(
            "no sinkage: W + Q = {target} N <= 0 at slip {slip} (the bulldozing term Q = D·i·exp(-E·i)·W = {q} N cancels the load {load} N); \
             with bekker.d = {}, bekker.e = {} the model holds for slip ratios above {:.4}",
            p.d,
            p.e,
            p.lowest_slip()
        ));
    }
    let r = w.radius;
    let a0 = w.width * beta.abs().cos() * (1.0 - slip).powf(p.alpha);
    let top = support(k, p.n, r, a0, r);
    if top.is_nan() || top < target {
        return Err(format!(
            "no sinkage in [0, r]: W + Q = {target} N exceeds the support sigma·A = {top} N of the wheel sunk to its centre (z = r = {r} m) at slip {slip}, side slip {beta} rad; outside the model: \
             at this slip and side slip the wheel carries at most wheel.load = {:.1} N",
            top / (1.0 + p.bulldozing_factor(slip))
        ));
    }
    // Bisection to the last representable bit; sigma·A rises monotonically on [0, r].
    let (mut lo, mut hi) = (0.0_f64, r);
    for _ in 0..2200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if support(k, p.n, r, a0, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let z = if target - support(k, p.n, r, a0, lo) <= support(k, p.n, r, a0, hi) - target { lo } else { hi };
    forces(p, w, k, load, z, slip, beta)
}

/// Position mode: the sinkage `z` \[m\] is given; the vertical force solves
/// `Fz + Q(Fz) = sigma(z)·A(z)`, i.e. `Fz = sigma·A/(1 + D·i·exp(−E·i))`.
/// `z ≤ 0` is out of contact (all forces 0); `z > r` is an error.
pub fn evaluate_sinkage(
    p: &BekkerParams,
    w: &Wheel,
    sinkage: f64,
    slip: f64,
    beta: f64,
) -> Result<BekkerOutput, String> {
    evaluate_sinkage_in(p, w, sinkage, slip, beta, 1.0)
}

/// [`evaluate_sinkage`] in soil whose pressure at the sinkage is `ratio` ∈
/// [0, 1] times the virgin `sigma(z)` over the contact patch (pre-compacted
/// soil of a rut, [`rut::Ground::ratio`]); `ratio = 1` is
/// [`evaluate_sinkage`] bit for bit (`k·1 = k`).
pub fn evaluate_sinkage_in(
    p: &BekkerParams,
    w: &Wheel,
    sinkage: f64,
    slip: f64,
    beta: f64,
    ratio: f64,
) -> Result<BekkerOutput, String> {
    if !(0.0..=1.0).contains(&ratio) {
        return Err(format!("pressure ratio of the rut = {ratio} outside [0, 1]"));
    }
    let k = check(p, w, slip, beta)? * ratio;
    if !sinkage.is_finite() {
        return Err(format!("sinkage = {sinkage} m is not finite"));
    }
    let r = w.radius;
    if sinkage > r {
        return Err(format!(
            "sinkage = {sinkage} m exceeds the wheel radius {r} m: the wheel is buried past its centre; outside the model"
        ));
    }
    if sinkage <= 0.0 {
        return Ok(BekkerOutput {
            slip,
            sinkage,
            sigma: 0.0,
            area: 0.0,
            bulldozing: 0.0,
            tau_x: 0.0,
            tau_y: 0.0,
            drawbar_pull: 0.0,
            side_force: 0.0,
            rolling_resistance: 0.0,
            gross_traction: 0.0,
            fx: 0.0,
            fy: 0.0,
            fz: 0.0,
            my: 0.0,
            entry_angle: 0.0,
        });
    }
    let denom = 1.0 + p.bulldozing_factor(slip);
    if !(denom > 0.0 && denom.is_finite()) {
        return Err(format!(
            "no vertical force: 1 + D·i·exp(-E·i) = {denom} <= 0 at slip {slip} (bulldozing exceeds the load); \
             with bekker.d = {}, bekker.e = {} the model holds for slip ratios above {:.4}",
            p.d,
            p.e,
            p.lowest_slip()
        ));
    }
    let a0 = w.width * beta.abs().cos() * (1.0 - slip).powf(p.alpha);
    let fz = support(k, p.n, r, a0, sinkage) / denom;
    forces(p, w, k, fz, sinkage, slip, beta)
}

/// Find the slip in `[−1, 0.999]` where `f(evaluate_load(..))` changes sign:
/// grid scan (failing slips skipped), sign change at the largest slip, then bisection.
fn solve_slip(
    p: &BekkerParams,
    w: &Wheel,
    load: f64,
    beta: f64,
    what: &str,
    f: fn(&BekkerOutput) -> f64,
) -> Result<BekkerOutput, String> {
    // Surface input errors (bad parameters, beta, load) before scanning.
    check(p, w, 0.0, beta)?;
    if !(load.is_finite() && load > 0.0) {
        return Err(format!("wheel load = {load} N must be finite and > 0"));
    }
    let eval = |i: f64| evaluate_load(p, w, load, i, beta).ok();
    let n = SLIP_SCAN_INTERVALS;
    let at = |j: usize| -1.0 + (SLIP_MAX_SCAN + 1.0) * (j as f64) / (n as f64);
    let mut upper = eval(at(n));
    for j in (0..n).rev() {
        if let Some(hi) = upper {
            if f(&hi) == 0.0 {
                return Ok(hi);
            }
        }
        let lower = eval(at(j));
        if let (Some(hi), Some(lo)) = (upper, lower) {
            if (f(&lo) < 0.0) != (f(&hi) < 0.0) {
                return bisect_slip(lo, hi, &eval, f, what);
            }
        }
        upper = lower;
    }
    if let Some(lo) = upper {
        if f(&lo) == 0.0 {
            return Ok(lo);
        }
    }
    Err(format!(
        "no {what}: its residual has no sign change over slip [-1, {SLIP_MAX_SCAN}] at load {load} N, side slip {beta} rad (e.g. the side slip is so large that drawbar pull < 0 at every slip)"
    ))
}

/// Bisect a bracketed sign change of `f` between the operating points `a` and `b`
/// (`a.slip < b.slip`) down to adjacent floats; returns the end with the smaller residual.
fn bisect_slip(
    mut a: BekkerOutput,
    mut b: BekkerOutput,
    eval: &dyn Fn(f64) -> Option<BekkerOutput>,
    f: fn(&BekkerOutput) -> f64,
    what: &str,
) -> Result<BekkerOutput, String> {
    let neg_a = f(&a) < 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a.slip + b.slip);
        if m <= a.slip || m >= b.slip {
            break;
        }
        let o = eval(m).ok_or_else(|| {
            format!("no {what}: the load solve fails at slip {m} inside the bracket [{}, {}]", a.slip, b.slip)
        })?;
        let fm = f(&o);
        if fm == 0.0 {
            return Ok(o);
        }
        if (fm < 0.0) == neg_a {
            a = o;
        } else {
            b = o;
        }
    }
    Ok(if f(&a).abs() <= f(&b).abs() { a } else { b })
}

/// Towed wheel (no driving torque): the slip where `GTE = 0`, so `DBP = −RR`.
pub fn solve_towed(p: &BekkerParams, w: &Wheel, load: f64, beta: f64) -> Result<BekkerOutput, String> {
    solve_slip(p, w, load, beta, "towed equilibrium (GTE = 0)", |o| o.gross_traction)
}

/// Self-propelled wheel (no drawbar load): the slip where `DBP = 0`.
pub fn solve_self_propelled(p: &BekkerParams, w: &Wheel, load: f64, beta: f64) -> Result<BekkerOutput, String> {
    solve_slip(p, w, load, beta, "self-propelled equilibrium (DBP = 0)", |o| o.drawbar_pull)
}

pub mod rut;
#[cfg(test)]
mod tests;
