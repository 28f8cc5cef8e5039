//! A wrist camera for a driver whose robot has none that clutch reads (the mock driver, a real
//! arm): it renders frames from where the measured arm holds it, and follows what the hand
//! holds. [`super::scene_camera::SceneCamera`] renders a scene file (with the `sim` feature).

use kinematics::JointVector;
use kinematics::camera::Intrinsics;
use kinematics::cell::Cell;
use kinematics::frames::CameraMount;

/// The wrist camera as the cell describes it: its intrinsics and its mount on the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSetup {
    /// The depth stream's intrinsics (its size must be the frames', 640×480).
    pub intrinsics: Intrinsics,
    /// The optical frame in the hand frame.
    pub mount: CameraMount,
}

impl From<&Cell> for CameraSetup {
    fn from(cell: &Cell) -> Self {
        Self {
            intrinsics: cell.intrinsics(),
            mount: cell.mount(),
        }
    }
}

/// A wrist camera that knows the objects in front of it.
pub trait WristCamera: Send {
    /// Starts capturing a frame with the arm at `q`; the sequence number it will be published
    /// with on the camera service, or why there is none.
    fn capture(&mut self, q: &JointVector) -> Result<u64, String>;

    /// A frame that is never published (the fault drills' lost frame): the sequence number
    /// it would have had.
    fn lose_frame(&mut self) -> u64;

    /// The object between the fingers of the hand at `q` opened to `width` (m), and how
    /// wide it is there (where the fingers stop).
    fn between_fingers(&self, q: &JointVector, width: f64) -> Option<(usize, f64)>;

    /// The hand at `q` has grasped `object`: it rides in the hand from now on.
    fn hold(&mut self, q: &JointVector, object: usize);

    /// The hand at `q` lets go of what it holds.
    fn release(&mut self, q: &JointVector);
}
