//! Joint-space trajectories with rsruckig: time-optimal from rest to rest under velocity,
//! acceleration and jerk limits, directly or through waypoints computed locally.

use kinematics::{DOF, JointVector};
use rsruckig::prelude::*;

use super::limits::MotionLimits;
use super::setpoint::Setpoint;
use crate::error::{PlannerError, Result};

/// A jerk-limited joint trajectory from rest to rest.
#[derive(Debug, Clone)]
pub struct JointTrajectory {
    trajectory: Trajectory<DOF>,
    goal: JointVector,
}

fn input_for(from: &JointVector, to: &JointVector, limits: &MotionLimits) -> InputParameter<DOF> {
    let l = &limits.joint;
    let mut input = InputParameter::<DOF>::new(None);
    input.current_position = DataArrayOrVec::Stack(*from);
    input.target_position = DataArrayOrVec::Stack(*to);
    input.max_velocity = DataArrayOrVec::Stack(l.dq_max);
    input.max_acceleration = DataArrayOrVec::Stack(l.ddq_max);
    input.max_jerk = DataArrayOrVec::Stack(l.dddq_max);
    input.min_position = Some(DataArrayOrVec::Stack(l.q_min));
    input.max_position = Some(DataArrayOrVec::Stack(l.q_max));
    input
}

fn check_configuration(what: &str, q: &JointVector, limits: &MotionLimits) -> Result<()> {
    limits
        .joint
        .check_configuration(q)
        .map(|_| ())
        .map_err(|e| PlannerError::InvalidInput {
            what: what.into(),
            reason: e.to_string(),
        })
}

impl JointTrajectory {
    /// The time-optimal rest-to-rest trajectory from `from` to `to`.
    pub fn plan(from: &JointVector, to: &JointVector, limits: &MotionLimits) -> Result<Self> {
        Self::plan_through(&[*from, *to], limits)
    }

    /// A rest-to-rest trajectory through `waypoints` (first = start, last = goal), passing
    /// the intermediate ones without stopping; the waypoint timing is solved locally by
    /// rsruckig.
    pub fn plan_through(waypoints: &[JointVector], limits: &MotionLimits) -> Result<Self> {
        let (Some(from), Some(to)) = (waypoints.first(), waypoints.last()) else {
            return Err(PlannerError::InvalidInput {
                what: "waypoints".into(),
                reason: "need at least a start and a goal".into(),
            });
        };
        if waypoints.len() < 2 {
            return Err(PlannerError::InvalidInput {
                what: "waypoints".into(),
                reason: "need at least a start and a goal".into(),
            });
        }
        for (i, w) in waypoints.iter().enumerate() {
            check_configuration(&format!("waypoint {i}"), w, limits)?;
        }
        let mut input = input_for(from, to, limits);
        input.intermediate_positions = waypoints[1..waypoints.len() - 1]
            .iter()
            .map(|w| DataArrayOrVec::Stack(*w))
            .collect();
        let mut otg =
            Ruckig::<DOF, ThrowErrorHandler>::new(None, kinematics::franka_rules::CONTROL_PERIOD);
        let mut trajectory = Trajectory::<DOF>::new(None);
        match otg.calculate(&input, &mut trajectory) {
            Ok(RuckigResult::Working | RuckigResult::Finished) => Ok(Self {
                trajectory,
                goal: *to,
            }),
            Ok(other) => Err(PlannerError::Trajectory {
                reason: format!("{other:?}"),
            }),
            Err(e) => Err(PlannerError::Trajectory {
                reason: e.to_string(),
            }),
        }
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.trajectory.get_duration()
    }

    /// The goal configuration.
    pub fn goal(&self) -> &JointVector {
        &self.goal
    }

    /// The state at time `t` (clamped to the trajectory), without allocation.
    pub fn sample(&self, t: f64) -> Setpoint {
        let t = t.clamp(0.0, self.duration());
        let mut q = DataArrayOrVec::Stack([0.0; DOF]);
        let mut dq = DataArrayOrVec::Stack([0.0; DOF]);
        let mut ddq = DataArrayOrVec::Stack([0.0; DOF]);
        let mut section = None;
        self.trajectory.at_time(
            t,
            &mut Some(&mut q),
            &mut Some(&mut dq),
            &mut Some(&mut ddq),
            &mut None,
            &mut section,
        );
        let arr = |d: &DataArrayOrVec<f64, DOF>| -> JointVector { std::array::from_fn(|j| d[j]) };
        Setpoint {
            q: arr(&q),
            dq: arr(&dq),
            ddq: arr(&ddq),
        }
    }
}
