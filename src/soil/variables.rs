//! The one variable table of the wheel–soil FMU. `modelDescription.xml` is
//! generated from it ([`crate::fmi2::model_description`]), the FMI layer checks
//! every access against it, and the model reads and writes it through the
//! typed handles generated with it (`values.real(WHEEL_LOAD)`).

#[cfg(test)]
use crate::fmi2::model::HandleKind;
use crate::fmi2::model::{
    Causality, EnumType, EnumVar, IntVar, ModelInfo, RealType, RealVar, Start, StrVar, Unit, VarType, Variable,
};
pub use crate::scene::kinematics::Drive;

/// modelIdentifier: names the shared library inside the FMU.
pub const MODEL_IDENTIFIER: &str = "WheelSoil";

/// Omega of the paper's circumferential speed v_c = 0.0976 m/s on r = 0.26745 m.
const OMEGA0: f64 = 0.0976 / 0.26745;
/// Travel speed at the paper's 21.6 % slip with v_c = 0.0976 m/s.
const V0: f64 = 0.0976 * (1.0 - 0.216);

// One argument per field of `Variable`: the table reads as rows.
#[allow(clippy::too_many_arguments)]
const fn v(
    name: &'static str,
    vr: u32,
    ty: VarType,
    causality: Causality,
    start: Start,
    declared_type: Option<&'static str>,
    min: Option<f64>,
    max: Option<f64>,
    description: &'static str,
) -> Variable {
    Variable { name, vr, ty, causality, start, declared_type, min, max, description }
}

const fn par(
    name: &'static str,
    vr: u32,
    start: f64,
    t: &'static str,
    min: Option<f64>,
    max: Option<f64>,
    d: &'static str,
) -> Variable {
    v(name, vr, VarType::Real, Causality::Parameter, Start::Real(start), Some(t), min, max, d)
}

const fn ipar(
    name: &'static str,
    vr: u32,
    start: i32,
    min: Option<f64>,
    max: Option<f64>,
    d: &'static str,
) -> Variable {
    v(name, vr, VarType::Integer, Causality::Parameter, Start::Integer(start), None, min, max, d)
}

const fn out(name: &'static str, vr: u32, t: &'static str, d: &'static str) -> Variable {
    v(name, vr, VarType::Real, Causality::Output, Start::None, Some(t), None, None, d)
}

const fn iout(name: &'static str, vr: u32, d: &'static str) -> Variable {
    v(name, vr, VarType::Integer, Causality::Output, Start::None, None, None, None, d)
}

const POS: Option<f64> = Some(0.0);
/// Largest friction angle: just under 90° (tan(phi) must stay finite); not
/// π/2 itself, which is why the literal only resembles it.
#[allow(clippy::approx_constant)]
const PHI_MAX: f64 = 1.5707;

/// An FMI enumeration as a Rust enum: the items' names, values and
/// descriptions for modelDescription.xml, and `TryFrom<i32>` for the model,
/// from one list.
macro_rules! fmi_enum {
    ($(#[$m:meta])* $ty:ident, $items:ident { $($var:ident = $val:literal, $item:literal, $desc:literal;)* }) => {
        /// Items of the enumeration as (name, value, description).
        pub const $items: &[(&str, i32, &str)] = &[$(($item, $val, $desc)),*];
        impl TryFrom<i32> for $ty {
            type Error = String;
            fn try_from(v: i32) -> Result<Self, String> {
                match v {
                    $($val => Ok($ty::$var),)*
                    _ => Err(format!("{} = {v} is not one of its items", stringify!($ty))),
                }
            }
        }
    };
}

/// Enumeration `SoilModel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SoilModel {
    /// The analytical Bekker/Janosi model.
    BekkerJanosi,
    /// The DEM soil bed.
    Dem,
}
fmi_enum!(SoilModel, SOIL_MODELS {
    BekkerJanosi = 1, "bekker_janosi", "Analytical Bekker/Janosi model with side slip (paper eqs. 19-27)";
    Dem = 2, "dem", "Discrete element soil bed with a faceted rigid wheel";
});

/// Enumeration `BekkerSource`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BekkerSource {
    /// Table 4 of the chosen material.
    MaterialPreset,
    /// The bekker.* values as set.
    Parameters,
}
fmi_enum!(BekkerSource, BEKKER_SOURCES {
    MaterialPreset = 1, "material_preset", "Table 4 preset of the chosen material";
    Parameters = 2, "parameters", "the bekker.* parameter values";
});

// Enumeration `DriveMode`: the scene's own drive modes.
fmi_enum!(Drive, DRIVE_MODES {
    Prescribed = 1, "prescribed", "v_travel and omega are inputs (prescribed slip)";
    Towed = 2, "towed", "v_travel is an input, omega is free (no driving torque)";
    SelfPropelled = 3, "self_propelled", "omega is an input, v_travel is free (no drawbar load)";
});

/// Enumeration `VerticalMode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerticalMode {
    /// The wheel carries wheel.load; its height is free.
    Load,
    /// The wheel centre height z is an input.
    Position,
}
fmi_enum!(VerticalMode, VERTICAL_MODES {
    Load = 1, "load", "the wheel carries wheel.load; its height is free";
    Position = 2, "position", "the wheel centre height z is an input";
});

/// Enumeration `Fidelity`: a documented set of DEM knobs (src/soil/fidelity.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// The dem.* knobs as set (their defaults: the small default scene).
    Custom,
    /// Coarse and quick: 20 mm spheres, a shallow bed.
    Preview,
    /// 15 mm spheres in a bed deep and long enough for sinkage.
    Standard,
    /// The paper's bed and particle size.
    Paper,
}
fmi_enum!(Fidelity, FIDELITIES {
    Custom = 1, "custom", "the dem.* knobs as set (defaults: the small default scene)";
    Preview = 2, "preview", "20 mm spheres, 1.2 x 0.48 x 0.15 m bed, zone 2 r, step 0.3 of Rayleigh";
    Standard = 3, "standard", "15 mm spheres, 2 x 0.48 x 0.3 m bed, zone 2.5 r, step 0.2 of Rayleigh";
    Paper = 4, "paper", "the paper's bed: 9.5 mm spheres, 3.015 x 0.48 x 0.6 m, zone 2.5 r, step 0.2 of Rayleigh";
});

/// Enumeration `SoilPatch`: where the DEM soil lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SoilPatch {
    /// The fixed bin with walls.
    Bin,
    /// Tiles of settled soil that travel with the wheels.
    Moving,
}
fmi_enum!(SoilPatch, SOIL_PATCHES {
    Bin = 1, "bin", "the fixed soil bin with walls (dem.bed_length x dem.bed_width, world frame): the run stops at its end";
    Moving = 2, "moving", "square tiles of settled soil (side dem.bed_width) laid around the wheels and dropped behind them: no limit on distance, any direction (README, Moving soil patch)";
});

/// Enumeration `Kinematics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kinematics {
    /// v_travel, omega, slip_angle and z drive the wheel along ground x.
    Slip,
    /// The wheel's multibody state (wheel_state.*) drives it along any path.
    WheelState,
}
fmi_enum!(Kinematics, KINEMATICS_ITEMS {
    Slip = 1, "slip", "v_travel, omega, slip_angle and z drive the wheel along ground x";
    WheelState = 2, "wheel_state", "the wheel state (wheel_state.pos, .rot, .lin_vel, .ang_vel; world frame) drives the wheel along any path in the ground plane; outputs wheel_load.force and .moment";
});

/// The table and a typed handle per row from one list: `HANDLE: Type =
/// row`. The handles' kinds are checked against the rows' types by a test.
macro_rules! variables {
    ($($(#[$m:meta])* $h:ident : $hty:ty = $row:expr,)*) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        #[repr(usize)]
        enum Row { $($h),* }
        $(
            #[doc = concat!("Handle of the row `", stringify!($h), "`.")]
            pub const $h: $hty = <$hty>::at(Row::$h as usize);
        )*
        /// The rows declared one by one; the per-wheel rows follow them in
        /// [`VARIABLES`] ([`super::wheel_vars`]).
        pub(super) const BASE: &[Variable] = &[$($row),*];
        /// Every handle's row and kind.
        #[cfg(test)]
        const HANDLES: &[(usize, HandleKind, &str)] = &[$((Row::$h as usize, <$hty>::KIND, stringify!($h))),*];
    };
}

variables! {
    // --- scene ---
    SOIL_MODEL: EnumVar<SoilModel> = v("soil_model", 1, VarType::Enumeration("SoilModel"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Soil model: 1 bekker_janosi, 2 dem"),
    MATERIAL: StrVar = v("material", 2, VarType::String, Causality::Parameter, Start::String("1311"), None, None, None,
      "Material: 1311 or 1111 (paper Tables 2 and 4; the DEM makes their calibrated particle, that of presets 1311-cal and 1111-cal), 1311-lit or 1111-lit (the same coefficients, the particle of the dem.clump_* knobs), another calibrated preset, or path/to/file.txt#name of a material file (README, Which particle)"),
    WHEEL_DIAMETER: RealVar = par("wheel.diameter", 3, 0.5349, "Length", Some(1e-3), None, "Wheel diameter D (paper Table 1)"),
    WHEEL_WIDTH: RealVar = par("wheel.width", 4, 0.1699, "Length", Some(1e-3), None, "Wheel width b (paper Table 1)"),
    WHEEL_LOAD: RealVar = par("wheel.load", 5, 980.33, "Force", Some(0.1), Some(1e4), "Vertical load carried by the wheel in vertical_mode = load"),
    DRIVE_MODE: EnumVar<Drive> = v("drive_mode", 6, VarType::Enumeration("DriveMode"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Drive mode: 1 prescribed, 2 towed, 3 self_propelled"),
    VERTICAL_MODE: EnumVar<VerticalMode> = v("vertical_mode", 7, VarType::Enumeration("VerticalMode"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Vertical mode: 1 load (z free under wheel.load), 2 position (z is an input)"),
    OUTPUT_FILTER_WINDOW: RealVar = par("output.filter_window", 8, 0.0, "Time", POS, None,
      "Moving-average window for the force and moment outputs; 0 = no filter"),
    WHEELS: IntVar = ipar("wheels", 10, 1, Some(1.0), Some(4.0),
      "Number of wheels on the one soil (1-4): wheel k is driven by wheel[k].wheel_state.* and reports wheel[k].wheel_load.*; wheel[1].* are aliases of the unprefixed wheel_state.*/wheel_load.*; more than 1 needs kinematics = wheel_state"),
    KINEMATICS: EnumVar<Kinematics> = v("kinematics", 9, VarType::Enumeration("Kinematics"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Kinematic interface: 1 slip (v_travel, omega, slip_angle, z), 2 wheel_state (the wheel's position, orientation and velocities in the world frame; needs vertical_mode = position and drive_mode = prescribed)"),
    // --- Bekker/Janosi (start values: Table 4 for 1311) ---
    BEKKER_SOURCE: EnumVar<BekkerSource> = v("bekker.source", 19, VarType::Enumeration("BekkerSource"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Where the bekker.* parameters come from: 1 material_preset (Table 4 of the chosen material; bekker.* values are ignored), 2 parameters (the bekker.* values as set)"),
    BEKKER_KC: RealVar = par("bekker.kc", 20, 1.40, "BekkerKc", POS, None, "Cohesive modulus kc [N/m^(n+1)]"),
    BEKKER_KPHI: RealVar = par("bekker.kphi", 21, 9.92e6, "BekkerKphi", POS, None, "Friction modulus kphi [N/m^(n+2)] (Table 4 prints kN)"),
    BEKKER_N: RealVar = par("bekker.n", 22, 1.48, "Dimensionless", Some(1e-3), None, "Bekker exponent n"),
    BEKKER_C: RealVar = par("bekker.c", 23, 0.0, "Pressure", POS, None, "Soil cohesion c (the paper omits it; default 0 for dry sand)"),
    BEKKER_PHI: RealVar = par("bekker.phi", 24, 0.5934119456780721, "Angle", POS, Some(PHI_MAX), "Internal friction angle phi (the paper omits it; default 34 deg, GEMM's angle of repose)"),
    BEKKER_KX: RealVar = par("bekker.kx", 25, 0.164, "Length", Some(1e-9), None, "Longitudinal shear modulus Kx"),
    BEKKER_KY: RealVar = par("bekker.ky", 26, 0.00124, "Length", Some(1e-9), None, "Lateral shear modulus Ky"),
    BEKKER_D: RealVar = par("bekker.d", 27, 0.703, "Dimensionless", None, None, "Bulldozing load scale D (eq. 22)"),
    BEKKER_E: RealVar = par("bekker.e", 28, 1.00, "Dimensionless", None, None, "Bulldozing slip scale E (eq. 22)"),
    BEKKER_MU_RR: RealVar = par("bekker.mu_rr", 29, 0.207, "Dimensionless", POS, None, "Running resistance coefficient mu_rr (eq. 26)"),
    BEKKER_ALPHA: RealVar = par("bekker.alpha", 30, 0.684, "Dimensionless", POS, None, "Slip exponent alpha of the contact area (eq. 21)"),
    BEKKER_RUT_CELL: RealVar = par("bekker.rut_cell", 600, 0.0, "Length", POS, None,
      "Cell size of the rut memory of the ground (kinematics = wheel_state): a square grid in world x/y; 0 = wheel.width/10"),
    BEKKER_RUT_K0: RealVar = par("bekker.rut_k0", 601, 0.0, "BekkerReload", POS, None,
      "Unloading/reloading modulus of pre-compacted soil, k_u = rut_k0 + rut_au*z_max (Wong): its constant part [Pa/m]"),
    BEKKER_RUT_AU: RealVar = par("bekker.rut_au", 602, 5.0e8, "BekkerReloadSlope", POS, None,
      "Unloading/reloading modulus k_u = rut_k0 + rut_au*z_max: its growth with the largest sinkage z_max so far [Pa/m^2]; k_u must exceed the virgin law's slope"),
    BEKKER_RUT_KEEP: RealVar = par("bekker.rut_keep", 603, 20.0, "Length", POS, None,
      "How long a rut is remembered: a cell is forgotten once the wheel that marked it last has travelled this much further; 0 = for ever (the memory then grows with the distance)"),
    // --- DEM numerics and scene ---
    DEM_DT_FRACTION: RealVar = par("dem.dt_fraction", 40, crate::dem::DT_FRACTION_DEFAULT, "Dimensionless", Some(1e-4), Some(1.0), "DEM time step as a fraction of the Rayleigh time step"),
    DEM_THREADS: IntVar = ipar("dem.threads", 41, 0, POS, Some(1024.0), "Worker threads for the DEM (0 = all cores; more than the cores are clamped to the cores, with a log line); results do not depend on it"),
    DEM_SEED: IntVar = ipar("dem.seed", 42, 1, POS, None, "Seed of the particle factory"),
    DEM_PARTICLE_RADIUS: RealVar = par("dem.particle_radius", 43, 0.015, "Length", Some(1e-4), None, "Radius of the spheres of a particle (paper: 9.5 mm; default 15 mm: the small default scene)"),
    DEM_CLUMP_SPHERES: IntVar = ipar("dem.clump_spheres", 44, 2, Some(1.0), Some(4.0), "Spheres per multi-sphere particle (1-4)"),
    DEM_CLUMP_DISTANCE: RealVar = par("dem.clump_distance", 45, 0.7, "Dimensionless", POS, Some(2.0), "Centre distance of neighbouring spheres in a particle, in sphere radii"),
    DEM_BED_LENGTH: RealVar = par("dem.bed_length", 46, 1.2, "Length", Some(0.01), None, "Soil bin length along x (paper: 3.015 m)"),
    DEM_BED_WIDTH: RealVar = par("dem.bed_width", 47, 0.48, "Length", Some(0.01), None, "Soil bin width along y (paper: 0.48 m)"),
    DEM_BED_DEPTH: RealVar = par("dem.bed_depth", 48, 0.12, "Length", Some(0.01), None, "Soil depth (paper: 0.60 m)"),
    DEM_ACTIVE_ZONE: RealVar = par("dem.active_zone", 49, 2.5, "Dimensionless", POS, None, "Half-size (along x and y) of the active soil zone around the wheel, in wheel radii; 0 = the whole bed is active"),
    DEM_FIDELITY: EnumVar<Fidelity> = v("dem.fidelity", 71, VarType::Enumeration("Fidelity"), Causality::Parameter, Start::Integer(1), None, None, None,
      "DEM fidelity preset: 1 custom (the dem.* knobs as set), 2 preview, 3 standard, 4 paper; a preset sets particle size, bed, active zone and step, and a knob set as well wins (README, Fidelity presets)"),
    DEM_ACTIVE_DEPTH: RealVar = par("dem.active_depth", 70, 0.0, "Dimensionless", POS, None, "Depth of the active soil below the undisturbed surface, in wheel radii (deeper soil stays frozen, a rough rigid floor); 0 = the full depth is active"),
    DEM_ACTIVE_BEHIND: RealVar = par("dem.active_behind", 123, 0.0, "Dimensionless", POS, None, "How far the active zone reaches behind the wheel centre (against its travel along x), in wheel radii; 0 = as far as dem.active_zone"),
    DEM_BED_CACHE: StrVar = v("dem.bed_cache", 50, VarType::String, Causality::Parameter, Start::String(""), None, None, None,
      "Folder of the bed cache; empty = the FMU's resources or the system cache folder"),
    DEM_STRESS_CSV: StrVar = v("dem.stress_csv", 51, VarType::String, Causality::Parameter, Start::String(""), None, None, None,
      "CSV file for stress profiles along the contact patch; empty = none"),
    DEM_STRESS_INTERVAL: RealVar = par("dem.stress_interval", 52, 0.5, "Time", Some(1e-6), None, "Interval of stress-profile output"),
    DEM_VELOCITY_CSV: StrVar = v("dem.velocity_csv", 90, VarType::String, Causality::Parameter, Start::String(""), None, None, None,
      "CSV file for the particle velocity field at and under the rim (paper figures 7 and 9): bins in the wheel's mid-plane, wheel-centred, velocities in the ground frame; empty = none"),
    DEM_VELOCITY_INTERVAL: RealVar = par("dem.velocity_interval", 91, 0.5, "Time", Some(1e-6), None, "Interval of velocity-field output (each record averages the samples, one per communication step, since the last)"),
    DEM_VELOCITY_BIN: RealVar = par("dem.velocity_bin", 92, 0.0, "Length", POS, None, "Edge of the square bins of the velocity field in the wheel's mid-plane; 0 = one sphere diameter (2 dem.particle_radius)"),
    DEM_PATCH: EnumVar<SoilPatch> = v("dem.patch", 93, VarType::Enumeration("SoilPatch"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Where the DEM soil lies: 1 bin (the fixed bin with walls), 2 moving (soil tiles of side dem.bed_width that travel with the wheels; README, Moving soil patch)"),
    DEM_PATCH_SIZE: RealVar = par("dem.patch_size", 94, PATCH_SIZE_DEFAULT, "Length", Some(0.01), None,
      "dem.patch = moving: half-size of the square of live soil around each wheel centre (every tile reaching into it is simulated; a ring of frozen tiles borders the live ones)"),
    DEM_TRACK_LENGTH: RealVar = par("dem.track_length", 95, 3.0, "Length", POS, None,
      "dem.patch = moving: length of each wheel's recent path along which the soil (and its rut) is kept, so following wheels meet it"),
    DEM_SETTLE_TIME: RealVar = par("dem.settle_time", 53, 0.5, "Time", POS, None, "Time the wheel settles under its load before the velocities ramp up"),
    DEM_RAMP_TIME: RealVar = par("dem.ramp_time", 54, 0.5, "Time", POS, None, "Time over which v_travel and omega ramp from 0 to their inputs"),
    DEM_BED_BLOCKS: IntVar = ipar("dem.bed_blocks", 55, 4, Some(1.0), Some(1000.0), "Blocks the bed is made of (one settled under periodic boundaries, replicated along x; paper: 5)"),
    DEM_WHEEL_X0: RealVar = par("dem.wheel_x0", 56, 0.0, "Length", POS, None, "Start position of the wheel centre along the bin; 0 = auto: min(0.5 m, bed length / 3), at least r + 5 cm"),
    DEM_WHEEL_FACETS: IntVar = ipar("dem.wheel_facets", 57, 72, Some(8.0), Some(100000.0), "Rim facets of the wheel mesh (72: chord sag 0.25 mm on the paper's wheel)"),
    DEM_MAX_PARTICLES: IntVar = ipar("dem.max_particles", 58, 200000, Some(1.0), None,
      "Budget of the bed: a scene whose bed takes more particles to make (counted before anything is allocated; the factory inserts up to 2x what the trimmed bed keeps) is refused; also refused when its memory (about 6 kB a particle) exceeds 80 % of the memory available"),
    // --- inputs ---
    V_TRAVEL: RealVar = v("v_travel", 100, VarType::Real, Causality::Input, Start::Real(V0), Some("Velocity"), None, None,
      "Travel speed of the carriage along ground x (input except in self_propelled)"),
    OMEGA: RealVar = v("omega", 101, VarType::Real, Causality::Input, Start::Real(OMEGA0), Some("AngularVelocity"), None, None,
      "Wheel spin rate about the wheel y axis, positive rolling forward (input except in towed)"),
    SLIP_ANGLE: RealVar = v("slip_angle", 102, VarType::Real, Causality::Input, Start::Real(0.0), Some("Angle"), Some(-1.5533430342749532), Some(1.5533430342749532),
      "Side-slip angle beta: yaw of the wheel heading from the travel direction, positive to the left (|beta| <= 89 deg)"),
    Z: RealVar = v("z", 103, VarType::Real, Causality::Input, Start::Real(0.25), Some("Length"), None, None,
      "Wheel centre height above the undisturbed soil surface (vertical_mode = position)"),
    // --- wheel state (kinematics = wheel_state; world frame, ISO 8855: x forward along the bin, y left, z up, origin on the undisturbed surface at the bin's start) ---
    WHEEL_STATE_POS_X: RealVar = v("wheel_state.pos.x", 110, VarType::Real, Causality::Input, Start::Real(0.4), Some("Length"), None, None,
      "Wheel centre x, world frame (kinematics = wheel_state)"),
    WHEEL_STATE_POS_Y: RealVar = v("wheel_state.pos.y", 111, VarType::Real, Causality::Input, Start::Real(0.0), Some("Length"), None, None,
      "Wheel centre y, world frame (kinematics = wheel_state)"),
    WHEEL_STATE_POS_Z: RealVar = v("wheel_state.pos.z", 112, VarType::Real, Causality::Input, Start::Real(0.25), Some("Length"), None, None,
      "Wheel centre z above the undisturbed soil surface, world frame (kinematics = wheel_state)"),
    WHEEL_STATE_ROT_E0: RealVar = v("wheel_state.rot.e0", 113, VarType::Real, Causality::Input, Start::Real(1.0), Some("Dimensionless"), None, None,
      "Unit quaternion wheel body frame -> world, scalar part (body x forward, y the spin axis to the left, z up)"),
    WHEEL_STATE_ROT_E1: RealVar = v("wheel_state.rot.e1", 114, VarType::Real, Causality::Input, Start::Real(0.0), Some("Dimensionless"), None, None,
      "Unit quaternion wheel body frame -> world, x part"),
    WHEEL_STATE_ROT_E2: RealVar = v("wheel_state.rot.e2", 115, VarType::Real, Causality::Input, Start::Real(0.0), Some("Dimensionless"), None, None,
      "Unit quaternion wheel body frame -> world, y part"),
    WHEEL_STATE_ROT_E3: RealVar = v("wheel_state.rot.e3", 116, VarType::Real, Causality::Input, Start::Real(0.0), Some("Dimensionless"), None, None,
      "Unit quaternion wheel body frame -> world, z part"),
    WHEEL_STATE_LIN_VEL_X: RealVar = v("wheel_state.lin_vel.x", 117, VarType::Real, Causality::Input, Start::Real(V0), Some("Velocity"), None, None,
      "Velocity of the wheel centre, world x"),
    WHEEL_STATE_LIN_VEL_Y: RealVar = v("wheel_state.lin_vel.y", 118, VarType::Real, Causality::Input, Start::Real(0.0), Some("Velocity"), None, None,
      "Velocity of the wheel centre, world y"),
    WHEEL_STATE_LIN_VEL_Z: RealVar = v("wheel_state.lin_vel.z", 119, VarType::Real, Causality::Input, Start::Real(0.0), Some("Velocity"), None, None,
      "Velocity of the wheel centre, world z"),
    WHEEL_STATE_ANG_VEL_X: RealVar = v("wheel_state.ang_vel.x", 120, VarType::Real, Causality::Input, Start::Real(0.0), Some("AngularVelocity"), None, None,
      "Angular velocity of the wheel body, world x"),
    WHEEL_STATE_ANG_VEL_Y: RealVar = v("wheel_state.ang_vel.y", 121, VarType::Real, Causality::Input, Start::Real(OMEGA0), Some("AngularVelocity"), None, None,
      "Angular velocity of the wheel body, world y (its component along the spin axis is the spin, positive rolling forward)"),
    WHEEL_STATE_ANG_VEL_Z: RealVar = v("wheel_state.ang_vel.z", 122, VarType::Real, Causality::Input, Start::Real(0.0), Some("AngularVelocity"), None, None,
      "Angular velocity of the wheel body, world z"),
    // --- outputs ---
    FX: RealVar = out("Fx", 200, "Force", "Soil force on the wheel along wheel x (heading)"),
    FY: RealVar = out("Fy", 201, "Force", "Soil force on the wheel along wheel y (spin axis, left)"),
    FZ: RealVar = out("Fz", 202, "Force", "Soil force on the wheel along z (up)"),
    MX: RealVar = out("Mx", 203, "Torque", "Soil moment on the wheel about wheel x through the wheel centre (overturning); 0 in bekker_janosi: not modelled"),
    MY: RealVar = out("My", 204, "Torque", "Soil moment on the wheel about the spin axis through the wheel centre; negative when it resists a driving torque"),
    MZ: RealVar = out("Mz", 205, "Torque", "Soil moment on the wheel about z through the wheel centre (self-aligning); 0 in bekker_janosi: not modelled"),
    DRAWBAR_PULL: RealVar = out("drawbar_pull", 206, "Force", "Net traction: soil force along the travel direction"),
    SIDE_FORCE: RealVar = out("side_force", 207, "Force", "Soil force perpendicular to travel in the ground plane, positive left"),
    SINKAGE: RealVar = out("sinkage", 208, "Length", "Depth of the wheel's lowest point below the undisturbed surface"),
    SLIP_RATIO: RealVar = out("slip_ratio", 209, "Dimensionless", "i = 1 - v_travel*cos(beta)/(omega*r)"),
    OMEGA_WHEEL: RealVar = out("omega_wheel", 210, "AngularVelocity", "Spin rate in use: the input, or the free degree of freedom in towed"),
    V_WHEEL: RealVar = out("v_wheel", 211, "Velocity", "Travel speed in use: the input, or the free degree of freedom in self_propelled"),
    GROSS_TRACTION: RealVar = out("gross_traction", 212, "Force", "Gross tractive effort -My/r (positive when the soil drives the wheel forward)"),
    GROSS_TRACTION_EQ16: RealVar = out("gross_traction_eq16", 213, "Force", "Gross tractive effort by the paper's eq. 16 (sum of rim-tangential contact forces times lever arm, over r)"),
    ENTRY_ANGLE: RealVar = out("entry_angle", 214, "Angle", "Angle from the bottom of the wheel, forward, at which the rim enters the soil"),
    EXIT_ANGLE: RealVar = out("exit_angle", 215, "Angle", "Angle from the bottom of the wheel, backward, at which the rim leaves the soil"),
    WHEEL_LOAD_FORCE_X: RealVar = out("wheel_load.force.x", 230, "Force", "Soil force on the wheel, world x (both interfaces; the world frame is the ground frame)"),
    WHEEL_LOAD_FORCE_Y: RealVar = out("wheel_load.force.y", 231, "Force", "Soil force on the wheel, world y"),
    WHEEL_LOAD_FORCE_Z: RealVar = out("wheel_load.force.z", 232, "Force", "Soil force on the wheel, world z"),
    WHEEL_LOAD_MOMENT_X: RealVar = out("wheel_load.moment.x", 233, "Torque", "Soil moment on the wheel about the wheel centre, world x"),
    WHEEL_LOAD_MOMENT_Y: RealVar = out("wheel_load.moment.y", 234, "Torque", "Soil moment on the wheel about the wheel centre, world y"),
    WHEEL_LOAD_MOMENT_Z: RealVar = out("wheel_load.moment.z", 235, "Torque", "Soil moment on the wheel about the wheel centre, world z"),
    SLIP_ANGLE_WHEEL: RealVar = out("slip_angle_wheel", 236, "Angle", "Side-slip angle in use: the input slip_angle, or derived from wheel_state (heading yaw from the travel direction, positive left)"),
    CAMBER: RealVar = out("camber", 237, "Angle", "Camber in use: tilt of the spin axis out of the ground plane, positive with the wheel top to the right (0 in kinematics = slip)"),
    DEM_CONTACTS: IntVar = iout("dem.contacts", 220, "Number of wheel-particle contacts (DEM)"),
    DEM_ACTIVE_PARTICLES: IntVar = iout("dem.active_particles", 221, "Number of particles integrated this step (DEM)"),
    DEM_KINETIC_ENERGY: RealVar = out("dem.kinetic_energy", 222, "Energy", "Kinetic energy of the soil bed (DEM)"),
    DEM_MAX_OVERLAP_RATIO: RealVar = out("dem.max_overlap_ratio", 223, "Dimensionless", "Largest overlap over sphere radius (DEM)"),
    DEM_WALL_PER_SIM: RealVar = out("dem.wall_per_sim", 224, "Dimensionless", "Wall-clock seconds per simulated second of the last step"),
    DEM_PATCH_TILES: IntVar = iout("dem.patch_tiles", 225, "Tiles of the moving patch laid and dropped so far (DEM, dem.patch = moving; 0 otherwise): a step that changes it moved the patch"),
}

/// The variables, in modelDescription order: [`BASE`], then the per-wheel rows.
pub static VARIABLES: &[Variable] = &super::wheel_vars::ALL;

/// Units with their SI base exponents.
pub static UNITS: &[Unit] = &[
    Unit { name: "m", base: &[("m", 1)], display: &[("mm", 1000.0)] },
    Unit { name: "N", base: &[("kg", 1), ("m", 1), ("s", -2)], display: &[] },
    Unit { name: "N.m", base: &[("kg", 1), ("m", 2), ("s", -2)], display: &[] },
    Unit { name: "J", base: &[("kg", 1), ("m", 2), ("s", -2)], display: &[] },
    Unit { name: "Pa", base: &[("kg", 1), ("m", -1), ("s", -2)], display: &[("kPa", 1e-3)] },
    Unit { name: "rad", base: &[("rad", 1)], display: &[("deg", 57.29577951308232)] },
    Unit { name: "rad/s", base: &[("rad", 1), ("s", -1)], display: &[] },
    Unit { name: "m/s", base: &[("m", 1), ("s", -1)], display: &[] },
    Unit { name: "s", base: &[("s", 1)], display: &[] },
    Unit { name: "1", base: &[], display: &[] },
    Unit { name: "N/m(n+1)", base: &[("kg", 1), ("s", -2)], display: &[] },
    Unit { name: "N/m(n+2)", base: &[("kg", 1), ("m", -1), ("s", -2)], display: &[] },
    Unit { name: "Pa/m", base: &[("kg", 1), ("m", -2), ("s", -2)], display: &[] },
    Unit { name: "Pa/m2", base: &[("kg", 1), ("m", -3), ("s", -2)], display: &[] },
];

/// Declared real types.
pub static TYPES: &[RealType] = &[
    RealType { name: "Length", quantity: "Length", unit: "m", display_unit: None },
    RealType { name: "Force", quantity: "Force", unit: "N", display_unit: None },
    RealType { name: "Torque", quantity: "Torque", unit: "N.m", display_unit: None },
    RealType { name: "Energy", quantity: "Energy", unit: "J", display_unit: None },
    RealType { name: "Pressure", quantity: "Pressure", unit: "Pa", display_unit: None },
    RealType { name: "Angle", quantity: "Angle", unit: "rad", display_unit: Some("deg") },
    RealType { name: "AngularVelocity", quantity: "AngularVelocity", unit: "rad/s", display_unit: None },
    RealType { name: "Velocity", quantity: "Velocity", unit: "m/s", display_unit: None },
    RealType { name: "Time", quantity: "Time", unit: "s", display_unit: None },
    RealType { name: "Dimensionless", quantity: "Dimensionless", unit: "1", display_unit: None },
    // Bekker moduli have exponent-dependent units; the base units shown are for n = 1.
    RealType { name: "BekkerKc", quantity: "BekkerCohesiveModulus", unit: "N/m(n+1)", display_unit: None },
    RealType { name: "BekkerKphi", quantity: "BekkerFrictionalModulus", unit: "N/m(n+2)", display_unit: None },
    RealType { name: "BekkerReload", quantity: "ReloadingModulus", unit: "Pa/m", display_unit: None },
    RealType { name: "BekkerReloadSlope", quantity: "ReloadingModulusSlope", unit: "Pa/m2", display_unit: None },
];

/// Enumerations.
pub static ENUMS: &[EnumType] = &[
    EnumType { name: "SoilModel", items: SOIL_MODELS },
    EnumType { name: "DriveMode", items: DRIVE_MODES },
    EnumType { name: "BekkerSource", items: BEKKER_SOURCES },
    EnumType { name: "VerticalMode", items: VERTICAL_MODES },
    EnumType { name: "Fidelity", items: FIDELITIES },
    EnumType { name: "Kinematics", items: KINEMATICS_ITEMS },
    EnumType { name: "SoilPatch", items: SOIL_PATCHES },
];

/// Default of `dem.patch_size` [m] (measured: README, Moving soil patch).
pub const PATCH_SIZE_DEFAULT: f64 = 0.8;

/// The model's static description.
pub static INFO: ModelInfo = ModelInfo {
    model_name: "WheelSoil",
    model_identifier: MODEL_IDENTIFIER,
    description: "Rigid wheel in soil with forward and side slip: six-axis wheel force and sinkage from a DEM soil bed or the Bekker/Janosi model",
    version: env!("CARGO_PKG_VERSION"),
    units: UNITS,
    types: TYPES,
    enums: ENUMS,
    variables: VARIABLES,
    default_experiment: (0.0, 2.0, 0.01),
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_handle_reads_its_row_by_type_and_name() {
        assert_eq!(HANDLES.len(), BASE.len());
        for (row, kind, handle) in HANDLES {
            let v = &VARIABLES[*row];
            assert!(kind.reads(v.ty), "{handle} reads {kind:?} but {} is {:?}", v.name, v.ty);
            assert_eq!(*handle, v.name.to_uppercase().replace('.', "_"), "handle name of {}", v.name);
        }
    }

    #[test]
    fn enumeration_items_round_trip_through_the_rust_enums() {
        for (name, items, check) in [
            ("SoilModel", SOIL_MODELS, (|v| SoilModel::try_from(v).is_ok()) as fn(i32) -> bool),
            ("BekkerSource", BEKKER_SOURCES, |v| BekkerSource::try_from(v).is_ok()),
            ("DriveMode", DRIVE_MODES, |v| Drive::try_from(v).is_ok()),
            ("VerticalMode", VERTICAL_MODES, |v| VerticalMode::try_from(v).is_ok()),
            ("Kinematics", KINEMATICS_ITEMS, |v| Kinematics::try_from(v).is_ok()),
            ("SoilPatch", SOIL_PATCHES, |v| SoilPatch::try_from(v).is_ok()),
        ] {
            for (_, v, _) in items {
                assert!(check(*v), "{name} item {v}");
            }
            assert!(!check(0) && !check(items.len() as i32 + 1), "{name} accepts a value it does not declare");
            assert!(ENUMS.iter().any(|e| e.name == name && e.items == items));
        }
        assert_eq!(Drive::try_from(2), Ok(Drive::Towed));
        assert_eq!(VerticalMode::try_from(2), Ok(VerticalMode::Position));
        assert_eq!(Kinematics::try_from(2), Ok(Kinematics::WheelState));
    }

    #[test]
    fn wheel_state_variables_are_chronos_names_in_fmi_order() {
        // The wheel state's 13 inputs and the load's 6 outputs under the names a
        // multibody master uses (Chrono's tire FMUs), with consecutive value references.
        let names = |vrs: std::ops::Range<u32>| -> Vec<&str> {
            vrs.map(|vr| VARIABLES.iter().find(|v| v.vr == vr).map(|v| v.name).unwrap_or("?")).collect()
        };
        let mut want = vec![];
        for (g, cs) in [("pos", "xyz"), ("rot", "0123"), ("lin_vel", "xyz"), ("ang_vel", "xyz")] {
            for c in cs.chars() {
                want.push(if g == "rot" { format!("wheel_state.rot.e{c}") } else { format!("wheel_state.{g}.{c}") });
            }
        }
        assert_eq!(names(110..123), want);
        let want: Vec<String> = ["force", "moment"]
            .iter()
            .flat_map(|g| "xyz".chars().map(move |c| format!("wheel_load.{g}.{c}")))
            .collect();
        assert_eq!(names(230..236), want);
        for vr in 110..123 {
            assert_eq!(VARIABLES.iter().find(|v| v.vr == vr).unwrap().causality, Causality::Input);
        }
    }

    #[test]
    fn committed_model_description_matches_the_variable_table() {
        let generated = crate::fmi2::model_description::generate(&INFO);
        let committed = include_str!("../../modelDescription/modelDescription.xml");
        assert!(
            generated == committed,
            "modelDescription/modelDescription.xml is stale: run `cargo run --release --bin package-fmu -- --write-model-description`"
        );
    }

    #[test]
    fn model_description_has_the_schema_order_of_top_level_elements() {
        let x = crate::fmi2::model_description::generate(&INFO);
        let order = [
            "<CoSimulation",
            "<UnitDefinitions",
            "<TypeDefinitions",
            "<LogCategories",
            "<DefaultExperiment",
            "<ModelVariables",
            "<ModelStructure",
        ];
        let pos: Vec<usize> = order.iter().map(|t| x.find(t).unwrap_or_else(|| panic!("{t} missing"))).collect();
        assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");
        assert!(!x.contains("<InitialUnknowns/>"));
    }

    #[test]
    fn value_references_are_unique_but_for_wheel_1s_aliases() {
        // FMI 2.0 allows variables with the same value reference (aliases):
        // wheel[1].* share theirs with the unprefixed names, and nothing else does.
        let mut vrs: Vec<u32> = BASE.iter().map(|v| v.vr).collect();
        vrs.extend(VARIABLES[BASE.len() + super::super::wheel_vars::PER_WHEEL..].iter().map(|v| v.vr));
        let n = vrs.len();
        vrs.sort();
        vrs.dedup();
        assert_eq!(vrs.len(), n);
        for v in &VARIABLES[BASE.len()..BASE.len() + super::super::wheel_vars::PER_WHEEL] {
            let b = BASE.iter().find(|b| b.vr == v.vr).unwrap();
            assert!(v.name.starts_with("wheel[1]."), "{}", v.name);
            assert_eq!((b.ty, b.causality, b.declared_type), (v.ty, v.causality, v.declared_type), "{}", v.name);
            assert_eq!(b.start, v.start, "{}", v.name);
        }
    }
}
