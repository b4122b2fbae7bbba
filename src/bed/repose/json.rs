//! The result as one JSON object, written by hand (the crate has no JSON
//! library and needs none for a flat object): numbers in Rust's shortest
//! round-trip form, non-finite numbers as `null`, strings escaped.

use super::{Protocol, ReposeResult, ReposeSpec};
use std::fmt::Write;

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".into()
    }
}

fn string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The object: protocol, material, template, the protocol's inputs, the
/// figures and the profile as [distance, height] pairs.
pub(super) fn result(r: &ReposeResult, s: &ReposeSpec) -> String {
    let cyl = r.protocol == Protocol::Cylinder;
    let opt = |on: bool, x: f64| if on { num(x) } else { "null".into() };
    let profile: Vec<String> = r.fit.profile.iter().map(|(x, z)| format!("[{},{}]", num(*x), num(*z))).collect();
    let fields = [
        ("protocol", string(r.protocol.name())),
        ("material", string(&s.material)),
        ("shape", string(s.shape.name())),
        ("spheres", s.template.spheres.to_string()),
        ("radius", num(s.template.radius)),
        ("distance", num(s.template.distance)),
        ("radius_ratio", num(s.template.radius_ratio)),
        ("seed", s.seed.to_string()),
        ("dt_fraction", num(s.dt_fraction)),
        ("fill_height", num(s.fill_height)),
        ("lift_speed", opt(cyl, s.lift_speed)),
        ("diameter", opt(cyl, s.diameter)),
        ("box_length", opt(!cyl, s.box_length)),
        ("box_depth", opt(!cyl, s.box_depth)),
        ("angle_deg", num(r.angle_deg)),
        ("bulk_density", num(r.bulk_density)),
        ("particles", r.particles.to_string()),
        ("filled", r.filled.to_string()),
        ("fit_points", r.fit.points.to_string()),
        ("heap_height", num(r.fit.height)),
        ("heap_extent", num(r.fit.extent)),
        ("simulated", num(r.simulated)),
        ("seconds", num(r.seconds)),
        ("profile", format!("[{}]", profile.join(","))),
    ];
    let body: Vec<String> = fields.iter().map(|(k, v)| format!("{}:{v}", string(k))).collect();
    format!("{{{}}}", body.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_numbers_and_strings() {
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(f64::NAN), "null");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(string("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000a\"");
    }
}
