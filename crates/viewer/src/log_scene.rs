//! The 3D scene: each controller's arm with the URDF's link geometry, posed at every logged
//! step; a translucent ghost arm at the desired pose; the end effector's desired and actual
//! paths. z up. Poses are the model's forward kinematics of the logged joint positions (the
//! rapier plant's own link poses agree with it to rounding: tests/rapier_plant.rs).

use anyhow::Result;
use control::Run;
use dynamics::{Data, Geometry, Model, ShapeRole};
use nalgebra::Isometry3;
use rerun::{RecordingStream, TimeColumn};

use crate::mesh_assets::{MeshAssets, MeshFile};

/// How big the robot is where it moves, over the reference of the run (every 10th sample)
/// and q = 0: the largest horizontal distance of a link from the base, the highest link, and
/// the box (x, y) of the links' origins around the base, which sets how closely arms stand.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RobotExtent {
    /// m.
    pub(crate) reach: f64,
    /// m.
    pub(crate) height: f64,
    /// The least and largest x and y of a link's origin, m, base frame.
    pub(crate) footprint: [[f64; 2]; 2],
}

impl RobotExtent {
    /// The extent of a robot that has not run: a 0.4 m reach, 1 m high.
    pub(crate) fn unknown() -> Self {
        Self {
            reach: 0.4,
            height: 1.0,
            footprint: [[-0.4, 0.4], [-0.4, 0.4]],
        }
    }

    pub(crate) fn of(model: &Model, run: &Run) -> Result<Self> {
        let n = model.dof();
        let mut data = Data::new(model);
        let mut extent = Self {
            reach: 0.0,
            height: 0.0,
            footprint: [[0.0; 2]; 2],
        };
        let zero = vec![0.0; n];
        let samples = run
            .recording
            .q_d
            .chunks_exact(n)
            .step_by(10)
            .chain(std::iter::once(zero.as_slice()));
        for q in samples {
            model.forward_kinematics(&mut data, q)?;
            for link in model.world_from_links(&data)? {
                let p = link.translation.vector;
                extent.reach = extent.reach.max(p.x.hypot(p.y));
                extent.height = extent.height.max(p.z);
                for (axis, v) in [p.x, p.y].into_iter().enumerate() {
                    let [lo, hi] = &mut extent.footprint[axis];
                    *lo = lo.min(v);
                    *hi = hi.max(v);
                }
            }
        }
        Ok(extent)
    }

    /// The gap between two arms' footprints: room for the links' own size, m.
    fn margin(&self) -> f64 {
        (0.3 * self.reach + 0.1 * self.height).max(0.15)
    }

    /// Spacing of the arms along x and along y, m: their footprint and a margin, so that arms
    /// that move along their reference do not overlap, and a flat arm is not lost in space
    /// kept for a turn it never makes.
    pub(crate) fn spacing(&self) -> [f64; 2] {
        let [sx, sy] = self
            .footprint
            .map(|[lo, hi]| (hi - lo).max(0.0) + self.margin());
        // Rows at least 0.6 of the columns' spacing apart: seen from above at an angle, rows
        // closer than that stack their arms' labels on each other.
        [sx, sy.max(0.6 * sx)]
    }

    /// The height of arm `index` of `count`'s label above its base, m: above the arm, and
    /// neighbours' labels (along a row and from row to row, a checkerboard) at two heights, so
    /// that long names of arms side by side do not overlap.
    pub(crate) fn label_height(&self, index: usize, count: usize) -> f64 {
        let columns = Self::columns(count);
        let stagger = if (index / columns + index % columns) % 2 == 1 {
            0.3 * self.reach.max(0.2)
        } else {
            0.0
        };
        (1.15 * self.height + 0.05).max(0.4 * self.reach).max(0.1) + stagger
    }

    /// Half the side of the square plinth under each arm, m.
    pub(crate) fn plinth_half(&self) -> f64 {
        let [sx, sy] = self.spacing();
        0.25 * sx.min(sy)
    }

    /// How many arms stand in a row: all of them up to 3, else a square-ish grid.
    fn columns(count: usize) -> usize {
        if count <= 3 {
            count.max(1)
        } else {
            (count as f64).sqrt().ceil() as usize
        }
    }

    /// Where the base of arm `index` of `count` stands (x, y), m: in rows along x, spaced by
    /// [`Self::spacing`], the rows one behind the other along +y (away from the eye), the
    /// footprints' grid centred on the origin and a short last row centred in it.
    pub(crate) fn place(&self, index: usize, count: usize) -> [f64; 2] {
        let columns = Self::columns(count);
        let rows = count.max(1).div_ceil(columns);
        let (row, column) = (index / columns, index % columns);
        let in_row = if row + 1 == rows {
            count.saturating_sub(row * columns).max(1)
        } else {
            columns
        };
        let [sx, sy] = self.spacing();
        let [[x0, x1], [y0, y1]] = self.footprint;
        [
            (column as f64 - (in_row as f64 - 1.0) / 2.0) * sx - 0.5 * (x0 + x1),
            (row as f64 - (rows as f64 - 1.0) / 2.0) * sy - 0.5 * (y0 + y1),
        ]
    }

    /// The box every arm of `count` moves in, up to the highest label: (least corner,
    /// largest corner), m.
    pub(crate) fn bounds(&self, count: usize) -> ([f64; 3], [f64; 3]) {
        // Each arm's footprint with its plinth, and half the margin around it: room for the
        // links' own size.
        let m = 0.5 * self.margin();
        let p = self.plinth_half();
        let [[x0, x1], [y0, y1]] = self.footprint.map(|[lo, hi]| [lo.min(-p), hi.max(p)]);
        let mut lo = [f64::INFINITY, f64::INFINITY, 0.0];
        let mut hi = [f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0];
        for k in 0..count.max(1) {
            let [x, y] = self.place(k, count);
            lo = [lo[0].min(x + x0 - m), lo[1].min(y + y0 - m), 0.0];
            hi = [
                hi[0].max(x + x1 + m),
                hi[1].max(y + y1 + m),
                hi[2].max(self.label_height(k, count)),
            ];
        }
        (lo, hi)
    }

    /// The 3D view's eye for `count` arms: in front of them (-y) and above,
    /// looking at the middle of their box from as far as the whole box needs.
    pub(crate) fn eye(&self, count: usize) -> crate::blueprint::Eye {
        let (lo, hi) = self.bounds(count);
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * hi[2]];
        let half = [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * hi[2]];
        // Far enough that the box's width, or its height, fills the view (its depth adds to
        // the distance: the front row is that much nearer). 37 deg above the horizon.
        let direction = nalgebra::Vector3::new(0.0, -1.0, 0.75).normalize();
        // The box as the eye sees it: its width across, and up the view its height
        // (cos 37 deg) and its depth (sin 37 deg).
        let (across, up) = (half[0], 0.8 * half[2] + 0.6 * half[1]);
        let distance = (EYE_PER_WIDTH * across).max(EYE_PER_HEIGHT * up) + half[1];
        let f = |v: f64| v as f32;
        crate::blueprint::Eye {
            position: [
                f(centre[0] + distance * direction.x),
                f(centre[1] + distance * direction.y),
                f(centre[2] + distance * direction.z),
            ],
            look_target: centre.map(f),
        }
    }
}

/// The eye's distance per half width, and per half height as the eye sees it, of the arms'
/// box: measured in the viewer (0.36.3, its default field of view, the 3D view as the
/// blueprint lays it out) with screenshots of the paper's two A465s (tall), five and fourteen
/// UR5s (wide and flat), the arms then filling the view across or up to their labels.
const EYE_PER_WIDTH: f64 = 1.7;
const EYE_PER_HEIGHT: f64 = 2.7;

fn f32x3(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn quaternion(iso: &Isometry3<f64>) -> rerun::Quaternion {
    let q = iso.rotation.quaternion();
    rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

fn static_transform(iso: &Isometry3<f64>) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(f32x3(&iso.translation.vector), quaternion(iso))
}

/// The link that stands for the end effector: `tcp` if the URDF has one, else the last link.
pub(crate) fn end_effector(model: &Model) -> usize {
    model.link_index("tcp").unwrap_or(model.links().len() - 1)
}

/// An RGBA colour in 0..1, its opacity scaled by `alpha`.
fn rgba_color(rgba: [f64; 4], alpha: f32) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(
        (rgba[0] * 255.0) as u8,
        (rgba[1] * 255.0) as u8,
        (rgba[2] * 255.0) as u8,
        (rgba[3] as f32 * alpha * 255.0) as u8,
    )
}

/// Two invisible points at opposite corners of the box every arm moves in (`world/frame`).
/// The view opens at the blueprint's eye, but resetting the view (a double click) goes to
/// Rerun's default camera, which frames the scene's bounding box; that box does not count
/// instanced meshes, so without the points it would frame only part of a mesh robot's arms.
pub(crate) fn log_frame(rec: &RecordingStream, extent: RobotExtent, count: usize) -> Result<()> {
    let (lo, hi) = extent.bounds(count);
    rec.log_static(
        "world/frame",
        &rerun::Points3D::new([lo.map(|v| v as f32), hi.map(|v| v as f32)])
            .with_colors([rerun::Color::from_unmultiplied_rgba(0, 0, 0, 0)])
            .with_radii([0.0f32]),
    )?;
    Ok(())
}

/// The entity name of a shape of `role`: `visual_<k>` or `collision_<k>`.
fn role_name(role: ShapeRole) -> &'static str {
    match role {
        ShapeRole::Visual => "visual",
        ShapeRole::Collision => "collision",
    }
}

/// How a copy of the robot is drawn.
#[derive(Clone, Copy)]
enum Look {
    /// The simulated arm: the URDF's colours, the primitive shapes of the links fixed to the
    /// world (the base) in the controller's colour; a plinth in that colour under every arm
    /// says whose it is.
    Arm { base: rerun::Color },
    /// The ghost at the desired pose: one translucent colour, primitive shapes as wireframes,
    /// so that it stays visible where it overlaps a well-tracking arm.
    Ghost { color: rerun::Color },
}

/// Logs the static geometry of every link under `root/<link>`, drawn as `look` says.
fn log_geometry(
    rec: &RecordingStream,
    model: &Model,
    root: &str,
    look: Look,
    role: ShapeRole,
    meshes: &mut MeshAssets,
) -> Result<()> {
    let alpha = match look {
        Look::Arm { .. } => 1.0,
        Look::Ghost { .. } => 0.45,
    };
    for (k, shape) in model
        .shapes()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.role == role)
    {
        let link = &model.links()[shape.link].name;
        let path = format!("{root}/{link}/{}_{k}", role_name(role));
        let on_base = model.links()[shape.link].body.is_none();
        let color = match look {
            Look::Arm { base } if on_base => base,
            Look::Arm { .. } => rgba_color(shape.rgba.unwrap_or([0.8, 0.8, 0.8, 1.0]), 1.0),
            Look::Ghost { color } => color,
        };
        // A mesh keeps its own colours unless the URDF, the base or the ghost sets one.
        let tinted = shape.rgba.is_some() || on_base || matches!(look, Look::Ghost { .. });
        let mesh_file = match &shape.geometry {
            Geometry::Mesh { filename, .. } => meshes.get(filename, link),
            _ => None,
        };
        // A found mesh is drawn once for every arm (or ghost) by `log_shared_meshes`; the
        // base's once for every arm (a ghost's base is where its arm's is).
        if mesh_file.is_some() {
            continue;
        }
        // A found mesh is drawn at the URDF's scale; a placeholder keeps its own size.
        let transform = match (&shape.geometry, &mesh_file) {
            (Geometry::Mesh { scale, .. }, Some(_)) => {
                static_transform(&shape.link_from_shape).with_scale(f32x3(scale))
            }
            _ => static_transform(&shape.link_from_shape),
        };
        rec.log_static(path.as_str(), &transform)?;
        let fill = match look {
            Look::Arm { .. } => rerun::components::FillMode::Solid,
            Look::Ghost { .. } => rerun::components::FillMode::MajorWireframe,
        };
        match &shape.geometry {
            Geometry::Box { size } => rec.log_static(
                path.as_str(),
                &rerun::Boxes3D::from_half_sizes([[
                    size.x as f32 / 2.0,
                    size.y as f32 / 2.0,
                    size.z as f32 / 2.0,
                ]])
                .with_colors([color])
                .with_fill_mode(fill),
            )?,
            Geometry::Cylinder { radius, length } => rec.log_static(
                path.as_str(),
                &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                    .with_colors([color])
                    .with_fill_mode(fill),
            )?,
            Geometry::Capsule { radius, length } => rec.log_static(
                path.as_str(),
                // rerun's capsule runs from 0 to `length` along z; URDF's is centred.
                &rerun::Capsules3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                    .with_translations([[0.0, 0.0, -(*length as f32) / 2.0]])
                    .with_colors([color])
                    .with_fill_mode(fill),
            )?,
            Geometry::Sphere { radius } => rec.log_static(
                path.as_str(),
                &rerun::Ellipsoids3D::from_radii([*radius as f32])
                    .with_colors([color])
                    .with_fill_mode(fill),
            )?,
            Geometry::Mesh { .. } => match mesh_file {
                Some(file) => log_mesh(rec, path.as_str(), &file, tinted, color, alpha)?,
                // A placeholder: a small sphere at the mesh's origin.
                None => rec.log_static(
                    path.as_str(),
                    &rerun::Ellipsoids3D::from_radii([0.02f32])
                        .with_colors([color])
                        .with_fill_mode(fill),
                )?,
            },
        }
    }
    Ok(())
}

/// Logs a mesh file at `path`: as Rerun's `Asset3D` (tinted with `color` when `tinted`) or as a
/// `Mesh3D` (in the file's colour unless `tinted`).
fn log_mesh(
    rec: &RecordingStream,
    path: &str,
    file: &MeshFile,
    tinted: bool,
    color: rerun::Color,
    alpha: f32,
) -> Result<()> {
    match file {
        MeshFile::Asset { bytes, media_type } => {
            let mut asset = rerun::Asset3D::from_file_contents(
                bytes.as_ref().clone(),
                Some(rerun::components::MediaType::from(*media_type)),
            );
            if tinted {
                asset = asset.with_albedo_factor(color.0);
            }
            rec.log_static(path, &asset)?;
        }
        MeshFile::Triangles(mesh) => {
            let color = match (tinted, mesh.color) {
                (false, Some(c)) => rgba_color(c.map(f64::from), alpha),
                _ => color,
            };
            let mut mesh3d = rerun::Mesh3D::new(mesh.positions.iter().copied())
                .with_triangle_indices(mesh.indices.iter().copied())
                .with_albedo_factor(color.0);
            if let Some(normals) = &mesh.normals {
                mesh3d = mesh3d.with_vertex_normals(normals.iter().copied());
            }
            rec.log_static(path, &mesh3d)?;
        }
    }
    Ok(())
}

/// Every found mesh of a moving link, drawn once for all arms (`world/meshes/arm/...`) and
/// once for all ghosts (`world/meshes/ghost/...`) by instancing: the file's geometry is in the
/// recording twice however many controllers run, and each arm's pose at each logged sample
/// (every `stride`-th recorded one, [`pose_stride`]) is an instance pose (the arm's place, then
/// the link's pose, then the URDF's origin and scale).
/// A run that stopped early keeps its last pose. Meshes on the base are drawn once for all
/// arms too, at one static pose per arm (the ghosts' bases would coincide with them).
pub(crate) fn log_shared_meshes(
    rec: &RecordingStream,
    model: &Model,
    runs: &[Run],
    extent: RobotExtent,
    role: ShapeRole,
    stride: usize,
    meshes: &mut MeshAssets,
) -> Result<()> {
    let Some(longest) = runs
        .iter()
        .map(|r| r.recording.len())
        .max()
        .filter(|&l| l > 0)
    else {
        return Ok(());
    };
    let Some(timeline) = runs.iter().find(|r| r.recording.len() == longest) else {
        return Ok(());
    };
    let picked = pose_samples(longest, stride);
    let times: Vec<f64> = picked.iter().map(|&k| timeline.recording.t[k]).collect();
    let offsets: Vec<[f64; 2]> = (0..runs.len())
        .map(|k| extent.place(k, runs.len()))
        .collect();
    let shapes: Vec<(usize, &dynamics::LinkShape, MeshFile, [f64; 3])> = model
        .shapes()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.role == role)
        .filter_map(|(k, s)| match &s.geometry {
            Geometry::Mesh { filename, scale } => {
                let link = &model.links()[s.link].name;
                meshes
                    .get(filename, link)
                    .map(|f| (k, s, f, [scale.x, scale.y, scale.z]))
            }
            _ => None,
        })
        .collect();
    if shapes.is_empty() {
        return Ok(());
    }
    let (ghost_color, ghost_alpha) = (crate::palette::ghost(), 0.45);
    for (set, series_of) in [
        ("arm", (|r: &Run| &r.recording.q) as fn(&Run) -> &Vec<f64>),
        ("ghost", |r: &Run| &r.recording.q_d),
    ] {
        // world_from_link of every run at every logged sample (a run that stopped early: its
        // samples up to its stop).
        let n = model.dof();
        let poses: Vec<Vec<Vec<Isometry3<f64>>>> = runs
            .iter()
            .map(|r| {
                let mine: Vec<usize> = picked
                    .iter()
                    .copied()
                    .filter(|&k| k < r.recording.len())
                    .collect();
                link_poses(model, &rows(series_of(r), n, &mine))
            })
            .collect::<Result<_>>()?;
        for (k, shape, file, scale) in &shapes {
            let on_base = model.links()[shape.link].body.is_none();
            if on_base && set == "ghost" {
                continue;
            }
            let link = &model.links()[shape.link].name;
            let path = format!("world/meshes/{set}/{link}/{}_{k}", role_name(role));
            let (tinted, color, alpha) = if set == "arm" {
                let c = rgba_color(shape.rgba.unwrap_or([0.8, 0.8, 0.8, 1.0]), 1.0);
                (shape.rgba.is_some(), c, 1.0)
            } else {
                (true, ghost_color, ghost_alpha)
            };
            log_mesh(rec, &path, file, tinted, color, alpha)?;
            // The base does not move: one pose per arm, static.
            let rows = if on_base { 1 } else { times.len() };
            let mut translations = Vec::with_capacity(rows * runs.len());
            let mut rotations = Vec::with_capacity(rows * runs.len());
            for s in 0..rows {
                for (j, run_poses) in poses.iter().enumerate() {
                    let Some(sample) = run_poses.get(s).or(run_poses.last()) else {
                        continue;
                    };
                    let world_from_shape = sample[shape.link] * shape.link_from_shape;
                    let mut t = f32x3(&world_from_shape.translation.vector);
                    t[0] += offsets[j][0] as f32;
                    t[1] += offsets[j][1] as f32;
                    translations.push(t);
                    rotations.push(quaternion(&world_from_shape));
                }
            }
            let per_row = translations.len() / rows.max(1);
            let mut poses3d = rerun::InstancePoses3D::update_fields()
                .with_translations(translations)
                .with_quaternions(rotations);
            if *scale != [1.0, 1.0, 1.0] {
                let s = [scale[0] as f32, scale[1] as f32, scale[2] as f32];
                poses3d = poses3d.with_scales(std::iter::repeat_n(s, per_row * rows));
            }
            if on_base {
                rec.log_static(path.as_str(), &poses3d)?;
                continue;
            }
            let time = TimeColumn::new_duration_secs("sim_time", times.iter().copied());
            rec.send_columns(
                path.as_str(),
                [time],
                poses3d.columns(std::iter::repeat_n(per_row, times.len()))?,
            )?;
        }
    }
    Ok(())
}

/// The most bytes of poses logged for one arm (its arm and ghost: every link's transform and
/// mesh instance) however long the run or big the robot; beyond it poses are decimated.
const POSE_BYTES_PER_ARM: usize = 8_000_000;

/// Bytes of one logged pose: translation, quaternion, time, and a mesh instance's scale.
const POSE_BYTES: usize = 40;

/// The most poses per second logged for a robot drawn with meshes: a display shows 60 frames a
/// second, and a mesh robot's poses (one instance per mesh, arm and ghost, per arm) are most of
/// a recording's per-law size. Robots of primitive shapes (the paper's CRS A465) keep every
/// recorded sample, within [`POSE_BYTES_PER_ARM`].
const MESH_POSE_RATE: f64 = 100.0;

/// Every how many recorded samples a pose is logged, for an arm of `model` drawn with `role`
/// over `samples` samples spanning `duration` s: 1 for a robot of primitive shapes whose poses
/// fit in [`POSE_BYTES_PER_ARM`]; at most [`MESH_POSE_RATE`] poses a second for one drawn with
/// meshes. What a recording's size grows with: docs/robots.md.
pub(crate) fn pose_stride(
    model: &Model,
    role: ShapeRole,
    samples: usize,
    duration: f64,
    meshes: &mut MeshAssets,
) -> usize {
    let mut entities = 0;
    for (l, link) in model.links().iter().enumerate() {
        if link.body.is_some() && draws_own_geometry(model, l, role, meshes) {
            entities += 1;
        }
    }
    let mesh_shapes = model
        .shapes()
        .iter()
        .filter(|s| s.role == role && model.links()[s.link].body.is_some())
        .filter(|s| matches!(&s.geometry, Geometry::Mesh { filename, .. } if meshes.get(filename, &model.links()[s.link].name).is_some()))
        .count();
    entities += mesh_shapes;
    let bytes = 2 * entities * samples * POSE_BYTES;
    let by_size = bytes.div_ceil(POSE_BYTES_PER_ARM).max(1);
    let rate = samples.saturating_sub(1) as f64 / duration;
    let by_rate = if mesh_shapes > 0 && rate.is_finite() && rate > MESH_POSE_RATE {
        (rate / MESH_POSE_RATE).round() as usize
    } else {
        1
    };
    by_size.max(by_rate)
}

/// The samples logged at `stride` of `len`: every stride-th from the first, and the last.
pub(crate) fn pose_samples(len: usize, stride: usize) -> Vec<usize> {
    let mut picked: Vec<usize> = (0..len).step_by(stride.max(1)).collect();
    if len > 0 && picked.last() != Some(&(len - 1)) {
        picked.push(len - 1);
    }
    picked
}

/// The rows `picked` of `samples` (row-major, `n` per row).
fn rows(samples: &[f64], n: usize, picked: &[usize]) -> Vec<f64> {
    picked
        .iter()
        .flat_map(|&k| samples[k * n..(k + 1) * n].iter().copied())
        .collect()
}

/// world_from_link of every link at every sample of `joint_samples` (row-major, n per sample).
fn link_poses(model: &Model, joint_samples: &[f64]) -> Result<Vec<Vec<Isometry3<f64>>>> {
    let mut data = Data::new(model);
    joint_samples
        .chunks_exact(model.dof())
        .map(|q| {
            model.forward_kinematics(&mut data, q)?;
            Ok(model.world_from_links(&data)?)
        })
        .collect()
}

/// Whether link `link` draws anything of its own under an arm's or ghost's entity: a primitive
/// shape or a placeholder for a missing mesh (found meshes are drawn by `log_shared_meshes`,
/// and need no per-arm frame).
fn draws_own_geometry(
    model: &Model,
    link: usize,
    role: ShapeRole,
    meshes: &mut MeshAssets,
) -> bool {
    let name = &model.links()[link].name;
    model
        .shapes()
        .iter()
        .filter(|s| s.role == role && s.link == link)
        .any(|s| match &s.geometry {
            Geometry::Mesh { filename, .. } => meshes.get(filename, name).is_none(),
            _ => true,
        })
}

/// Logs, under `root/<link>`, the pose of each link that draws its own geometry at the samples
/// `picked` of `joint_samples` (row-major q, n per sample) as one column; returns every link's
/// translations at those samples (for the paths).
#[allow(clippy::too_many_arguments)]
fn log_poses(
    rec: &RecordingStream,
    model: &Model,
    root: &str,
    times: &[f64],
    joint_samples: &[f64],
    picked: &[usize],
    role: ShapeRole,
    meshes: &mut MeshAssets,
) -> Result<Vec<Vec<[f32; 3]>>> {
    let n = model.dof();
    let picked: Vec<usize> = picked
        .iter()
        .copied()
        .filter(|&k| k < times.len())
        .collect();
    let times: Vec<f64> = picked.iter().map(|&k| times[k]).collect();
    let joint_samples = rows(joint_samples, n, &picked);
    let mut data = Data::new(model);
    let links = model.links().len();
    let mut translations = vec![Vec::with_capacity(times.len()); links];
    let mut rotations = vec![Vec::with_capacity(times.len()); links];
    for q in joint_samples.chunks_exact(n) {
        model.forward_kinematics(&mut data, q)?;
        for (l, world_from_link) in model.world_from_links(&data)?.iter().enumerate() {
            translations[l].push(f32x3(&world_from_link.translation.vector));
            rotations[l].push(quaternion(world_from_link));
        }
    }
    for (l, link) in model.links().iter().enumerate() {
        let path = format!("{root}/{}", link.name);
        if !draws_own_geometry(model, l, role, meshes) {
            continue;
        }
        if link.body.is_none() {
            rec.log_static(path.as_str(), &static_transform(&Isometry3::identity()))?;
            continue;
        }
        let time = TimeColumn::new_duration_secs("sim_time", times.iter().copied());
        rec.send_columns(
            path.as_str(),
            [time],
            rerun::Transform3D::update_fields()
                .with_many_translation(translations[l].iter().copied())
                .with_many_quaternion(rotations[l].iter().copied())
                .columns_of_unit_batches()?,
        )?;
    }
    Ok(translations)
}

/// Logs one controller's arm, ghost and paths under `world/<name>`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn log_arm(
    rec: &RecordingStream,
    model: &Model,
    run: &Run,
    index: usize,
    count: usize,
    extent: RobotExtent,
    role: ShapeRole,
    stride: usize,
    meshes: &mut MeshAssets,
) -> Result<()> {
    let name = &run.controller;
    let root = format!("world/{name}");
    let [x, y] = extent.place(index, count);
    let label_height = extent.label_height(index, count) as f32;
    rec.log_static(
        root.as_str(),
        &rerun::Transform3D::from_translation([x as f32, y as f32, 0.0]),
    )?;
    rec.log_static(
        format!("{root}/label").as_str(),
        // Over the front edge of the plinth, toward the eye: Rerun draws a label below its
        // point and hides it behind the meshes in front of it, and above the base itself the
        // arm's own column covered it.
        &rerun::Points3D::new([[0.0f32, -extent.plinth_half() as f32, label_height]])
            .with_labels([name.as_str()])
            .with_colors([crate::palette::controller(index)])
            .with_radii([0.01f32]),
    )?;
    let base = crate::palette::controller(index);
    // A plinth under the arm in its controller's colour, so that every arm says whose it is
    // (its base's meshes are shared by all arms, in the URDF's colours).
    let half = extent.plinth_half() as f32;
    rec.log_static(
        format!("{root}/plinth").as_str(),
        &rerun::Boxes3D::from_centers_and_half_sizes([[0.0, 0.0, -0.004]], [[half, half, 0.004]])
            .with_colors([base])
            .with_fill_mode(rerun::components::FillMode::Solid),
    )?;
    log_geometry(
        rec,
        model,
        &format!("{root}/arm"),
        Look::Arm { base },
        role,
        meshes,
    )?;
    let ghost = crate::palette::ghost();
    log_geometry(
        rec,
        model,
        &format!("{root}/ghost"),
        Look::Ghost { color: ghost },
        role,
        meshes,
    )?;
    let rec_data = &run.recording;
    let picked = pose_samples(rec_data.len(), stride);
    let actual = log_poses(
        rec,
        model,
        &format!("{root}/arm"),
        &rec_data.t,
        &rec_data.q,
        &picked,
        role,
        meshes,
    )?;
    let desired = log_poses(
        rec,
        model,
        &format!("{root}/ghost"),
        &rec_data.t,
        &rec_data.q_d,
        &picked,
        role,
        meshes,
    )?;
    let ee = end_effector(model);
    rec.log_static(
        format!("{root}/path_desired").as_str(),
        &rerun::LineStrips3D::new([desired[ee].clone()])
            .with_colors([crate::palette::desired()])
            .with_radii([0.002f32]),
    )?;
    rec.log_static(
        format!("{root}/path_actual").as_str(),
        &rerun::LineStrips3D::new([actual[ee].clone()])
            .with_colors([crate::palette::controller(index)])
            .with_radii([0.002f32]),
    )?;
    Ok(())
}
