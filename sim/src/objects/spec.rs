//! A shape as scene files give it: a procedural primitive with its dimensions, or an OBJ
//! file, and the meshes and convex pieces it makes.

use std::path::{Path, PathBuf};

use kinematics::collision::mesh::{
    DecompositionParams, TriangleMesh, convex_decomposition, load_obj,
};
use nalgebra::{Point3, Vector3};
use parry3d::shape::ConvexPolyhedron;
use serde::{Deserialize, Serialize};

use super::{procedural, shapes};
use crate::error::{Result, SimError};

/// The shape of an object: a procedural primitive or an OBJ file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MeshSpec {
    /// A box standing on its bottom face: full sizes along x, y, z (m).
    Box {
        /// Edge lengths (m).
        size: [f64; 3],
    },
    /// An upright solid cylinder.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
    /// A bottle: a cylindrical body, a conical shoulder and a neck.
    Bottle {
        /// Body radius (m).
        radius: f64,
        /// Total height (m).
        height: f64,
        /// Neck radius (m).
        neck_radius: f64,
        /// Neck length (m).
        neck_height: f64,
    },
    /// An open bowl with walls of the given thickness.
    Bowl {
        /// Rim radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
        /// Wall thickness (m).
        thickness: f64,
    },
    /// An open cylindrical mug with a handle on its +x side.
    Mug {
        /// Outer radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
        /// Wall thickness (m).
        thickness: f64,
    },
    /// A superquadric centred on its frame: semi-axes, and exponents [ε1, ε2] (latitude,
    /// longitude) in [0.1, 2] — a box with rounded edges near 0.1, an ellipsoid at 1, a
    /// diamond at 2 (convex throughout).
    Superquadric {
        /// Semi-axes along x, y, z (m).
        axes: [f64; 3],
        /// Shape exponents [ε1, ε2].
        exponents: [f64; 2],
    },
    /// A smooth blob centred on its frame: a sphere raised and lowered by bumps, stretched
    /// per axis.
    Blob {
        /// Radius of the sphere before bumps and stretch (m).
        radius: f64,
        /// Stretch along x, y, z.
        stretch: [f64; 3],
        /// The bumps.
        bumps: Vec<shapes::Bump>,
    },
    /// The convex hull of points (object frame, m).
    Polytope {
        /// The points.
        points: Vec<[f64; 3]>,
    },
    /// Convex primitives fused into one object.
    Union {
        /// The parts.
        parts: Vec<shapes::Part>,
    },
    /// Convex polygons (x, y; counter-clockwise, meeting edge to edge) extruded from z = 0.
    Extrusion {
        /// The polygons that tile the outline (m).
        parts: Vec<Vec<[f64; 2]>>,
        /// Height (m).
        height: f64,
    },
    /// A torus lying on z = 0 around the z axis.
    Torus {
        /// Radius of the tube's centre line (m).
        ring: f64,
        /// Radius of the tube (m).
        tube: f64,
    },
    /// A user's OBJ mesh, relative to the scene file's folder, scaled uniformly.
    Obj {
        /// Path of the OBJ file.
        path: PathBuf,
        /// Uniform scale applied to the file's coordinates.
        scale: f64,
    },
}

impl MeshSpec {
    /// A solid of revolution's profile, with a mug's handle; None for the others.
    fn profile(&self) -> Option<procedural::Profile> {
        use procedural::{Handle, Profile};
        // A hollow solid: its bottom and its wall, bottom radius `b` and wall thickness `t`.
        let hollow = |b: f64, radius: f64, height: f64, t: f64, handle| Profile {
            outline: vec![
                (0.0, 0.0),
                (b, 0.0),
                (radius, height),
                (radius - t, height),
                (b - t, t),
                (0.0, t),
            ],
            parts: vec![
                vec![(0.0, 0.0), (b, 0.0), (b - t, t), (0.0, t)],
                vec![(b, 0.0), (radius, height), (radius - t, height), (b - t, t)],
            ],
            handle,
        };
        match *self {
            MeshSpec::Cylinder { radius, height } => {
                let outline = vec![(0.0, 0.0), (radius, 0.0), (radius, height), (0.0, height)];
                Some(Profile {
                    parts: vec![outline.clone()],
                    outline,
                    handle: None,
                })
            }
            MeshSpec::Bottle {
                radius,
                height,
                neck_radius,
                neck_height,
            } => {
                let shoulder = (radius - neck_radius).max(0.005);
                let body = (height - neck_height - shoulder).max(0.01);
                let neck = body + shoulder;
                Some(Profile {
                    outline: vec![
                        (0.0, 0.0),
                        (radius, 0.0),
                        (radius, body),
                        (neck_radius, neck),
                        (neck_radius, height),
                        (0.0, height),
                    ],
                    parts: vec![
                        vec![
                            (0.0, 0.0),
                            (radius, 0.0),
                            (radius, body),
                            (neck_radius, neck),
                            (0.0, neck),
                        ],
                        vec![
                            (0.0, neck),
                            (neck_radius, neck),
                            (neck_radius, height),
                            (0.0, height),
                        ],
                    ],
                    handle: None,
                })
            }
            MeshSpec::Bowl {
                radius,
                height,
                thickness,
            } => Some(hollow(0.55 * radius, radius, height, thickness, None)),
            MeshSpec::Mug {
                radius,
                height,
                thickness,
            } => {
                let tube = 0.006;
                let handle = Handle {
                    centre: Vector3::new(radius - tube, 0.0, 0.5 * height),
                    ring: 0.3 * height,
                    tube,
                };
                Some(hollow(radius, radius, height, thickness, Some(handle)))
            }
            MeshSpec::Torus { ring, tube } => Some(shapes::torus(ring, tube)),
            _ => None,
        }
    }

    /// The object's closed triangle mesh in its own frame (outward-facing; the parts of a
    /// union overlap where they fuse).
    pub fn mesh(&self, base: &Path) -> Result<TriangleMesh> {
        use procedural::*;
        Ok(match self {
            MeshSpec::Box { size } => box_mesh(size[0], size[1], size[2]),
            MeshSpec::Obj { path, scale } => {
                let full = base.join(path);
                load_obj(&full, [*scale; 3]).map_err(|e| SimError::Object {
                    reason: e.to_string(),
                })?
            }
            MeshSpec::Superquadric { .. } | MeshSpec::Polytope { .. } => {
                let points = self.hull_points().expect("convex shapes have hull points");
                shapes::hull_mesh(&points).ok_or_else(|| self.flat())?
            }
            MeshSpec::Blob { .. } | MeshSpec::Union { .. } | MeshSpec::Extrusion { .. } => {
                self.built()?.0
            }
            _ => self
                .profile()
                .expect("solids of revolution have a profile")
                .mesh(),
        })
    }

    /// The mesh and the convex pieces' points of a blob, a union or an extrusion, which
    /// build both at once.
    fn built(&self) -> Result<(TriangleMesh, Vec<Vec<Point3<f64>>>)> {
        match self {
            MeshSpec::Blob {
                radius,
                stretch,
                bumps,
            } => Ok(shapes::blob(*radius, *stretch, bumps)),
            MeshSpec::Union { parts } => shapes::union(parts).ok_or_else(|| self.flat()),
            MeshSpec::Extrusion { parts, height } => Ok(shapes::extrusion(parts, *height)),
            _ => unreachable!("only blobs, unions and extrusions are built"),
        }
    }

    /// The points a convex shape is the hull of; None for the others.
    fn hull_points(&self) -> Option<Vec<Point3<f64>>> {
        match self {
            MeshSpec::Superquadric { axes, exponents } => {
                Some(shapes::superquadric_points(*axes, *exponents))
            }
            MeshSpec::Polytope { points } => {
                Some(points.iter().map(|p| Point3::from(*p)).collect())
            }
            _ => None,
        }
    }

    /// The error of a shape that spans no volume.
    fn flat(&self) -> SimError {
        SimError::Object {
            reason: format!("{} spans no volume", self.kind()),
        }
    }

    /// The object as convex pieces in its own frame, for the physics: exact for the
    /// procedural shapes (a box, a superquadric or a polytope is one piece, a solid of
    /// revolution one per convex region of its profile — walls split into wedges — and a
    /// handle one per segment, a union one per part, an extrusion one prism per polygon; a
    /// blob one per patch of its surface, with the patch's shallow dents filled), so the
    /// physics' object is the rendered one; an OBJ mesh is decomposed with V-HACD
    /// (enclosing its surface, so concave parts can come out filled).
    pub fn convex_pieces(&self, base: &Path) -> Result<Vec<ConvexPolyhedron>> {
        let point_sets: Vec<Vec<Point3<f64>>> = match self {
            MeshSpec::Obj { .. } => {
                return Ok(convex_decomposition(
                    &self.mesh(base)?,
                    &DecompositionParams::default(),
                ));
            }
            MeshSpec::Box { .. } => vec![self.mesh(base)?.vertices],
            MeshSpec::Superquadric { .. } | MeshSpec::Polytope { .. } => {
                vec![self.hull_points().expect("convex shapes have hull points")]
            }
            MeshSpec::Blob { .. } | MeshSpec::Union { .. } | MeshSpec::Extrusion { .. } => {
                self.built()?.1
            }
            _ => self
                .profile()
                .expect("solids of revolution have a profile")
                .pieces(),
        };
        point_sets
            .iter()
            .map(|points| {
                ConvexPolyhedron::from_convex_hull(points).ok_or_else(|| SimError::Object {
                    reason: format!("{self:?} has a flat convex piece"),
                })
            })
            .collect()
    }
}
