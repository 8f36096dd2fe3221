//! The URDF's visual meshes for Rerun: each file resolved (`package://`, `file://`, relative)
//! and read once, however many arms and ghosts draw it, and logged as an `Asset3D` that Rerun
//! decodes (STL, OBJ, glTF/GLB). A file that cannot be found, read or decoded is one warning,
//! and its link is drawn as a placeholder instead.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use dynamics::PackagePaths;

/// A mesh file's bytes and Rerun media type, shared by every entity that draws it.
#[derive(Clone)]
pub(crate) struct MeshFile {
    pub(crate) bytes: Arc<Vec<u8>>,
    pub(crate) media_type: &'static str,
}

/// Resolves and reads mesh files once each.
pub(crate) struct MeshAssets {
    packages: PackagePaths,
    urdf_dir: PathBuf,
    files: HashMap<String, Option<MeshFile>>,
    warnings: Vec<String>,
}

/// The media type Rerun decodes a file as, from its extension.
fn media_type(path: &Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "stl" => Some("model/stl"),
        "obj" => Some("model/obj"),
        "glb" => Some("model/gltf-binary"),
        "gltf" => Some("model/gltf+json"),
        _ => None,
    }
}

impl MeshAssets {
    /// For a URDF in `urdf_dir`, with `packages` to resolve `package://` URIs.
    pub(crate) fn new(packages: PackagePaths, urdf_dir: &Path) -> Self {
        Self {
            packages,
            urdf_dir: urdf_dir.to_path_buf(),
            files: HashMap::new(),
            warnings: Vec::new(),
        }
    }

    /// The file behind `uri`, read on first use; `None` (and one warning) when it cannot be
    /// drawn.
    pub(crate) fn get(&mut self, uri: &str, link: &str) -> Option<MeshFile> {
        if let Some(known) = self.files.get(uri) {
            return known.clone();
        }
        let loaded = match self.load(uri) {
            Ok(file) => Some(file),
            Err(why) => {
                self.warnings.push(format!(
                    "{why}; link `{link}` (and any other that uses it) drawn as a placeholder"
                ));
                None
            }
        };
        self.files.insert(uri.to_string(), loaded.clone());
        loaded
    }

    fn load(&self, uri: &str) -> Result<MeshFile, String> {
        let path = self
            .packages
            .resolve(uri, &self.urdf_dir)
            .map_err(|e| e.to_string())?;
        let media_type = media_type(&path).ok_or_else(|| {
            format!(
                "{} is not a format Rerun draws (STL, OBJ, glTF, GLB)",
                path.display()
            )
        })?;
        let bytes =
            std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Ok(MeshFile {
            bytes: Arc::new(bytes),
            media_type,
        })
    }

    /// The warnings so far, one per file.
    pub(crate) fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
}
