//! Inertia from geometry: the mass, centre of mass and inertia of a link that has no
//! `<inertial>`, from its shapes, as MuJoCo's `inertiafromgeom` gives them.
//!
//! The ROS-Industrial support packages (ABB, FANUC, KUKA, Motoman, Staubli) and some vendors'
//! descriptions are kinematic: their links have geometry but no `<inertial>`. With
//! [`crate::UrdfOptions::inertia_from_geometry`] each moving link without one (a link fixed to
//! the world takes no part in the dynamics) gets the body of its collision shapes (its visual
//! shapes where it has no collision shape) filled with a uniform density: boxes, cylinders,
//! spheres and capsules by their closed forms, meshes (STL, OBJ, Collada, glTF) by
//! [`crate::mass_properties::solid_mesh`]. Shapes of one link are added as separate bodies, so
//! overlapping shapes count their common volume twice, as MuJoCo counts it. Each such link is
//! named in a [`crate::ModelWarning::InertiaFromGeometry`].
//!
//! Modelling assumption: a link is a solid of one density. Real links are shells of metal around
//! motors and gears, so the mass of a filled collision mesh at the density of water (MuJoCo's
//! default, 1000 kg/m^3) is an estimate of the order of magnitude; `TotalMass` spreads a known
//! robot mass (a datasheet's) over the links by volume.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;

use crate::error::ModelError;
use crate::geometry::{Geometry, LinkShape, ShapeRole};
use crate::mass_properties::{self, MeshSolid};
use crate::mesh_file;
use crate::mesh_path::PackagePaths;
use crate::rigid_body::RigidBodyInertia;
use crate::warning::ModelWarning;
use crate::xml_scan::{TagKind, tags};

/// How links without an `<inertial>` get their mass: uniform solids of a density, or of the
/// density that gives them a total mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InertiaFromGeometry {
    /// Every such link a solid of this density, kg/m^3 (MuJoCo's default is 1000, water;
    /// aluminium is 2700).
    Density(f64),
    /// The links so estimated weigh this much together, kg, spread over them by volume (a
    /// datasheet's robot mass, less the links that have an `<inertial>`).
    TotalMass(f64),
}

impl InertiaFromGeometry {
    /// The value, checked: finite and positive, at most 1e5 kg/m^3 (22 600 is osmium, the densest
    /// element) or [`crate::physical_range::MAX_MASS`] kg.
    pub fn check(&self) -> Result<(), String> {
        let (v, what, max) = match *self {
            Self::Density(v) => (v, "density (kg/m^3)", 1e5),
            Self::TotalMass(v) => (v, "mass (kg)", crate::physical_range::MAX_MASS),
        };
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(())
        } else {
            Err(format!(
                "inertia from geometry: {what} = {v}, expected a number in (0, {max:e}]"
            ))
        }
    }
}

/// For each top-level `<link>` of `text`, in order (urdf-rs keeps the file's order): whether it
/// has an `<inertial>` element (urdf-rs gives a link without one a zero inertial, which cannot
/// be told from a written zero).
pub(crate) fn links_with_inertial(text: &str) -> Vec<bool> {
    let mut found = Vec::new();
    let mut depth = 0usize;
    let mut in_link = false;
    for tag in tags(text) {
        match tag.kind {
            TagKind::Start { self_closing } => {
                let name = tag.name(text);
                if depth == 1 && name == b"link" {
                    found.push(false);
                    in_link = !self_closing;
                } else if depth == 2
                    && in_link
                    && name == b"inertial"
                    && let Some(last) = found.last_mut()
                {
                    *last = true;
                }
                if !self_closing {
                    depth += 1;
                }
            }
            TagKind::End => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    in_link = false;
                }
            }
        }
    }
    found
}

/// One link's body of density 1, its volume's shapes, and the meshes that were not closed.
struct UnitBody {
    body: RigidBodyInertia,
    role: ShapeRole,
    shapes: usize,
    open_meshes: Vec<String>,
}

/// The body of density 1 of one shape in its link's frame, and whether it is an open mesh.
fn shape_body(
    shape: &LinkShape,
    meshes: &mut HashMap<String, mesh_file::MeshData>,
    packages: &PackagePaths,
    urdf_dir: &Path,
) -> Result<(RigidBodyInertia, Option<usize>), String> {
    let (body, open) = match &shape.geometry {
        Geometry::Box { size } => (mass_properties::solid_box(size), None),
        Geometry::Cylinder { radius, length } => {
            (mass_properties::solid_cylinder(*radius, *length), None)
        }
        Geometry::Capsule { radius, length } => {
            (mass_properties::solid_capsule(*radius, *length), None)
        }
        Geometry::Sphere { radius } => (mass_properties::solid_sphere(*radius), None),
        Geometry::Mesh { filename, scale } => {
            if !meshes.contains_key(filename) {
                let path = packages
                    .resolve(filename, urdf_dir)
                    .map_err(|e| e.to_string())?;
                let data = mesh_file::read_mesh(&path).map_err(|e| format!("`{filename}`: {e}"))?;
                meshes.insert(filename.clone(), data);
            }
            let data = &meshes[filename];
            let vertices: Vec<Vector3<f64>> = data
                .positions
                .iter()
                .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64).component_mul(scale))
                .collect();
            let (body, solid) = mass_properties::solid_mesh(&vertices, &data.indices)
                .map_err(|e| format!("mesh `{filename}`: {e}"))?;
            let open = match solid {
                MeshSolid::Closed => None,
                MeshSolid::Open { bad_edges } => Some(bad_edges),
            };
            (body, open)
        }
    };
    if !(body.mass.is_finite() && body.mass >= 0.0) {
        return Err(format!("a shape's volume is {:e} m^3", body.mass));
    }
    Ok((body.transformed(&shape.link_from_shape), open))
}

/// The unit-density body of `link`'s collision shapes (visual where it has none); `None` when
/// it has no shape.
fn link_unit_body(
    link: usize,
    shapes: &[LinkShape],
    meshes: &mut HashMap<String, mesh_file::MeshData>,
    packages: &PackagePaths,
    urdf_dir: &Path,
) -> Result<Option<UnitBody>, String> {
    let of = |role: ShapeRole| {
        shapes
            .iter()
            .filter(move |s| s.link == link && s.role == role)
    };
    let role = if of(ShapeRole::Collision).next().is_some() {
        ShapeRole::Collision
    } else {
        ShapeRole::Visual
    };
    let mut unit = UnitBody {
        body: RigidBodyInertia::zero(),
        role,
        shapes: 0,
        open_meshes: Vec::new(),
    };
    for shape in of(role) {
        let (body, open) = shape_body(shape, meshes, packages, urdf_dir)?;
        if let (Some(edges), Geometry::Mesh { filename, .. }) = (open, &shape.geometry) {
            unit.open_meshes
                .push(format!("{filename} ({edges} open edges)"));
        }
        unit.body = unit.body.combined(&body);
        unit.shapes += 1;
    }
    Ok((unit.shapes > 0).then_some(unit))
}

/// The estimated body of every link in `links` (indices into the URDF's links, each a moving
/// link without an `<inertial>`), in its link's frame, and the warning that names it.
pub(crate) fn estimate(
    links: &[(usize, &str)],
    shapes: &[LinkShape],
    mode: InertiaFromGeometry,
    packages: &PackagePaths,
    urdf_dir: &Path,
    origin: &str,
) -> Result<Vec<(usize, RigidBodyInertia, ModelWarning)>, ModelError> {
    mode.check().map_err(|what| ModelError::GeometryInertia {
        origin: origin.to_string(),
        link: String::new(),
        what,
    })?;
    let mut meshes = HashMap::new();
    let mut units = Vec::new();
    for &(li, name) in links {
        let unit = link_unit_body(li, shapes, &mut meshes, packages, urdf_dir).map_err(|what| {
            ModelError::GeometryInertia {
                origin: origin.to_string(),
                link: name.to_string(),
                what,
            }
        })?;
        if let Some(unit) = unit {
            units.push((li, name, unit));
        }
    }
    let volume: f64 = units.iter().map(|(_, _, u)| u.body.mass).sum();
    let density = match mode {
        InertiaFromGeometry::Density(d) => d,
        InertiaFromGeometry::TotalMass(m) => {
            if !(volume > 0.0) {
                return Err(ModelError::GeometryInertia {
                    origin: origin.to_string(),
                    link: String::new(),
                    what: format!(
                        "a total mass of {m} kg to spread, but the links without an <inertial> have no volume"
                    ),
                });
            }
            m / volume
        }
    };
    Ok(units
        .into_iter()
        .map(|(li, name, unit)| {
            let body = unit.body.scaled(density);
            let warning = ModelWarning::InertiaFromGeometry {
                origin: origin.to_string(),
                link: name.to_string(),
                mass: body.mass,
                volume: unit.body.mass,
                density,
                shapes: unit.shapes,
                role: match unit.role {
                    ShapeRole::Collision => "collision",
                    ShapeRole::Visual => "visual",
                },
                open_meshes: unit.open_meshes,
            };
            (li, body, warning)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_which_links_have_an_inertial() {
        let text = r#"<robot name="r"><!-- <link name="c"><inertial/></link> -->
            <link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
            <link name="b"><inertial><mass value="1"/></inertial></link>
            <link name="c"/>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
            <link name="d"><collision><inertial/></collision></link></robot>"#;
        assert_eq!(links_with_inertial(text), [false, true, false, false]);
    }
}
