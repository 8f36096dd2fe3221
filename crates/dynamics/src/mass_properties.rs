//! The mass, centre of mass and inertia of a solid of uniform density: the closed forms of the
//! URDF primitives and an exact integration over a triangle mesh.
//!
//! Every function returns the body of density 1 kg/m^3 (its mass is its volume, m^3), in the
//! shape's own frame: scale it with [`RigidBodyInertia::scaled`] (mass and inertia are linear in
//! the density).
//!
//! A mesh that is closed and consistently oriented (every edge shared by exactly two triangles,
//! which traverse it in opposite directions) is integrated exactly as the solid it bounds: the
//! sum over its triangles of the signed tetrahedra they span with a reference point (Mirtich,
//! "Fast and accurate computation of polyhedral mass properties", J. Graphics Tools 1(2), 1996;
//! the tetrahedron's second moment as in Tonon, J. Math. Stat. 1(1), 2005). A mesh with its
//! normals pointing inwards gives the same body (its signed volume is negated). A mesh that is
//! not closed bounds no solid: it is integrated as MuJoCo's `legacy` mesh inertia does (its
//! default through MuJoCo 4.0): the pyramids from the area-weighted centre of the faces to each
//! face, every one counted with a positive volume, which equals the exact solid for a convex
//! closed mesh and over-counts a concave one.

use nalgebra::{Matrix3, Vector3};

use crate::rigid_body::RigidBodyInertia;

/// A box of full extents `size` (m), centred on its frame's origin.
pub fn solid_box(size: &Vector3<f64>) -> RigidBodyInertia {
    let m = size.x * size.y * size.z;
    let [x2, y2, z2] = [size.x * size.x, size.y * size.y, size.z * size.z];
    RigidBodyInertia {
        mass: m,
        com: Vector3::zeros(),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(y2 + z2, x2 + z2, x2 + y2)) * (m / 12.0),
    }
}

/// A cylinder of `radius` and `length` (m) along its frame's z, centred on its origin.
pub fn solid_cylinder(radius: f64, length: f64) -> RigidBodyInertia {
    let m = std::f64::consts::PI * radius * radius * length;
    let side = m * (3.0 * radius * radius + length * length) / 12.0;
    RigidBodyInertia {
        mass: m,
        com: Vector3::zeros(),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(side, side, m * radius * radius / 2.0)),
    }
}

/// A sphere of `radius` (m) centred on its frame's origin.
pub fn solid_sphere(radius: f64) -> RigidBodyInertia {
    let m = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    RigidBodyInertia {
        mass: m,
        com: Vector3::zeros(),
        inertia_com: Matrix3::from_diagonal_element(0.4 * m * radius * radius),
    }
}

/// A capsule along its frame's z, centred on its origin: a cylinder of `radius` and `length`
/// (m) with a hemisphere of `radius` on each end.
pub fn solid_capsule(radius: f64, length: f64) -> RigidBodyInertia {
    let cylinder = solid_cylinder(radius, length);
    let r2 = radius * radius;
    // Each hemisphere: mass 2/3 pi r^3, its centre of mass 3r/8 beyond the cylinder's end;
    // moments about the hemisphere's flat face 2/5 m r^2 (every axis through the sphere's
    // centre), moved to the capsule's centre by the parallel-axis theorem about the face.
    let mh = 2.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let h = length / 2.0;
    let side = 2.0 * mh * (0.4 * r2 + h * h + 0.75 * h * radius);
    let axial = 2.0 * mh * 0.4 * r2;
    RigidBodyInertia {
        mass: cylinder.mass + 2.0 * mh,
        com: Vector3::zeros(),
        inertia_com: cylinder.inertia_com
            + Matrix3::from_diagonal(&Vector3::new(side, side, axial)),
    }
}

/// How a mesh was integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshSolid {
    /// Closed and consistently oriented: the exact solid it bounds.
    Closed,
    /// Not closed (or not consistently oriented): MuJoCo's `legacy` pyramids, exact only for a
    /// convex closed mesh. The count is of the edges not shared by exactly two triangles
    /// traversing it in opposite directions.
    Open {
        /// Edges that are borders, shared by more than two triangles, or traversed twice in
        /// one direction.
        bad_edges: usize,
    },
}

/// Why a mesh has no mass properties.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshMassError {
    /// No triangle of non-zero area.
    #[error("the mesh has no triangle of non-zero area")]
    NoTriangles,
    /// A face names a vertex that the mesh does not have.
    #[error("a face names vertex {index}, but the mesh has {vertices} vertices")]
    BadIndex {
        /// The index a face gives.
        index: u32,
        /// The number of vertices.
        vertices: usize,
    },
    /// A vertex coordinate is not a finite number.
    #[error("vertex {index} has a coordinate that is not a finite number")]
    NotFinite {
        /// The vertex's index.
        index: usize,
    },
    /// The volume is zero, to rounding: a flat or degenerate mesh bounds no solid.
    #[error(
        "the mesh encloses a volume of {volume:e} m^3, which is zero to rounding for its size (a flat or degenerate mesh)"
    )]
    NoVolume {
        /// The integrated volume, m^3.
        volume: f64,
    },
}

/// The solid of density 1 that a triangle mesh bounds (see the module's documentation), in the
/// mesh's frame, and how it was integrated. `vertices` in m; `triangles` index them.
pub fn solid_mesh(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> Result<(RigidBodyInertia, MeshSolid), MeshMassError> {
    if let Some(index) = vertices
        .iter()
        .position(|v| !v.iter().all(|c| c.is_finite()))
    {
        return Err(MeshMassError::NotFinite { index });
    }
    for t in triangles {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(MeshMassError::BadIndex {
                index,
                vertices: vertices.len(),
            });
        }
    }
    // Faces of non-zero area, their vertices welded by exact position (STL repeats every
    // vertex per face), so that shared edges are found.
    let mut welded: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
    let mut weld = |v: &Vector3<f64>| -> u32 {
        // -0.0 and 0.0 are one position.
        let key = [v.x + 0.0, v.y + 0.0, v.z + 0.0].map(f64::to_bits);
        let next = welded.len() as u32;
        *welded.entry(key).or_insert(next)
    };
    let mut faces: Vec<[usize; 3]> = Vec::with_capacity(triangles.len());
    let mut ids: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let w = [weld(&vertices[a]), weld(&vertices[b]), weld(&vertices[c])];
        let area2 = (vertices[b] - vertices[a])
            .cross(&(vertices[c] - vertices[a]))
            .norm();
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || !(area2 > 0.0) {
            continue;
        }
        faces.push([a, b, c]);
        ids.push(w);
    }
    if faces.is_empty() {
        return Err(MeshMassError::NoTriangles);
    }
    // Each undirected edge: how often it is traversed low-to-high and high-to-low.
    let mut edges: std::collections::HashMap<(u32, u32), (u32, u32)> =
        std::collections::HashMap::with_capacity(faces.len() * 3 / 2);
    for w in &ids {
        for (p, q) in [(w[0], w[1]), (w[1], w[2]), (w[2], w[0])] {
            let entry = edges.entry((p.min(q), p.max(q))).or_insert((0, 0));
            if p < q {
                entry.0 += 1;
            } else {
                entry.1 += 1;
            }
        }
    }
    let bad_edges = edges.values().filter(|&&e| e != (1, 1)).count();
    let solid = if bad_edges == 0 {
        MeshSolid::Closed
    } else {
        MeshSolid::Open { bad_edges }
    };

    // The reference point: the mean vertex for the exact sum (it keeps the tetrahedra small,
    // against cancellation), the area-weighted centre of the faces for MuJoCo's legacy sum.
    let apex = match solid {
        MeshSolid::Closed => {
            faces
                .iter()
                .flat_map(|f| f.iter().map(|&i| vertices[i]))
                .sum::<Vector3<f64>>()
                / (3 * faces.len()) as f64
        }
        MeshSolid::Open { .. } => {
            let (mut weighted, mut area) = (Vector3::zeros(), 0.0);
            for f in &faces {
                let [a, b, c] = f.map(|i| vertices[i]);
                let s = (b - a).cross(&(c - a)).norm() / 2.0;
                weighted += s * (a + b + c) / 3.0;
                area += s;
            }
            weighted / area
        }
    };
    let (mut volume, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for f in &faces {
        let [a, b, c] = f.map(|i| vertices[i] - apex);
        for v in [a, b, c] {
            lo = lo.inf(&v);
            hi = hi.sup(&v);
        }
        let mut v = a.dot(&b.cross(&c)) / 6.0;
        if matches!(solid, MeshSolid::Open { .. }) {
            v = v.abs();
        }
        let s = a + b + c;
        volume += v;
        first += v * s / 4.0;
        second += (v / 20.0)
            * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    // Inward normals: the same solid, every signed term negated.
    if volume < 0.0 {
        volume = -volume;
        first = -first;
        second = -second;
    }
    let extent = hi - lo;
    if !(volume > 1e-12 * extent.x * extent.y * extent.z) || !(volume > 0.0) {
        return Err(MeshMassError::NoVolume { volume });
    }
    let com = first / volume;
    // Second moment about the centre of mass, then the inertia tensor tr(S) 1 - S.
    let about_com = second - volume * com * com.transpose();
    let inertia = Matrix3::identity() * about_com.trace() - about_com;
    Ok((
        RigidBodyInertia {
            mass: volume,
            com: com + apex,
            inertia_com: (inertia + inertia.transpose()) / 2.0,
        },
        solid,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 12 triangles of an axis-aligned box of full extents `size` centred on `centre`,
    /// outward normals.
    fn box_mesh(size: Vector3<f64>, centre: Vector3<f64>) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let h = size / 2.0;
        let vertices: Vec<Vector3<f64>> = (0..8)
            .map(|k| {
                centre
                    + Vector3::new(
                        if k & 1 == 0 { -h.x } else { h.x },
                        if k & 2 == 0 { -h.y } else { h.y },
                        if k & 4 == 0 { -h.z } else { h.z },
                    )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (vertices, triangles)
    }

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (a - b).amax() <= tol * b.amax()
    }

    #[test]
    fn a_box_mesh_is_the_closed_form_box_wherever_it_sits() {
        let size = Vector3::new(0.3, 0.5, 0.7);
        let centre = Vector3::new(10.0, -3.0, 2.0);
        let (v, t) = box_mesh(size, centre);
        let (body, solid) = solid_mesh(&v, &t).unwrap();
        let expected = solid_box(&size);
        assert_eq!(solid, MeshSolid::Closed);
        assert!((body.mass - expected.mass).abs() < 1e-12 * expected.mass);
        assert!((body.com - centre).norm() < 1e-12 * centre.norm());
        assert!(close(&body.inertia_com, &expected.inertia_com, 1e-9));
        // Inward normals: the same solid.
        let flipped: Vec<[u32; 3]> = t.iter().map(|f| [f[0], f[2], f[1]]).collect();
        let (inward, _) = solid_mesh(&v, &flipped).unwrap();
        assert!((inward.mass - expected.mass).abs() < 1e-12 * expected.mass);
        assert!(close(&inward.inertia_com, &expected.inertia_com, 1e-9));
    }

    #[test]
    fn an_open_box_is_counted_as_mujoco_legacy_counts_it_and_says_so() {
        let size = Vector3::new(1.0, 2.0, 3.0);
        let (v, mut t) = box_mesh(size, Vector3::zeros());
        t.truncate(10); // the +x face removed: four border edges, and the diagonal's two halves
        let (body, solid) = solid_mesh(&v, &t).unwrap();
        assert_eq!(solid, MeshSolid::Open { bad_edges: 4 });
        // The pyramids from the centre of the five faces' area: positive, smaller than the box.
        assert!(body.mass > 0.0 && body.mass < solid_box(&size).mass);
    }

    #[test]
    fn a_flat_or_broken_mesh_is_an_error_that_says_why() {
        let v = vec![Vector3::zeros(), Vector3::x(), Vector3::y()];
        assert!(matches!(
            solid_mesh(&v, &[[0, 1, 2], [0, 2, 1]]),
            Err(MeshMassError::NoVolume { .. })
        ));
        assert_eq!(
            solid_mesh(&v, &[[0, 1, 3]]),
            Err(MeshMassError::BadIndex {
                index: 3,
                vertices: 3
            })
        );
        assert_eq!(
            solid_mesh(&v, &[[0, 0, 1]]),
            Err(MeshMassError::NoTriangles)
        );
        let nan = vec![
            Vector3::zeros(),
            Vector3::x(),
            Vector3::new(0.0, f64::NAN, 0.0),
        ];
        assert_eq!(
            solid_mesh(&nan, &[[0, 1, 2]]),
            Err(MeshMassError::NotFinite { index: 2 })
        );
    }

    /// A UV sphere of `rings` x `2 rings` facets: its volume and moments approach the sphere's
    /// as the facets shrink, with error of order 1/rings^2 (the inscribed polyhedron).
    #[test]
    fn a_sphere_mesh_converges_to_the_sphere() {
        let r = 0.2;
        let exact = solid_sphere(r);
        let mut last_error = f64::INFINITY;
        for rings in [8usize, 16, 32, 64] {
            let segments = 2 * rings;
            let mut v = vec![Vector3::new(0.0, 0.0, r)];
            for i in 1..rings {
                let theta = std::f64::consts::PI * i as f64 / rings as f64;
                for j in 0..segments {
                    let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
                    v.push(
                        r * Vector3::new(
                            theta.sin() * phi.cos(),
                            theta.sin() * phi.sin(),
                            theta.cos(),
                        ),
                    );
                }
            }
            v.push(Vector3::new(0.0, 0.0, -r));
            let bottom = (v.len() - 1) as u32;
            let at = |i: usize, j: usize| (1 + (i - 1) * segments + j % segments) as u32;
            let mut t = Vec::new();
            for j in 0..segments {
                t.push([0, at(1, j), at(1, j + 1)]);
                t.push([bottom, at(rings - 1, j + 1), at(rings - 1, j)]);
            }
            for i in 1..rings - 1 {
                for j in 0..segments {
                    t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                    t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
            let (body, solid) = solid_mesh(&v, &t).unwrap();
            assert_eq!(solid, MeshSolid::Closed, "rings {rings}");
            let error = (body.mass - exact.mass).abs() / exact.mass;
            let moment_error =
                (body.inertia_com - exact.inertia_com).amax() / exact.inertia_com.amax();
            // The inscribed polyhedron's volume deficit is about pi^2/(2 rings^2)... within 2x.
            assert!(
                error < 6.0 / (rings * rings) as f64,
                "rings {rings}: {error:e}"
            );
            assert!(
                moment_error < 10.0 / (rings * rings) as f64,
                "rings {rings}: {moment_error:e}"
            );
            assert!(
                error < last_error / 3.0,
                "rings {rings}: {error:e} after {last_error:e}"
            );
            assert!(body.com.norm() < 1e-12);
            last_error = error;
        }
    }

    #[test]
    fn the_capsule_is_a_cylinder_and_a_sphere() {
        let (r, l) = (0.1, 0.4);
        let capsule = solid_capsule(r, l);
        let (cylinder, sphere) = (solid_cylinder(r, l), solid_sphere(r));
        assert!((capsule.mass - cylinder.mass - sphere.mass).abs() < 1e-15);
        // About the axis the two halves of the sphere add as the whole sphere does.
        assert!(
            (capsule.inertia_com[(2, 2)]
                - cylinder.inertia_com[(2, 2)]
                - sphere.inertia_com[(2, 2)])
                .abs()
                < 1e-15
        );
        // With no cylinder, it is the sphere about every axis.
        let ball = solid_capsule(r, 0.0);
        assert!(close(&ball.inertia_com, &sphere.inertia_com, 1e-12));
    }
}
