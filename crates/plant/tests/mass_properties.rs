//! The inertia from geometry against rapier's geometry library (parry), an implementation
//! written apart from this project's: the same solids, the same mass, centre of mass and inertia.
// Tests unwrap: a failure is the test failing.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use dynamics::RigidBodyInertia;
use dynamics::mass_properties::{self, MeshSolid};
use nalgebra::{Matrix3, Vector3};
use rapier3d_f64::parry::mass_properties::MassProperties;
use rapier3d_f64::prelude::Vector;

fn parry_body(p: &MassProperties) -> RigidBodyInertia {
    let m = p.reconstruct_inertia_matrix();
    let c = |v: Vector| Vector3::new(v.x, v.y, v.z);
    RigidBodyInertia {
        mass: p.mass(),
        com: c(p.local_com),
        inertia_com: Matrix3::from_columns(&[c(m.x_axis), c(m.y_axis), c(m.z_axis)]),
    }
}

fn assert_same(what: &str, ours: &RigidBodyInertia, theirs: &RigidBodyInertia, tol: f64) {
    let scale = theirs.inertia_com.amax();
    assert!(
        (ours.mass - theirs.mass).abs() <= tol * theirs.mass,
        "{what}: mass {} vs parry {}",
        ours.mass,
        theirs.mass
    );
    assert!(
        (ours.com - theirs.com).norm() <= tol * (1.0 + theirs.com.norm()),
        "{what}: com {:?} vs parry {:?}",
        ours.com,
        theirs.com
    );
    assert!(
        (ours.inertia_com - theirs.inertia_com).amax() <= tol * scale,
        "{what}: inertia {:?} vs parry {:?}",
        ours.inertia_com,
        theirs.inertia_com
    );
}

/// A closed prism over a five-pointed star (not convex), `height` along z, centred at
/// `centre`: the star's rim at the bottom and the top, its sides, and both caps as fans from
/// the axis (the star is star-shaped about it).
fn star_prism(centre: Vector3<f64>, height: f64) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let rim: Vec<(f64, f64)> = (0..10)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 5.0;
            let r = if k % 2 == 0 { 0.5 } else { 0.2 };
            (r * a.cos(), r * a.sin())
        })
        .collect();
    let n = rim.len() as u32;
    let mut v = Vec::new();
    for z in [-height / 2.0, height / 2.0] {
        for &(x, y) in &rim {
            v.push(centre + Vector3::new(x, y, z));
        }
    }
    v.push(centre + Vector3::new(0.0, 0.0, -height / 2.0));
    v.push(centre + Vector3::new(0.0, 0.0, height / 2.0));
    let (bottom, top) = (2 * n, 2 * n + 1);
    let mut t = Vec::new();
    for k in 0..n {
        let next = (k + 1) % n;
        t.push([bottom, next, k]);
        t.push([top, n + k, n + next]);
        t.push([k, next, n + next]);
        t.push([k, n + next, n + k]);
    }
    (v, t)
}

#[test]
fn primitives_equal_parrys() {
    let size = Vector3::new(0.3, 0.5, 0.7);
    assert_same(
        "box",
        &mass_properties::solid_box(&size),
        &parry_body(&MassProperties::from_cuboid(
            1.0,
            Vector::new(0.15, 0.25, 0.35),
        )),
        1e-12,
    );
    assert_same(
        "sphere",
        &mass_properties::solid_sphere(0.2),
        &parry_body(&MassProperties::from_ball(1.0, 0.2)),
        1e-12,
    );
    // parry's cylinder and capsule lie along y, this project's (URDF's) along z: swap the axes.
    let swap = |b: RigidBodyInertia| {
        let p = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0);
        RigidBodyInertia {
            mass: b.mass,
            com: p * b.com,
            inertia_com: p * b.inertia_com * p,
        }
    };
    assert_same(
        "cylinder",
        &swap(mass_properties::solid_cylinder(0.1, 0.6)),
        &parry_body(&MassProperties::from_cylinder(1.0, 0.3, 0.1)),
        1e-12,
    );
    assert_same(
        "capsule",
        &swap(mass_properties::solid_capsule(0.1, 0.6)),
        &parry_body(&MassProperties::from_capsule(
            1.0,
            Vector::new(0.0, -0.3, 0.0),
            Vector::new(0.0, 0.3, 0.0),
            0.1,
        )),
        1e-12,
    );
}

#[test]
fn a_closed_concave_mesh_equals_parrys_trimesh() {
    let (v, t) = star_prism(Vector3::new(0.4, -1.2, 2.0), 0.3);
    let (ours, solid) = mass_properties::solid_mesh(&v, &t).unwrap();
    assert_eq!(solid, MeshSolid::Closed);
    let points: Vec<Vector> = v.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let theirs = parry_body(&MassProperties::from_trimesh(1.0, &points, &t));
    assert_same("star prism", &ours, &theirs, 1e-9);
}
