//! The work cell: what a cell file (TOML, `cells/sim.toml` and docs/cell.md) says about the
//! robot, its hand, the wrist camera and its mount, the table, where the arm looks from, where
//! picked objects go and how far the arm approaches and lifts. The controller, the hardware
//! adapter and the simulator read the same file, so that a cell is described once.

mod check;
mod error;
mod file;

use nalgebra::{Isometry3, Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use crate::camera::Intrinsics;
use crate::frames::{CameraMount, grasp_from_hand};
use crate::limits::{JointVector, SafetyScale};
use crate::workspace::Table;

pub use error::CellError;

/// A work cell, as its file describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// The arm and the share of its limits the motions use.
    pub robot: RobotCell,
    /// The Franka Hand's grasp.
    pub hand: HandCell,
    /// The wrist camera: intrinsics and mount on the hand.
    pub camera: CameraCell,
    /// The table, or `estimate = true`.
    pub table: TableCell,
    /// Where the arm looks from.
    #[serde(default)]
    pub observation: ObservationCell,
    /// Where picked objects are let go of.
    pub drop: DropCell,
    /// The approach and lift of a pick.
    pub motion: MotionCell,
}

/// `[robot]`: the arm's model and the share of Franka's limits its motions use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotCell {
    /// The arm's URDF, relative to the cell file (absent: the shipped Panda).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// Share of the joint velocity limits, in (0, 1].
    pub velocity_scale: f64,
    /// Share of the joint acceleration limits, in (0, 1].
    pub acceleration_scale: f64,
    /// Share of the joint jerk limits, in (0, 1].
    pub jerk_scale: f64,
    /// Speed of the straight segments (m/s).
    pub cartesian_speed: f64,
}

/// `[hand]`: how the Franka Hand grasps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandCell {
    /// Force of a grasp (N).
    pub grasp_force: f64,
    /// A grasp holds when the fingers stop within this of the object's width (m).
    pub grasp_epsilon: f64,
    /// Opening of the hand on its way back from the drop zone (m).
    pub open_width: f64,
}

/// `[camera]`: the depth stream's pinhole intrinsics and, in `[camera.mount]`, the camera's
/// pose on the hand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraCell {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
    /// Nearest measurable depth (m).
    pub min_depth: f64,
    /// Farthest measurable depth (m).
    pub max_depth: f64,
    /// The hand–eye calibration.
    pub mount: MountCell,
}

/// `[camera.mount]`: the optical frame in the hand frame (hand ← camera).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountCell {
    /// Position of the optical centre (m).
    pub translation: [f64; 3],
    /// Orientation as a unit quaternion, x, y, z, w.
    pub quaternion: [f64; 4],
}

/// `[table]`: the table's top face, or `estimate = true` to leave it to the first frame's
/// table plane.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableCell {
    /// Take the table from the first frame instead of the cell.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub estimate: bool,
    /// Centre of the top face in x, y (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    /// Extent along x and y (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 2]>,
    /// Height of the top face (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_height: Option<f64>,
}

/// `[observation]`: the joints the arm looks from (absent: chosen so that the camera sees the
/// whole table).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationCell {
    /// The observation configuration (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointVector>,
}

/// `[drop]`: where picked objects are let go of, the hand pointing down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropCell {
    /// The palm's position (m).
    pub position: [f64; 3],
    /// The hand's turn about the vertical (rad); 0 puts its x along the base's −x.
    pub yaw: f64,
}

/// `[motion]`: the approach onto a grasp and the lift after it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionCell {
    /// Straight approach onto the grasp (m).
    pub approach_distance: f64,
    /// Shortest lift (m).
    pub min_lift: f64,
    /// Longest lift (m).
    pub max_lift: f64,
    /// How far the held object clears the tallest other object when carried (m).
    pub carry_clearance: f64,
}

impl Cell {
    /// The camera's intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        let c = &self.camera;
        Intrinsics {
            width: c.width,
            height: c.height,
            fx: c.fx,
            fy: c.fy,
            cx: c.cx,
            cy: c.cy,
            min_depth: c.min_depth,
            max_depth: c.max_depth,
        }
    }

    /// The camera's mount on the hand.
    pub fn mount(&self) -> CameraMount {
        let [x, y, z, w] = self.camera.mount.quaternion;
        CameraMount::new(
            Vector3::from(self.camera.mount.translation),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        )
    }

    /// The table, unless the cell leaves it to the first frame.
    pub fn table(&self) -> Option<Table> {
        let t = &self.table;
        match (t.estimate, t.center, t.size, t.top_height) {
            (false, Some(center), Some(size), Some(top_height)) => Some(Table {
                center,
                size,
                top_height,
            }),
            _ => None,
        }
    }

    /// This cell with `table` as its table.
    pub fn on_table(&self, table: &Table) -> Cell {
        Cell {
            table: TableCell {
                estimate: false,
                center: Some(table.center),
                size: Some(table.size),
                top_height: Some(table.top_height),
            },
            ..self.clone()
        }
    }

    /// The motions' share of Franka's limits.
    pub fn safety_scale(&self) -> SafetyScale {
        SafetyScale {
            velocity: self.robot.velocity_scale,
            acceleration: self.robot.acceleration_scale,
            jerk: self.robot.jerk_scale,
            ..SafetyScale::default()
        }
    }

    /// The grasp-frame pose to let go of picked objects at.
    pub fn drop_pose(&self) -> Isometry3<f64> {
        let down = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
            -Vector3::x(),
            Vector3::y(),
            -Vector3::z(),
        ]));
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), self.drop.yaw);
        let hand = Isometry3::from_parts(
            Vector3::from(self.drop.position).into(),
            UnitQuaternion::from_rotation_matrix(&(turn * down)),
        );
        grasp_from_hand(&hand)
    }
}

impl Default for Table {
    /// The simulated cell's table (cells/sim.toml): 0.6 × 0.8 m in front of the robot, top
    /// level with the robot's base.
    fn default() -> Self {
        Cell::sim()
            .table()
            .expect("cells/sim.toml gives its table (checked by kinematics' tests)")
    }
}

#[cfg(test)]
mod tests;
