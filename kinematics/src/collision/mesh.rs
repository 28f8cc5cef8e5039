//! Triangle meshes from OBJ files, and their decomposition into convex pieces.

use std::path::Path;

use parry3d::math::Point;
use parry3d::query::PointQuery;
use parry3d::shape::ConvexPolyhedron;
use parry3d::transformation::vhacd::{VHACD, VHACDParameters};

use crate::error::{KinematicsError, Result};

/// An indexed triangle mesh, as collision queries use it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions (m).
    pub vertices: Vec<Point<f64>>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// The mesh as Wavefront OBJ text (`v` and `f` lines, 1-based indices), readable by
    /// [`load_obj`] and any mesh viewer.
    pub fn to_obj(&self) -> String {
        use std::fmt::Write;
        let mut out = String::with_capacity(32 * (self.vertices.len() + self.triangles.len()));
        for v in &self.vertices {
            let _ = writeln!(out, "v {} {} {}", v.x, v.y, v.z);
        }
        for [a, b, c] in &self.triangles {
            let _ = writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1);
        }
        out
    }
}

/// Loads an OBJ file (every object in it, polygons fan-triangulated), scaled per axis.
///
/// Materials are ignored; a missing file, a parse error, an empty mesh or a non-finite
/// vertex is an error naming the file.
pub fn load_obj(path: &Path, scale: [f64; 3]) -> Result<TriangleMesh> {
    let bytes = std::fs::read(path).map_err(|e| KinematicsError::Mesh {
        file: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    parse_obj(&bytes, path, scale)
}

/// An OBJ file's `bytes` as a mesh, scaled per axis ([`load_obj`]); `path` names it in errors.
pub fn parse_obj(bytes: &[u8], path: &Path, scale: [f64; 3]) -> Result<TriangleMesh> {
    let fail = |reason: String| KinematicsError::Mesh {
        file: path.to_path_buf(),
        reason,
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let text = std::str::from_utf8(bytes).map_err(|e| fail(format!("not text: {e}")))?;
    let text = super::obj_text::positions_and_faces(text)
        .map_err(|(line, why)| fail(format!("line {line}: {why}")))?;
    let (models, _materials) =
        tobj::load_obj_buf(&mut std::io::Cursor::new(text.as_bytes()), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .map_err(|e| fail(e.to_string()))?;
    let mut mesh = TriangleMesh::default();
    for model in &models {
        let base = mesh.vertices.len() as u32;
        let positions = &model.mesh.positions;
        for p in positions.chunks_exact(3) {
            let v = Point::new(
                f64::from(p[0]) * scale[0],
                f64::from(p[1]) * scale[1],
                f64::from(p[2]) * scale[2],
            );
            if !v.iter().all(|c| c.is_finite()) {
                return Err(fail(format!(
                    "object {}: vertex {v:?} is not finite",
                    model.name
                )));
            }
            mesh.vertices.push(v);
        }
        let count = (positions.len() / 3) as u32;
        for t in model.mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i >= count) {
                return Err(fail(format!(
                    "object {}: face index out of range",
                    model.name
                )));
            }
            mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if mesh.triangles.is_empty() {
        return Err(fail("no triangles".into()));
    }
    Ok(mesh)
}

/// How finely meshes are split into convex pieces (V-HACD).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecompositionParams {
    /// Voxel resolution along the mesh's longest side.
    pub resolution: u32,
    /// Largest allowed concavity, relative to the mesh size.
    pub concavity: f64,
    /// Most convex pieces per mesh.
    pub max_pieces: u32,
}

impl Default for DecompositionParams {
    /// Resolution 32: about 0.5 s for the whole Panda on one core, 5–9 pieces per link.
    fn default() -> Self {
        Self {
            resolution: 32,
            concavity: 0.01,
            max_pieces: 12,
        }
    }
}

/// Splits a mesh into convex pieces that together enclose its whole surface.
///
/// V-HACD splits the voxelised mesh into nearly convex parts; each triangle of the mesh is
/// then given to the part nearest its centroid, and a piece is the convex hull of its
/// triangles' vertices. Every triangle lies inside one piece, so no vertex or face of the
/// mesh sticks out (V-HACD's own voxel hulls miss vertices by up to a voxel).
pub fn convex_decomposition(
    mesh: &TriangleMesh,
    params: &DecompositionParams,
) -> Vec<ConvexPolyhedron> {
    let vhacd_params = VHACDParameters {
        resolution: params.resolution,
        concavity: params.concavity,
        max_convex_hulls: params.max_pieces,
        ..Default::default()
    };
    let decomposition = VHACD::decompose(&vhacd_params, &mesh.vertices, &mesh.triangles, false);
    let parts: Vec<ConvexPolyhedron> = decomposition
        .compute_convex_hulls(4)
        .into_iter()
        .filter_map(|(points, _)| ConvexPolyhedron::from_convex_hull(&points))
        .collect();
    let mut groups: Vec<Vec<Point<f64>>> = vec![Vec::new(); parts.len().max(1)];
    for t in &mesh.triangles {
        let corners = t.map(|i| mesh.vertices[i as usize]);
        let centroid =
            Point::from((corners[0].coords + corners[1].coords + corners[2].coords) / 3.0);
        let nearest = parts
            .iter()
            .map(|p| p.distance_to_local_point(&centroid, true))
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        groups[nearest].extend(corners);
    }
    groups
        .iter_mut()
        .filter_map(|g| {
            dedup_points(g);
            ConvexPolyhedron::from_convex_hull(g)
        })
        .collect()
}

/// Removes exact duplicates (meshes repeat a vertex for every face that shares it).
fn dedup_points(points: &mut Vec<Point<f64>>) {
    points.sort_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    points.dedup();
}
