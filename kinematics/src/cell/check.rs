//! What makes a cell's values usable: each check names the key at fault and why.

use super::Cell;
use crate::FRANKA_LIMITS;
use crate::limits::DOF;
use crate::pose::pose_from_xyz_quat;

/// A key of the cell and what is wrong with its value.
pub(super) type Invalid = (String, String);

/// `value` of `key` must lie in (`low`, `high`] (`low` itself too when `closed`).
fn range(
    key: &str,
    value: f64,
    low: f64,
    high: f64,
    closed: bool,
    unit: &str,
) -> Result<(), Invalid> {
    let above = if closed { value >= low } else { value > low };
    if value.is_finite() && above && value <= high {
        return Ok(());
    }
    let open = if closed { '[' } else { '(' };
    Err((
        key.into(),
        format!("{value} must lie in {open}{low}, {high}]{unit}"),
    ))
}

impl Cell {
    /// The first value that makes no sense, as the key that holds it and why.
    pub(super) fn check(&self) -> Result<(), Invalid> {
        let r = &self.robot;
        range(
            "robot.velocity_scale",
            r.velocity_scale,
            0.0,
            1.0,
            false,
            "",
        )?;
        range(
            "robot.acceleration_scale",
            r.acceleration_scale,
            0.0,
            1.0,
            false,
            "",
        )?;
        range("robot.jerk_scale", r.jerk_scale, 0.0, 1.0, false, "")?;
        range(
            "robot.cartesian_speed",
            r.cartesian_speed,
            0.0,
            1.7,
            false,
            " m/s (Franka's Cartesian limit)",
        )?;
        let h = &self.hand;
        range(
            "hand.grasp_force",
            h.grasp_force,
            0.0,
            140.0,
            false,
            " N (the Franka Hand's continuous force)",
        )?;
        range(
            "hand.grasp_epsilon",
            h.grasp_epsilon,
            0.0,
            0.08,
            false,
            " m",
        )?;
        range(
            "hand.open_width",
            h.open_width,
            0.0,
            0.08,
            false,
            " m (the Franka Hand's stroke)",
        )?;
        let m = &self.motion;
        range(
            "motion.approach_distance",
            m.approach_distance,
            0.0,
            0.5,
            false,
            " m",
        )?;
        range("motion.min_lift", m.min_lift, 0.0, 1.0, false, " m")?;
        range(
            "motion.max_lift",
            m.max_lift,
            m.min_lift,
            1.0,
            true,
            " m (from motion.min_lift)",
        )?;
        range(
            "motion.carry_clearance",
            m.carry_clearance,
            0.0,
            0.5,
            true,
            " m",
        )?;
        for (axis, v) in ["x", "y", "z"].iter().zip(self.drop.position) {
            range(&format!("drop.position ({axis})"), v, -2.0, 2.0, true, " m")?;
        }
        range("drop.yaw", self.drop.yaw, -10.0, 10.0, true, " rad")?;
        self.intrinsics()
            .validate()
            .map_err(|e| ("camera".to_string(), e.to_string()))?;
        let mount = &self.camera.mount;
        for (axis, v) in ["x", "y", "z"].iter().zip(mount.translation) {
            range(
                &format!("camera.mount.translation ({axis})"),
                v,
                -0.3,
                0.3,
                true,
                " m of the palm",
            )?;
        }
        let mut pose = mount.translation.to_vec();
        pose.extend(mount.quaternion);
        pose_from_xyz_quat(&pose)
            .map_err(|e| ("camera.mount.quaternion".to_string(), e.to_string()))?;
        self.check_table()?;
        self.check_observation()
    }

    fn check_table(&self) -> Result<(), Invalid> {
        let t = &self.table;
        let given = [t.center.is_some(), t.size.is_some(), t.top_height.is_some()];
        if t.estimate {
            if given.iter().any(|g| *g) {
                return Err((
                    "table".into(),
                    "`estimate = true` takes no center, size or top_height".into(),
                ));
            }
            if self.observation.joints.is_none() {
                return Err((
                    "observation.joints".into(),
                    "is needed when the table is estimated: the arm must know where to look from before it has seen the table".into(),
                ));
            }
            return Ok(());
        }
        for (key, g) in ["table.center", "table.size", "table.top_height"]
            .iter()
            .zip(given)
        {
            if !g {
                return Err((
                    (*key).into(),
                    "is missing (or set `estimate = true`)".into(),
                ));
            }
        }
        let Some(table) = self.table() else {
            return Err(("table".into(), "is incomplete".into()));
        };
        for (axis, v) in ["x", "y"].iter().zip(table.center) {
            range(&format!("table.center ({axis})"), v, -2.0, 2.0, true, " m")?;
        }
        for (axis, v) in ["x", "y"].iter().zip(table.size) {
            range(&format!("table.size ({axis})"), v, 0.05, 4.0, true, " m")?;
        }
        range("table.top_height", table.top_height, -1.0, 1.0, true, " m")?;
        let [x, y, z] = self.drop.position;
        let over = (x - table.center[0]).abs() < 0.5 * table.size[0]
            && (y - table.center[1]).abs() < 0.5 * table.size[1];
        if over {
            return Err((
                "drop.position".into(),
                format!(
                    "[{x}, {y}] lies over the table: objects would be dropped onto the clutter"
                ),
            ));
        }
        if z < table.top_height + self.motion.min_lift {
            return Err((
                "drop.position".into(),
                format!("z = {z} m lies less than motion.min_lift above the table's top"),
            ));
        }
        Ok(())
    }

    fn check_observation(&self) -> Result<(), Invalid> {
        let Some(q) = self.observation.joints else {
            return Ok(());
        };
        let l = FRANKA_LIMITS;
        match (0..DOF).find(|&j| !(q[j] >= l.q_min[j] && q[j] <= l.q_max[j])) {
            None => Ok(()),
            Some(j) => Err((
                "observation.joints".into(),
                format!(
                    "joint {} = {} rad lies outside Franka's limits [{}, {}]",
                    j + 1,
                    q[j],
                    l.q_min[j],
                    l.q_max[j]
                ),
            )),
        }
    }
}
