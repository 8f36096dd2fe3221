//! Reading a URDF's mesh files: the one decoder that both the inertia from geometry and the
//! viewer use.
//!
//! A mesh file is read only when it is a regular file of at most [`MAX_MESH_BYTES`] (never a
//! device, FIFO or procfs file, which could block or never end), and decoded with `mesh-loader`
//! (STL, OBJ, Collada; Collada's `<unit>` applied, so positions are in metres when the file says
//! what its unit is) or the `gltf` crate (glTF 2.0, `.gltf` with its buffers in data URIs or in
//! files beside it, read by the same bounded reader, or `.glb`; the default scene's triangles
//! with every node's transform applied, in the file's metres and axes: a glTF's +Y up is not
//! turned, as the viewer's Rerun `Asset3D` does not turn it). A panic inside the decoder on a malformed file is caught and reported as
//! that file's error, and every face index is checked against the vertex count.

use std::path::{Path, PathBuf};

use crate::regular_file::{Refusal, read_regular};

/// The largest mesh file read, bytes: far above any robot description's meshes (the largest in
/// the public collections are tens of MB) and far below what could exhaust memory once decoded.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// Why a mesh file could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshFileError {
    /// The path names no regular file (a folder, device, FIFO, socket, or a file under /proc,
    /// /sys or /dev).
    #[error(
        "mesh {path}: not a regular file (expected a mesh file; devices, FIFOs and /proc, /sys, /dev are never read)"
    )]
    NotRegular {
        /// The resolved path.
        path: PathBuf,
    },
    /// Larger than [`MAX_MESH_BYTES`].
    #[error("mesh {path}: {size} bytes, expected at most {limit} bytes")]
    TooLarge {
        /// The resolved path.
        path: PathBuf,
        /// The file's size, bytes.
        size: u64,
        /// [`MAX_MESH_BYTES`].
        limit: u64,
    },
    /// The file could not be read.
    #[error("mesh {path}: cannot read it: {why}")]
    Read {
        /// The resolved path.
        path: PathBuf,
        /// The operating system's message.
        why: String,
    },
    /// Not a format the decoder reads.
    #[error(
        "mesh {path}: not a format that can be decoded here (expected STL, OBJ, Collada .dae or glTF .gltf/.glb)"
    )]
    Format {
        /// The resolved path.
        path: PathBuf,
    },
    /// The decoder refused the file, or its faces name vertices it does not have.
    #[error("mesh {path}: cannot decode it: {why}")]
    Decode {
        /// The resolved path.
        path: PathBuf,
        /// What the decoder or the check said.
        why: String,
    },
    /// The file decodes to no triangle.
    #[error("mesh {path}: holds no triangles")]
    Empty {
        /// The resolved path.
        path: PathBuf,
    },
}

/// One mesh file's triangles, every sub-mesh merged, in the file's frame and (for Collada) in
/// metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Triangles, indices into `positions` (each checked to be in range).
    pub indices: Vec<[u32; 3]>,
    /// Per-vertex normals, when the file gives one for every vertex.
    pub normals: Option<Vec<[f32; 3]>>,
    /// The first material's diffuse colour, when the file has one.
    pub color: Option<[f32; 4]>,
}

/// The bytes of the mesh file at `path`, checked as the module says.
pub fn read_mesh_bytes(path: &Path) -> Result<Vec<u8>, MeshFileError> {
    read_regular(path, MAX_MESH_BYTES).map_err(|refusal| match refusal {
        Refusal::NotRegular => MeshFileError::NotRegular {
            path: path.to_path_buf(),
        },
        Refusal::TooLarge(size) => MeshFileError::TooLarge {
            path: path.to_path_buf(),
            size,
            limit: MAX_MESH_BYTES,
        },
        Refusal::Io(e) => MeshFileError::Read {
            path: path.to_path_buf(),
            why: e.to_string(),
        },
    })
}

/// The file's extension, lower case.
fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Decodes `bytes`, the contents of the file at `path` (whose extension names the format),
/// into one triangle mesh.
pub fn decode_mesh(bytes: &[u8], path: &Path) -> Result<MeshData, MeshFileError> {
    let ext = extension(path);
    if matches!(ext.as_str(), "gltf" | "glb") {
        return decode_gltf(bytes, path);
    }
    if !matches!(ext.as_str(), "stl" | "obj" | "dae") {
        return Err(MeshFileError::Format {
            path: path.to_path_buf(),
        });
    }
    let decode_error = |why: String| MeshFileError::Decode {
        path: path.to_path_buf(),
        why,
    };
    // An OBJ's material library is not read: only its geometry is used here.
    let no_files = |p: &Path| -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("{} not read (only the mesh's own file is)", p.display()),
        ))
    };
    if ext == "dae"
        && let Some((depth, line)) =
            crate::xml_depth::too_deep(&String::from_utf8_lossy(bytes), COLLADA_MAX_DEPTH)
    {
        return Err(decode_error(format!(
            "its elements nest {depth} deep at line {line}, beyond {COLLADA_MAX_DEPTH} (a corrupt or hostile file: the XML parser would overflow its stack)"
        )));
    }
    if ext == "dae"
        && let Some((count, at)) = collada_count_beyond(bytes)
    {
        return Err(decode_error(format!(
            "a count=\"{count}\" (at byte {at}) is more elements than the file's {} bytes can write: a corrupt or hostile file (decoding it would reserve that much memory)",
            bytes.len()
        )));
    }
    let loader = mesh_loader::Loader::default().merge_meshes(true);
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match ext.as_str() {
        "stl" => loader.load_stl_from_slice(bytes, path),
        "obj" => loader.load_obj_from_slice_with_reader(bytes, path, no_files),
        _ => loader.load_collada_from_slice(bytes, path),
    }));
    let scene = match decoded {
        Ok(Ok(scene)) => scene,
        Ok(Err(e)) => return Err(decode_error(e.to_string())),
        Err(_) => {
            return Err(decode_error(
                "the decoder (mesh-loader) failed on malformed content".into(),
            ));
        }
    };
    let color = scene.materials.first().and_then(|m| m.color.diffuse);
    let Some(mesh) = scene.meshes.into_iter().next() else {
        return Err(MeshFileError::Empty {
            path: path.to_path_buf(),
        });
    };
    if mesh.faces.is_empty() {
        return Err(MeshFileError::Empty {
            path: path.to_path_buf(),
        });
    }
    let n = mesh.vertices.len();
    if let Some(&index) = mesh.faces.iter().flatten().find(|&&i| i as usize >= n) {
        return Err(decode_error(format!(
            "a face names vertex {index}, but the mesh has {n} vertices"
        )));
    }
    let normals = (mesh.normals.len() == n).then_some(mesh.normals);
    Ok(MeshData {
        positions: mesh.vertices,
        indices: mesh.faces,
        normals,
        color,
    })
}

/// The deepest element nesting a Collada file may have: node hierarchies of real robots'
/// meshes nest some tens deep, the recursive parser overflows a thread's stack at thousands.
const COLLADA_MAX_DEPTH: usize = 1024;

/// The first `count="N"` attribute of a Collada document that its bytes cannot hold, as (N,
/// its offset), or `None`. Every element a Collada count counts (an array's values, a
/// primitive's polygons, an accessor's entries) is written in the file as at least one
/// character and a separator, so N <= (bytes + 1) / 2 in any well-formed file; mesh-loader
/// reserves memory for N elements before reading them, so a larger N is refused before it.
fn collada_count_beyond(bytes: &[u8]) -> Option<(u64, usize)> {
    const KEY: &[u8] = b"count=\"";
    let limit = (bytes.len() as u64).div_ceil(2);
    let mut from = 0;
    while let Some(k) = bytes[from..].windows(KEY.len()).position(|w| w == KEY) {
        let start = from + k + KEY.len();
        let digits = bytes[start..]
            .iter()
            .take_while(|b| b.is_ascii_whitespace() || b.is_ascii_digit())
            .filter(|b| b.is_ascii_digit())
            .try_fold(0u64, |n, b| {
                n.checked_mul(10)?.checked_add(u64::from(b - b'0'))
            });
        match digits {
            Some(n) if n <= limit => {}
            // Beyond u64 or beyond the file: either way more than it holds.
            n => return Some((n.unwrap_or(u64::MAX), from + k)),
        }
        from = start;
    }
    None
}

/// Decodes a glTF 2.0 file (`.gltf` or `.glb`) at `path`: every triangle primitive of the
/// default scene (the first scene, or every mesh at the identity when there is none), placed by
/// its node's transform.
fn decode_gltf(bytes: &[u8], path: &Path) -> Result<MeshData, MeshFileError> {
    let decode_error = |why: String| MeshFileError::Decode {
        path: path.to_path_buf(),
        why,
    };
    // gltf-json's validation indexes the document's arrays with the indices it validates (an
    // accessor the file does not have panics): a panic is this file's error.
    let document = match std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes)) {
        Ok(parsed) => parsed.map_err(|e| decode_error(e.to_string()))?,
        Err(_) => {
            return Err(decode_error(
                "the decoder (gltf) failed on malformed content".into(),
            ));
        }
    };
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => document.blob.clone().ok_or_else(|| {
                decode_error("a buffer names the GLB's BIN chunk, which it does not have".into())
            })?,
            gltf::buffer::Source::Uri(uri) => buffer_from_uri(uri, path)?,
        };
        if data.len() < buffer.length() {
            return Err(decode_error(format!(
                "buffer {} holds {} bytes, its declared length is {}",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    let mut mesh = MeshData::default();
    let mut add = |node_mesh: gltf::Mesh,
                   world: nalgebra::Matrix4<f64>|
     -> Result<(), MeshFileError> {
        for primitive in node_mesh.primitives() {
            if primitive.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let Some(positions) = reader.read_positions() else {
                continue;
            };
            let base = mesh.positions.len();
            for p in positions {
                let v = world * nalgebra::Vector4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
                mesh.positions.push([v.x as f32, v.y as f32, v.z as f32]);
            }
            let count = mesh.positions.len() - base;
            let indices: Vec<u32> = match reader.read_indices() {
                Some(indices) => indices.into_u32().collect(),
                None => (0..count as u32).collect(),
            };
            if let Some(&index) = indices.iter().find(|&&i| i as usize >= count) {
                return Err(decode_error(format!(
                    "a triangle names vertex {index}, but its primitive has {count} vertices"
                )));
            }
            let base = base as u32;
            mesh.indices.extend(
                indices
                    .chunks_exact(3)
                    .map(|t| [base + t[0], base + t[1], base + t[2]]),
            );
        }
        Ok(())
    };
    let walked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(scene) => {
                let mut stack: Vec<(gltf::Node, nalgebra::Matrix4<f64>)> = scene
                    .nodes()
                    .map(|n| (n, nalgebra::Matrix4::identity()))
                    .collect();
                // glTF node hierarchies are trees (the validator refuses cycles); the walk
                // stops at a depth no real file reaches anyway.
                let mut visited = 0usize;
                while let Some((node, parent)) = stack.pop() {
                    visited += 1;
                    if visited > 1 << 20 {
                        return Err(decode_error("more than 2^20 nodes in its scene".into()));
                    }
                    let m = node.transform().matrix();
                    let local = nalgebra::Matrix4::from_fn(|r, c| m[c][r] as f64);
                    let world = parent * local;
                    if let Some(node_mesh) = node.mesh() {
                        add(node_mesh, world)?;
                    }
                    stack.extend(node.children().map(|c| (c, world)));
                }
                Ok(())
            }
            None => document
                .meshes()
                .try_for_each(|m| add(m, nalgebra::Matrix4::identity())),
        }
    }));
    match walked {
        Ok(result) => result?,
        Err(_) => {
            return Err(decode_error(
                "the decoder (gltf) failed on malformed content".into(),
            ));
        }
    }
    if mesh.indices.is_empty() {
        return Err(MeshFileError::Empty {
            path: path.to_path_buf(),
        });
    }
    mesh.color = document
        .materials()
        .next()
        .map(|m| m.pbr_metallic_roughness().base_color_factor());
    Ok(mesh)
}

/// A glTF buffer's bytes from its URI: a `data:` URI's base64 payload, or a file relative to
/// the glTF's folder (percent-escapes decoded), read as any mesh file is.
fn buffer_from_uri(uri: &str, gltf_path: &Path) -> Result<Vec<u8>, MeshFileError> {
    use base64::Engine as _;
    if let Some(rest) = uri.strip_prefix("data:") {
        let payload =
            rest.split_once(";base64,")
                .map(|(_, p)| p)
                .ok_or_else(|| MeshFileError::Decode {
                    path: gltf_path.to_path_buf(),
                    why: "a buffer's data URI is not base64 (expected data:...;base64,...)".into(),
                })?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| MeshFileError::Decode {
                path: gltf_path.to_path_buf(),
                why: format!("a buffer's data URI: {e}"),
            });
    }
    let mut name = Vec::with_capacity(uri.len());
    let raw = uri.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if raw[i] == b'%'
            && i + 2 < raw.len()
            && let (Some(h), Some(l)) = (hex(raw[i + 1]), hex(raw[i + 2]))
        {
            name.push((h * 16 + l) as u8);
            i += 3;
        } else {
            name.push(raw[i]);
            i += 1;
        }
    }
    let name = String::from_utf8_lossy(&name).into_owned();
    let dir = gltf_path.parent().unwrap_or(Path::new("."));
    read_mesh_bytes(&dir.join(name))
}

/// Reads and decodes the mesh file at `path`.
pub fn read_mesh(path: &Path) -> Result<MeshData, MeshFileError> {
    decode_mesh(&read_mesh_bytes(path)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        for path in ["/dev/zero", "/proc/self/status", "/tmp"] {
            let e = read_mesh_bytes(Path::new(path)).unwrap_err();
            assert!(matches!(e, MeshFileError::NotRegular { .. }), "{path}: {e}");
        }
        let e = read_mesh(Path::new("/no/such/mesh.stl")).unwrap_err();
        assert!(e.to_string().contains("/no/such/mesh.stl"), "{e}");
    }

    #[test]
    fn an_ascii_stl_decodes_and_a_broken_one_says_so() {
        let dir = std::env::temp_dir().join(format!("mesh_file_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("tri.stl");
        std::fs::write(
            &good,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let mesh = read_mesh(&good).unwrap();
        assert_eq!(mesh.indices.len(), 1);
        assert_eq!(mesh.positions.len(), 3);
        let bad = dir.join("bad.dae");
        std::fs::write(&bad, "<COLLADA><library_geometries>").unwrap();
        let e = read_mesh(&bad).unwrap_err();
        assert!(matches!(e, MeshFileError::Decode { .. }), "{e}");
        let other = dir.join("mesh.ply");
        std::fs::write(&other, "ply").unwrap();
        assert!(matches!(
            read_mesh(&other),
            Err(MeshFileError::Format { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A one-triangle Collada document; `positions` is the float_array's count attribute and
    /// `p` the triangle's indices.
    fn collada(positions: &str, p: &str) -> String {
        format!(
            r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="pos"><float_array id="pa" count="{positions}">0 0 0 1 0 0 0 1 0</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>{p}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##
        )
    }

    /// Collada from strangers: a count beyond what the file can hold (mesh-loader would reserve
    /// 4e9 elements, 16 GB) is refused before decoding, naming the count; an index beyond the
    /// vertices (mesh-loader panics on it) is a decode error; the well-formed file decodes.
    #[test]
    fn a_collada_count_beyond_the_file_or_a_bad_index_is_an_error_not_a_crash() {
        let path = Path::new("robot/meshes/link.dae");
        let good = decode_mesh(collada("9", "0 1 2").as_bytes(), path).unwrap();
        assert_eq!(good.indices, vec![[0, 1, 2]]);
        for count in ["4000000000", "99999999999999999999999"] {
            let e = decode_mesh(collada(count, "0 1 2").as_bytes(), path).unwrap_err();
            let text = e.to_string();
            assert!(
                matches!(e, MeshFileError::Decode { .. })
                    && text.contains("link.dae")
                    && text.contains("more elements than"),
                "{text}"
            );
        }
        let e = decode_mesh(collada("9", "0 1 7").as_bytes(), path).unwrap_err();
        assert!(matches!(e, MeshFileError::Decode { .. }), "{e}");
        // Elements nested 20 000 deep (a fuzz finding: the parser overflowed its stack and
        // aborted the process).
        let deep = collada("9", "0 1 2").replace(
            "<library_geometries>",
            &format!("{}<library_geometries>", "<extra>".repeat(20_000)),
        );
        let e = decode_mesh(deep.as_bytes(), path).unwrap_err();
        assert!(e.to_string().contains("nest"), "{e}");
    }

    /// A glTF whose primitive names an accessor it does not have (a fuzz finding: gltf-json's
    /// validation panicked indexing it) is a decode error.
    #[test]
    fn a_gltf_naming_a_missing_accessor_is_an_error_not_a_crash() {
        let text = r#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
        let e = decode_mesh(text.as_bytes(), Path::new("m.gltf")).unwrap_err();
        assert!(matches!(e, MeshFileError::Decode { .. }), "{e}");
    }
}
