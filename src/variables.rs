//! The one variable table of the wheel–soil FMU. `modelDescription.xml` is
//! generated from it ([`crate::model_description`]) and the FMI layer checks
//! every access against it.

use crate::model::{Causality, EnumType, ModelInfo, RealType, Start, Unit, VarType, Variable};

/// modelIdentifier: names the shared library inside the FMU.
pub const MODEL_IDENTIFIER: &str = "WheelSoil";

/// Omega of the paper's circumferential speed v_c = 0.0976 m/s on r = 0.26745 m.
const OMEGA0: f64 = 0.0976 / 0.26745;
/// Travel speed at the paper's 21.6 % slip with v_c = 0.0976 m/s.
const V0: f64 = 0.0976 * (1.0 - 0.216);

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

const fn par(name: &'static str, vr: u32, start: f64, t: &'static str, min: Option<f64>, max: Option<f64>, d: &'static str) -> Variable {
    v(name, vr, VarType::Real, Causality::Parameter, Start::Real(start), Some(t), min, max, d)
}

const fn ipar(name: &'static str, vr: u32, start: i32, min: Option<f64>, max: Option<f64>, d: &'static str) -> Variable {
    v(name, vr, VarType::Integer, Causality::Parameter, Start::Integer(start), None, min, max, d)
}

const fn out(name: &'static str, vr: u32, t: &'static str, d: &'static str) -> Variable {
    v(name, vr, VarType::Real, Causality::Output, Start::None, Some(t), None, None, d)
}

const fn iout(name: &'static str, vr: u32, d: &'static str) -> Variable {
    v(name, vr, VarType::Integer, Causality::Output, Start::None, None, None, None, d)
}

const POS: Option<f64> = Some(0.0);

/// Enumeration `SoilModel`.
pub const SOIL_MODELS: &[(&str, i32, &str)] = &[
    ("bekker_janosi", 1, "Analytical Bekker/Janosi model with side slip (paper eqs. 19-27)"),
    ("dem", 2, "Discrete element soil bed with a faceted rigid wheel"),
];
/// Enumeration `BekkerSource`.
pub const BEKKER_SOURCES: &[(&str, i32, &str)] = &[
    ("material_preset", 1, "Table 4 preset of the chosen material"),
    ("parameters", 2, "the bekker.* parameter values"),
];
/// Enumeration `DriveMode`.
pub const DRIVE_MODES: &[(&str, i32, &str)] = &[
    ("prescribed", 1, "v_travel and omega are inputs (prescribed slip)"),
    ("towed", 2, "v_travel is an input, omega is free (no driving torque)"),
    ("self_propelled", 3, "omega is an input, v_travel is free (no drawbar load)"),
];
/// Enumeration `VerticalMode`.
pub const VERTICAL_MODES: &[(&str, i32, &str)] = &[
    ("load", 1, "the wheel carries wheel.load; its height is free"),
    ("position", 2, "the wheel centre height z is an input"),
];

/// The variables, in modelDescription order.
pub static VARIABLES: &[Variable] = &[
    // --- scene ---
    v("soil_model", 1, VarType::Enumeration("SoilModel"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Soil model: 1 bekker_janosi, 2 dem"),
    v("material", 2, VarType::String, Causality::Parameter, Start::String("1311"), None, None, None,
      "Material: built-in 1311 or 1111 (paper Tables 2 and 4), or path/to/file.txt#name of a material file"),
    par("wheel.diameter", 3, 0.5349, "Length", Some(1e-3), None, "Wheel diameter D (paper Table 1)"),
    par("wheel.width", 4, 0.1699, "Length", Some(1e-3), None, "Wheel width b (paper Table 1)"),
    par("wheel.load", 5, 980.33, "Force", Some(0.1), Some(1e4), "Vertical load carried by the wheel in vertical_mode = load"),
    v("drive_mode", 6, VarType::Enumeration("DriveMode"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Drive mode: 1 prescribed, 2 towed, 3 self_propelled"),
    v("vertical_mode", 7, VarType::Enumeration("VerticalMode"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Vertical mode: 1 load (z free under wheel.load), 2 position (z is an input)"),
    par("output.filter_window", 8, 0.0, "Time", POS, None,
      "Moving-average window for the force and moment outputs; 0 = no filter"),
    // --- Bekker/Janosi (start values: Table 4 for 1311) ---
    v("bekker.source", 19, VarType::Enumeration("BekkerSource"), Causality::Parameter, Start::Integer(1), None, None, None,
      "Where the bekker.* parameters come from: 1 material_preset (Table 4 of the chosen material; bekker.* values are ignored), 2 parameters (the bekker.* values as set)"),
    par("bekker.kc", 20, 1.40, "BekkerKc", POS, None, "Cohesive modulus kc [N/m^(n+1)]"),
    par("bekker.kphi", 21, 9.92e6, "BekkerKphi", POS, None, "Friction modulus kphi [N/m^(n+2)] (Table 4 prints kN)"),
    par("bekker.n", 22, 1.48, "Dimensionless", Some(1e-3), None, "Bekker exponent n"),
    par("bekker.c", 23, 0.0, "Pressure", POS, None, "Soil cohesion c (the paper omits it; default 0 for dry sand)"),
    par("bekker.phi", 24, 0.5934119456780721, "Angle", POS, Some(1.5707), "Internal friction angle phi (the paper omits it; default 34 deg, GEMM's angle of repose)"),
    par("bekker.kx", 25, 0.164, "Length", Some(1e-9), None, "Longitudinal shear modulus Kx"),
    par("bekker.ky", 26, 0.00124, "Length", Some(1e-9), None, "Lateral shear modulus Ky"),
    par("bekker.d", 27, 0.703, "Dimensionless", None, None, "Bulldozing load scale D (eq. 22)"),
    par("bekker.e", 28, 1.00, "Dimensionless", None, None, "Bulldozing slip scale E (eq. 22)"),
    par("bekker.mu_rr", 29, 0.207, "Dimensionless", POS, None, "Running resistance coefficient mu_rr (eq. 26)"),
    par("bekker.alpha", 30, 0.684, "Dimensionless", POS, None, "Slip exponent alpha of the contact area (eq. 21)"),
    // --- DEM numerics and scene ---
    par("dem.dt_fraction", 40, crate::dem::DT_FRACTION_DEFAULT, "Dimensionless", Some(1e-4), Some(1.0), "DEM time step as a fraction of the Rayleigh time step"),
    ipar("dem.threads", 41, 0, POS, Some(1024.0), "Worker threads for the DEM (0 = all cores; more than the cores are clamped to the cores, with a log line); results do not depend on it"),
    ipar("dem.seed", 42, 1, POS, None, "Seed of the particle factory"),
    par("dem.particle_radius", 43, 0.015, "Length", Some(1e-4), None, "Radius of the spheres of a particle (paper: 9.5 mm; default 15 mm: the small default scene)"),
    ipar("dem.clump_spheres", 44, 2, Some(1.0), Some(4.0), "Spheres per multi-sphere particle (1-4)"),
    par("dem.clump_distance", 45, 0.7, "Dimensionless", POS, Some(2.0), "Centre distance of neighbouring spheres in a particle, in sphere radii"),
    par("dem.bed_length", 46, 1.2, "Length", Some(0.01), None, "Soil bin length along x (paper: 3.015 m)"),
    par("dem.bed_width", 47, 0.48, "Length", Some(0.01), None, "Soil bin width along y (paper: 0.48 m)"),
    par("dem.bed_depth", 48, 0.12, "Length", Some(0.01), None, "Soil depth (paper: 0.60 m)"),
    par("dem.active_zone", 49, 2.5, "Dimensionless", POS, None, "Half-size (along x and y) of the active soil zone around the wheel, in wheel radii; 0 = the whole bed is active"),
    v("dem.bed_cache", 50, VarType::String, Causality::Parameter, Start::String(""), None, None, None,
      "Folder of the bed cache; empty = the FMU's resources or the system cache folder"),
    v("dem.stress_csv", 51, VarType::String, Causality::Parameter, Start::String(""), None, None, None,
      "CSV file for stress profiles along the contact patch; empty = none"),
    par("dem.stress_interval", 52, 0.5, "Time", Some(1e-6), None, "Interval of stress-profile output"),
    par("dem.settle_time", 53, 0.5, "Time", POS, None, "Time the wheel settles under its load before the velocities ramp up"),
    par("dem.ramp_time", 54, 0.5, "Time", POS, None, "Time over which v_travel and omega ramp from 0 to their inputs"),
    ipar("dem.bed_blocks", 55, 4, Some(1.0), Some(1000.0), "Blocks the bed is made of (one settled under periodic boundaries, replicated along x; paper: 5)"),
    par("dem.wheel_x0", 56, 0.0, "Length", POS, None, "Start position of the wheel centre along the bin; 0 = auto: min(0.5 m, bed length / 3), at least r + 5 cm"),
    ipar("dem.wheel_facets", 57, 72, Some(8.0), Some(100000.0), "Rim facets of the wheel mesh (72: chord sag 0.25 mm on the paper's wheel)"),
    ipar("dem.max_particles", 58, 200000, Some(1.0), None,
      "Budget of the bed: a scene whose bed takes more particles to make (counted before anything is allocated; the factory inserts up to 2x what the trimmed bed keeps) is refused; also refused when its memory (about 6 kB a particle) exceeds 80 % of the memory available"),
    // --- inputs ---
    v("v_travel", 100, VarType::Real, Causality::Input, Start::Real(V0), Some("Velocity"), None, None,
      "Travel speed of the carriage along ground x (input except in self_propelled)"),
    v("omega", 101, VarType::Real, Causality::Input, Start::Real(OMEGA0), Some("AngularVelocity"), None, None,
      "Wheel spin rate about the wheel y axis, positive rolling forward (input except in towed)"),
    v("slip_angle", 102, VarType::Real, Causality::Input, Start::Real(0.0), Some("Angle"), Some(-1.5533430342749532), Some(1.5533430342749532),
      "Side-slip angle beta: yaw of the wheel heading from the travel direction, positive to the left (|beta| <= 89 deg)"),
    v("z", 103, VarType::Real, Causality::Input, Start::Real(0.25), Some("Length"), None, None,
      "Wheel centre height above the undisturbed soil surface (vertical_mode = position)"),
    // --- outputs ---
    out("Fx", 200, "Force", "Soil force on the wheel along wheel x (heading)"),
    out("Fy", 201, "Force", "Soil force on the wheel along wheel y (spin axis, left)"),
    out("Fz", 202, "Force", "Soil force on the wheel along z (up)"),
    out("Mx", 203, "Torque", "Soil moment on the wheel about wheel x through the wheel centre (overturning); 0 in bekker_janosi: not modelled"),
    out("My", 204, "Torque", "Soil moment on the wheel about the spin axis through the wheel centre; negative when it resists a driving torque"),
    out("Mz", 205, "Torque", "Soil moment on the wheel about z through the wheel centre (self-aligning); 0 in bekker_janosi: not modelled"),
    out("drawbar_pull", 206, "Force", "Net traction: soil force along the travel direction"),
    out("side_force", 207, "Force", "Soil force perpendicular to travel in the ground plane, positive left"),
    out("sinkage", 208, "Length", "Depth of the wheel's lowest point below the undisturbed surface"),
    out("slip_ratio", 209, "Dimensionless", "i = 1 - v_travel*cos(beta)/(omega*r)"),
    out("omega_wheel", 210, "AngularVelocity", "Spin rate in use: the input, or the free degree of freedom in towed"),
    out("v_wheel", 211, "Velocity", "Travel speed in use: the input, or the free degree of freedom in self_propelled"),
    out("gross_traction", 212, "Force", "Gross tractive effort -My/r (positive when the soil drives the wheel forward)"),
    out("gross_traction_eq16", 213, "Force", "Gross tractive effort by the paper's eq. 16 (sum of rim-tangential contact forces times lever arm, over r)"),
    out("entry_angle", 214, "Angle", "Angle from the bottom of the wheel, forward, at which the rim enters the soil"),
    out("exit_angle", 215, "Angle", "Angle from the bottom of the wheel, backward, at which the rim leaves the soil"),
    iout("dem.contacts", 220, "Number of wheel-particle contacts (DEM)"),
    iout("dem.active_particles", 221, "Number of particles integrated this step (DEM)"),
    out("dem.kinetic_energy", 222, "Energy", "Kinetic energy of the soil bed (DEM)"),
    out("dem.max_overlap_ratio", 223, "Dimensionless", "Largest overlap over sphere radius (DEM)"),
    out("dem.wall_per_sim", 224, "Dimensionless", "Wall-clock seconds per simulated second of the last step"),
];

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
];

/// Enumerations.
pub static ENUMS: &[EnumType] = &[
    EnumType { name: "SoilModel", items: SOIL_MODELS },
    EnumType { name: "DriveMode", items: DRIVE_MODES },
    EnumType { name: "BekkerSource", items: BEKKER_SOURCES },
    EnumType { name: "VerticalMode", items: VERTICAL_MODES },
];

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
