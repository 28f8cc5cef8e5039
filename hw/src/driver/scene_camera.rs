//! A wrist camera on a scene file, for a driver without a world of its own (the mock driver):
//! frames of the scene's objects rendered from where the measured arm holds the camera. The
//! objects stay where the file puts them, except the one the fingers close on: it rides in
//! the hand from the grasp, and once let go off the table (in the drop zone) it is gone, so
//! that a pick in the loop ends as on the robot — Verify sees the object gone. No physics:
//! an object let go over the table stays where the hand left it.

use kinematics::frames::{CameraMount, grasp_from_hand};
use kinematics::{JointVector, PandaModel};
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use sim::Scene;
use sim::scene::Table;

use super::camera::CameraWorker;
use super::wrist_camera::CameraSetup;
use super::wrist_camera::WristCamera;
use crate::error::HwError;

/// Where the fingers' pads meet an object, sampled on each pad: offsets across the pad
/// (grasp y) and along the approach from the TCP (grasp z), m.
const PAD_ACROSS: [f64; 3] = [-0.008, 0.0, 0.008];
const PAD_ALONG: [f64; 3] = [-0.012, -0.004, 0.006];

/// Where a gone object is drawn: far below the table, out of every frame.
const GONE: Translation3<f64> = Translation3::new(0.0, 0.0, -10.0);

/// The scene camera: its renderer and the objects it draws.
pub struct SceneCamera {
    worker: CameraWorker,
    mount: CameraMount,
    objects: SceneObjects,
}

/// The scene file's objects as the camera draws them: where each is, which one the hand
/// holds, and what the fingers close on.
pub struct SceneObjects {
    model: PandaModel,
    table: Table,
    shapes: Vec<TriMesh>,
    /// Each object's pose; `None` once it has left the table.
    poses: Vec<Option<Isometry3<f64>>>,
    /// The object in the hand and its pose in the hand frame.
    held: Option<(usize, Isometry3<f64>)>,
}

impl SceneCamera {
    /// The `camera` on `scene` (its objects' meshes loaded, the renderer started); frames
    /// with the depth camera's `noise`, and with instance masks when `masks`.
    pub fn new(
        scene: &Scene,
        camera: CameraSetup,
        noise: bool,
        masks: bool,
    ) -> Result<Self, HwError> {
        Ok(Self {
            objects: SceneObjects::new(scene)?,
            worker: CameraWorker::start(scene, camera.intrinsics, noise, masks)?,
            mount: camera.mount,
        })
    }

    /// The objects it draws.
    pub fn objects(&self) -> &SceneObjects {
        &self.objects
    }

    /// The objects it draws, to move.
    pub fn objects_mut(&mut self) -> &mut SceneObjects {
        &mut self.objects
    }

    /// Starts a frame from the camera on the hand at `q`; its sequence number.
    pub fn capture(&mut self, q: &JointVector) -> Result<u64, String> {
        let o = &self.objects;
        let hand = o.model.hand_pose(q);
        let camera = self.mount.camera_pose(&hand);
        let objects = (0..o.poses.len()).map(|i| o.drawn_at(i, &hand)).collect();
        self.worker.request(camera, objects)
    }
}

impl SceneObjects {
    /// The objects of `scene`, their meshes loaded, where the file puts them.
    pub fn new(scene: &Scene) -> Result<Self, HwError> {
        let config = |e: &dyn std::fmt::Display| HwError::Config(e.to_string());
        let model = PandaModel::load_default().map_err(|e| config(&e))?;
        let shapes = (0..scene.objects.len())
            .map(|i| {
                let mesh = scene.object_mesh(i).map_err(|e| config(&e))?;
                TriMesh::new(mesh.vertices, mesh.triangles)
                    .map_err(|e| config(&format!("object {}'s mesh: {e}", scene.objects[i].id)))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            model,
            table: scene.table.clone(),
            shapes,
            poses: scene
                .objects
                .iter()
                .map(|o| Some(o.pose.isometry()))
                .collect(),
            held: None,
        })
    }

    /// The object the fingers of the hand at `q`, opened to `width`, close on, and the
    /// opening at which both pads touch it; `None` when the pads do not both meet one object.
    pub fn between_fingers(&self, q: &JointVector, width: f64) -> Option<(usize, f64)> {
        let grasp = grasp_from_hand(&self.model.hand_pose(q));
        let tcp = self.model.grasp_target.translation.z;
        let half = 0.5 * width;
        // Each pad's first contact closing in: (object, travel).
        let first_contact = |side: f64| -> Option<(usize, f64)> {
            let mut best: Option<(usize, f64)> = None;
            for y in PAD_ACROSS {
                for dz in PAD_ALONG {
                    let origin = grasp * Point3::new(side * half, y, tcp + dz);
                    let ray = Ray::new(origin, grasp * Vector3::new(-side, 0.0, 0.0));
                    for (i, shape) in self.shapes.iter().enumerate() {
                        let Some(pose) = self.pose_of(i) else {
                            continue;
                        };
                        if let Some(t) = shape.cast_ray(&pose, &ray, half, true)
                            && best.is_none_or(|(_, b)| t < b)
                        {
                            best = Some((i, t));
                        }
                    }
                }
            }
            best
        };
        let (left, l) = first_contact(-1.0)?;
        let (right, r) = first_contact(1.0)?;
        (left == right).then_some((left, (width - l - r).max(0.0)))
    }

    /// Object `object` is held by the hand at `q` from now on.
    pub fn hold(&mut self, q: &JointVector, object: usize) {
        if let Some(pose) = self.pose_of(object) {
            self.held = Some((object, self.model.hand_pose(q).inverse() * pose));
        }
    }

    /// The hand at `q` lets go of what it holds: gone when its centre is off the table's
    /// top, else left where it is.
    pub fn release(&mut self, q: &JointVector) {
        let Some((i, in_hand)) = self.held.take() else {
            return;
        };
        let pose = self.model.hand_pose(q) * in_hand;
        let p = pose.translation.vector;
        let t = &self.table;
        let on_table = (p.x - t.center[0]).abs() <= 0.5 * t.size[0]
            && (p.y - t.center[1]).abs() <= 0.5 * t.size[1];
        self.poses[i] = on_table.then_some(pose);
        if !on_table {
            eprintln!("clutch-hw: the camera's object {i} was let go off the table: gone");
        }
    }

    /// Where object `i` is while on the table and not held.
    fn pose_of(&self, i: usize) -> Option<Isometry3<f64>> {
        match self.held {
            Some((h, _)) if h == i => None,
            _ => self.poses[i],
        }
    }

    /// Where object `i` is drawn with the hand at `hand`: in the hand, on the table, or far
    /// below it once gone.
    fn drawn_at(&self, i: usize, hand: &Isometry3<f64>) -> Isometry3<f64> {
        match self.held {
            Some((h, in_hand)) if h == i => hand * in_hand,
            _ => self.poses[i].unwrap_or(Isometry3::from_parts(GONE, Default::default())),
        }
    }

    /// Whether object `i` is still on the table (or in the hand).
    pub fn present(&self, i: usize) -> bool {
        self.poses.get(i).is_some_and(|p| p.is_some())
    }
}

impl WristCamera for SceneCamera {
    fn capture(&mut self, q: &JointVector) -> Result<u64, String> {
        SceneCamera::capture(self, q)
    }

    fn lose_frame(&mut self) -> u64 {
        self.worker.lose()
    }

    fn between_fingers(&self, q: &JointVector, width: f64) -> Option<(usize, f64)> {
        self.objects.between_fingers(q, width)
    }

    fn hold(&mut self, q: &JointVector, object: usize) {
        self.objects.hold(q, object);
    }

    fn release(&mut self, q: &JointVector) {
        self.objects.release(q);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{IkConfig, IkSolver};
    use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

    /// A 5 × 6 × 8 cm box standing at (0.5, 0) on the table, its objects, and the arm
    /// configuration that puts the TCP at `(x, y, 0.05)` with the hand pointing down and the
    /// fingers closing along world x.
    fn setup() -> (SceneObjects, impl Fn(f64, f64) -> JointVector) {
        let text = r#"{"version": 1,
            "table": {"center": [0.55, 0.0], "size": [0.6, 0.8], "top_height": 0.0},
            "objects": [{"id": 7, "mesh": {"box": {"size": [0.05, 0.06, 0.08]}},
                         "pose": {"position": [0.5, 0.0, 0.04], "quaternion": [0, 0, 0, 1]},
                         "mass": 0.2, "friction": 0.8}]}"#;
        let scene = Scene::from_json(text, std::path::Path::new("."), "box.json").unwrap();
        let objects = SceneObjects::new(&scene).unwrap();
        let model = objects.model.clone();
        let tcp = model.grasp_target.translation.z;
        let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default()).unwrap();
        let down = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
            Vector3::x(),
            -Vector3::y(),
            -Vector3::z(),
        ]));
        let at = move |x: f64, y: f64| {
            let grasp = Isometry3::from_parts(
                Translation3::new(x, y, 0.05 + tcp),
                UnitQuaternion::from_rotation_matrix(&down),
            );
            let start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
            ik.solve_nearest(&grasp, &start).unwrap().q
        };
        (objects, at)
    }

    #[test]
    fn the_fingers_stop_on_the_box_between_them_and_it_leaves_with_the_hand() {
        let (mut objects, at) = setup();
        let over = at(0.5, 0.0);
        let (object, width) = objects.between_fingers(&over, 0.08).unwrap();
        assert_eq!(object, 0);
        assert!((width - 0.05).abs() < 1e-3, "{width}");
        // Beside the box, nothing between the pads.
        assert!(objects.between_fingers(&at(0.5, 0.12), 0.08).is_none());
        // Held, let go over the table: it stays; let go beside the table: gone.
        objects.hold(&over, 0);
        assert!(objects.between_fingers(&over, 0.08).is_none());
        objects.release(&at(0.55, 0.1));
        assert!(objects.present(0));
        let moved = at(0.55, 0.1);
        assert!(objects.between_fingers(&moved, 0.08).is_some());
        objects.hold(&moved, 0);
        objects.release(&at(0.45, 0.5));
        assert!(!objects.present(0));
        assert!(objects.between_fingers(&moved, 0.08).is_none());
    }
}
