//! Code the benches share with the examples.

pub(crate) mod arms;
