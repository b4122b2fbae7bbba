//! Fidelity presets (`dem.fidelity`): one choice in place of the DEM's speed
//! knobs. A preset fills in particle size, bed, active zone and time-step
//! fraction; the rest of the parameters (wheel, load, material, drive) stay
//! the user's. What each preset costs and how far it lies from `paper` is
//! measured by `examples/fidelity.rs` (README, "Fidelity presets").
//!
//! A knob the user set as well wins over the preset's value (a preview at a
//! larger step, say), and the log line of the preset names each such knob.

use super::variables::*;
use crate::fmi2::model::Values;

/// The knobs a preset sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// The enumeration item's name.
    pub name: &'static str,
    /// `dem.particle_radius` [m].
    pub particle_radius: f64,
    /// `dem.bed_length` [m].
    pub bed_length: f64,
    /// `dem.bed_width` [m].
    pub bed_width: f64,
    /// `dem.bed_depth` [m].
    pub bed_depth: f64,
    /// `dem.bed_blocks`.
    pub bed_blocks: i32,
    /// `dem.active_zone` [wheel radii].
    pub active_zone: f64,
    /// `dem.active_depth` [wheel radii]; 0 = the full depth.
    pub active_depth: f64,
    /// `dem.dt_fraction`.
    pub dt_fraction: f64,
}

/// Why each value: the preview keeps the default scene's bed but coarser
/// spheres and a larger step (a quick look, sinkage from a shallow bed); the
/// standard is the 15 mm scene of `wheel_knobs` made deep and long enough
/// that sinkage does not feel the floor within the knob table's noise and the
/// wheel rolls 1 m; the paper is Table 1's bin with the paper's particle size.
pub const PRESETS: [(Fidelity, Preset); 3] = [
    (
        Fidelity::Preview,
        Preset {
            name: "preview",
            particle_radius: 0.020,
            bed_length: 1.2,
            bed_width: 0.48,
            bed_depth: 0.15,
            bed_blocks: 3,
            active_zone: 2.0,
            active_depth: 0.0,
            dt_fraction: 0.3,
        },
    ),
    (
        Fidelity::Standard,
        Preset {
            name: "standard",
            particle_radius: 0.015,
            bed_length: 2.0,
            bed_width: 0.48,
            bed_depth: 0.30,
            bed_blocks: 5,
            active_zone: 2.5,
            active_depth: 0.0,
            dt_fraction: 0.2,
        },
    ),
    (
        Fidelity::Paper,
        Preset {
            name: "paper",
            particle_radius: 0.0095,
            bed_length: 3.015,
            bed_width: 0.48,
            bed_depth: 0.60,
            bed_blocks: 5,
            active_zone: 2.5,
            active_depth: 0.0,
            dt_fraction: 0.2,
        },
    ),
];

/// The preset of a fidelity level (`None` for `custom`).
pub fn preset(f: Fidelity) -> Option<Preset> {
    PRESETS.iter().find(|(g, _)| *g == f).map(|(_, p)| *p)
}

/// A preset in use and the knobs the user set beside it (as "name = value (the preset's x)").
pub type Applied = (Preset, Vec<String>);

/// The values the DEM runs with: `values` itself for `custom`, else a copy
/// with the preset's knobs filled in where the user did not set them, and
/// the knobs the user set (as "name = value (the preset's x)").
pub fn effective(values: &Values) -> Result<(Values, Option<Applied>), String> {
    let f: Fidelity = values.enumeration(DEM_FIDELITY)?;
    let Some(p) = preset(f) else {
        return Ok((values.clone(), None));
    };
    let reals = [
        (DEM_PARTICLE_RADIUS, p.particle_radius),
        (DEM_BED_LENGTH, p.bed_length),
        (DEM_BED_WIDTH, p.bed_width),
        (DEM_BED_DEPTH, p.bed_depth),
        (DEM_ACTIVE_ZONE, p.active_zone),
        (DEM_ACTIVE_DEPTH, p.active_depth),
        (DEM_DT_FRACTION, p.dt_fraction),
    ];
    let mut v = values.clone();
    let mut own = Vec::new();
    for (h, x) in reals {
        if values.was_set(h.0) {
            own.push(format!("{} = {} (the preset's {x})", VARIABLES[h.0].name, values.real(h)));
        } else {
            v.set_real(h, x);
        }
    }
    if values.was_set(DEM_BED_BLOCKS.0) {
        own.push(format!("dem.bed_blocks = {} (the preset's {})", values.int(DEM_BED_BLOCKS), p.bed_blocks));
    } else {
        v.set_int(DEM_BED_BLOCKS, p.bed_blocks);
    }
    Ok((v, Some((p, own))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_fidelity(f: i32) -> Values {
        let mut v = Values::from_table(VARIABLES);
        v.values[DEM_FIDELITY.0] = crate::fmi2::model::Value::Integer(f);
        v.set_by_user[DEM_FIDELITY.0] = true;
        v
    }

    #[test]
    fn custom_fidelity_leaves_every_knob_as_set() {
        let mut v = with_fidelity(1);
        v.set_real(DEM_PARTICLE_RADIUS, 0.011);
        v.set_by_user[DEM_PARTICLE_RADIUS.0] = true;
        let (e, p) = effective(&v).unwrap();
        assert!(p.is_none());
        assert_eq!(e.real(DEM_PARTICLE_RADIUS), 0.011);
        assert_eq!(e.real(DEM_BED_LENGTH), v.real(DEM_BED_LENGTH));
    }

    #[test]
    fn each_preset_sets_its_documented_knobs() {
        for (item, value, desc) in FIDELITIES.iter().skip(1) {
            let v = with_fidelity(*value);
            let (e, p) = effective(&v).unwrap();
            let (p, own) = p.unwrap();
            assert!(own.is_empty());
            assert_eq!(p.name, *item);
            assert_eq!(e.real(DEM_PARTICLE_RADIUS), p.particle_radius);
            assert_eq!(e.real(DEM_BED_LENGTH), p.bed_length);
            assert_eq!(e.real(DEM_BED_WIDTH), p.bed_width);
            assert_eq!(e.real(DEM_BED_DEPTH), p.bed_depth);
            assert_eq!(e.int(DEM_BED_BLOCKS), p.bed_blocks);
            assert_eq!(e.real(DEM_ACTIVE_ZONE), p.active_zone);
            assert_eq!(e.real(DEM_ACTIVE_DEPTH), p.active_depth);
            assert_eq!(e.real(DEM_DT_FRACTION), p.dt_fraction);
            // The model description's item text states the preset's values.
            let mm = format!("{} mm", 1e3 * p.particle_radius);
            assert!(desc.contains(&mm), "{item}: {desc:?} lacks {mm}");
            assert!(desc.contains(&format!("{} x {} x", p.bed_length, p.bed_width)), "{item}: {desc:?}");
            assert!(desc.contains(&format!("step {} of Rayleigh", p.dt_fraction)), "{item}: {desc:?}");
        }
        // The paper preset is Table 1's bin.
        let paper = preset(Fidelity::Paper).unwrap();
        let spec = crate::bed::BedSpec::paper();
        assert_eq!((paper.bed_length, paper.bed_width, paper.bed_depth), (spec.length, spec.width, spec.depth));
        assert_eq!(paper.particle_radius, spec.template.radius);
    }

    #[test]
    fn a_knob_set_as_well_wins_over_the_preset_and_is_named() {
        let mut v = with_fidelity(2);
        v.set_real(DEM_DT_FRACTION, 0.4);
        v.set_by_user[DEM_DT_FRACTION.0] = true;
        let (e, p) = effective(&v).unwrap();
        let (p, own) = p.unwrap();
        assert_eq!(e.real(DEM_DT_FRACTION), 0.4);
        assert_eq!(e.real(DEM_PARTICLE_RADIUS), p.particle_radius);
        assert_eq!(own, vec!["dem.dt_fraction = 0.4 (the preset's 0.3)".to_string()]);
        // Knobs a preset does not own stay the user's.
        let mut v = with_fidelity(2);
        v.set_real(WHEEL_LOAD, 500.0);
        v.set_by_user[WHEEL_LOAD.0] = true;
        assert_eq!(effective(&v).unwrap().0.real(WHEEL_LOAD), 500.0);
    }
}
