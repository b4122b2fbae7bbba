//! Helpers shared by the integration tests.

/// The tests' generator lives in the library so unit tests, integration tests
/// and examples draw the same sequence from one implementation.
pub use wheelsoil::test_rng::Lcg;

/// Every body's position, velocity, angular momentum and orientation, as
/// bits: two worlds agree bitwise when their fingerprints are equal.
#[allow(dead_code)] // not every test that shares these helpers compares states
pub fn fingerprint(w: &wheelsoil::dem::World) -> Vec<u64> {
    let mut v = Vec::new();
    for tag in 0..w.particles().n_bodies() as u32 {
        let k = w.body(tag);
        for x in k.pos.iter().chain(k.vel.iter()).chain(k.angmom.iter()).chain(k.orient.coords.iter()) {
            v.push(x.to_bits());
        }
    }
    v
}

/// A single sphere of radius `r` and a two-sphere clump of the same spheres
/// 0.7 r apart, of density `rho`: the templates of the small mixed beds.
#[allow(dead_code)] // not every test that shares these helpers builds a bed
pub fn sphere_and_pair(r: f64, rho: f64) -> Vec<wheelsoil::dem::ClumpTemplate> {
    use nalgebra::Vector3;
    use wheelsoil::dem::ClumpTemplate;
    let pair =
        ClumpTemplate::new(&[(Vector3::new(-0.35 * r, 0.0, 0.0), r), (Vector3::new(0.35 * r, 0.0, 0.0), r)], rho);
    vec![ClumpTemplate::sphere(r, rho).unwrap(), pair.unwrap()]
}
