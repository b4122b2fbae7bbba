//! Particle storage: rigid bodies (clumps, single spheres being 1-sphere clumps)
//! and their spheres, as structures of arrays. A body's spheres are contiguous,
//! and bodies are periodically reordered by grid cell so that spatial
//! neighbours are memory neighbours.

use crate::dem::clump::ClumpTemplate;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Kinematic state of one rigid body (kept together: the integrator touches
/// all of it at once).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyKin {
    /// Centre of mass [m].
    pub pos: Vector3<f64>,
    /// Velocity of the centre of mass [m/s].
    pub vel: Vector3<f64>,
    /// Angular momentum about the centre of mass, world frame [kg m²/s].
    pub angmom: Vector3<f64>,
    /// Angular velocity, world frame [rad/s] (derived from `angmom`).
    pub omega: Vector3<f64>,
    /// Orientation: principal body frame to world.
    pub orient: UnitQuaternion<f64>,
}

/// All particles. Indices change when the world reorders; tags do not.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Particles {
    /// Body kinematics.
    pub body: Vec<BodyKin>,
    /// Template index of each body.
    pub body_template: Vec<u32>,
    /// Whether the body is integrated (frozen bodies stay put but still push).
    pub body_active: Vec<bool>,
    /// Stable identifier of each body (its insertion number).
    pub body_tag: Vec<u32>,
    /// Total force on each body from the last force evaluation (without gravity).
    pub body_force: Vec<Vector3<f64>>,
    /// Total torque about each body's centre of mass.
    pub body_torque: Vec<Vector3<f64>>,
    /// Spheres of body b are `sphere_start[b]..sphere_start[b+1]`.
    pub sphere_start: Vec<u32>,
    /// Body index of each body tag.
    pub index_of_tag: Vec<u32>,
    /// Sphere centres [m].
    pub s_pos: Vec<Vector3<f64>>,
    /// Velocity of each sphere's centre.
    pub s_vel: Vec<Vector3<f64>>,
    /// Angular velocity of each sphere (its body's).
    pub s_omega: Vec<Vector3<f64>>,
    /// Sphere centre minus body centre of mass, world frame.
    pub s_arm: Vec<Vector3<f64>>,
    /// Sphere centre in the body's principal frame.
    pub s_local: Vec<Vector3<f64>>,
    /// Sphere radius.
    pub s_radius: Vec<f64>,
    /// Body index of each sphere.
    pub s_body: Vec<u32>,
    /// Inverse mass of the sphere's body (0 while frozen: an immovable partner).
    pub s_inv_mass: Vec<f64>,
    /// Inverse of the body's smallest principal inertia (0 while frozen), for
    /// the rolling-friction limiter.
    pub s_inv_inertia: Vec<f64>,
    /// Whether the sphere's body is active.
    pub s_active: Vec<bool>,
    /// Stable sphere identifier.
    pub s_tag: Vec<u32>,
}

impl Particles {
    /// Number of bodies.
    pub fn n_bodies(&self) -> usize {
        self.body.len()
    }
    /// Number of spheres.
    pub fn n_spheres(&self) -> usize {
        self.s_pos.len()
    }

    /// Append a body; returns its tag.
    pub fn push(&mut self, templates: &[ClumpTemplate], template: u32, kin: BodyKin) -> u32 {
        let t = &templates[template as usize];
        let b = self.body.len() as u32;
        let tag = self.index_of_tag.len() as u32;
        self.body.push(kin);
        self.body_template.push(template);
        self.body_active.push(true);
        self.body_tag.push(tag);
        self.index_of_tag.push(b);
        self.body_force.push(Vector3::zeros());
        self.body_torque.push(Vector3::zeros());
        if self.sphere_start.is_empty() {
            self.sphere_start.push(0);
        }
        for (o, r) in t.offsets.iter().zip(&t.radii) {
            let arm = kin.orient * o;
            self.s_tag.push(self.s_pos.len() as u32);
            self.s_pos.push(kin.pos + arm);
            self.s_vel.push(kin.vel + kin.omega.cross(&arm));
            self.s_omega.push(kin.omega);
            self.s_arm.push(arm);
            self.s_local.push(*o);
            self.s_radius.push(*r);
            self.s_body.push(b);
            self.s_inv_mass.push(1.0 / t.mass);
            self.s_inv_inertia.push(1.0 / t.min_inertia());
            self.s_active.push(true);
        }
        self.sphere_start.push(self.s_pos.len() as u32);
        tag
    }

    /// Permute bodies into the order `order` (new index → old index); spheres
    /// follow their bodies. Returns the sphere permutation (new → old).
    pub fn permute(&mut self, order: &[u32]) -> Vec<u32> {
        fn take<T: Clone>(v: &[T], idx: &[u32]) -> Vec<T> {
            idx.iter().map(|&k| v[k as usize].clone()).collect()
        }
        let mut sph = Vec::with_capacity(self.n_spheres());
        let mut start = Vec::with_capacity(order.len() + 1);
        start.push(0u32);
        for &ob in order {
            let (a, b) = (self.sphere_start[ob as usize], self.sphere_start[ob as usize + 1]);
            sph.extend(a..b);
            start.push(sph.len() as u32);
        }
        self.body = take(&self.body, order);
        self.body_template = take(&self.body_template, order);
        self.body_active = take(&self.body_active, order);
        self.body_tag = take(&self.body_tag, order);
        self.body_force = take(&self.body_force, order);
        self.body_torque = take(&self.body_torque, order);
        self.sphere_start = start;
        for (b, &t) in self.body_tag.iter().enumerate() {
            self.index_of_tag[t as usize] = b as u32;
        }
        self.s_pos = take(&self.s_pos, &sph);
        self.s_vel = take(&self.s_vel, &sph);
        self.s_omega = take(&self.s_omega, &sph);
        self.s_arm = take(&self.s_arm, &sph);
        self.s_local = take(&self.s_local, &sph);
        self.s_radius = take(&self.s_radius, &sph);
        self.s_inv_mass = take(&self.s_inv_mass, &sph);
        self.s_inv_inertia = take(&self.s_inv_inertia, &sph);
        self.s_active = take(&self.s_active, &sph);
        self.s_tag = take(&self.s_tag, &sph);
        for b in 0..self.n_bodies() {
            for s in self.sphere_start[b]..self.sphere_start[b + 1] {
                self.s_body[s as usize] = b as u32;
            }
        }
        sph
    }
}
