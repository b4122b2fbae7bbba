//! The small trait between the generic FMI layer and a model, and the variable
//! table type both sides share.
//!
//! The FMI layer owns the values of all variables ([`Values`]); it checks value
//! references, types, causality, ranges and finiteness before a model sees
//! anything, so a model only reads parameters and inputs and writes outputs.

use serde::{Deserialize, Serialize};

/// Type of a variable as FMI 2.0 declares it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
    /// An enumeration (accessed as `fmi2Integer`); the name of its declared type.
    Enumeration(&'static str),
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Fixed before initialization.
    Parameter,
    /// Set by the master between steps.
    Input,
    /// Computed by the model.
    Output,
}

/// Start (default) value of a variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// No start value (outputs).
    None,
    /// A real.
    Real(f64),
    /// An integer or enumeration.
    Integer(i32),
    /// A boolean.
    Boolean(bool),
    /// A string.
    String(&'static str),
}

/// One row of the variable table: everything modelDescription.xml says of it.
#[derive(Debug, Clone, Copy)]
pub struct Variable {
    /// Structured name, e.g. `wheel.diameter`.
    pub name: &'static str,
    /// Value reference, unique over all variables.
    pub vr: u32,
    /// Type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Start value (required for parameters and inputs).
    pub start: Start,
    /// Declared type name for reals (from [`ModelInfo::types`]), if any.
    pub declared_type: Option<&'static str>,
    /// Smallest allowed value (reals and integers).
    pub min: Option<f64>,
    /// Largest allowed value (reals and integers).
    pub max: Option<f64>,
    /// What it means, its sign convention and units.
    pub description: &'static str,
}

/// A simple type definition (`<SimpleType>` with a `<Real>`).
#[derive(Debug, Clone, Copy)]
pub struct RealType {
    /// Type name.
    pub name: &'static str,
    /// Physical quantity.
    pub quantity: &'static str,
    /// Unit name (must be in [`ModelInfo::units`]).
    pub unit: &'static str,
    /// Display unit, if any.
    pub display_unit: Option<&'static str>,
}

/// An enumeration type definition.
#[derive(Debug, Clone, Copy)]
pub struct EnumType {
    /// Type name.
    pub name: &'static str,
    /// Items as (name, value, description).
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// A unit definition with its SI base-unit exponents.
#[derive(Debug, Clone, Copy)]
pub struct Unit {
    /// Unit name.
    pub name: &'static str,
    /// Exponents as (base unit attribute, exponent), e.g. `[("kg",1),("m",1),("s",-2)]`.
    pub base: &'static [(&'static str, i32)],
    /// Display units as (name, factor).
    pub display: &'static [(&'static str, f64)],
}

/// Static description of a model: enough to write modelDescription.xml and to
/// run the generic FMI layer.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// Model name.
    pub model_name: &'static str,
    /// modelIdentifier: names the shared library.
    pub model_identifier: &'static str,
    /// Description.
    pub description: &'static str,
    /// Version string.
    pub version: &'static str,
    /// Units.
    pub units: &'static [Unit],
    /// Real simple types.
    pub types: &'static [RealType],
    /// Enumeration types.
    pub enums: &'static [EnumType],
    /// Variables in modelDescription order.
    pub variables: &'static [Variable],
    /// Default experiment as (start, stop, step).
    pub default_experiment: (f64, f64, f64),
}

/// A value held by the FMI layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Value {
    /// A real.
    Real(f64),
    /// An integer or enumeration.
    Integer(i32),
    /// A boolean.
    Boolean(bool),
    /// A string.
    String(String),
}

/// Current values of all variables, in table order, with a flag saying which
/// ones the master set explicitly (a model may fall back to a preset otherwise).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Values {
    /// Values in the order of the table.
    pub values: Vec<Value>,
    /// `true` where the master set the value.
    pub set_by_user: Vec<bool>,
}

impl Values {
    /// Start values of a table.
    pub fn from_table(table: &'static [Variable]) -> Self {
        let values = table
            .iter()
            .map(|v| match (v.ty, v.start) {
                (_, Start::Real(x)) => Value::Real(x),
                (_, Start::Integer(i)) => Value::Integer(i),
                (_, Start::Boolean(b)) => Value::Boolean(b),
                (_, Start::String(s)) => Value::String(s.to_string()),
                (VarType::Real, Start::None) => Value::Real(0.0),
                (VarType::Integer | VarType::Enumeration(_), Start::None) => Value::Integer(0),
                (VarType::Boolean, Start::None) => Value::Boolean(false),
                (VarType::String, Start::None) => Value::String(String::new()),
            })
            .collect();
        Values { values, set_by_user: vec![false; table.len()] }
    }

    /// Check values restored from an FMU state against the table: the same
    /// number of variables, each of its declared type.
    pub fn attach(&mut self, table: &'static [Variable]) -> Result<(), String> {
        if self.values.len() != table.len() || self.set_by_user.len() != table.len() {
            return Err(format!("state holds {} variables, this model has {}", self.values.len(), table.len()));
        }
        for (v, d) in self.values.iter().zip(table) {
            let ok = matches!(
                (v, d.ty),
                (Value::Real(_), VarType::Real)
                    | (Value::Integer(_), VarType::Integer | VarType::Enumeration(_))
                    | (Value::Boolean(_), VarType::Boolean)
                    | (Value::String(_), VarType::String)
            );
            if !ok {
                return Err(format!("state holds a value of the wrong type for {}", d.name));
            }
        }
        Ok(())
    }

    fn get(&self, row: usize) -> &Value {
        &self.values[row]
    }

    /// A real.
    pub fn real(&self, h: RealVar) -> f64 {
        match self.get(h.0) {
            Value::Real(x) => *x,
            v => unreachable!("row {} is not a real: {v:?} (the table's handle test checks every handle)", h.0),
        }
    }

    /// An integer.
    pub fn int(&self, h: IntVar) -> i32 {
        match self.get(h.0) {
            Value::Integer(x) => *x,
            v => unreachable!("row {} is not an integer: {v:?}", h.0),
        }
    }

    /// A string.
    pub fn string(&self, h: StrVar) -> &str {
        match self.get(h.0) {
            Value::String(x) => x,
            v => unreachable!("row {} is not a string: {v:?}", h.0),
        }
    }

    /// An enumeration as its Rust enum. The FMI layer lets only the declared
    /// items through, so the error case means the table and the enum disagree.
    pub fn enumeration<E: TryFrom<i32, Error = String>>(&self, h: EnumVar<E>) -> Result<E, String> {
        match self.get(h.row()) {
            Value::Integer(x) => E::try_from(*x),
            v => unreachable!("row {} is not an enumeration: {v:?}", h.row()),
        }
    }

    /// Whether the master set this variable explicitly.
    pub fn was_set(&self, row: usize) -> bool {
        self.set_by_user[row]
    }

    /// Write a real output.
    pub fn set_real(&mut self, h: RealVar, x: f64) {
        self.values[h.0] = Value::Real(x);
    }

    /// Write an integer output.
    pub fn set_int(&mut self, h: IntVar, x: i32) {
        self.values[h.0] = Value::Integer(x);
    }
}

/// Handle of a real variable: its row in the table. Handles are generated
/// with the table, so a misspelt variable does not compile and an access is
/// an index, not a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealVar(pub usize);
/// Handle of an integer variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntVar(pub usize);
/// Handle of a string variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StrVar(pub usize);
/// Handle of an enumeration variable read as the Rust enum `E`.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumVar<E>(pub usize, pub std::marker::PhantomData<fn() -> E>);

impl<E> Clone for EnumVar<E> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<E> Copy for EnumVar<E> {}

impl<E> EnumVar<E> {
    /// The handle of row `row`.
    pub const fn at(row: usize) -> Self {
        EnumVar(row, std::marker::PhantomData)
    }
    /// Its row in the table.
    pub const fn row(&self) -> usize {
        self.0
    }
}

/// What a handle reads, to check handles against the table's types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandleKind {
    /// [`RealVar`].
    Real,
    /// [`IntVar`].
    Integer,
    /// [`StrVar`].
    String,
    /// [`EnumVar`].
    Enumeration,
}

macro_rules! plain_handle {
    ($t:ident, $kind:ident) => {
        impl $t {
            /// The handle of row `row`.
            pub const fn at(row: usize) -> Self {
                $t(row)
            }
            /// Its row in the table.
            pub const fn row(&self) -> usize {
                self.0
            }
            /// What it reads.
            pub const KIND: HandleKind = HandleKind::$kind;
        }
    };
}
plain_handle!(RealVar, Real);
plain_handle!(IntVar, Integer);
plain_handle!(StrVar, String);

impl<E> EnumVar<E> {
    /// What it reads.
    pub const KIND: HandleKind = HandleKind::Enumeration;
}

impl HandleKind {
    /// Whether a handle of this kind reads a variable of type `ty`.
    pub fn reads(self, ty: VarType) -> bool {
        matches!(
            (self, ty),
            (HandleKind::Real, VarType::Real)
                | (HandleKind::Integer, VarType::Integer)
                | (HandleKind::String, VarType::String)
                | (HandleKind::Enumeration, VarType::Enumeration(_))
        )
    }
}

impl PartialEq for Values {
    fn eq(&self, o: &Self) -> bool {
        self.values == o.values && self.set_by_user == o.set_by_user
    }
}

/// Log categories a model or the FMI layer may write to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// Errors (`logStatusError`).
    Error,
    /// Warnings (`logStatusWarning`).
    Warning,
    /// Events: initialization, mode changes, progress (`logEvents`).
    Event,
    /// Debug detail (`logDebug`).
    Debug,
}

/// What a model may call to log; the FMI layer filters by category.
pub type Log<'a> = &'a mut dyn FnMut(LogCategory, &str);

/// A failed step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepError {
    /// What went wrong and what to do about it.
    pub message: String,
    /// `true` when the instance cannot go on (the master must reset or restore a
    /// state); `false` when it is left as before the step and may be stepped again.
    pub fatal: bool,
}

/// A model behind the generic FMI layer.
pub trait Model: Send + Sized + 'static {
    /// The static description (variables, types, units).
    fn info() -> &'static ModelInfo;
    /// A fresh model; `resources` is the FMU's resources folder if known.
    fn new(resources: Option<std::path::PathBuf>) -> Self;
    /// Called at `fmi2ExitInitializationMode`: read parameters, set up, write
    /// the outputs at `start_time`.
    fn initialize(&mut self, values: &mut Values, start_time: f64, log: Log) -> Result<(), String>;
    /// Advance from `t` by `h` with the inputs in `values`, then write outputs.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: Log) -> Result<(), StepError>;
    /// The model's own state (everything not in [`Values`]) as bytes.
    fn save_state(&self) -> Result<Vec<u8>, String>;
    /// Restore what [`Model::save_state`] wrote; on error the model is unchanged.
    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String>;
}
