//! Straight Cartesian segments (approach, lift, retreat): dense IK along the line, kept in
//! one branch, a C² joint spline through the solutions, and a jerk-limited time scaling of
//! the path parameter whose 1 kHz joint stream passes Franka's rules.

use kinematics::franka_rules::{CONTROL_PERIOD, StreamChecker};
use kinematics::ik::refine::{RefineConfig, refine};
use kinematics::{DOF, IkSolver, JointLimits, JointVector};
use nalgebra::Isometry3;
use rsruckig::prelude::*;

use super::limits::MotionLimits;
use super::setpoint::Setpoint;
use super::spline::JointSpline;
use crate::error::{PlannerError, Result};

/// How densely a line is sampled for IK.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSampling {
    /// Largest translation between IK samples (m).
    pub max_translation: f64,
    /// Largest rotation between IK samples (rad).
    pub max_rotation: f64,
    /// Largest change of any joint between neighbouring samples (rad); more is a branch flip.
    pub max_joint_step: f64,
}

impl Default for LineSampling {
    /// 5 mm and 1° (half the 1 cm / 2° the motion must at least hold), 0.2 rad per step.
    fn default() -> Self {
        Self {
            max_translation: 0.005,
            max_rotation: 1f64.to_radians(),
            max_joint_step: 0.2,
        }
    }
}

/// A straight-line motion of the grasp frame, timed from rest to rest.
#[derive(Debug, Clone)]
pub struct CartesianPath {
    spline: JointSpline,
    timing: Trajectory<1>,
    start_pose: Isometry3<f64>,
    end_pose: Isometry3<f64>,
}

/// The grasp-frame pose a fraction `s` of the way from `a` to `b` (lerp and slerp).
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, s: f64) -> Isometry3<f64> {
    a.lerp_slerp(b, s)
}

/// The joint configurations along a straight line, before the line is timed: where the
/// next segment can start while this one's timing is worked out.
#[derive(Debug, Clone)]
pub struct LineKnots {
    knots: Vec<JointVector>,
    start_pose: Isometry3<f64>,
    end_pose: Isometry3<f64>,
    length: f64,
    angle: f64,
    limits: MotionLimits,
    segment: String,
}

impl LineKnots {
    /// Configuration at the end of the line.
    pub fn goal(&self) -> &JointVector {
        self.knots.last().expect("a line has knots")
    }

    /// The line timed from rest to rest under the limits its IK was solved within.
    pub fn timed(self) -> Result<CartesianPath> {
        let spline = JointSpline::new(self.knots);
        let timing =
            time_scaling(&spline, &self.limits, self.length, self.angle).map_err(|reason| {
                PlannerError::CartesianPath {
                    segment: self.segment,
                    percent: 0.0,
                    reason,
                }
            })?;
        Ok(CartesianPath {
            spline,
            timing,
            start_pose: self.start_pose,
            end_pose: self.end_pose,
        })
    }
}

impl CartesianPath {
    /// Plans the grasp frame along the straight line from its pose at `start` to `end`.
    /// `segment` names the segment in errors.
    pub fn plan(
        ik: &IkSolver,
        start: &JointVector,
        end: &Isometry3<f64>,
        limits: &MotionLimits,
        sampling: &LineSampling,
        segment: &str,
    ) -> Result<Self> {
        Self::knots(ik, start, end, limits, sampling, segment)?.timed()
    }

    /// The configurations along the line of [`CartesianPath::plan`], not yet timed (the
    /// timing is [`LineKnots::timed`], under the same `limits`).
    pub fn knots(
        ik: &IkSolver,
        start: &JointVector,
        end: &Isometry3<f64>,
        limits: &MotionLimits,
        sampling: &LineSampling,
        segment: &str,
    ) -> Result<LineKnots> {
        let fail = |percent: f64, reason: String| PlannerError::CartesianPath {
            segment: segment.to_string(),
            percent,
            reason,
        };
        limits
            .joint
            .check_configuration(start)
            .map_err(|e| fail(0.0, format!("start configuration: {e}")))?;
        let model = ik.model();
        let start_pose = model.grasp_pose(start);
        let length = (end.translation.vector - start_pose.translation.vector).norm();
        let angle = start_pose.rotation.angle_to(&end.rotation);
        if !(length.is_finite() && angle.is_finite()) {
            return Err(fail(0.0, "target pose is not finite".into()));
        }
        if length < 1e-6 && angle < 1e-6 {
            return Err(fail(0.0, "the line has zero length".into()));
        }
        let steps = ((length / sampling.max_translation).ceil())
            .max((angle / sampling.max_rotation).ceil())
            .max(2.0) as usize;
        let mut knots = Vec::with_capacity(steps + 1);
        knots.push(*start);
        let refine_config = RefineConfig::default();
        for k in 1..=steps {
            let s = k as f64 / steps as f64;
            let pose = interpolate(&start_pose, end, s);
            let prev = *knots.last().expect("knots start with the start");
            // Closed form at the previous q7 keeps the branch; DLS from the previous
            // configuration where the closed form finds nothing near.
            let nearest = ik
                .solve_q7(&pose, prev[DOF - 1], prev[0])
                .as_slice()
                .iter()
                .copied()
                .min_by(|a, b| {
                    kinematics::ik::distance(a, &prev)
                        .total_cmp(&kinematics::ik::distance(b, &prev))
                });
            let q = match nearest {
                Some(q) if max_step(&q, &prev) <= sampling.max_joint_step => q,
                _ => {
                    let r = refine(model, &limits.joint, &refine_config, &pose, &prev);
                    if r.position_error > 1e-5 || r.rotation_error > 1e-4 {
                        return Err(fail(
                            100.0 * s,
                            format!(
                                "no IK solution continuous with the previous one (best {:.1e} m, {:.1e} rad)",
                                r.position_error, r.rotation_error
                            ),
                        ));
                    }
                    r.q
                }
            };
            let step = max_step(&q, &prev);
            if step > sampling.max_joint_step {
                return Err(fail(
                    100.0 * s,
                    format!("a joint would jump {step:.3} rad between samples (branch flip)"),
                ));
            }
            knots.push(q);
        }
        Ok(LineKnots {
            knots,
            start_pose,
            end_pose: *end,
            length,
            angle,
            limits: *limits,
            segment: segment.to_string(),
        })
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.timing.get_duration()
    }

    /// Grasp-frame pose at the start of the line.
    pub fn start_pose(&self) -> &Isometry3<f64> {
        &self.start_pose
    }

    /// Grasp-frame pose at the end of the line.
    pub fn end_pose(&self) -> &Isometry3<f64> {
        &self.end_pose
    }

    /// Configuration at the end of the line.
    pub fn goal(&self) -> &JointVector {
        self.spline.knots().last().expect("a spline has knots")
    }

    /// The state at time `t` (clamped to the segment), without allocation.
    pub fn sample(&self, t: f64) -> Setpoint {
        let t = t.clamp(0.0, self.duration());
        let mut s = DataArrayOrVec::Stack([0.0; 1]);
        let mut ds = DataArrayOrVec::Stack([0.0; 1]);
        let mut dds = DataArrayOrVec::Stack([0.0; 1]);
        let mut section = None;
        self.timing.at_time(
            t,
            &mut Some(&mut s),
            &mut Some(&mut ds),
            &mut Some(&mut dds),
            &mut None,
            &mut section,
        );
        let p = self.spline.eval(s[0]);
        let (v, a) = (ds[0], dds[0]);
        Setpoint {
            q: p.q,
            dq: std::array::from_fn(|j| p.d1[j] * v),
            ddq: std::array::from_fn(|j| p.d2[j] * v * v + p.d1[j] * a),
        }
    }
}

fn max_step(a: &JointVector, b: &JointVector) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A rest-to-rest profile of s from 0 to 1 under the Cartesian limits, stretched in time
/// until the 1 kHz joint stream it produces passes Franka's rules at the planning limits.
///
/// Stretching by k divides the speed by k, the acceleration by k² and the jerk by k³, and
/// the joint derivatives q̇ = q′ṡ, q̈ = q″ṡ² + q′s̈, q⃛ = q‴ṡ³ + 3q″ṡs̈ + q′s⃛ fall with them.
fn time_scaling(
    spline: &JointSpline,
    limits: &MotionLimits,
    length: f64,
    angle: f64,
) -> std::result::Result<Trajectory<1>, String> {
    let [m1, _, _] = spline.derivative_bounds();
    let l = &limits.joint;
    let ratio = |num: f64, den: f64| {
        if den > 1e-12 {
            num / den
        } else {
            f64::INFINITY
        }
    };
    let mut v =
        ratio(limits.cartesian_speed, length).min(ratio(limits.cartesian_angular_speed, angle));
    for (dq, m) in l.dq_max.iter().zip(&m1) {
        v = v.min(ratio(*dq, *m));
    }
    let a0 = ratio(limits.cartesian_acceleration, length)
        .min(ratio(10.0 * limits.cartesian_angular_speed, angle));
    let j0 = ratio(limits.cartesian_jerk, length)
        .min(ratio(100.0 * limits.cartesian_angular_speed, angle));
    if !(v.is_finite() && v > 0.0 && a0.is_finite() && j0.is_finite()) {
        return Err(format!("no usable time scaling (v {v}, a {a0}, j {j0})"));
    }
    // The stretch that brings the worst joint velocity, acceleration and jerk of the
    // unstretched profile inside the limits, then a check of the 1 kHz stream itself.
    let mut k = required_stretch(spline, &profile(v, a0, j0)?, l).max(1.0) * 1.01;
    for _ in 0..40 {
        let timing = profile(v / k, a0 / (k * k), j0 / (k * k * k))?;
        if stream_passes(spline, &timing, l) {
            return Ok(timing);
        }
        k *= 1.05;
    }
    Err("no time scaling keeps the joints inside their limits".into())
}

/// max(|q̇|/q̇max, √(|q̈|/q̈max), ∛(|q⃛|/q⃛max)) over the profile sampled at 1 kHz: the
/// stretch k after which every joint derivative is inside its limit.
fn required_stretch(spline: &JointSpline, timing: &Trajectory<1>, limits: &JointLimits) -> f64 {
    let mut worst = [0.0f64; 3];
    let (mut s, mut v, mut a, mut j) = (
        DataArrayOrVec::Stack([0.0; 1]),
        DataArrayOrVec::Stack([0.0; 1]),
        DataArrayOrVec::Stack([0.0; 1]),
        DataArrayOrVec::Stack([0.0; 1]),
    );
    let cycles = (timing.get_duration() / CONTROL_PERIOD).ceil() as u64 + 1;
    for c in 0..cycles {
        let mut section = None;
        timing.at_time(
            c as f64 * CONTROL_PERIOD,
            &mut Some(&mut s),
            &mut Some(&mut v),
            &mut Some(&mut a),
            &mut Some(&mut j),
            &mut section,
        );
        let p = spline.eval(s[0]);
        let (sd, sdd, sddd) = (v[0], a[0], j[0]);
        for k in 0..DOF {
            let dq = p.d1[k] * sd;
            let ddq = p.d2[k] * sd * sd + p.d1[k] * sdd;
            let dddq = p.d3[k] * sd * sd * sd + 3.0 * p.d2[k] * sd * sdd + p.d1[k] * sddd;
            worst[0] = worst[0].max(dq.abs() / limits.dq_max[k]);
            worst[1] = worst[1].max(ddq.abs() / limits.ddq_max[k]);
            worst[2] = worst[2].max(dddq.abs() / limits.dddq_max[k]);
        }
    }
    worst[0].max(worst[1].sqrt()).max(worst[2].cbrt())
}

/// The time-optimal rest-to-rest profile of s from 0 to 1 under v, a, j.
fn profile(v: f64, a: f64, j: f64) -> std::result::Result<Trajectory<1>, String> {
    let mut input = InputParameter::<1>::new(None);
    input.current_position = DataArrayOrVec::Stack([0.0]);
    input.target_position = DataArrayOrVec::Stack([1.0]);
    input.max_velocity = DataArrayOrVec::Stack([v]);
    input.max_acceleration = DataArrayOrVec::Stack([a]);
    input.max_jerk = DataArrayOrVec::Stack([j]);
    let mut otg = Ruckig::<1, ThrowErrorHandler>::new(None, CONTROL_PERIOD);
    let mut trajectory = Trajectory::<1>::new(None);
    match otg.calculate(&input, &mut trajectory) {
        Ok(RuckigResult::Working | RuckigResult::Finished) => Ok(trajectory),
        Ok(other) => Err(format!("{other:?}")),
        Err(e) => Err(e.to_string()),
    }
}

/// True when the joint positions of the spline timed by `timing`, sampled at 1 kHz, pass
/// Franka's rules under `limits`.
fn stream_passes(spline: &JointSpline, timing: &Trajectory<1>, limits: &JointLimits) -> bool {
    let start = spline.position(0.0);
    let mut checker = StreamChecker::new(*limits, start);
    let cycles = (timing.get_duration() / CONTROL_PERIOD).ceil() as u64 + 1;
    let mut s = DataArrayOrVec::Stack([0.0; 1]);
    for c in 0..cycles {
        let mut section = None;
        timing.at_time(
            c as f64 * CONTROL_PERIOD,
            &mut Some(&mut s),
            &mut None,
            &mut None,
            &mut None,
            &mut section,
        );
        if checker.push(&spline.position(s[0])).is_err() {
            return false;
        }
    }
    true
}
