//! URDF texts of test robots that the tests write themselves, shared by the crates' tests
//! through `#[path]`: a 7-joint arm (rpy-rotated frames, a general axis, a continuous and a
//! prismatic joint, fixed links merged in between) and a branching tree (a prismatic torso
//! lift carrying two arms and a head). Every link has an off-centre, rotated, non-diagonal
//! inertia, so that no term of the dynamics can vanish by symmetry.
#![allow(dead_code, unreachable_pub)]

/// The models the cross-checks run on: the bundled 3-joint arm, the 7-joint arm, the
/// branching tree and a leg whose hip is three revolute joints joined by massless links.
pub fn test_models() -> Vec<(&'static str, dynamics::Model)> {
    let load = |text: String| dynamics::Model::from_urdf_str(&text).expect("a test robot loads");
    vec![
        (
            "crs_a465",
            dynamics::sample::crs_a465().expect("the bundled URDF loads"),
        ),
        ("seven_joint_arm", load(seven_joint_arm())),
        ("branching_tree", load(branching_tree())),
        ("massless_hip", load(massless_hip())),
    ]
}

/// A link whose inertial is offset by `com`, rotated by `rpy`, with principal-ish moments
/// `moments` and small products of inertia.
fn link(name: &str, mass: f64, com: [f64; 3], rpy: [f64; 3], moments: [f64; 3]) -> String {
    let [x, y, z] = com;
    let [r, p, w] = rpy;
    let [a, b, c] = moments;
    let small = 0.05 * a.min(b).min(c);
    format!(
        r#"<link name="{name}">
  <inertial><origin xyz="{x} {y} {z}" rpy="{r} {p} {w}"/><mass value="{mass}"/>
    <inertia ixx="{a}" ixy="{small}" ixz="{}" iyy="{b}" iyz="{}" izz="{c}"/></inertial>
  <visual><geometry><cylinder radius="0.03" length="0.1"/></geometry></visual>
  <collision><geometry><box size="0.05 0.05 0.1"/></geometry></collision>
</link>
"#,
        -0.5 * small,
        0.7 * small
    )
}

fn bare_link(name: &str) -> String {
    format!("<link name=\"{name}\"/>\n")
}

#[allow(clippy::too_many_arguments)]
fn joint(
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    range: Option<(f64, f64)>,
) -> String {
    let [x, y, z] = xyz;
    let [r, p, w] = rpy;
    let [ax, ay, az] = axis;
    let limit = match range {
        Some((lo, hi)) => {
            format!(r#"<limit lower="{lo}" upper="{hi}" velocity="2" effort="80"/>"#)
        }
        None => r#"<limit velocity="2" effort="80"/>"#.to_string(),
    };
    let axis = if kind == "fixed" {
        String::new()
    } else {
        format!(r#"<axis xyz="{ax} {ay} {az}"/>{limit}<dynamics damping="0.3"/>"#)
    };
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
  <origin xyz="{x} {y} {z}" rpy="{r} {p} {w}"/>{axis}</joint>
"#
    )
}

/// A 7-joint arm: revolute z, revolute y (rotated frame), continuous about a general axis,
/// prismatic, then a fixed flange and three revolute wrist joints with rotated frames.
pub fn seven_joint_arm() -> String {
    let mut s = String::from("<robot name=\"seven_joint_arm\">\n");
    s += &link("base", 5.0, [0.0, 0.0, 0.05], [0.0; 3], [0.05, 0.05, 0.04]);
    s += &link(
        "l1",
        3.0,
        [0.01, -0.02, 0.1],
        [0.1, 0.0, 0.2],
        [0.03, 0.035, 0.02],
    );
    s += &link(
        "l2",
        2.5,
        [0.02, 0.03, 0.15],
        [0.0, 0.3, 0.0],
        [0.04, 0.03, 0.015],
    );
    s += &link(
        "l3",
        2.0,
        [-0.01, 0.0, 0.12],
        [0.2, 0.1, -0.3],
        [0.025, 0.03, 0.01],
    );
    s += &link(
        "l4",
        1.5,
        [0.0, 0.01, 0.08],
        [0.0, 0.0, 0.4],
        [0.012, 0.015, 0.008],
    );
    s += &link(
        "flange",
        0.4,
        [0.0, 0.0, 0.02],
        [0.0; 3],
        [0.002, 0.002, 0.001],
    );
    s += &link(
        "l5",
        1.0,
        [0.01, 0.0, 0.05],
        [0.3, 0.0, 0.0],
        [0.006, 0.007, 0.004],
    );
    s += &link(
        "l6",
        0.8,
        [0.0, 0.02, 0.04],
        [0.0, -0.2, 0.1],
        [0.004, 0.005, 0.003],
    );
    s += &link(
        "l7",
        0.5,
        [0.0, 0.0, 0.03],
        [0.0; 3],
        [0.002, 0.0025, 0.0015],
    );
    let pi = std::f64::consts::PI;
    s += &joint(
        "j1",
        "revolute",
        "base",
        "l1",
        [0.0, 0.0, 0.15],
        [0.0; 3],
        [0.0, 0.0, 1.0],
        Some((-2.9, 2.9)),
    );
    s += &joint(
        "j2",
        "revolute",
        "l1",
        "l2",
        [0.0, 0.05, 0.2],
        [0.3, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        Some((-1.8, 1.8)),
    );
    s += &joint(
        "j3",
        "continuous",
        "l2",
        "l3",
        [0.0, 0.0, 0.3],
        [0.1, -0.2, 0.4],
        [0.0, 0.6, 0.8],
        None,
    );
    s += &joint(
        "j4",
        "prismatic",
        "l3",
        "l4",
        [0.02, 0.0, 0.25],
        [0.0, 0.5, 0.0],
        [0.0, 0.0, 1.0],
        Some((0.0, 0.2)),
    );
    s += &joint(
        "flange_mount",
        "fixed",
        "l4",
        "flange",
        [0.0, 0.0, 0.12],
        [0.0, 0.0, pi / 2.0],
        [0.0; 3],
        None,
    );
    s += &joint(
        "j5",
        "revolute",
        "flange",
        "l5",
        [0.0, 0.0, 0.04],
        [0.0; 3],
        [1.0, 0.0, 0.0],
        Some((-2.0, 2.0)),
    );
    s += &joint(
        "j6",
        "revolute",
        "l5",
        "l6",
        [0.0, 0.0, 0.1],
        [-0.4, 0.0, 0.2],
        [0.0, 1.0, 0.0],
        Some((-2.0, 2.0)),
    );
    s += &joint(
        "j7",
        "revolute",
        "l6",
        "l7",
        [0.0, 0.02, 0.08],
        [0.0, 0.3, 0.0],
        [0.0, 0.0, -1.0],
        Some((-3.0, 3.0)),
    );
    s += "</robot>\n";
    s
}

/// A branching tree: a prismatic torso lift carrying a 3-joint left arm, a 3-joint right arm
/// ending in a prismatic slide, and a head on a fixed neck. 8 moving joints.
pub fn branching_tree() -> String {
    let mut s = String::from("<robot name=\"branching_tree\">\n");
    s += &bare_link("world");
    s += &link("pedestal", 20.0, [0.0, 0.0, 0.3], [0.0; 3], [1.0, 1.0, 0.5]);
    s += &link(
        "torso",
        8.0,
        [0.0, 0.01, 0.25],
        [0.0, 0.0, 0.1],
        [0.3, 0.25, 0.1],
    );
    s += &link(
        "left1",
        1.5,
        [0.0, 0.05, 0.0],
        [0.1, 0.0, 0.0],
        [0.01, 0.008, 0.009],
    );
    s += &link(
        "left2",
        1.2,
        [0.12, 0.0, 0.0],
        [0.0, 0.2, 0.0],
        [0.004, 0.012, 0.011],
    );
    s += &link(
        "left3",
        0.8,
        [0.1, 0.0, 0.01],
        [0.0; 3],
        [0.002, 0.006, 0.006],
    );
    s += &link(
        "right1",
        1.5,
        [0.0, -0.05, 0.0],
        [-0.1, 0.0, 0.0],
        [0.01, 0.008, 0.009],
    );
    s += &link(
        "right2",
        1.2,
        [0.12, 0.0, 0.0],
        [0.0, -0.2, 0.1],
        [0.004, 0.012, 0.011],
    );
    s += &link(
        "right3",
        0.6,
        [0.05, 0.0, 0.0],
        [0.0; 3],
        [0.001, 0.003, 0.003],
    );
    s += &bare_link("neck");
    s += &link(
        "head",
        2.0,
        [0.02, 0.0, 0.08],
        [0.0, 0.1, 0.0],
        [0.01, 0.012, 0.009],
    );
    s += &joint(
        "anchor", "fixed", "world", "pedestal", [0.0; 3], [0.0; 3], [0.0; 3], None,
    );
    s += &joint(
        "lift",
        "prismatic",
        "pedestal",
        "torso",
        [0.0, 0.0, 0.6],
        [0.0; 3],
        [0.0, 0.0, 1.0],
        Some((0.0, 0.4)),
    );
    s += &joint(
        "left_yaw",
        "revolute",
        "torso",
        "left1",
        [0.0, 0.2, 0.45],
        [0.2, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        Some((-1.5, 1.5)),
    );
    s += &joint(
        "left_pitch",
        "revolute",
        "left1",
        "left2",
        [0.0, 0.08, 0.0],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((-2.0, 2.0)),
    );
    s += &joint(
        "left_elbow",
        "revolute",
        "left2",
        "left3",
        [0.25, 0.0, 0.0],
        [0.0, 0.0, 0.3],
        [0.0, 1.0, 0.0],
        Some((-2.2, 2.2)),
    );
    s += &joint(
        "right_yaw",
        "revolute",
        "torso",
        "right1",
        [0.0, -0.2, 0.45],
        [-0.2, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        Some((-1.5, 1.5)),
    );
    s += &joint(
        "right_roll",
        "revolute",
        "right1",
        "right2",
        [0.0, -0.08, 0.0],
        [0.0; 3],
        [1.0, 0.0, 0.0],
        Some((-2.0, 2.0)),
    );
    s += &joint(
        "right_slide",
        "prismatic",
        "right2",
        "right3",
        [0.25, 0.0, 0.0],
        [0.0, 0.0, -0.3],
        [1.0, 0.0, 0.0],
        Some((-0.05, 0.1)),
    );
    s += &joint(
        "neck_mount",
        "fixed",
        "torso",
        "neck",
        [0.0, 0.0, 0.55],
        [0.0; 3],
        [0.0; 3],
        None,
    );
    s += &joint(
        "head_yaw",
        "revolute",
        "neck",
        "head",
        [0.0, 0.0, 0.05],
        [0.0, 0.0, 0.2],
        [0.0, 0.0, 1.0],
        Some((-1.0, 1.0)),
    );
    s += "</robot>\n";
    s
}

/// A leg hung from a hip decomposed into three revolute joints (yaw, roll, pitch) joined by
/// massless links, as humanoid descriptions write a ball joint, then a knee: 4 moving joints,
/// two of whose bodies have no mass (the mass below them turns with every hip joint).
pub fn massless_hip() -> String {
    let mut s = String::from("<robot name=\"massless_hip\">\n");
    s += &link("pelvis", 10.0, [0.0, 0.0, 0.1], [0.0; 3], [0.1, 0.1, 0.08]);
    s += &bare_link("hip_yaw_link");
    s += &bare_link("hip_roll_link");
    s += &link(
        "thigh",
        4.0,
        [0.01, 0.02, -0.2],
        [0.1, -0.05, 0.2],
        [0.05, 0.048, 0.008],
    );
    s += &link(
        "shin",
        2.5,
        [0.0, -0.01, -0.18],
        [0.0, 0.1, 0.0],
        [0.03, 0.028, 0.004],
    );
    s += &joint(
        "hip_yaw",
        "revolute",
        "pelvis",
        "hip_yaw_link",
        [0.0, 0.1, -0.05],
        [0.0; 3],
        [0.0, 0.0, 1.0],
        Some((-0.8, 0.8)),
    );
    s += &joint(
        "hip_roll",
        "revolute",
        "hip_yaw_link",
        "hip_roll_link",
        [0.0; 3],
        [0.0; 3],
        [1.0, 0.0, 0.0],
        Some((-0.5, 0.7)),
    );
    s += &joint(
        "hip_pitch",
        "revolute",
        "hip_roll_link",
        "thigh",
        [0.0; 3],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((-1.5, 0.6)),
    );
    s += &joint(
        "knee",
        "revolute",
        "thigh",
        "shin",
        [0.0, 0.0, -0.4],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((0.0, 2.2)),
    );
    s += "</robot>\n";
    s
}

/// A humanoid-sized tree of 31 joints in five branches, written by loops: a three-joint
/// waist, two seven-joint arms and a two-joint head on the chest, two six-joint legs on the
/// pelvis (the shape of iCub's or Talos's descriptions, without meshes). Axes cycle through
/// x, y and z, every link has the off-centre, rotated inertia of [`link`].
pub fn humanoid() -> String {
    let mut s = String::from("<robot name=\"humanoid\">\n");
    s += &bare_link("world");
    s += &link(
        "pelvis",
        10.0,
        [0.0, 0.0, 0.05],
        [0.0; 3],
        [0.1, 0.08, 0.06],
    );
    s += &joint(
        "pelvis_mount",
        "fixed",
        "world",
        "pelvis",
        [0.0, 0.0, 1.0],
        [0.0; 3],
        [0.0; 3],
        None,
    );
    let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // A branch of `count` joints from `root`, each link `length` along `direction`.
    let branch = |s: &mut String,
                  name: &str,
                  root: &str,
                  count: usize,
                  offset: [f64; 3],
                  length: [f64; 3],
                  mass: f64| {
        let mut parent = root.to_string();
        for k in 0..count {
            let child = format!("{name}_{k}");
            let scale = 1.0 - 0.08 * k as f64;
            let m = mass * scale;
            *s += &link(
                &child,
                m,
                [0.5 * length[0], 0.5 * length[1] + 0.01, 0.5 * length[2]],
                [0.1 * k as f64, -0.05, 0.02 * k as f64],
                [0.02 * m, 0.018 * m, 0.012 * m],
            );
            let xyz = if k == 0 { offset } else { length };
            *s += &joint(
                &format!("{name}_j{k}"),
                "revolute",
                &parent,
                &child,
                xyz,
                [0.0, 0.0, 0.05 * k as f64],
                axes[(k + name.len()) % 3],
                Some((-1.5, 1.5)),
            );
            parent = child;
        }
        parent
    };
    let chest = branch(
        &mut s,
        "waist",
        "pelvis",
        3,
        [0.0, 0.0, 0.1],
        [0.0, 0.0, 0.1],
        6.0,
    );
    branch(
        &mut s,
        "left_arm",
        &chest,
        7,
        [0.0, 0.2, 0.3],
        [0.0, 0.05, -0.12],
        1.5,
    );
    branch(
        &mut s,
        "right_arm",
        &chest,
        7,
        [0.0, -0.2, 0.3],
        [0.0, -0.05, -0.12],
        1.5,
    );
    branch(
        &mut s,
        "head",
        &chest,
        2,
        [0.0, 0.0, 0.4],
        [0.0, 0.0, 0.05],
        1.0,
    );
    branch(
        &mut s,
        "left_leg",
        "pelvis",
        6,
        [0.0, 0.1, -0.1],
        [0.0, 0.0, -0.16],
        3.0,
    );
    branch(
        &mut s,
        "right_leg",
        "pelvis",
        6,
        [0.0, -0.1, -0.1],
        [0.0, 0.0, -0.16],
        3.0,
    );
    s += "</robot>\n";
    s
}

/// A 3-joint arm with a two-finger gripper whose fingers are coupled (a Panda's hand): the
/// prismatic `finger_right` mimics `finger_left` (multiplier -1, offset 0.04 m), and a knuckle
/// turns with the left finger (10 rad/m) carrying a tip that turns back with the knuckle
/// (-0.5: a mimic of a mimic). Four coordinates: `j1`, `j2`, `j3`, `finger_left`.
pub fn mimic_gripper() -> String {
    let mut s = String::from("<robot name=\"mimic_gripper\">\n");
    s += &bare_link("base");
    s += &link("l1", 3.0, [0.0, 0.0, 0.1], [0.0; 3], [0.03, 0.03, 0.02]);
    s += &link("l2", 2.0, [0.02, 0.0, 0.15], [0.0; 3], [0.03, 0.025, 0.01]);
    s += &link(
        "hand",
        0.8,
        [0.0, 0.0, 0.04],
        [0.0; 3],
        [0.002, 0.002, 0.001],
    );
    s += &link("left", 0.1, [0.0, 0.0, 0.02], [0.0; 3], [4e-5, 4e-5, 2e-5]);
    s += &link("right", 0.1, [0.0, 0.0, 0.02], [0.0; 3], [4e-5, 4e-5, 2e-5]);
    s += &link(
        "knuckle",
        0.05,
        [0.0, 0.0, 0.01],
        [0.0; 3],
        [1e-5, 1e-5, 5e-6],
    );
    s += &link("tip", 0.03, [0.0, 0.0, 0.01], [0.0; 3], [5e-6, 5e-6, 3e-6]);
    s += &joint(
        "j1",
        "revolute",
        "base",
        "l1",
        [0.0, 0.0, 0.1],
        [0.0; 3],
        [0.0, 0.0, 1.0],
        Some((-2.5, 2.5)),
    );
    s += &joint(
        "j2",
        "revolute",
        "l1",
        "l2",
        [0.0, 0.0, 0.2],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((-1.5, 1.5)),
    );
    s += &joint(
        "j3",
        "revolute",
        "l2",
        "hand",
        [0.3, 0.0, 0.0],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((-2.0, 2.0)),
    );
    s += &joint(
        "finger_left",
        "prismatic",
        "hand",
        "left",
        [0.0, 0.0, 0.08],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((0.0, 0.04)),
    );
    let right = joint(
        "finger_right",
        "prismatic",
        "hand",
        "right",
        [0.0, 0.0, 0.08],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        Some((0.0, 0.04)),
    );
    s += &right.replace(
        "</joint>",
        r#"<mimic joint="finger_left" multiplier="-1" offset="0.04"/></joint>"#,
    );
    let knuckle = joint(
        "knuckle_joint",
        "revolute",
        "hand",
        "knuckle",
        [0.03, 0.0, 0.05],
        [0.0; 3],
        [1.0, 0.0, 0.0],
        Some((-1.0, 1.0)),
    );
    s += &knuckle.replace(
        "</joint>",
        r#"<mimic joint="finger_left" multiplier="10"/></joint>"#,
    );
    let tip = joint(
        "tip_joint",
        "revolute",
        "knuckle",
        "tip",
        [0.0, 0.0, 0.03],
        [0.0; 3],
        [1.0, 0.0, 0.0],
        Some((-1.0, 1.0)),
    );
    s += &tip.replace(
        "</joint>",
        r#"<mimic joint="knuckle_joint" multiplier="-0.5"/></joint>"#,
    );
    s += "</robot>\n";
    s
}
