//! The observation pose: the wrist camera above the table, looking down at the workspace,
//! reached by the arm with IK from the ready pose, unless the cell gives the joints.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::camera::Intrinsics;
use crate::cell::Cell;
use crate::error::{KinematicsError, Result};
use crate::workspace::Table;
use crate::{CameraMount, IkSolver, JointVector, frames};

/// The Panda's ready pose, the seed of the observation IK.
pub const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Where the camera goes: `height` above the table top over `(x, y)`, its optical axis
/// tilted `tilt` rad from straight down towards +x, image x along world −y.
pub fn camera_pose(x: f64, y: f64, height: f64, tilt: f64, table: &Table) -> Isometry3<f64> {
    // Straight down: optical z = −world z, x = −world y, y (image down) = −world x.
    let down = Rotation3::from_basis_unchecked(&[-Vector3::y(), -Vector3::x(), -Vector3::z()]);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -tilt);
    Isometry3::from_parts(
        Translation3::new(x, y, table.top_height + height),
        tilt * UnitQuaternion::from_rotation_matrix(&down),
    )
}

/// The corners of the table's usable area (inset by `margin`) at the table top.
pub fn workspace_corners(table: &Table, margin: f64) -> [Point3<f64>; 4] {
    let (hx, hy) = (0.5 * table.size[0] - margin, 0.5 * table.size[1] - margin);
    let [cx, cy] = table.center;
    let z = table.top_height;
    [
        Point3::new(cx - hx, cy - hy, z),
        Point3::new(cx + hx, cy - hy, z),
        Point3::new(cx + hx, cy + hy, z),
        Point3::new(cx - hx, cy + hy, z),
    ]
}

/// True when every corner of the workspace projects inside the image.
pub fn sees_workspace(
    camera: &Isometry3<f64>,
    intrinsics: &Intrinsics,
    table: &Table,
    margin: f64,
) -> bool {
    let inv = camera.inverse();
    workspace_corners(table, margin).iter().all(|c| {
        intrinsics.project(&(inv * c)).is_some_and(|(u, v)| {
            u >= 0.0
                && v >= 0.0
                && u <= intrinsics.width as f64 - 1.0
                && v <= intrinsics.height as f64 - 1.0
        })
    })
}

/// The observation configuration: of camera placements over the table (heights, tilts and
/// set-backs searched from high to low), the first that sees the whole workspace and that the
/// arm reaches, solved nearest to the ready pose.
pub fn observation_configuration(
    ik: &IkSolver,
    mount: &CameraMount,
    intrinsics: &Intrinsics,
    table: &Table,
) -> Result<JointVector> {
    let margin = 0.04;
    for height in [0.75, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45] {
        for setback in [0.0, 0.05, 0.1, 0.15, 0.2, 0.25] {
            for tilt_deg in [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0] {
                let cam = camera_pose(
                    table.center[0] - setback,
                    table.center[1],
                    height,
                    f64::to_radians(tilt_deg),
                    table,
                );
                if !sees_workspace(&cam, intrinsics, table, margin) {
                    continue;
                }
                let hand = cam * mount.hand_from_camera.inverse();
                let grasp = frames::grasp_from_hand(&hand);
                if let Ok(solution) = ik.solve_nearest(&grasp, &READY) {
                    return Ok(solution.q);
                }
            }
        }
    }
    Err(KinematicsError::Unreachable {
        reason: "no reachable camera placement sees the whole table".into(),
    })
}

impl Cell {
    /// Where the arm looks from: the cell's `observation.joints`, or else the first camera
    /// placement over its table that sees it whole ([`observation_configuration`]).
    pub fn observation_joints(&self, ik: &IkSolver) -> Result<JointVector> {
        match (self.observation.joints, self.table()) {
            (Some(q), _) => Ok(q),
            (None, Some(table)) => {
                observation_configuration(ik, &self.mount(), &self.intrinsics(), &table)
            }
            (None, None) => Err(KinematicsError::InvalidParameter {
                what: "cell observation.joints".into(),
                reason: "the table is estimated, so the joints to look from must be given".into(),
            }),
        }
    }
}

/// The observation configuration of `cell` over `table` (a scene's, which the cell is moved
/// onto) and the camera pose there.
pub fn cell_observation(
    model: &crate::PandaModel,
    cell: &Cell,
    table: &Table,
) -> Result<(JointVector, Isometry3<f64>)> {
    let ik = IkSolver::new(model.clone(), model.limits, crate::IkConfig::default())?;
    let q = cell.on_table(table).observation_joints(&ik)?;
    Ok((q, cell.mount().camera_pose(&model.hand_pose(&q))))
}
