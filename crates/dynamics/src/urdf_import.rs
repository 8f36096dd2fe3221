//! Building a [`Model`] from a URDF.
//!
//! Supported: a tree of links joined by revolute, continuous, prismatic and fixed joints (a
//! serial chain, or a tree that branches: two arms, a hand, legs on a fixed torso). Fixed
//! joints are merged into their parent body, as Pinocchio does: the body moved by a joint is its
//! child link plus every link fixed to it, with the composite mass, centre of mass and inertia
//! (parallel-axis theorem). A continuous joint is a revolute joint without range limits. The
//! moving joints are numbered depth first from the root, each link's children in the order of
//! their joints' names, as Pinocchio numbers them (urdfdom keeps the joints by name). The root
//! link is fixed to the world at the identity: floating and planar joints (a mobile or legged
//! base) are out of scope and refused.
//! Modelling assumptions: URDF `<dynamics friction>` (Coulomb) is not modelled; `damping` is
//! the viscous coefficient of D; a link without `<inertial>` is massless unless
//! [`UrdfOptions::inertia_from_geometry`] estimates it; a `<mimic>` joint follows its leader
//! (no coordinate of its own: [`crate::Model::joints`] and [`crate::Model::tree_joints`]); gravity is 9.81 m/s^2 along the root's -z. A joint whose range is empty (`lower = upper`)
//! loads with a warning ([`crate::ModelWarning`]); its range then counts as unknown. A link
//! fixed to the world takes no part in the dynamics: its inertia is not checked for a physical
//! body. A moving link's inertia that no rigid body has is an error, or balanced with a warning
//! on request ([`UrdfOptions::balance_inertia`]).

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::JointType;

use crate::error::ModelError;
use crate::geometry::{Geometry, LinkShape, ShapeRole};
use crate::geometry_inertia::{self, InertiaFromGeometry};
use crate::mesh_path::PackagePaths;
use crate::model::{Joint, JointKind, JointLimits, LinkFrame, Model, STANDARD_GRAVITY};
use crate::physical_range::{MAX_DAMPING, MAX_INERTIA, MAX_LENGTH, MAX_MASS, MAX_POSITION, within};
use crate::rigid_body::RigidBodyInertia;
use crate::warning::ModelWarning;
use crate::{urdf_locate, urdf_repair, xml_depth};

/// What the URDF loader may repair or estimate, beyond what it always accepts. The default
/// repairs nothing: every doubtful value is an error or a warning.
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// A moving link whose inertia's principal moments violate the triangle inequality (no
    /// rigid body has them: a hand-written or exported value) loads with every principal
    /// moment set to their mean, and a [`crate::ModelWarning::BalancedInertia`], instead of
    /// being an error; MuJoCo's `balanceinertia`. Negative moments stay an error.
    pub balance_inertia: bool,
    /// Each moving link without an `<inertial>` gets the body of its geometry at a uniform
    /// density, with a [`crate::ModelWarning::InertiaFromGeometry`] (MuJoCo's
    /// `inertiafromgeom="auto"`): see [`crate::geometry_inertia`].
    pub inertia_from_geometry: Option<InertiaFromGeometry>,
    /// Where `package://` meshes are, for the inertia from geometry (relative paths are
    /// relative to the URDF's folder; the current folder for URDF text).
    pub packages: PackagePaths,
}

impl Model {
    /// Loads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        Self::from_urdf_file_with(path, &UrdfOptions::default())
    }

    /// Loads a URDF file with `options`.
    pub fn from_urdf_file_with(
        path: impl AsRef<Path>,
        options: &UrdfOptions,
    ) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let read_error = |source| ModelError::Read {
            path: path.to_path_buf(),
            source,
        };
        let bytes = crate::regular_file::read_regular(path, MAX_URDF_BYTES).map_err(|refusal| {
            read_error(match refusal {
                crate::regular_file::Refusal::Io(e) => e,
                other => std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("{other} (expected a URDF file of at most {MAX_URDF_BYTES} bytes)"),
                ),
            })
        })?;
        let text = String::from_utf8(bytes).map_err(|e| {
            read_error(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text ({e})"),
            ))
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_urdf_text(&text, &path.display().to_string(), dir, options)
    }

    /// Parses URDF text.
    pub fn from_urdf_str(text: &str) -> Result<Self, ModelError> {
        Self::from_urdf_str_with_origin(text, "<string>")
    }

    /// Parses URDF text; `origin` names it in error messages.
    pub fn from_urdf_str_with_origin(text: &str, origin: &str) -> Result<Self, ModelError> {
        Self::from_urdf_str_with_options(text, origin, &UrdfOptions::default())
    }

    /// Parses URDF text with `options`; `origin` names it in error messages, and relative mesh
    /// paths are relative to the current folder.
    pub fn from_urdf_str_with_options(
        text: &str,
        origin: &str,
        options: &UrdfOptions,
    ) -> Result<Self, ModelError> {
        Self::from_urdf_text(text, origin, Path::new("."), options)
    }

    /// Parses URDF text from `urdf_dir` (for relative mesh paths).
    fn from_urdf_text(
        text: &str,
        origin: &str,
        urdf_dir: &Path,
        options: &UrdfOptions,
    ) -> Result<Self, ModelError> {
        if let Some((depth, line)) = xml_depth::too_deep(text, xml_depth::MAX_DEPTH) {
            return Err(ModelError::TooDeep {
                origin: origin.to_string(),
                depth,
                line,
                limit: xml_depth::MAX_DEPTH,
            });
        }
        let (text, repairs) = urdf_repair::repaired(text);
        let robot = urdf_rs::read_from_string(&text).map_err(|source| {
            // urdf-rs names no place in the text: `urdf_locate` parses it once more with a
            // parser that keeps positions, for the line of broken XML or of the element that
            // lacks what urdf-rs requires or holds a value it cannot read (only on this error
            // path, so no file it would be stricter about is refused).
            match urdf_locate::locate(&text, &source.to_string()) {
                Err(xml) => ModelError::Xml {
                    origin: origin.to_string(),
                    line: xml.pos().row,
                    column: xml.pos().col,
                    source: xml,
                },
                Ok(Some(defect)) => ModelError::UrdfDefect {
                    origin: origin.to_string(),
                    line: defect.line,
                    column: defect.column,
                    what: defect.what,
                    source,
                },
                Ok(None) => ModelError::Parse {
                    origin: origin.to_string(),
                    source,
                },
            }
        })?;
        // Which links have an `<inertial>` matters only to the inertia from geometry.
        let with_inertial = match options.inertia_from_geometry {
            Some(_) => geometry_inertia::links_with_inertial(&text),
            None => Vec::new(),
        };
        let mut model = from_robot(&robot, &with_inertial, origin, urdf_dir, options)?;
        for repair in repairs {
            model.add_warning(ModelWarning::Repaired {
                origin: origin.to_string(),
                line: repair.line,
                what: repair.what,
            });
        }
        Ok(model)
    }
}

/// Every moving joint's `<mimic>`, its leader named by index among the moving joints. A
/// `<mimic>` on a fixed joint moves nothing and is ignored; one naming a joint the URDF does not
/// have, or a fixed joint, is an error (urdfdom accepts the first and Pinocchio refuses it).
fn resolve_mimics(
    robot: &urdf_rs::Robot,
    joints: &mut [Joint],
    origin: &str,
) -> Result<(), ModelError> {
    let index: HashMap<String, usize> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.clone(), k))
        .collect();
    for urdf in robot
        .joints
        .iter()
        .filter(|j| j.joint_type != JointType::Fixed)
    {
        let Some(mimic) = &urdf.mimic else { continue };
        let Some(&k) = index.get(&urdf.name) else {
            continue;
        };
        let Some(&leader) = index.get(&mimic.joint) else {
            let what = if robot.joints.iter().any(|j| j.name == mimic.joint) {
                "a fixed joint"
            } else {
                "no joint of the URDF"
            };
            return Err(bad_joint(
                origin,
                urdf,
                "mimic joint",
                format!("`{}` ({what})", mimic.joint),
                "the name of a revolute, continuous or prismatic joint",
            ));
        };
        joints[k].mimic = Some(crate::Mimic {
            leader,
            multiplier: mimic.multiplier.unwrap_or(1.0),
            offset: mimic.offset.unwrap_or(0.0),
        });
    }
    Ok(())
}

fn pose_to_isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    )
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// The largest URDF file read, bytes: the biggest public descriptions (humanoids with every
/// sensor) are a few MB; a larger file, or one that never ends (`/dev/zero`), is refused.
const MAX_URDF_BYTES: u64 = 64 << 20;

/// A joint range bound of at least this magnitude is no bound (SDFormat's "no limit" is
/// +-1e16), rad or m.
const NO_LIMIT: f64 = 1e15;

/// A body's principal moments within m r^2 of the physical limits (>= 0, the triangle
/// inequality), with r this radius of gyration, m: count as on them (a body of 1 um is a point
/// mass; a 1 g, 1 mm link has moments of 1e-10 kg m^2, six orders above its m r^2).
const POINT_MASS_RADIUS: f64 = 1e-6;

/// A link's inertia about its origin, checked: finite, within the physical ranges, and (for a
/// link that moves: `moves`) principal moments that a rigid body can have, or balanced to their
/// mean with `options.balance_inertia` (the warning returned beside). A link fixed to the world
/// (the root, and links fixed to it) never moves: its inertia takes no part in the dynamics, so
/// that its principal moments are not checked (public descriptions often give such a link a
/// placeholder, as ANYmal's `base` with moments (3e-6, 0, 0)).
fn link_inertia(
    link: &urdf_rs::Link,
    origin: &str,
    moves: bool,
    options: &UrdfOptions,
) -> Result<(RigidBodyInertia, Option<ModelWarning>), ModelError> {
    let inertial = &link.inertial;
    let bad = |what: String| ModelError::BadInertial {
        origin: origin.to_string(),
        link: link.name.clone(),
        what,
    };
    let m = inertial.mass.value;
    let i = &inertial.inertia;
    if !finite(&[m, i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz])
        || !finite(&inertial.origin.xyz.0)
        || !finite(&inertial.origin.rpy.0)
    {
        return Err(bad("a value is not a finite number".into()));
    }
    if !(0.0..=MAX_MASS).contains(&m) {
        return Err(bad(format!(
            "mass = {m:e} kg, expected a value in [0, {MAX_MASS:e}] kg"
        )));
    }
    for (name, v) in [
        ("ixx", i.ixx),
        ("ixy", i.ixy),
        ("ixz", i.ixz),
        ("iyy", i.iyy),
        ("iyz", i.iyz),
        ("izz", i.izz),
    ] {
        if !within(v, MAX_INERTIA) {
            return Err(bad(format!(
                "inertia {name} = {v:e} kg m^2, expected a magnitude of at most {MAX_INERTIA:e} kg m^2"
            )));
        }
    }
    if let Some(&v) = inertial
        .origin
        .xyz
        .0
        .iter()
        .find(|v| !within(**v, MAX_LENGTH))
    {
        return Err(bad(format!(
            "origin coordinate {v:e} m, expected a magnitude of at most {MAX_LENGTH:e} m"
        )));
    }
    let mut inertia = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let mut warning = None;
    if m > 0.0 && moves {
        let eig = inertia.symmetric_eigenvalues();
        let mut moments = [eig[0], eig[1], eig[2]];
        moments.sort_by(f64::total_cmp);
        let [a, b, c] = moments;
        // Rounding of the file's digits, relative to the moments, and the moment of the body's
        // mass at POINT_MASS_RADIUS, for exported zeros that carry rounding noise: iCub gives
        // point masses moments such as ixx = iyy = -5.4e-20 kg m^2 or only ixz = 2.4e-35.
        let tol = 1e-12 * (a.abs() + b.abs() + c.abs()) + m * POINT_MASS_RADIUS.powi(2);
        let negative = a < -tol;
        if negative || a + b < c - tol {
            let mean = (a + b + c) / 3.0;
            if negative || !options.balance_inertia {
                return Err(bad(format!(
                    "inertia principal moments {moments:?} kg m^2 are not those of a physical body (expected >= 0 and satisfying the triangle inequality{hint})",
                    hint = if negative {
                        ""
                    } else {
                        "; `balance_inertia = true` in a scenario's [model] table, or --balance-inertia, loads it with every moment set to their mean, as MuJoCo's balanceinertia does"
                    }
                )));
            }
            inertia = Matrix3::from_diagonal_element(mean);
            warning = Some(ModelWarning::BalancedInertia {
                origin: origin.to_string(),
                link: link.name.clone(),
                moments,
                mean,
            });
        }
    }
    let link_from_inertial = pose_to_isometry(&inertial.origin);
    let inertia = RigidBodyInertia {
        mass: m,
        com: Vector3::zeros(),
        inertia_com: inertia,
    }
    .transformed(&link_from_inertial);
    Ok((inertia, warning))
}

fn joint_type_name(t: &JointType) -> String {
    format!("{t:?}").to_lowercase()
}

fn convert_geometry(g: &urdf_rs::Geometry) -> Geometry {
    match g {
        urdf_rs::Geometry::Box { size } => Geometry::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Geometry::Mesh {
            filename: filename.clone(),
            scale: scale
                .as_ref()
                .map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0)),
        },
    }
}

/// The model of `robot`; `with_inertial` says which of its links have an `<inertial>` (read
/// only with an inertia from geometry; in the
/// order of `robot.links`).
fn from_robot(
    robot: &urdf_rs::Robot,
    with_inertial: &[bool],
    origin: &str,
    urdf_dir: &Path,
    options: &UrdfOptions,
) -> Result<Model, ModelError> {
    let org = || origin.to_string();
    for (what, names) in [
        (
            "link",
            robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>(),
        ),
        (
            "joint",
            robot.joints.iter().map(|j| j.name.as_str()).collect(),
        ),
    ] {
        let mut seen = std::collections::HashSet::new();
        if let Some(name) = names.into_iter().find(|n| !seen.insert(*n)) {
            return Err(ModelError::DuplicateName {
                origin: org(),
                what,
                name: name.to_string(),
            });
        }
    }
    let link_index: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();

    // Validate joints and find each link's parent joint.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, joint) in robot.joints.iter().enumerate() {
        match joint.joint_type {
            JointType::Revolute
            | JointType::Continuous
            | JointType::Prismatic
            | JointType::Fixed => {}
            ref other => {
                return Err(ModelError::UnsupportedJoint {
                    origin: org(),
                    joint: joint.name.clone(),
                    joint_type: joint_type_name(other),
                });
            }
        }
        let lookup = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::UnknownLink {
                    origin: org(),
                    joint: joint.name.clone(),
                    link: name.to_string(),
                })
        };
        let parent = lookup(&joint.parent.link)?;
        let child = lookup(&joint.child.link)?;
        if let Some(previous) = parent_joint[child] {
            return Err(ModelError::MultipleParents {
                origin: org(),
                link: joint.child.link.clone(),
                joints: vec![robot.joints[previous].name.clone(), joint.name.clone()],
            });
        }
        parent_joint[child] = Some(ji);
        children[parent].push(ji);
        if !joint.origin.xyz.0.iter().all(|&v| within(v, MAX_LENGTH))
            || !finite(&joint.origin.rpy.0)
        {
            return Err(bad_joint(
                origin,
                joint,
                "origin",
                format!("xyz {:?} rpy {:?}", joint.origin.xyz.0, joint.origin.rpy.0),
                format!("finite numbers, coordinates of magnitude at most {MAX_LENGTH:e} m"),
            ));
        }
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.len() != 1 {
        return Err(ModelError::Root {
            origin: org(),
            roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
        });
    }
    let root = roots[0];
    // Each link's child joints in the order of their names (byte by byte), fixed joints
    // included: the order urdfdom gives them (it keeps the joints in a map by name), so that
    // the moving joints are numbered as Pinocchio numbers them.
    for list in &mut children {
        list.sort_by(|&a, &b| robot.joints[a].name.cmp(&robot.joints[b].name));
    }

    // Walk the tree depth first from the root, children by joint name; every link gets its
    // body and its pose in that body, every moving joint its index when it is reached (so a
    // joint's parent body always has a smaller index). An explicit stack, not recursion, so
    // that a long chain cannot overflow the call stack.
    // body: None = base, Some(k) = moved by the k-th moving joint.
    let mut link_body: Vec<Option<Option<usize>>> = vec![None; robot.links.len()];
    let mut body_from_link: Vec<Isometry3<f64>> = vec![Isometry3::identity(); robot.links.len()];
    let mut joints: Vec<Joint> = Vec::new();
    link_body[root] = Some(None);
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(ji) = stack.pop() {
        let joint = &robot.joints[ji];
        let parent = link_index[joint.parent.link.as_str()];
        let child = link_index[joint.child.link.as_str()];
        let body = link_body[parent].flatten();
        let parent_from_joint = body_from_link[parent] * pose_to_isometry(&joint.origin);
        if joint.joint_type == JointType::Fixed {
            link_body[child] = Some(body);
            body_from_link[child] = parent_from_joint;
        } else {
            let k = joints.len();
            joints.push(build_joint(
                joint,
                &robot.links[child].name,
                body,
                parent_from_joint,
                origin,
            )?);
            link_body[child] = Some(Some(k));
            body_from_link[child] = Isometry3::identity();
        }
        stack.extend(children[child].iter().rev());
    }
    let unreachable: Vec<String> = (0..robot.links.len())
        .filter(|&l| link_body[l].is_none())
        .map(|l| robot.links[l].name.clone())
        .collect();
    if !unreachable.is_empty() {
        return Err(ModelError::Unreachable {
            origin: org(),
            links: unreachable,
        });
    }
    if joints.is_empty() {
        return Err(ModelError::NoJoints { origin: org() });
    }
    resolve_mimics(robot, &mut joints, origin)?;

    // Every link's shapes, then the inertia of every link merged into its body.
    let mut links = Vec::with_capacity(robot.links.len());
    let mut shapes = Vec::new();
    for (li, link) in robot.links.iter().enumerate() {
        links.push(LinkFrame {
            name: link.name.clone(),
            body: link_body[li].flatten(),
            body_from_link: body_from_link[li],
        });
        for v in &link.visual {
            shapes.push(LinkShape {
                link: li,
                role: ShapeRole::Visual,
                link_from_shape: pose_to_isometry(&v.origin),
                geometry: convert_geometry(&v.geometry),
                rgba: v.material.as_ref().and_then(|m| {
                    m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
                        robot
                            .materials
                            .iter()
                            .find(|g| g.name == m.name)
                            .and_then(|g| g.color.as_ref().map(|c| c.rgba.0))
                    })
                }),
            });
        }
        for c in &link.collision {
            shapes.push(LinkShape {
                link: li,
                role: ShapeRole::Collision,
                link_from_shape: pose_to_isometry(&c.origin),
                geometry: convert_geometry(&c.geometry),
                rgba: None,
            });
        }
    }
    // The moving links without an `<inertial>` (when the scan and urdf-rs disagree on the
    // links, which only a text the scan misreads could cause, none is taken as missing).
    let mut estimated: HashMap<usize, RigidBodyInertia> = HashMap::new();
    let mut warnings = Vec::new();
    if let Some(mode) = options.inertia_from_geometry {
        let missing: Vec<(usize, &str)> = if with_inertial.len() == robot.links.len() {
            (0..robot.links.len())
                .filter(|&li| !with_inertial[li] && link_body[li].flatten().is_some())
                .map(|li| (li, robot.links[li].name.as_str()))
                .collect()
        } else {
            Vec::new()
        };
        for (li, body, warning) in geometry_inertia::estimate(
            &missing,
            &shapes,
            mode,
            &options.packages,
            urdf_dir,
            origin,
        )? {
            estimated.insert(li, body);
            warnings.push(warning);
        }
    }
    for (li, link) in robot.links.iter().enumerate() {
        let body = link_body[li].flatten();
        let inertia = match estimated.remove(&li) {
            Some(inertia) => inertia,
            None => {
                let (inertia, warning) = link_inertia(link, origin, body.is_some(), options)?;
                warnings.extend(warning);
                inertia
            }
        };
        if let Some(k) = body {
            let merged = inertia.transformed(&body_from_link[li]);
            joints[k].inertia = joints[k].inertia.combined(&merged);
        }
    }
    let mut model = Model::new(
        robot.name.clone(),
        org(),
        robot.links[root].name.clone(),
        joints,
        links,
        shapes,
        Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
    )?;
    for w in warnings {
        model.add_warning(w);
    }
    Ok(model)
}

fn bad_joint(
    origin: &str,
    joint: &urdf_rs::Joint,
    field: &'static str,
    value: String,
    expected: impl Into<String>,
) -> ModelError {
    ModelError::BadJointValue {
        origin: origin.to_string(),
        joint: joint.name.clone(),
        field,
        value,
        expected: expected.into(),
    }
}

fn build_joint(
    joint: &urdf_rs::Joint,
    link: &str,
    parent: Option<usize>,
    parent_from_joint: Isometry3<f64>,
    origin: &str,
) -> Result<Joint, ModelError> {
    // Scaled by its largest entry before it is normalised, so that no square overflows
    // (`1e200 1e200 0` is the unit diagonal) or underflows.
    let axis = Vector3::from(joint.axis.xyz.0);
    let largest = axis.amax();
    let axis = axis / largest;
    if !finite(axis.as_slice()) || !(largest >= 1e-9) {
        return Err(bad_joint(
            origin,
            joint,
            "axis",
            format!("{:?}", joint.axis.xyz.0),
            "a finite non-zero vector",
        ));
    }
    let damping = joint.dynamics.as_ref().map_or(0.0, |d| d.damping);
    if !(0.0..=MAX_DAMPING).contains(&damping) {
        return Err(bad_joint(
            origin,
            joint,
            "dynamics damping",
            format!("{damping:e}"),
            format!("a value in [0, {MAX_DAMPING:e}]"),
        ));
    }
    let l = &joint.limit;
    let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
    let (lower, upper) = if joint.joint_type == JointType::Continuous {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        // SDFormat writes "no limit" as +-1e16 (its default), and URDFs converted from SDF
        // carry it (the rotors of example-robot-data's `iris.urdf`): a bound of magnitude
        // NO_LIMIT or more is no bound on that side.
        let lower = if l.lower <= -NO_LIMIT {
            f64::NEG_INFINITY
        } else {
            l.lower
        };
        let upper = if l.upper >= NO_LIMIT {
            f64::INFINITY
        } else {
            l.upper
        };
        let bounded = |v: f64| v.is_infinite() || within(v, MAX_POSITION);
        if !(bounded(lower) && bounded(upper) && l.lower <= l.upper) {
            return Err(bad_joint(
                origin,
                joint,
                "limit lower/upper",
                format!("[{:e}, {:e}]", l.lower, l.upper),
                format!(
                    "numbers of magnitude at most {MAX_POSITION:e} with lower <= upper (or beyond {NO_LIMIT:e} for no limit)"
                ),
            ));
        }
        (lower, upper)
    };
    for (field, v) in [("limit velocity", l.velocity), ("limit effort", l.effort)] {
        if v.is_nan() || v < 0.0 {
            return Err(bad_joint(
                origin,
                joint,
                field,
                v.to_string(),
                "a value >= 0 (0 means unlimited)",
            ));
        }
    }
    Ok(Joint {
        name: joint.name.clone(),
        link: link.to_string(),
        kind: if joint.joint_type == JointType::Prismatic {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        },
        parent,
        parent_from_joint,
        axis: Unit::new_normalize(axis),
        inertia: RigidBodyInertia::zero(),
        damping,
        armature: 0.0,
        mimic: None,
        limits: JointLimits {
            lower,
            upper,
            velocity: positive_or_inf(l.velocity),
            effort: positive_or_inf(l.effort),
            acceleration: if l.acceleration.is_finite() && l.acceleration > 0.0 {
                l.acceleration
            } else {
                f64::INFINITY
            },
        },
    })
}
