//! The object library: the paper's categories as procedural meshes with seeded random sizes
//! that the Franka Hand can grasp somewhere (≤ 8 cm across), and users' own OBJ meshes.

pub mod procedural;

use std::path::{Path, PathBuf};

use kinematics::collision::mesh::{
    DecompositionParams, TriangleMesh, convex_decomposition, load_obj,
};
use nalgebra::{Point3, Vector3};
use parry3d::shape::ConvexPolyhedron;
use rand::Rng;
use serde::{Deserialize, Serialize};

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
    /// A user's OBJ mesh, relative to the scene file's folder, scaled uniformly.
    Obj {
        /// Path of the OBJ file.
        path: PathBuf,
        /// Uniform scale applied to the file's coordinates.
        scale: f64,
    },
}

/// The procedural categories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Boxes.
    Box,
    /// Cylinders (cans).
    Cylinder,
    /// Bottles.
    Bottle,
    /// Bowls.
    Bowl,
    /// Mugs with handles.
    Mug,
}

impl Category {
    /// Every category.
    pub const ALL: [Category; 5] = [
        Category::Box,
        Category::Cylinder,
        Category::Bottle,
        Category::Bowl,
        Category::Mug,
    ];

    /// A seeded random object of this category, graspable somewhere by the Franka Hand.
    pub fn sample(self, rng: &mut impl Rng) -> MeshSpec {
        let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
        match self {
            Category::Box => MeshSpec::Box {
                size: [u(0.03, 0.075), u(0.03, 0.075), u(0.03, 0.14)],
            },
            Category::Cylinder => MeshSpec::Cylinder {
                radius: u(0.02, 0.037),
                height: u(0.05, 0.14),
            },
            Category::Bottle => {
                let radius = u(0.025, 0.037);
                MeshSpec::Bottle {
                    radius,
                    height: u(0.12, 0.22),
                    neck_radius: u(0.009, 0.015),
                    neck_height: u(0.025, 0.045),
                }
            }
            Category::Bowl => MeshSpec::Bowl {
                radius: u(0.05, 0.075),
                height: u(0.04, 0.065),
                thickness: u(0.004, 0.008),
            },
            Category::Mug => MeshSpec::Mug {
                radius: u(0.035, 0.045),
                height: u(0.08, 0.11),
                thickness: u(0.004, 0.007),
            },
        }
    }
}

impl MeshSpec {
    /// The shape's kind as scene files name it: `box`, `cylinder`, `bottle`, `bowl`, `mug`
    /// or `obj`.
    pub fn kind(&self) -> &'static str {
        match self {
            MeshSpec::Box { .. } => "box",
            MeshSpec::Cylinder { .. } => "cylinder",
            MeshSpec::Bottle { .. } => "bottle",
            MeshSpec::Bowl { .. } => "bowl",
            MeshSpec::Mug { .. } => "mug",
            MeshSpec::Obj { .. } => "obj",
        }
    }

    /// Checks the dimensions; the error is `(field, reason)` relative to the spec.
    pub fn validate(&self, base: &Path) -> std::result::Result<(), (String, String)> {
        let positive = |name: &str, v: f64| -> std::result::Result<(), (String, String)> {
            if v.is_finite() && v > 0.0 && v <= 1.0 {
                Ok(())
            } else {
                Err((
                    name.to_string(),
                    format!("{v} must be a finite length in (0, 1] m"),
                ))
            }
        };
        match self {
            MeshSpec::Box { size } => {
                for (k, v) in size.iter().enumerate() {
                    positive(&format!("box.size[{k}]"), *v)?;
                }
            }
            MeshSpec::Cylinder { radius, height } => {
                positive("cylinder.radius", *radius)?;
                positive("cylinder.height", *height)?;
            }
            MeshSpec::Bottle {
                radius,
                height,
                neck_radius,
                neck_height,
            } => {
                positive("bottle.radius", *radius)?;
                positive("bottle.height", *height)?;
                positive("bottle.neck_radius", *neck_radius)?;
                positive("bottle.neck_height", *neck_height)?;
                if neck_radius >= radius {
                    return Err((
                        "bottle.neck_radius".into(),
                        "must be smaller than the radius".into(),
                    ));
                }
                if *neck_height + 0.01 >= *height {
                    return Err((
                        "bottle.neck_height".into(),
                        "leaves no room for the body".into(),
                    ));
                }
            }
            MeshSpec::Bowl {
                radius,
                height,
                thickness,
            }
            | MeshSpec::Mug {
                radius,
                height,
                thickness,
            } => {
                let kind = self.kind();
                positive(&format!("{kind}.radius"), *radius)?;
                positive(&format!("{kind}.height"), *height)?;
                positive(&format!("{kind}.thickness"), *thickness)?;
                if *thickness * 3.0 >= radius.min(*height) {
                    return Err((
                        format!("{kind}.thickness"),
                        "is too thick for the size".into(),
                    ));
                }
            }
            MeshSpec::Obj { path, scale } => {
                if !(scale.is_finite() && *scale > 0.0 && *scale <= 1000.0) {
                    return Err(("obj.scale".into(), format!("{scale} must lie in (0, 1000]")));
                }
                let full = base.join(path);
                if !full.is_file() {
                    return Err((
                        "obj.path".into(),
                        format!("{} does not exist", full.display()),
                    ));
                }
            }
        }
        Ok(())
    }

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
            MeshSpec::Box { .. } | MeshSpec::Obj { .. } => None,
        }
    }

    /// The object's closed triangle mesh in its own frame (procedural ones stand on z = 0).
    pub fn mesh(&self, base: &Path) -> Result<TriangleMesh> {
        use procedural::*;
        Ok(match *self {
            MeshSpec::Box { size } => box_mesh(size[0], size[1], size[2]),
            MeshSpec::Obj { ref path, scale } => {
                let full = base.join(path);
                load_obj(&full, [scale; 3]).map_err(|e| SimError::Object {
                    reason: e.to_string(),
                })?
            }
            _ => self
                .profile()
                .expect("solids of revolution have a profile")
                .mesh(),
        })
    }

    /// The object as convex pieces in its own frame, for the physics: exact for the
    /// procedural shapes (a box is one piece, a solid of revolution one per convex region of
    /// its profile — walls split into wedges — and a handle one per segment), so the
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_shape_kind_is_the_tag_scene_files_give_it() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut specs: Vec<MeshSpec> = Category::ALL.iter().map(|c| c.sample(&mut rng)).collect();
        specs.push(MeshSpec::Obj {
            path: "cup.obj".into(),
            scale: 1.0,
        });
        for spec in specs {
            let value = serde_json::to_value(&spec).unwrap();
            let tags: Vec<&String> = value.as_object().unwrap().keys().collect();
            assert_eq!(tags, vec![spec.kind()], "{spec:?}");
        }
    }
}
