//! Writes `modelDescription.xml` from a [`ModelInfo`], in FMI 2.0 schema order:
//! CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories,
//! DefaultExperiment, ModelVariables, ModelStructure. Generic: knows no physics.

use super::model::{Causality, ModelInfo, Start, VarType};
use crate::fmi2::{guid_of, LOG_CATEGORIES};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

struct W(Writer<Vec<u8>>);

impl W {
    fn open(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.0.write_event(Event::Start(e)).expect("write to Vec");
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.0.write_event(Event::Empty(e)).expect("write to Vec");
    }
    fn close(&mut self, name: &str) {
        self.0.write_event(Event::End(BytesEnd::new(name))).expect("write to Vec");
    }
}

fn num(x: f64) -> String {
    // Rust's shortest round-trip form is a valid xs:double.
    format!("{x:?}")
}

/// The XML text of modelDescription.xml for `info`.
pub fn generate(info: &ModelInfo) -> String {
    let mut w = W(Writer::new_with_indent(Vec::new(), b' ', 2));
    w.0.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).unwrap();
    w.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0".into()),
            ("modelName", info.model_name.into()),
            ("guid", guid_of(info)),
            ("description", info.description.into()),
            ("version", info.version.into()),
            ("generationTool", format!("wheelsoil {}", info.version)),
            ("variableNamingConvention", "structured".into()),
            ("numberOfEventIndicators", "0".into()),
        ],
    );
    w.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", info.model_identifier.into()),
            ("needsExecutionTool", "false".into()),
            ("canHandleVariableCommunicationStepSize", "true".into()),
            ("canInterpolateInputs", "false".into()),
            ("maxOutputDerivativeOrder", "0".into()),
            ("canRunAsynchronuously", "false".into()),
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canNotUseMemoryManagementFunctions", "true".into()),
            ("canGetAndSetFMUstate", "true".into()),
            ("canSerializeFMUstate", "true".into()),
            ("providesDirectionalDerivative", "false".into()),
        ],
    );

    w.open("UnitDefinitions", &[]);
    for u in info.units {
        w.open("Unit", &[("name", u.name.into())]);
        let base: Vec<(&str, String)> = u.base.iter().map(|(k, e)| (*k, e.to_string())).collect();
        w.empty("BaseUnit", &base);
        for (d, f) in u.display {
            w.empty("DisplayUnit", &[("name", (*d).into()), ("factor", num(*f))]);
        }
        w.close("Unit");
    }
    w.close("UnitDefinitions");

    w.open("TypeDefinitions", &[]);
    for t in info.types {
        w.open("SimpleType", &[("name", t.name.into())]);
        let mut a = vec![("quantity", t.quantity.to_string()), ("unit", t.unit.to_string())];
        if let Some(d) = t.display_unit {
            a.push(("displayUnit", d.into()));
        }
        w.empty("Real", &a);
        w.close("SimpleType");
    }
    for e in info.enums {
        w.open("SimpleType", &[("name", e.name.into())]);
        w.open("Enumeration", &[]);
        for (n, v, d) in e.items {
            w.empty("Item", &[("name", (*n).into()), ("value", v.to_string()), ("description", (*d).into())]);
        }
        w.close("Enumeration");
        w.close("SimpleType");
    }
    w.close("TypeDefinitions");

    w.open("LogCategories", &[]);
    for (n, d) in LOG_CATEGORIES {
        w.empty("Category", &[("name", n.into()), ("description", d.into())]);
    }
    w.close("LogCategories");

    let (t0, t1, dt) = info.default_experiment;
    w.empty("DefaultExperiment", &[("startTime", num(t0)), ("stopTime", num(t1)), ("stepSize", num(dt))]);

    w.open("ModelVariables", &[]);
    for v in info.variables {
        let (causality, variability) = match (v.causality, v.ty) {
            (Causality::Parameter, _) => ("parameter", "fixed"),
            (Causality::Input, VarType::Real) => ("input", "continuous"),
            (Causality::Input, _) => ("input", "discrete"),
            (Causality::Output, VarType::Real) => ("output", "continuous"),
            (Causality::Output, _) => ("output", "discrete"),
        };
        w.open(
            "ScalarVariable",
            &[
                ("name", v.name.into()),
                ("valueReference", v.vr.to_string()),
                ("description", v.description.into()),
                ("causality", causality.into()),
                ("variability", variability.into()),
            ],
        );
        let mut a: Vec<(&str, String)> = Vec::new();
        let tag = match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration(t) => {
                a.push(("declaredType", t.into()));
                "Enumeration"
            }
        };
        if let Some(t) = v.declared_type {
            a.push(("declaredType", t.into()));
        }
        let fmt = |x: f64| if matches!(v.ty, VarType::Real) { num(x) } else { (x as i64).to_string() };
        if let Some(m) = v.min {
            a.push(("min", fmt(m)));
        }
        if let Some(m) = v.max {
            a.push(("max", fmt(m)));
        }
        match v.start {
            Start::None => {}
            Start::Real(x) => a.push(("start", num(x))),
            Start::Integer(i) => a.push(("start", i.to_string())),
            Start::Boolean(b) => a.push(("start", b.to_string())),
            Start::String(s) => a.push(("start", s.into())),
        }
        w.empty(tag, &a);
        w.close("ScalarVariable");
    }
    w.close("ModelVariables");

    let outputs: Vec<usize> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    w.open("ModelStructure", &[]);
    if !outputs.is_empty() {
        w.open("Outputs", &[]);
        for i in &outputs {
            w.empty("Unknown", &[("index", i.to_string())]);
        }
        w.close("Outputs");
        // An empty <InitialUnknowns/> is invalid: only written when there are outputs.
        w.open("InitialUnknowns", &[]);
        for i in &outputs {
            w.empty("Unknown", &[("index", i.to_string())]);
        }
        w.close("InitialUnknowns");
    }
    w.close("ModelStructure");
    w.close("fmiModelDescription");
    let mut s = String::from_utf8(w.0.into_inner()).expect("UTF-8");
    s.push('\n');
    s
}
