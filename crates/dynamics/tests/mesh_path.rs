//! Mesh file resolution: package:// through every source ROS users rely on, file://, relative
//! paths, and the errors, on folders the tests write.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use dynamics::{MeshPathError, PackagePaths};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smc_arm_mesh_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn touch(path: &Path) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, b"solid x\nendsolid x\n").unwrap();
}

#[test]
fn package_uris_resolve_from_every_source() {
    let root = scratch("sources");
    // A description checked out as `checkout/` whose package.xml names it `arm_description`.
    let pkg = root.join("checkout");
    std::fs::create_dir_all(&pkg).unwrap();
    std::fs::write(
        pkg.join("package.xml"),
        b"<package><name>arm_description</name></package>",
    )
    .unwrap();
    touch(&pkg.join("meshes/base.stl"));
    let urdf_dir = pkg.join("urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    let none = PackagePaths::none();
    // Upward from the URDF, by package.xml.
    assert_eq!(
        none.resolve("package://arm_description/meshes/base.stl", &urdf_dir)
            .unwrap(),
        std::path::absolute(pkg.join("meshes/base.stl")).unwrap()
    );
    // Upward, by a sibling folder of that name.
    touch(&root.join("gripper/meshes/finger.stl"));
    assert!(
        none.resolve("package://gripper/meshes/finger.stl", &urdf_dir)
            .is_ok()
    );
    // ROS_PACKAGE_PATH-style search root, AMENT_PREFIX_PATH-style prefix, explicit.
    let elsewhere = scratch("elsewhere");
    touch(&elsewhere.join("ros_pkg/m.stl"));
    touch(&elsewhere.join("install/share/ament_pkg/m.stl"));
    touch(&elsewhere.join("mine/m.stl"));
    let paths = PackagePaths::none()
        .with_search_root(&elsewhere)
        .with_ament_prefix(elsewhere.join("install"))
        .with_package("explicit_pkg", elsewhere.join("mine"));
    for (uri, expected) in [
        ("package://ros_pkg/m.stl", elsewhere.join("ros_pkg/m.stl")),
        (
            "package://ament_pkg/m.stl",
            elsewhere.join("install/share/ament_pkg/m.stl"),
        ),
        ("package://explicit_pkg/m.stl", elsewhere.join("mine/m.stl")),
    ] {
        assert_eq!(
            paths.resolve(uri, Path::new("/")).unwrap(),
            expected,
            "{uri}"
        );
    }
    // file:// and relative paths.
    let file = elsewhere.join("mine/m.stl");
    assert_eq!(
        paths
            .resolve(&format!("file://{}", file.display()), Path::new("/"))
            .unwrap(),
        file
    );
    assert_eq!(
        paths.resolve("../meshes/base.stl", &urdf_dir).unwrap(),
        urdf_dir.join("../meshes/base.stl")
    );
}

#[test]
fn unresolvable_meshes_are_named_errors() {
    let root = scratch("errors");
    let paths = PackagePaths::none();
    let e = paths
        .resolve("package://no_such_pkg_xyz/a.stl", &root)
        .unwrap_err();
    assert!(
        matches!(&e, MeshPathError::UnknownPackage { package, .. } if package == "no_such_pkg_xyz")
    );
    assert!(
        e.to_string().contains("--package-path no_such_pkg_xyz=DIR"),
        "{e}"
    );
    let e = paths.resolve("meshes/missing.stl", &root).unwrap_err();
    assert!(
        matches!(&e, MeshPathError::Missing { path, .. } if path == &root.join("meshes/missing.stl")),
        "{e}"
    );
    let e = paths
        .resolve("http://example.org/a.stl", &root)
        .unwrap_err();
    assert!(matches!(e, MeshPathError::UnsupportedScheme { .. }));
}
