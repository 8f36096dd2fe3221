//! Where a URDF's mesh file is: `package://NAME/...` resolved the way ROS users expect,
//! `file://` URIs, and paths relative to the URDF's folder.
//!
//! `package://NAME/rest` is looked up, in order, in: the packages given explicitly
//! ([`PackagePaths::with_package`], the `--package-path NAME=DIR` option); every entry E of
//! `ROS_PACKAGE_PATH` (E/NAME, or E itself when it is named NAME or its `package.xml` says
//! `<name>NAME</name>`); every prefix P of `AMENT_PREFIX_PATH` (P/share/NAME); and every folder
//! from the URDF's upward (a folder named NAME, one whose `package.xml` names NAME, or one with
//! a NAME sub-folder), which finds the meshes of a description checked out anywhere.

use std::path::{Path, PathBuf};

/// Why a mesh file could not be found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshPathError {
    /// No folder found for a `package://` name.
    #[error(
        "mesh `{uri}`: package `{package}` not found (looked in --package-path, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH/share and the folders above the URDF; give it with --package-path {package}=DIR)"
    )]
    UnknownPackage {
        /// The URI as the URDF writes it.
        uri: String,
        /// The package name.
        package: String,
    },
    /// The path resolved, but no file is there.
    #[error("mesh `{uri}`: no file at {path}")]
    Missing {
        /// The URI as the URDF writes it.
        uri: String,
        /// Where it was looked for.
        path: PathBuf,
    },
    /// A URI scheme other than `package://` and `file://`.
    #[error("mesh `{uri}`: unsupported URI scheme (expected package://, file:// or a path)")]
    UnsupportedScheme {
        /// The URI as the URDF writes it.
        uri: String,
    },
}

/// Where packages are: explicit ones first, then the ROS environment variables.
#[derive(Clone, Debug, Default)]
pub struct PackagePaths {
    explicit: Vec<(String, PathBuf)>,
    ros_package_path: Vec<PathBuf>,
    ament_prefix_path: Vec<PathBuf>,
}

fn split_path_list(value: Option<std::ffi::OsString>) -> Vec<PathBuf> {
    value
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

/// The `<name>` a `package.xml` in `dir` declares, if there is one.
fn package_xml_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = start + text[start..].find("</name>")?;
    Some(text[start..end].trim().to_string())
}

fn names_package(dir: &Path, package: &str) -> bool {
    dir.file_name().is_some_and(|n| n == package)
        || package_xml_name(dir).as_deref() == Some(package)
}

impl PackagePaths {
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` from the environment, no explicit package.
    pub fn from_env() -> Self {
        Self {
            explicit: Vec::new(),
            ros_package_path: split_path_list(std::env::var_os("ROS_PACKAGE_PATH")),
            ament_prefix_path: split_path_list(std::env::var_os("AMENT_PREFIX_PATH")),
        }
    }

    /// No package anywhere but the folders above the URDF (for tests and sealed setups).
    pub fn none() -> Self {
        Self::default()
    }

    /// Adds package `name` at `dir`, looked at before anything else.
    pub fn with_package(mut self, name: impl Into<String>, dir: impl Into<PathBuf>) -> Self {
        self.explicit.push((name.into(), dir.into()));
        self
    }

    /// [`PackagePaths::with_package`] for each `(name, dir)`, in order (earlier ones first).
    pub fn with_packages<'a>(
        self,
        packages: impl IntoIterator<Item = &'a (String, PathBuf)>,
    ) -> Self {
        packages.into_iter().fold(self, |paths, (name, dir)| {
            paths.with_package(name.clone(), dir.clone())
        })
    }

    /// Adds `dir` as one more entry of `ROS_PACKAGE_PATH` (after the environment's).
    pub fn with_search_root(mut self, dir: impl Into<PathBuf>) -> Self {
        self.ros_package_path.push(dir.into());
        self
    }

    /// Adds `prefix` as one more entry of `AMENT_PREFIX_PATH` (packages in `prefix/share`).
    pub fn with_ament_prefix(mut self, prefix: impl Into<PathBuf>) -> Self {
        self.ament_prefix_path.push(prefix.into());
        self
    }

    /// The folder of package `package`, for a URDF in `urdf_dir`.
    pub fn package_dir(&self, package: &str, urdf_dir: &Path) -> Option<PathBuf> {
        if let Some((_, dir)) = self.explicit.iter().find(|(n, _)| n == package) {
            return Some(dir.clone());
        }
        for entry in &self.ros_package_path {
            let sub = entry.join(package);
            if sub.is_dir() {
                return Some(sub);
            }
            if names_package(entry, package) {
                return Some(entry.clone());
            }
        }
        for prefix in &self.ament_prefix_path {
            let share = prefix.join("share").join(package);
            if share.is_dir() {
                return Some(share);
            }
        }
        let start = std::path::absolute(urdf_dir).unwrap_or_else(|_| urdf_dir.to_path_buf());
        for dir in start.ancestors() {
            if names_package(dir, package) {
                return Some(dir.to_path_buf());
            }
            let sub = dir.join(package);
            if sub.is_dir() {
                return Some(sub);
            }
        }
        None
    }

    /// The file a URDF in `urdf_dir` means by `uri`; an error when it is not there.
    pub fn resolve(&self, uri: &str, urdf_dir: &Path) -> Result<PathBuf, MeshPathError> {
        let path = if let Some(rest) = uri.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            let dir = self.package_dir(package, urdf_dir).ok_or_else(|| {
                MeshPathError::UnknownPackage {
                    uri: uri.to_string(),
                    package: package.to_string(),
                }
            })?;
            dir.join(inner)
        } else if let Some(rest) = uri.strip_prefix("file://") {
            PathBuf::from(rest)
        } else if uri.contains("://") {
            return Err(MeshPathError::UnsupportedScheme {
                uri: uri.to_string(),
            });
        } else {
            urdf_dir.join(uri)
        };
        if path.is_file() {
            Ok(path)
        } else {
            Err(MeshPathError::Missing {
                uri: uri.to_string(),
                path,
            })
        }
    }
}
