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
        p.validate()
            .map_err(|e| format!("material `{material}`: {e}"))?;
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
            return Err(format!(
                "bekker.kphi = {} must be >= 0",
                self.kphi
            ));
        }
        if !(self.kphi > 0.0 || self.kc > 0.0) {
            return Err(format!(
                "bekker.kc = {} and bekker.kphi = {}: one of them must be > 0",
                self.kc, self.kphi
            ));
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
            return Err(format!(
                "bekker.phi = {} rad must be in [0, pi/2)",
                self.phi
            ));
        }
        Ok(())
    }

    /// `Q/W = D·i·exp(−E·i)` (eq. 22).
    fn bulldozing_factor(&self, slip: f64) -> f64 {
        self.d * slip * (-self.e * slip).exp()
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
            return Err(format!(
                "wheel radius = {} must be finite and > 0",
                self.radius
            ));
        }
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(format!(
                "wheel width = {} must be finite and > 0",
                self.width
            ));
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
        return Err(format!(
            "slip = {slip} outside [-1, 1): at i >= 1 the contact area (1 - i)^alpha vanishes"
        ));
    }
    if !beta.is_finite() {
        return Err(format!("side slip angle beta = {beta} is not finite"));
    }
    if beta.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(format!(
            "side slip angle beta = {beta} rad: |beta| must be < pi/2 (90 deg)"
        ));
    }
    let k = p.kc / w.width + p.kphi;
    if !(k > 0.0 && k.is_finite()) {
        return Err(format!(
            "kc/b + kphi = {k} must be > 0 (kc = {}, b = {}, kphi = {})",
            p.kc, w.width, p.kphi
        ));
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
    let area =
        (z * (2.0 * r - z)).max(0.0).sqrt() * w.width * ab.cos() * (1.0 - slip).powf(p.alpha);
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
pub fn evaluate_load(
    p: &BekkerParams,
    w: &Wheel,
    load: f64,
    slip: f64,
    beta: f64,
) -> Result<BekkerOutput, String> {
    let k = check(p, w, slip, beta)?;
    if !(load.is_finite() && load > 0.0) {
        return Err(format!("wheel load = {load} N must be finite and > 0"));
    }
    let q = p.bulldozing_factor(slip) * load;
    let target = load + q;
    if !target.is_finite() {
        return Err(format!(
            "bulldozing load Q = {q} N is not finite at slip {slip}"
        ));
    }
    if target <= 0.0 {
        return Err(format!(
            "no sinkage: W + Q = {target} N <= 0 at slip {slip} (the bulldozing term Q = D·i·exp(-E·i)·W = {q} N cancels the load {load} N)"
        ));
    }
    let r = w.radius;
    let a0 = w.width * beta.abs().cos() * (1.0 - slip).powf(p.alpha);
    let top = support(k, p.n, r, a0, r);
    if top.is_nan() || top < target {
        return Err(format!(
            "no sinkage in [0, r]: W + Q = {target} N exceeds the support sigma·A = {top} N of the wheel sunk to its centre (z = r = {r} m) at slip {slip}, side slip {beta} rad; outside the model"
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
    let z = if target - support(k, p.n, r, a0, lo) <= support(k, p.n, r, a0, hi) - target {
        lo
    } else {
        hi
    };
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
    let k = check(p, w, slip, beta)?;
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
            "no vertical force: 1 + D·i·exp(-E·i) = {denom} <= 0 at slip {slip} (bulldozing exceeds the load)"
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
            format!(
                "no {what}: the load solve fails at slip {m} inside the bracket [{}, {}]",
                a.slip, b.slip
            )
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
pub fn solve_towed(
    p: &BekkerParams,
    w: &Wheel,
    load: f64,
    beta: f64,
) -> Result<BekkerOutput, String> {
    solve_slip(p, w, load, beta, "towed equilibrium (GTE = 0)", |o| {
        o.gross_traction
    })
}

/// Self-propelled wheel (no drawbar load): the slip where `DBP = 0`.
pub fn solve_self_propelled(
    p: &BekkerParams,
    w: &Wheel,
    load: f64,
    beta: f64,
) -> Result<BekkerOutput, String> {
    solve_slip(
        p,
        w,
        load,
        beta,
        "self-propelled equilibrium (DBP = 0)",
        |o| o.drawbar_pull,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;
    /// The paper's wheel (D = 0.5349 m, 165/60R13 width) and load.
    const WHEEL: Wheel = Wheel {
        radius: 0.26745,
        width: 0.1699,
    };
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
        assert_eq!(
            (a.kx, a.ky, a.d, a.e, a.mu_rr, a.alpha),
            (0.164, 0.00124, 0.703, 1.0, 0.207, 0.684)
        );
        let b = BekkerParams::preset("1111").unwrap();
        assert_eq!(b.kphi, 31_500.0e3);
        assert_eq!(
            (b.n, b.kx, b.ky, b.d, b.mu_rr, b.alpha),
            (2.0, 0.206, 0.00147, 0.240, 0.255, 0.869)
        );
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
    fn validate_names_field_and_value() {
        let ok = p1311();
        let cases: Vec<(BekkerParams, &str)> = vec![
            (BekkerParams { n: 0.0, ..ok }, "n = 0"),
            (BekkerParams { kx: -0.1, ..ok }, "kx = -0.1"),
            (BekkerParams { ky: 0.0, ..ok }, "ky = 0"),
            (BekkerParams { c: -1.0, ..ok }, "c = -1"),
            (BekkerParams { phi: 1.6, ..ok }, "phi = 1.6"),
            (BekkerParams { phi: -0.1, ..ok }, "phi = -0.1"),
            (BekkerParams { alpha: -0.5, ..ok }, "alpha = -0.5"),
            (BekkerParams { mu_rr: -0.2, ..ok }, "mu_rr = -0.2"),
            (BekkerParams { kphi: -3.0, ..ok }, "kphi = -3"),
            (
                BekkerParams {
                    kphi: 0.0,
                    kc: 0.0,
                    ..ok
                },
                "kc = 0 and kphi = 0",
            ),
            (BekkerParams { d: f64::NAN, ..ok }, "d = NaN"),
            (
                BekkerParams {
                    e: f64::INFINITY,
                    ..ok
                },
                "e = inf",
            ),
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
        let e =
            evaluate_load(&BekkerParams { kc: -1e7, ..ok }, &WHEEL, LOAD, 0.2, 0.0).unwrap_err();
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
        assert!(
            rel(o.drawbar_pull, dbp) < 1e-11,
            "{} {}",
            o.drawbar_pull,
            dbp
        );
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
        assert!(
            rel(o.drawbar_pull, 61.22455177714109) < 1e-9,
            "{}",
            o.drawbar_pull
        );
        assert!(
            rel(o.side_force, 771.7368987926434) < 1e-9,
            "{}",
            o.side_force
        );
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
        for &(i, max_deg) in &[
            (-0.5, 1.0),
            (-0.059, 1.0),
            (0.0, 1.0),
            (0.216, 12.0),
            (0.548, 12.0),
        ] {
            let mut prev = 0.0;
            for k in 1..=40 {
                let beta = max_deg * k as f64 / 40.0 * DEG;
                let o = evaluate_load(&p, &WHEEL, LOAD, i, beta).unwrap();
                assert!(
                    o.side_force.abs() > prev,
                    "i = {i}: |S| not rising at {} deg",
                    beta / DEG
                );
                prev = o.side_force.abs();
            }
        }
        // side slip costs drawbar pull
        let d0 = evaluate_load(&p, &WHEEL, LOAD, 0.216, 0.0)
            .unwrap()
            .drawbar_pull;
        let d12 = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG)
            .unwrap()
            .drawbar_pull;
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
                assert!(
                    o.slip < 0.0 && o.slip > -0.5,
                    "{m} {bd}: towed slip {}",
                    o.slip
                );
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
                    assert!(
                        o.slip.abs() < 1e-12,
                        "c = 0: free rolling at zero slip, got {}",
                        o.slip
                    );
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
                                for r in [
                                    solve_towed(&p, &WHEEL, w, b),
                                    solve_self_propelled(&p, &WHEEL, w, b),
                                ] {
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
        assert!(evaluate_load(
            &BekkerParams::preset("1111").unwrap(),
            &WHEEL,
            LOAD,
            -1.0,
            0.0
        )
        .is_ok());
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
        for w in [
            Wheel {
                radius: 0.0,
                width: 0.17,
            },
            Wheel {
                radius: 0.27,
                width: -1.0,
            },
            Wheel {
                radius: nan,
                width: 0.17,
            },
        ] {
            let e = evaluate_load(&p, &w, LOAD, 0.2, 0.0).unwrap_err();
            assert!(e.contains("wheel"), "{e}");
        }
        // tiny kx: exp overflows at braking slip -> Err, not inf
        let e =
            evaluate_load(&BekkerParams { kx: 1e-6, ..p }, &WHEEL, LOAD, -0.5, 0.0).unwrap_err();
        assert!(e.contains("not finite"), "{e}");
    }

    #[test]
    fn deterministic_bits() {
        let p = p1311();
        let a = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG).unwrap();
        let b = evaluate_load(&p, &WHEEL, LOAD, 0.216, 12.0 * DEG).unwrap();
        assert_eq!(
            a.fields().map(|(_, v)| v.to_bits()),
            b.fields().map(|(_, v)| v.to_bits())
        );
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
            println!(
                "towed {bd}: slip {:.17e} DBP {} ; self-propelled slip {:.17e}",
                t.slip, t.drawbar_pull, s.slip
            );
        }
    }
}
