//! Grasps kept clear of the table: a grasp from above whose open hand reaches into the
//! table plane (a low object grasped as deep as the network put it) is moved back along its
//! approach until the hand clears the plane, when that is a short way. The networks cannot
//! place fingertips to the millimetre over the table; the plane is known, so geometry does it.

use kinematics::gripper::{Grasp, Gripper};
use nalgebra::Vector3;
use parry3d::shape::SupportMap;
use perception::plane::Plane;

/// How grasps are kept clear of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableStandoff {
    /// Height the open hand's lowest point keeps above the table plane (m).
    pub clearance: f64,
    /// Farthest a grasp is moved back along its approach (m), about the length of a
    /// finger: a grasp deeper in the table than that was not meant for the object above it.
    /// Whether a moved grasp's pads still hold the object is the quality score's question,
    /// asked again where the grasp is now.
    pub max_backoff: f64,
    /// Least downward component of the approach (cosine with the table's normal) for a
    /// grasp to be moved: backing off a side grasp hardly raises it.
    pub min_descent: f64,
}

impl Default for TableStandoff {
    fn default() -> Self {
        Self {
            clearance: 0.004,
            max_backoff: 0.06,
            min_descent: 0.3,
        }
    }
}

/// Height of the lowest point of the open hand at `grasp` above `plane` (m).
pub fn lowest_height(gripper: &Gripper, grasp: &Grasp, plane: &Plane) -> f64 {
    let n: Vector3<f64> = plane.normal.cast::<f64>();
    gripper
        .posed(grasp)
        .iter()
        .map(|p| {
            let low = p.shape.support_point(&p.pose, &-n);
            n.dot(&low.coords) - f64::from(plane.d)
        })
        .fold(f64::INFINITY, f64::min)
}

impl TableStandoff {
    /// `grasp` moved back along its approach so that the open hand clears `plane` by
    /// [`TableStandoff::clearance`]; `grasp` itself when it clears it already, approaches
    /// too flat to be raised, or would have to move back more than
    /// [`TableStandoff::max_backoff`].
    pub fn apply(&self, gripper: &Gripper, grasp: &Grasp, plane: &Plane) -> Grasp {
        let deficit = self.clearance - lowest_height(gripper, grasp, plane);
        if deficit <= 0.0 {
            return *grasp;
        }
        let approach = grasp.pose.rotation * Vector3::z();
        let descent = -approach.dot(&plane.normal.cast::<f64>());
        if descent < self.min_descent {
            return *grasp;
        }
        let back = deficit / descent;
        if back > self.max_backoff {
            return *grasp;
        }
        let mut moved = *grasp;
        moved.pose.translation.vector -= approach * back;
        moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::PandaModel;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    fn table() -> Plane {
        Plane {
            normal: Vector3::z(),
            d: 0.02,
        }
    }

    /// A grasp straight down (approach −z) with its palm at `z`.
    fn from_above(z: f64, tilt: f64) -> Grasp {
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let tilted = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt) * down;
        Grasp {
            pose: Isometry3::from_parts(Translation3::new(0.5, 0.0, z), tilted),
            width: 0.08,
        }
    }

    #[test]
    fn a_grasp_into_the_table_backs_off_until_the_hand_clears_it() {
        let gripper = Gripper::load(&PandaModel::load_default().unwrap()).unwrap();
        let standoff = TableStandoff::default();
        let plane = table();
        // Moved, and its open hand just clears the table.
        let raised = |grasp: &Grasp| {
            let moved = standoff.apply(&gripper, grasp, &plane);
            let h = lowest_height(&gripper, &moved, &plane);
            assert!((h - standoff.clearance).abs() < 1e-6, "{h}");
            moved
        };
        // Palm 10 cm above the table: the fingertips (10.5 cm out) reach into it.
        let deep = from_above(0.02 + 0.10, 0.0);
        assert!(lowest_height(&gripper, &deep, &plane) < 0.0);
        let moved = raised(&deep);
        assert_eq!(moved.pose.rotation, deep.pose.rotation);
        assert!(moved.pose.translation.z > deep.pose.translation.z);
        // A plate 2 cm tall grasped as deep as a tall box: the fingertips 4 cm into the table.
        let low = from_above(0.02 + 0.065, 0.0);
        let depth = -lowest_height(&gripper, &low, &plane);
        assert!(depth > 0.035 && depth < standoff.max_backoff, "{depth}");
        raised(&low);
        // Tilted 30° about y, the hand's wide side dips: moved back along its own approach,
        // not straight up.
        let tilted = from_above(0.02 + 0.125, 30f64.to_radians());
        assert!(lowest_height(&gripper, &tilted, &plane) < standoff.clearance);
        let shift = raised(&tilted).pose.translation.vector - tilted.pose.translation.vector;
        let approach = tilted.pose.rotation * Vector3::z();
        assert!(shift.cross(&approach).norm() < 1e-9 && shift.dot(&approach) < 0.0);
    }

    #[test]
    fn clear_flat_and_far_too_deep_grasps_stay_as_they_are() {
        let gripper = Gripper::load(&PandaModel::load_default().unwrap()).unwrap();
        let standoff = TableStandoff::default();
        let plane = table();
        let clear = from_above(0.02 + 0.15, 0.0);
        assert_eq!(standoff.apply(&gripper, &clear, &plane), clear);
        // 10 cm into the table: no short way back.
        let buried = from_above(0.02 + 0.02, 0.0);
        assert_eq!(standoff.apply(&gripper, &buried, &plane), buried);
        // A side grasp (approach horizontal) low over the table.
        let side = from_above(0.03, std::f64::consts::FRAC_PI_2);
        assert_eq!(standoff.apply(&gripper, &side, &plane), side);
    }
}
