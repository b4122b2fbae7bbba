//! The random calls, one function each: what the model predicts, the call,
//! the checks, and what the model then says of the instance.

mod lifecycle;
mod states;
mod status;
mod values;

pub(crate) use states::{layout, rechecksum};
