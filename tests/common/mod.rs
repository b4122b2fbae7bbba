//! Helpers shared by the integration tests.

/// The tests' generator lives in the library so unit tests, integration tests
/// and examples draw the same sequence from one implementation.
pub use wheelsoil::test_rng::Lcg;
