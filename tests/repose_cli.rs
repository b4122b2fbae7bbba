//! `wheelsoil repose --json` on tiny heaps, both protocols: stdout is exactly
//! one JSON object (checked by a small strict parser here, the crate has no
//! JSON library) with the documented fields and plausible values.

use std::collections::BTreeMap;
use std::process::Command;

#[derive(Debug, Clone, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(BTreeMap<String, Json>),
}

/// A strict parser of RFC 8259 JSON (enough of it: no \u surrogate pairs).
struct P<'a>(&'a [u8], usize);

impl P<'_> {
    fn ws(&mut self) {
        while self.1 < self.0.len() && b" \t\r\n".contains(&self.0[self.1]) {
            self.1 += 1;
        }
    }
    fn eat(&mut self, c: u8) -> Result<(), String> {
        self.ws();
        if self.0.get(self.1) == Some(&c) {
            self.1 += 1;
            Ok(())
        } else {
            Err(format!("expected {:?} at {}", c as char, self.1))
        }
    }
    fn value(&mut self) -> Result<Json, String> {
        self.ws();
        match self.0.get(self.1).copied() {
            Some(b'{') => {
                self.1 += 1;
                let mut m = BTreeMap::new();
                self.ws();
                if self.0.get(self.1) == Some(&b'}') {
                    self.1 += 1;
                    return Ok(Json::Obj(m));
                }
                loop {
                    self.ws();
                    let Json::Str(k) = self.value()? else { return Err("object key must be a string".into()) };
                    self.eat(b':')?;
                    let v = self.value()?;
                    if m.insert(k.clone(), v).is_some() {
                        return Err(format!("duplicate key {k}"));
                    }
                    self.ws();
                    match self.0.get(self.1) {
                        Some(b',') => self.1 += 1,
                        Some(b'}') => {
                            self.1 += 1;
                            return Ok(Json::Obj(m));
                        }
                        _ => return Err(format!("bad object at {}", self.1)),
                    }
                }
            }
            Some(b'[') => {
                self.1 += 1;
                let mut v = Vec::new();
                self.ws();
                if self.0.get(self.1) == Some(&b']') {
                    self.1 += 1;
                    return Ok(Json::Arr(v));
                }
                loop {
                    v.push(self.value()?);
                    self.ws();
                    match self.0.get(self.1) {
                        Some(b',') => self.1 += 1,
                        Some(b']') => {
                            self.1 += 1;
                            return Ok(Json::Arr(v));
                        }
                        _ => return Err(format!("bad array at {}", self.1)),
                    }
                }
            }
            Some(b'"') => {
                self.1 += 1;
                let mut s = String::new();
                loop {
                    let c = *self.0.get(self.1).ok_or("unterminated string")?;
                    self.1 += 1;
                    match c {
                        b'"' => return Ok(Json::Str(s)),
                        b'\\' => {
                            let e = *self.0.get(self.1).ok_or("bad escape")?;
                            self.1 += 1;
                            match e {
                                b'"' | b'\\' | b'/' => s.push(e as char),
                                b'n' => s.push('\n'),
                                b't' => s.push('\t'),
                                b'u' => {
                                    let h =
                                        std::str::from_utf8(&self.0[self.1..self.1 + 4]).map_err(|e| e.to_string())?;
                                    s.push(
                                        char::from_u32(u32::from_str_radix(h, 16).map_err(|e| e.to_string())?).unwrap(),
                                    );
                                    self.1 += 4;
                                }
                                _ => return Err("bad escape".into()),
                            }
                        }
                        c if c < 0x20 => return Err("control character in string".into()),
                        c => s.push(c as char),
                    }
                }
            }
            Some(b't') if self.0[self.1..].starts_with(b"true") => {
                self.1 += 4;
                Ok(Json::Bool(true))
            }
            Some(b'f') if self.0[self.1..].starts_with(b"false") => {
                self.1 += 5;
                Ok(Json::Bool(false))
            }
            Some(b'n') if self.0[self.1..].starts_with(b"null") => {
                self.1 += 4;
                Ok(Json::Null)
            }
            Some(_) => {
                let st = self.1;
                while self.1 < self.0.len() && b"+-0123456789.eE".contains(&self.0[self.1]) {
                    self.1 += 1;
                }
                let t = std::str::from_utf8(&self.0[st..self.1]).unwrap();
                // JSON numbers: no leading '+', no bare '.', digits after '.'.
                let ok = !t.is_empty()
                    && !t.starts_with('+')
                    && !t.starts_with('.')
                    && !t.contains(".e")
                    && !t.ends_with('.')
                    && !(t.starts_with("0") && t.len() > 1 && t.as_bytes()[1].is_ascii_digit());
                if !ok {
                    return Err(format!("bad number {t:?}"));
                }
                t.parse().map(Json::Num).map_err(|_| format!("bad number {t:?}"))
            }
            None => Err("unexpected end".into()),
        }
    }
}

fn parse_one_object(s: &str) -> BTreeMap<String, Json> {
    let mut p = P(s.as_bytes(), 0);
    let v = p.value().unwrap_or_else(|e| panic!("{e} in {s}"));
    p.ws();
    assert_eq!(p.1, s.len(), "more than one JSON value on stdout: {s}");
    match v {
        Json::Obj(m) => m,
        other => panic!("not an object: {other:?}"),
    }
}

fn num(m: &BTreeMap<String, Json>, k: &str) -> f64 {
    match m.get(k) {
        Some(Json::Num(x)) => *x,
        other => panic!("{k}: {other:?}"),
    }
}

fn run(args: &[&str]) -> BTreeMap<String, Json> {
    let out = Command::new(env!("CARGO_BIN_EXE_wheelsoil")).args(args).output().expect("run wheelsoil");
    assert!(out.status.success(), "wheelsoil failed: {}", String::from_utf8_lossy(&out.stderr));
    parse_one_object(String::from_utf8(out.stdout).unwrap().trim_end())
}

#[test]
fn repose_json_is_one_object_with_the_figures_for_both_protocols() {
    let density = wheelsoil::dem::Material::resolve("1311").unwrap().density;
    // A few hundred 12 mm clumps: seconds per run. The particle flags win
    // over 1311's calibrated particle, a quarter longer than this pair and
    // too long for this box.
    let tiny =
        ["repose", "--json", "--quiet", "--threads", "1", "--radius", "0.012", "--spheres", "2", "--distance", "0.7"];
    for (protocol, extra) in [
        ("cylinder", &["--diameter", "0.25", "--fill-height", "0.12", "--lift-speed", "0.2"][..]),
        ("drawdown", &["--box-length", "0.2", "--box-depth", "0.12", "--fill-height", "0.2"][..]),
    ] {
        let args: Vec<&str> =
            tiny.iter().copied().chain(["--protocol", protocol]).chain(extra.iter().copied()).collect();
        let m = run(&args);
        assert_eq!(m.get("protocol"), Some(&Json::Str(protocol.into())));
        assert_eq!(m.get("material"), Some(&Json::Str("1311".into())));
        let angle = num(&m, "angle_deg");
        assert!(angle > 10.0 && angle < 50.0, "{protocol}: angle {angle}");
        let phi = num(&m, "bulk_density") / density;
        assert!(phi > 0.35 && phi < 0.74, "{protocol}: solid fraction {phi}");
        let (n, filled) = (num(&m, "particles"), num(&m, "filled"));
        assert!(n >= 10.0 && n <= filled && n.fract() == 0.0, "{protocol}: {n} of {filled}");
        // The protocol's own inputs are numbers, the other's null.
        let (mine, other) =
            if protocol == "cylinder" { ("lift_speed", "box_length") } else { ("box_length", "lift_speed") };
        assert!(matches!(m.get(mine), Some(Json::Num(_))) && m.get(other) == Some(&Json::Null), "{m:?}");
        assert!(matches!(m.get("profile"), Some(Json::Arr(p)) if !p.is_empty()));
        assert_eq!((num(&m, "distance"), num(&m, "radius_ratio")), (0.7, 1.0), "{protocol}: the flags' particle");
    }
}

#[test]
fn json_parser_rejects_what_it_should() {
    let bad = |s: &str| P(s.as_bytes(), 0).value().is_err();
    assert!(bad("{\"a\":01}") && bad("{\"a\":.5}") && bad("{\"a\":NaN}") && bad("{\"a\" 1}") && bad("[1,]"));
    assert_eq!(parse_one_object(" {\"a\":[1e-7,null],\"b\":\"x\\\"\"} ").len(), 2);
}
