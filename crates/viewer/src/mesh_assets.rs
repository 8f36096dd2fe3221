//! The URDF's visual meshes for Rerun: each file resolved (`package://`, `file://`, relative)
//! and read once, however many arms and ghosts draw it. STL, OBJ and glTF/GLB go to Rerun as
//! they are (an `Asset3D`, which Rerun decodes); Collada (`.dae`), which Rerun does not read, is
//! decoded by [`dynamics::mesh_file`] (the decoder the inertia from geometry uses) into one
//! triangle mesh with normals (a `Mesh3D`), in metres, the file's axes kept. Files are read as
//! [`dynamics::mesh_file`] allows: regular files of bounded size only. A file that cannot be found, read or
//! decoded is one warning, and its link is drawn as a placeholder instead.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use dynamics::PackagePaths;

/// A mesh file as Rerun takes it, shared by every entity that draws it.
#[derive(Clone)]
pub(crate) enum MeshFile {
    /// The file's bytes, which Rerun decodes, and their media type.
    Asset {
        bytes: Arc<Vec<u8>>,
        media_type: &'static str,
    },
    /// A decoded triangle mesh.
    Triangles(Arc<Triangles>),
}

/// One triangle mesh: vertices, faces, normals (per vertex, when the file has them) and the
/// file's diffuse colour.
pub(crate) struct Triangles {
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) indices: Vec<[u32; 3]>,
    pub(crate) normals: Option<Vec<[f32; 3]>>,
    pub(crate) color: Option<[f32; 4]>,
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
        let bytes = dynamics::mesh_file::read_mesh_bytes(&path)
            .map_err(|e| format!("mesh `{uri}`: {e}"))?;
        // A vertex that is NaN or infinite would blank or stretch the whole view: such a mesh
        // is not drawn. Checked on our own decoding of the file (the formats Rerun decodes
        // itself too, where ours reads them).
        let decoded = dynamics::mesh_file::decode_mesh(&bytes, &path);
        if let Ok(mesh) = &decoded
            && let Some(k) = mesh
                .positions
                .iter()
                .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(format!(
                "mesh `{uri}`: {} has a vertex that is not finite (vertex {k}: {:?}): not drawn",
                path.display(),
                mesh.positions[k]
            ));
        }
        if let Some(media_type) = media_type(&path) {
            return Ok(MeshFile::Asset {
                bytes: Arc::new(bytes),
                media_type,
            });
        }
        let is_collada = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("dae"));
        if !is_collada {
            return Err(format!(
                "mesh `{uri}`: {} is not a format the viewer draws (STL, OBJ, glTF, GLB, Collada)",
                path.display()
            ));
        }
        let mesh = decoded.map_err(|e| format!("mesh `{uri}`: {e}"))?;
        Ok(MeshFile::Triangles(Arc::new(Triangles {
            positions: mesh.positions,
            indices: mesh.indices,
            normals: mesh.normals,
            color: mesh.color,
        })))
    }

    /// The warnings so far, one per file.
    pub(crate) fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
}
