//! Triangle meshes read from OBJ and STL files for [`super::Obstacle::Mesh`], checked before
//! anything is built: a mesh with no triangles, a coordinate that is not a finite number, an
//! index past the vertices, or more triangles or a larger extent than [`super::bounds`] allows
//! is refused with the file named. Plain arrays come out; the simulation makes the collider.

use super::bounds;
use std::path::{Path, PathBuf};

/// A triangle mesh in metres (the file's coordinates times the scene's `scale`).
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside for files
    /// that follow the convention.
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh file is refused.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read mesh: {source}")]
    Io {
        /// The mesh file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The extension is neither `.obj` nor `.stl`.
    #[error("{file}: unknown mesh format (expected a .obj or .stl file)")]
    UnknownFormat {
        /// The mesh file.
        file: PathBuf,
    },
    /// The loader could not parse the file.
    #[error("{file}: not a valid {format} file: {message}")]
    Format {
        /// The mesh file.
        file: PathBuf,
        /// "OBJ" or "STL".
        format: &'static str,
        /// What the loader said.
        message: String,
    },
    /// No triangle with a non-zero area.
    #[error("{file}: the mesh has no triangles (of non-zero area)")]
    Empty {
        /// The mesh file.
        file: PathBuf,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file}: vertex {vertex} is not finite")]
    NonFinite {
        /// The mesh file.
        file: PathBuf,
        /// 0-based vertex index.
        vertex: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("{file}: triangle {triangle} refers to a vertex past the {vertices} there are")]
    BadIndex {
        /// The mesh file.
        file: PathBuf,
        /// 0-based triangle index.
        triangle: usize,
        /// How many vertices the file has.
        vertices: usize,
    },
    /// More triangles than [`bounds::MAX_MESH_TRIANGLES`].
    #[error("{file}: {triangles} triangles exceed the limit of {max}")]
    TooManyTriangles {
        /// The mesh file.
        file: PathBuf,
        /// How many the file has.
        triangles: usize,
        /// The limit.
        max: usize,
    },
    /// A scaled coordinate beyond [`bounds::MAX_COORDINATE`] or an extent beyond
    /// [`bounds::MAX_SIZE`].
    #[error("{file}: the mesh spans {extent} m after scaling, beyond the limit of {max} m")]
    TooLarge {
        /// The mesh file.
        file: PathBuf,
        /// The largest extent or coordinate found.
        extent: f32,
        /// The limit it exceeds.
        max: f32,
    },
}

/// Reads the mesh at `file` (OBJ or STL by extension, any case) and scales it by `scale`.
///
/// Triangles of zero area are dropped (they carry no surface); the others are kept as they
/// are. Quads and polygons in OBJ files are split into triangles.
///
/// # Errors
/// A [`MeshError`] naming the file: unreadable, unknown format, unparsable, empty, non-finite,
/// a bad index, too many triangles or too large.
pub fn load_mesh(file: &Path, scale: f32) -> Result<TriangleMesh, MeshError> {
    let extension = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (vertices, triangles) = match extension.as_deref() {
        Some("obj") => read_obj(file)?,
        Some("stl") => read_stl(file)?,
        _ => {
            return Err(MeshError::UnknownFormat {
                file: file.to_path_buf(),
            });
        }
    };
    check_mesh(file, vertices, triangles, scale)
}

/// Vertices and triangles as a file gives them, before any check.
type RawMesh = (Vec<[f32; 3]>, Vec<[usize; 3]>);

fn read_obj(file: &Path) -> Result<RawMesh, MeshError> {
    let text = std::fs::read(file).map_err(|source| MeshError::Io {
        file: file.to_path_buf(),
        source,
    })?;
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Materials do not matter to contact: any `mtllib` line is answered with no materials.
    let (models, _materials) = tobj::load_obj_buf(&mut text.as_slice(), &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| MeshError::Format {
        file: file.to_path_buf(),
        format: "OBJ",
        message: e.to_string(),
    })?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in models {
        let base = vertices.len();
        let mesh = model.mesh;
        vertices.extend(mesh.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        triangles.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|t| [0, 1, 2].map(|k| base + t[k] as usize)),
        );
    }
    Ok((vertices, triangles))
}

fn read_stl(file: &Path) -> Result<RawMesh, MeshError> {
    let mut reader = std::fs::File::open(file)
        .map(std::io::BufReader::new)
        .map_err(|source| MeshError::Io {
            file: file.to_path_buf(),
            source,
        })?;
    let mesh = stl_io::read_stl(&mut reader).map_err(|e| MeshError::Format {
        file: file.to_path_buf(),
        format: "STL",
        message: e.to_string(),
    })?;
    let vertices = mesh.vertices.iter().map(|v| v.0).collect();
    let triangles = mesh.faces.iter().map(|f| f.vertices).collect();
    Ok((vertices, triangles))
}

fn check_mesh(
    file: &Path,
    vertices: Vec<[f32; 3]>,
    triangles: Vec<[usize; 3]>,
    scale: f32,
) -> Result<TriangleMesh, MeshError> {
    let file_buf = || file.to_path_buf();
    if triangles.is_empty() {
        return Err(MeshError::Empty { file: file_buf() });
    }
    if triangles.len() > bounds::MAX_MESH_TRIANGLES {
        return Err(MeshError::TooManyTriangles {
            file: file_buf(),
            triangles: triangles.len(),
            max: bounds::MAX_MESH_TRIANGLES,
        });
    }
    if let Some(vertex) = vertices
        .iter()
        .position(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(MeshError::NonFinite {
            file: file_buf(),
            vertex,
        });
    }
    if let Some(triangle) = triangles
        .iter()
        .position(|t| t.iter().any(|&i| i >= vertices.len()))
    {
        return Err(MeshError::BadIndex {
            file: file_buf(),
            triangle,
            vertices: vertices.len(),
        });
    }
    let vertices: Vec<[f32; 3]> = vertices.iter().map(|v| v.map(|x| x * scale)).collect();
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for v in &vertices {
        for i in 0..3 {
            lo[i] = lo[i].min(v[i]);
            hi[i] = hi[i].max(v[i]);
        }
    }
    let far = lo.iter().chain(&hi).fold(0.0f32, |m, x| m.max(x.abs()));
    let extent = (0..3).fold(0.0f32, |m, i| m.max(hi[i] - lo[i]));
    for (value, max) in [(far, bounds::MAX_COORDINATE), (extent, bounds::MAX_SIZE)] {
        // An overflow to infinity counts as too large.
        if value.is_nan() || value > max {
            return Err(MeshError::TooLarge {
                file: file_buf(),
                extent: value,
                max,
            });
        }
    }
    let triangles: Vec<[u32; 3]> = triangles
        .into_iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| vertices[i]);
            let (u, w) = (sub(b, a), sub(c, a));
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            n.iter().any(|x| *x != 0.0)
        })
        .map(|t| t.map(|i| i as u32))
        .collect();
    if triangles.is_empty() {
        return Err(MeshError::Empty { file: file_buf() });
    }
    Ok(TriangleMesh {
        vertices,
        triangles,
    })
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rapier-dlo-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

    #[test]
    fn an_obj_quad_becomes_two_scaled_triangles() {
        let mesh = load_mesh(&write("quad.obj", QUAD), 0.5).unwrap();
        assert_eq!(mesh.triangles.len(), 2);
        assert_eq!(mesh.vertices[2], [0.5, 0.5, 0.0]);
    }

    #[test]
    fn an_ascii_stl_is_read() {
        let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                   vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let mesh = load_mesh(&write("tri.STL", stl), 1.0).unwrap();
        assert_eq!((mesh.vertices.len(), mesh.triangles.len()), (3, 1));
    }

    #[test]
    fn bad_meshes_are_refused_naming_the_file() {
        type Expected = fn(&MeshError) -> bool;
        let cases: [(&str, &str, Expected); 6] = [
            ("empty.obj", "", |e| matches!(e, MeshError::Empty { .. })),
            ("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", |e| {
                matches!(e, MeshError::Empty { .. })
            }),
            ("nan.obj", "v 0 0 NaN\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", |e| {
                matches!(e, MeshError::NonFinite { vertex: 0, .. })
            }),
            ("huge.obj", "v 0 0 0\nv 1e9 0 0\nv 0 1 0\nf 1 2 3\n", |e| {
                matches!(e, MeshError::TooLarge { .. })
            }),
            ("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", |e| {
                matches!(e, MeshError::Format { .. } | MeshError::BadIndex { .. })
            }),
            ("mesh.ply", QUAD, |e| {
                matches!(e, MeshError::UnknownFormat { .. })
            }),
        ];
        for (name, text, expected) in cases {
            let path = write(name, text);
            let err = load_mesh(&path, 1.0).unwrap_err();
            assert!(expected(&err), "{name}: {err}");
            assert!(err.to_string().contains(name), "{err}");
        }
        let missing = load_mesh(Path::new("no/such/mesh.stl"), 1.0).unwrap_err();
        assert!(matches!(missing, MeshError::Io { .. }), "{missing}");
    }
}
