//! The calibration file (TOML): the base material, the search space, the
//! measurement protocols and the targets. Every error names the key, the
//! value, the limit and a remedy; unknown keys are refused (a typo would
//! otherwise silently drop a target).

use crate::bed::repose::Protocol;
use crate::bed::{Shape, SizeDistribution};
use toml::Value;

/// How candidates are drawn from the search space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Every combination of the listed values.
    Grid,
    /// A seeded Latin-hypercube sample of `samples` points: a parameter
    /// given as `[min, max]` is sampled in that range, one stratum of
    /// 1/samples each; a list of names is stratified the same way.
    Lhs {
        /// Number of candidates.
        samples: usize,
        /// Seed of the sample.
        seed: u64,
    },
}

/// The particle geometry searched: the centre distance in sphere radii, or
/// the clump's union volume in volumes of one median sphere.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// `distance` values (grid) or `[min, max]` (lhs).
    Distance(Vec<f64>),
    /// `volume_ratio` values (grid) or `[min, max]` (lhs).
    VolumeRatio(Vec<f64>),
}

/// The search space (`[search]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// Grid or Latin hypercube.
    pub method: Method,
    /// Arrangements (`shape`).
    pub shapes: Vec<Shape>,
    /// Sphere counts of a line (`spheres`; triangle 3, tetrahedron 4).
    pub spheres: Vec<usize>,
    /// Distance or volume ratio.
    pub geometry: Geometry,
    /// Radius of each particle's last sphere over the others' (`radius_ratio`,
    /// in (0, 1]; 1: equal spheres).
    pub radius_ratio: Vec<f64>,
    /// Size distributions (`size_distribution`).
    pub size_distributions: Vec<SizeDistribution>,
    /// Size spreads (`size_spread`).
    pub size_spread: Vec<f64>,
    /// Size classes (`size_classes`).
    pub size_classes: usize,
    /// Particle–particle rolling friction (`rolling_friction_pp`): a
    /// declared surrogate for shape, flagged in every output.
    pub rolling_friction_pp: Vec<f64>,
    /// Allowed mean particle volume, in median-sphere volumes (`volume_bound`).
    pub volume_bound: (f64, f64),
}

/// A target value with its tolerance: `tolerance` absolute,
/// `tolerance_rel` a fraction of |value|; the larger applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Target value (SI units: kg/m³, degrees, N, m).
    pub value: f64,
    /// Absolute tolerance.
    pub tolerance: f64,
    /// Relative tolerance.
    pub tolerance_rel: f64,
}

impl Target {
    /// The tolerance that applies: max(tolerance, tolerance_rel × |value|).
    pub fn tol(&self) -> f64 {
        self.tolerance.max(self.tolerance_rel * self.value.abs())
    }
}

/// One wheel operating point with its targets (`[[targets.wheel]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelTarget {
    /// Longitudinal slip (0.216 = 21.6 %).
    pub slip: f64,
    /// Side slip [degrees].
    pub side_slip_deg: f64,
    /// Drawbar pull [N].
    pub drawbar_pull: Option<Target>,
    /// Gross traction [N].
    pub gross_traction: Option<Target>,
    /// Sinkage [m].
    pub sinkage: Option<Target>,
}

/// The wheel runs (`[wheel]`): the bed and the run protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelRun {
    /// Bin length, width, depth [m] and blocks.
    pub length: f64,
    /// Bin width [m].
    pub width: f64,
    /// Soil depth [m].
    pub depth: f64,
    /// Blocks of the factory.
    pub blocks: usize,
    /// Rim speed ω r [m/s].
    pub rim_speed: f64,
    /// Simulated time of a run [s].
    pub time: f64,
    /// Averaging window at the end of the run [s].
    pub window: f64,
    /// Communication step [s].
    pub step: f64,
    /// Settle and ramp time of the scene [s].
    pub settle_time: f64,
    /// Ramp time [s].
    pub ramp_time: f64,
}

/// The repose/density measurement (`[repose]`): overrides of
/// [`crate::bed::repose::ReposeSpec::standard`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReposeRun {
    /// The protocol that measures the angle and the fill's bulk density.
    pub protocol: Option<Protocol>,
    /// (field, value) overrides: diameter, box_length, box_depth, fill_height, lift_speed.
    pub overrides: Vec<(String, f64)>,
}

/// A calibration file.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Material the candidates start from (`base.material`).
    pub material: String,
    /// Median sphere radius [m] (`base.radius`).
    pub radius: f64,
    /// Bed seeds per candidate (`base.seeds`).
    pub seeds: Vec<u64>,
    /// DEM step as a fraction of the Rayleigh step (`base.dt_fraction`).
    pub dt_fraction: f64,
    /// The search space.
    pub search: Search,
    /// The repose/density measurement.
    pub repose: ReposeRun,
    /// The wheel runs (needed when a wheel target is given).
    pub wheel: Option<WheelRun>,
    /// Bulk density target [kg/m³].
    pub bulk_density: Option<Target>,
    /// Angle of repose target [degrees].
    pub repose_angle: Option<Target>,
    /// Wheel targets.
    pub wheel_targets: Vec<WheelTarget>,
}

type Table = toml::map::Map<String, Value>;

fn err<T>(key: &str, v: impl std::fmt::Display, why: &str) -> Result<T, String> {
    Err(format!("calibrate: {key} = {v} {why}"))
}

fn table<'a>(t: &'a Table, key: &str, path: &str) -> Result<Option<&'a Table>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::Table(x)) => Ok(Some(x)),
        Some(v) => err(&format!("{path}{key}"), v, "must be a table ([section])"),
    }
}

fn known(t: &Table, path: &str, keys: &[&str]) -> Result<(), String> {
    for k in t.keys() {
        if !keys.contains(&k.as_str()) {
            return Err(format!(
                "calibrate: unknown key {path}{k} (known here: {}); check its spelling",
                keys.join(", ")
            ));
        }
    }
    Ok(())
}

fn num(v: &Value, key: &str) -> Result<f64, String> {
    match v {
        Value::Float(x) if x.is_finite() => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => err(key, v, "must be a finite number"),
    }
}

fn get_num(t: &Table, key: &str, path: &str) -> Result<Option<f64>, String> {
    t.get(key).map(|v| num(v, &format!("{path}{key}"))).transpose()
}

fn get_uint(t: &Table, key: &str, path: &str) -> Result<Option<u64>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::Integer(i)) if *i >= 0 => Ok(Some(*i as u64)),
        Some(v) => err(&format!("{path}{key}"), v, "must be a non-negative integer"),
    }
}

/// A number or a list of numbers.
fn get_nums(t: &Table, key: &str, path: &str) -> Result<Option<Vec<f64>>, String> {
    let k = format!("{path}{key}");
    match t.get(key) {
        None => Ok(None),
        Some(Value::Array(a)) if !a.is_empty() => a.iter().map(|v| num(v, &k)).collect::<Result<_, _>>().map(Some),
        Some(Value::Array(_)) => err(&k, "[]", "must list at least one value"),
        Some(v) => Ok(Some(vec![num(v, &k)?])),
    }
}

/// A string or a list of strings.
fn get_strs(t: &Table, key: &str, path: &str) -> Result<Option<Vec<String>>, String> {
    let k = format!("{path}{key}");
    let one = |v: &Value| match v {
        Value::String(s) => Ok(s.clone()),
        _ => err(&k, v, "must be a string"),
    };
    match t.get(key) {
        None => Ok(None),
        Some(Value::Array(a)) if !a.is_empty() => a.iter().map(one).collect::<Result<_, _>>().map(Some),
        Some(Value::Array(_)) => err(&k, "[]", "must list at least one name"),
        Some(v) => Ok(Some(vec![one(v)?])),
    }
}

fn target(t: &Table, path: &str) -> Result<Target, String> {
    known(t, path, &["value", "tolerance", "tolerance_rel", "protocol"])?;
    let value =
        get_num(t, "value", path)?.ok_or_else(|| format!("calibrate: {path}value is missing; give the target"))?;
    let tolerance = get_num(t, "tolerance", path)?.unwrap_or(0.0);
    let tolerance_rel = get_num(t, "tolerance_rel", path)?.unwrap_or(0.0);
    for (k, v) in [("tolerance", tolerance), ("tolerance_rel", tolerance_rel)] {
        if v < 0.0 {
            return err(&format!("{path}{k}"), v, "must be non-negative");
        }
    }
    let tg = Target { value, tolerance, tolerance_rel };
    if !(tg.tol() > 0.0) {
        return Err(format!(
            "calibrate: {path}tolerance = {tolerance} and tolerance_rel = {tolerance_rel} give no tolerance \
             (value {value}); give tolerance > 0 or tolerance_rel > 0"
        ));
    }
    Ok(tg)
}

fn positive(v: f64, key: &str) -> Result<f64, String> {
    if v > 0.0 {
        Ok(v)
    } else {
        err(key, v, "must be positive")
    }
}

impl Config {
    /// Parse and check the text of a calibration file.
    pub fn parse(text: &str) -> Result<Config, String> {
        let root: Table = toml::from_str(text).map_err(|e| format!("calibrate: the file is not valid TOML: {e}"))?;
        known(&root, "", &["base", "search", "repose", "wheel", "targets"])?;
        let base = table(&root, "base", "")?.ok_or("calibrate: [base] is missing (material, radius, seeds)")?;
        known(base, "base.", &["material", "radius", "seeds", "dt_fraction"])?;
        let material = match base.get("material") {
            Some(Value::String(s)) => s.clone(),
            Some(v) => return err("base.material", v, "must be a string such as \"1311\""),
            None => return Err("calibrate: base.material is missing; give \"1311\" or \"1111\"".into()),
        };
        let radius = positive(get_num(base, "radius", "base.")?.unwrap_or(0.0095), "base.radius")?;
        let seeds: Vec<u64> = match base.get("seeds") {
            None => vec![1],
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .map(|v| match v {
                    Value::Integer(i) if *i >= 0 => Ok(*i as u64),
                    _ => err("base.seeds", v, "must list non-negative integers"),
                })
                .collect::<Result<_, _>>()?,
            Some(v) => return err("base.seeds", v, "must be a non-empty list of seeds such as [1, 2, 3]"),
        };
        let mut sorted = seeds.clone();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!(
                "calibrate: base.seeds = {seeds:?} lists seed {} twice: the same bed twice would fake a zero \
                 spread; list distinct seeds",
                w[0]
            ));
        }
        let dt_fraction = get_num(base, "dt_fraction", "base.")?.unwrap_or(crate::dem::DT_FRACTION_DEFAULT);
        crate::dem::check_dt_fraction("calibrate: base.dt_fraction", dt_fraction)?;

        let search = parse_search(table(&root, "search", "")?.ok_or("calibrate: [search] is missing")?)?;

        let mut repose = ReposeRun::default();
        if let Some(r) = table(&root, "repose", "")? {
            let keys = ["protocol", "diameter", "box_length", "box_depth", "fill_height", "lift_speed"];
            known(r, "repose.", &keys)?;
            if let Some(p) = get_strs(r, "protocol", "repose.")? {
                let bad = |_| format!("calibrate: repose.protocol = {:?} is not one of cylinder, drawdown", p[0]);
                repose.protocol = Some(Protocol::parse(&p[0]).map_err(bad)?);
            }
            for k in &keys[1..] {
                if let Some(v) = get_num(r, k, "repose.")? {
                    repose.overrides.push((k.to_string(), positive(v, &format!("repose.{k}"))?));
                }
            }
        }

        let wheel = table(&root, "wheel", "")?.map(parse_wheel).transpose()?;

        let targets =
            table(&root, "targets", "")?.ok_or("calibrate: [targets] is missing; name at least one target")?;
        known(targets, "targets.", &["bulk_density", "repose", "wheel"])?;
        let bulk_density =
            table(targets, "bulk_density", "targets.")?.map(|t| target(t, "targets.bulk_density.")).transpose()?;
        let rt = table(targets, "repose", "targets.")?;
        let repose_angle = rt.map(|t| target(t, "targets.repose.")).transpose()?;
        if let Some(p) = rt.and_then(|t| t.get("protocol")) {
            let Value::String(p) = p else { return err("targets.repose.protocol", p, "must be a string") };
            let bad = |_| format!("calibrate: targets.repose.protocol = {p:?} is not one of cylinder, drawdown");
            let p = Protocol::parse(p).map_err(bad)?;
            match repose.protocol {
                Some(q) if q != p => {
                    return Err(format!(
                        "calibrate: targets.repose.protocol = {:?} differs from repose.protocol = {:?}; give one",
                        p.name(),
                        q.name()
                    ))
                }
                _ => repose.protocol = Some(p),
            }
        }
        if (bulk_density.is_some() || repose_angle.is_some()) && repose.protocol.is_none() {
            return Err("calibrate: a bulk density or repose target needs a protocol: set targets.repose.protocol \
                        (or repose.protocol) to \"cylinder\" or \"drawdown\""
                .into());
        }
        let mut wheel_targets = Vec::new();
        match targets.get("wheel") {
            None => {}
            Some(Value::Array(a)) => {
                for (i, v) in a.iter().enumerate() {
                    let path = format!("targets.wheel[{i}].");
                    let Value::Table(t) = v else { return err(&path, v, "must be a table") };
                    known(t, &path, &["slip", "side_slip_deg", "drawbar_pull", "gross_traction", "sinkage"])?;
                    let slip = get_num(t, "slip", &path)?.ok_or_else(|| format!("calibrate: {path}slip is missing"))?;
                    if !(slip > -1.0 && slip < 1.0) {
                        return err(&format!("{path}slip"), slip, "must lie in (-1, 1) (0.216 = 21.6 %)");
                    }
                    let side_slip_deg = get_num(t, "side_slip_deg", &path)?.unwrap_or(0.0);
                    if side_slip_deg.abs() >= 60.0 {
                        return err(&format!("{path}side_slip_deg"), side_slip_deg, "must lie in (-60, 60) degrees");
                    }
                    let tg = |k: &str| table(t, k, &path)?.map(|x| target(x, &format!("{path}{k}."))).transpose();
                    let w = WheelTarget {
                        slip,
                        side_slip_deg,
                        drawbar_pull: tg("drawbar_pull")?,
                        gross_traction: tg("gross_traction")?,
                        sinkage: tg("sinkage")?,
                    };
                    if w.drawbar_pull.is_none() && w.gross_traction.is_none() && w.sinkage.is_none() {
                        return Err(format!(
                            "calibrate: {path} names no response; give drawbar_pull, gross_traction or sinkage"
                        ));
                    }
                    wheel_targets.push(w);
                }
            }
            Some(v) => return err("targets.wheel", v, "must be an array of tables ([[targets.wheel]])"),
        }
        if !wheel_targets.is_empty() && wheel.is_none() {
            return Err("calibrate: wheel targets need a [wheel] section (bed size and run length)".into());
        }
        if bulk_density.is_none() && repose_angle.is_none() && wheel_targets.is_empty() {
            return Err("calibrate: [targets] names no target; give bulk_density, repose or [[targets.wheel]]".into());
        }
        let cfg = Config {
            material,
            radius,
            seeds,
            dt_fraction,
            search,
            repose,
            wheel,
            bulk_density,
            repose_angle,
            wheel_targets,
        };
        crate::dem::Material::resolve(&cfg.material)
            .map_err(|e| format!("calibrate: base.material = {:?}: {e}", cfg.material))?;
        Ok(cfg)
    }

    /// Whether the repose protocol runs (a density or repose target).
    pub fn needs_repose(&self) -> bool {
        self.bulk_density.is_some() || self.repose_angle.is_some()
    }
}

fn parse_search(s: &Table) -> Result<Search, String> {
    let p = "search.";
    known(
        s,
        p,
        &[
            "method",
            "samples",
            "seed",
            "shape",
            "spheres",
            "distance",
            "volume_ratio",
            "radius_ratio",
            "size_distribution",
            "size_spread",
            "size_classes",
            "rolling_friction_pp",
            "volume_bound",
        ],
    )?;
    let grid_only = |m: Method| -> Result<Method, String> {
        for k in ["samples", "seed"] {
            if s.contains_key(k) {
                return Err(format!(
                    "calibrate: search.{k} is for method = \"lhs\", not a grid; remove it or set method = \"lhs\""
                ));
            }
        }
        Ok(m)
    };
    let method = match get_strs(s, "method", p)?.as_deref() {
        None => grid_only(Method::Grid)?,
        Some([m]) if m == "grid" => grid_only(Method::Grid)?,
        Some([m]) if m == "lhs" => {
            let samples =
                get_uint(s, "samples", p)?.ok_or("calibrate: search.samples is missing (method = \"lhs\")")?;
            if !(1..=10_000).contains(&samples) {
                return err("search.samples", samples, "must lie in 1..=10000");
            }
            Method::Lhs { samples: samples as usize, seed: get_uint(s, "seed", p)?.unwrap_or(1) }
        }
        Some(m) => return err("search.method", format!("{m:?}"), "must be \"grid\" or \"lhs\""),
    };
    let shapes = get_strs(s, "shape", p)?
        .unwrap_or_else(|| vec!["line".into()])
        .iter()
        .map(|x| Shape::parse(x).map_err(|e| format!("calibrate: search.{e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let spheres = get_nums(s, "spheres", p)?.unwrap_or(vec![2.0]);
    let spheres = spheres
        .iter()
        .map(|&n| {
            if n.fract() == 0.0 && (1.0..=4.0).contains(&n) {
                Ok(n as usize)
            } else {
                err("search.spheres", n, "must be whole numbers 1 to 4 (spheres of a line)")
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let geometry = match (get_nums(s, "distance", p)?, get_nums(s, "volume_ratio", p)?) {
        (Some(_), Some(_)) => return Err("calibrate: give search.distance or search.volume_ratio, not both".into()),
        (Some(d), None) => Geometry::Distance(d),
        (None, Some(v)) => Geometry::VolumeRatio(v),
        (None, None) => Geometry::Distance(vec![crate::bed::TemplateSpec::default().distance]),
    };
    let radius_ratio = get_nums(s, "radius_ratio", p)?.unwrap_or(vec![1.0]);
    for &q in &radius_ratio {
        if !(q > 0.0 && q <= 1.0) {
            return err("search.radius_ratio", q, "must lie in (0, 1] (the last sphere's radius over the others')");
        }
    }
    let size_distributions = get_strs(s, "size_distribution", p)?
        .unwrap_or_else(|| vec!["uniform".into()])
        .iter()
        .map(|x| SizeDistribution::parse(x).map_err(|e| format!("calibrate: search.{e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let size_spread = get_nums(s, "size_spread", p)?.unwrap_or(vec![0.0]);
    let size_classes = get_uint(s, "size_classes", p)?.unwrap_or(crate::bed::size::DEFAULT_CLASSES as u64) as usize;
    let rolling_friction_pp = get_nums(s, "rolling_friction_pp", p)?.unwrap_or(vec![0.0]);
    for &v in &rolling_friction_pp {
        if !(v >= 0.0) {
            return err("search.rolling_friction_pp", v, "must be non-negative (0: Table 2's value)");
        }
    }
    let volume_bound = match get_nums(s, "volume_bound", p)?.as_deref() {
        None => super::VOLUME_BOUND,
        Some([lo, hi]) if *lo > 0.0 && lo < hi => (*lo, *hi),
        Some(v) => return err("search.volume_bound", format!("{v:?}"), "must be [min, max] with 0 < min < max"),
    };
    if let Method::Lhs { .. } = method {
        let g = match &geometry {
            Geometry::Distance(v) => ("distance", v),
            Geometry::VolumeRatio(v) => ("volume_ratio", v),
        };
        for (k, v) in [
            g,
            ("radius_ratio", &radius_ratio),
            ("size_spread", &size_spread),
            ("rolling_friction_pp", &rolling_friction_pp),
        ] {
            if v.len() > 2 || (v.len() == 2 && v[0] > v[1]) {
                return err(
                    &format!("search.{k}"),
                    format!("{v:?}"),
                    "must be one value or a range [min, max] with method = \"lhs\"",
                );
            }
        }
    }
    Ok(Search {
        method,
        shapes,
        spheres,
        geometry,
        radius_ratio,
        size_distributions,
        size_spread,
        size_classes,
        rolling_friction_pp,
        volume_bound,
    })
}

fn parse_wheel(t: &Table) -> Result<WheelRun, String> {
    let p = "wheel.";
    let keys =
        ["length", "width", "depth", "blocks", "rim_speed", "time", "window", "step", "settle_time", "ramp_time"];
    known(t, p, &keys)?;
    let g = |k: &str, d: f64| -> Result<f64, String> { positive(get_num(t, k, p)?.unwrap_or(d), &format!("{p}{k}")) };
    let w = WheelRun {
        length: g("length", 1.2)?,
        width: g("width", 0.3)?,
        depth: g("depth", 0.15)?,
        blocks: get_uint(t, "blocks", p)?.unwrap_or(4) as usize,
        rim_speed: g("rim_speed", 0.3)?,
        time: g("time", 1.5)?,
        window: g("window", 1.0)?,
        step: g("step", 0.005)?,
        settle_time: g("settle_time", 0.3)?,
        ramp_time: g("ramp_time", 0.2)?,
    };
    if w.window > w.time {
        return Err(format!("calibrate: wheel.window = {} must not exceed wheel.time = {}", w.window, w.time));
    }
    if w.blocks == 0 {
        return err("wheel.blocks", 0, "must be at least 1");
    }
    Ok(w)
}
