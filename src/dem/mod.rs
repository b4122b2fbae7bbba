//! The discrete element engine: particles, contact laws, neighbour search,
//! integration. Knows nothing of FMI.
//!
//! - [`material`]: validated material and per-pair coefficients.
//! - [`balance`]: per-chunk timing of the parallel regions, and what it
//!   predicts for more cores.
//! - [`clump`]: multi-sphere templates (mass properties of the union).
//! - [`contact`]: the contact law composed from parts.
//! - [`particles`]: structure-of-arrays storage.
//! - [`neighbor`]: cell grid, Verlet list, history transfer.
//! - [`geometry`]: geometry bodies (plane walls; meshes plug in here).
//! - [`integrate`]: velocity Verlet + symplectic rigid-body rotation.
//! - [`world`]: the world and its timed step stages.
//!
//! # Modelling choices where the paper (section 2) is silent
//!
//! - Damping (eqs. 4, 10) uses β of eq. 6 with the 2·sqrt(5/6) prefactor; for
//!   a Hertz spring this returns the requested restitution exactly (tested).
//!   The damping force is not clipped, so a contact ends when the overlap
//!   returns to zero.
//! - Coulomb limit μ_s·max(F_n, 0) on the total (elastic + damping) normal
//!   force; while sliding the stored displacement is reset to hold exactly the
//!   sliding force. For JKR contacts the limit uses the Hertzian part
//!   4E*a³/(3R*), which stays positive in a stretched neck.
//! - Type-A rolling (eq. 11) acts against the relative angular velocity
//!   ω_i − ω_j (twist included); d_i is the distance from the contact point to
//!   the body's centre of mass. It is limited so that it alone cannot reverse
//!   the relative spin within one step (lethe#1433), using the body's smallest
//!   principal inertia. Geometry loads do not include the rolling couples.
//! - JKR (eqs. 12–13) as printed: its largest tensile force is 3πγR*
//!   (= 1.5π·w·R* with w = 2γ the work of adhesion; EDEM's manual quotes
//!   1.5πγR* for the same formula, which is inconsistent with it), and the
//!   contact breaks at the smallest overlap of eq. 13, where F = −(5/3)πγR*.
//! - Time step: `dt_fraction` (default [`DT_FRACTION_DEFAULT`], checked by
//!   [`check_dt_fraction`]) of the Rayleigh step of the smallest sphere; a
//!   requested step above the Rayleigh step itself is an error.
//! - Frozen bodies act as immovable partners (infinite mass in m*), are not
//!   integrated, and do not query geometry; pairs of two frozen spheres are not
//!   listed, their histories are parked by tag until one wakes.

pub mod balance;
pub mod clump;
pub mod contact;
pub mod geometry;
pub mod integrate;
pub mod lanes;
pub mod material;
pub mod neighbor;
pub mod particles;
pub mod world;

/// Default time step as a fraction of the Rayleigh step: measured stable on
/// the default scene up to 0.4 (two-sphere clumps; 0.5 went unstable), so 0.2
/// leaves a factor of two.
pub const DT_FRACTION_DEFAULT: f64 = 0.2;

/// The one check of a time-step fraction: in (0, 1] (above the Rayleigh step
/// itself no Hertzian contact is resolved). The error names `name`.
pub fn check_dt_fraction(name: &str, f: f64) -> Result<(), String> {
    if f > 0.0 && f <= 1.0 {
        Ok(())
    } else {
        Err(format!(
            "{name} = {f} must lie in (0, 1] (a fraction of the Rayleigh time step; default {DT_FRACTION_DEFAULT})"
        ))
    }
}

pub use clump::ClumpTemplate;
pub use geometry::{BodyMotion, GeometryBody, PlaneWall};
pub use material::{Material, PairCoeffs};
pub use neighbor::Domain;
pub use world::{
    GeoContact, GeometryLoad, PairParts, PairProbe, PairTiming, Stability, StageTimers, Workers, World, WorldConfig,
    WorldSnapshot,
};
