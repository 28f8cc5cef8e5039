//! Closed-form Panda IK with q7 as the free parameter.
//!
//! With q7 fixed the flange pose fixes frame 6 (origin O6 and rotation R6). The shoulder
//! (axes 1–3) is spherical about O2, so |O2 − O6| depends on q4 alone and gives q4 (two
//! roots). The vector O2 − O6 lies in the plane of links 3–5, whose normal is z4, and its
//! component along z5 (= y4) is fixed by q4: that gives q6 (two roots). With q6 the frames 5
//! and 4 follow, hence q5; frame 3 follows from frame 4 and q4, and its z axis and x axis give
//! q1, q2 (two roots, sign of q2) and q3. Up to 8 solutions per q7; every one is checked by
//! forward kinematics before it is returned.

use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::error::{KinematicsError, Result};
use crate::limits::{DOF, JointLimits, JointVector};
use crate::model::PandaModel;
use crate::pose::pose_error;

/// Most solutions one q7 can give.
pub const MAX_SOLUTIONS: usize = 8;

/// How far a solution's flange may be from the target before it is discarded (m, rad).
const VERIFY_TOLERANCE: f64 = 1e-7;

/// The Panda's link lengths as the analytic solver uses them, read from the URDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PandaDims {
    /// Shoulder height: base → joint 2 (m).
    pub d1: f64,
    /// Upper arm: joint 2 → joint 3 along z3 (m).
    pub d3: f64,
    /// Elbow offset of joint 4 along x3 (m).
    pub a4: f64,
    /// Elbow offset of joint 5 along x4 (m, negative on the Panda).
    pub a5: f64,
    /// Forearm: joint 4 → joint 5 along y4 (m).
    pub d5: f64,
    /// Wrist offset of joint 7 along x6 (m).
    pub a7: f64,
    /// Flange: joint 7 → `panda_link8` along z7 (m).
    pub d_flange: f64,
}

/// Solutions for one value of q7, without allocation.
#[derive(Debug, Clone, Copy)]
pub struct AnalyticSolutions {
    q: [JointVector; MAX_SOLUTIONS],
    len: usize,
}

impl AnalyticSolutions {
    fn new() -> Self {
        Self {
            q: [[0.0; DOF]; MAX_SOLUTIONS],
            len: 0,
        }
    }

    fn push(&mut self, q: JointVector) {
        if self.len < MAX_SOLUTIONS {
            self.q[self.len] = q;
            self.len += 1;
        }
    }

    /// The solutions found.
    pub fn as_slice(&self) -> &[JointVector] {
        &self.q[..self.len]
    }

    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there is no solution.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Rotation about x by `a`.
fn rot_x(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::x_axis(), a).matrix()
}

/// Rotation about z by `a`.
fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The representative of `a` (modulo 2π) inside [lo, hi], if there is one.
fn wrap_into(a: f64, lo: f64, hi: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    let mut v = a.rem_euclid(TAU);
    if v > std::f64::consts::PI {
        v -= TAU;
    }
    [v, v - TAU, v + TAU]
        .into_iter()
        .find(|x| (lo..=hi).contains(x))
}

impl PandaDims {
    /// Reads the dimensions from the model and checks that its chain has the Panda's shape
    /// (every axis +z, the joint origins' rotations and zero offsets as on the Panda).
    pub fn from_model(model: &PandaModel) -> Result<Self> {
        use std::f64::consts::FRAC_PI_2;
        const TOL: f64 = 1e-6;
        // Expected rotation about x of each joint origin, and which translation entries
        // must be zero.
        let expected_rx = [
            0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
        ];
        let nonzero: [[bool; 3]; DOF] = [
            [false, false, true],
            [false, false, false],
            [false, true, false],
            [true, false, false],
            [true, true, false],
            [false, false, false],
            [true, false, false],
        ];
        for (i, joint) in model.joints.iter().enumerate() {
            if (joint.axis.into_inner() - Vector3::z()).norm() > TOL {
                return Err(KinematicsError::UnsupportedChain {
                    reason: format!("{} axis is not +z", joint.name),
                });
            }
            let want = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), expected_rx[i]);
            if joint.origin.rotation.angle_to(&want) > TOL {
                return Err(KinematicsError::UnsupportedChain {
                    reason: format!("{} origin rotation differs from the Panda's", joint.name),
                });
            }
            let t = joint.origin.translation.vector;
            for k in 0..3 {
                if !nonzero[i][k] && t[k].abs() > TOL {
                    return Err(KinematicsError::UnsupportedChain {
                        reason: format!(
                            "{} origin offset {:?} differs from the Panda's",
                            joint.name, t
                        ),
                    });
                }
            }
        }
        let f = &model.flange;
        if f.rotation.angle() > TOL || f.translation.x.abs() > TOL || f.translation.y.abs() > TOL {
            return Err(KinematicsError::UnsupportedChain {
                reason: "flange is not a pure offset along z7".into(),
            });
        }
        let t = |i: usize| model.joints[i].origin.translation.vector;
        Ok(Self {
            d1: t(0).z,
            d3: -t(2).y,
            a4: t(3).x,
            a5: t(4).x,
            d5: t(4).y,
            a7: t(6).x,
            d_flange: f.translation.z,
        })
    }

    /// Greatest distance from the shoulder (O2) to the wrist (O6) over q4 ∈ ℝ.
    pub fn max_shoulder_to_wrist(&self) -> f64 {
        let (k, p, q) = self.elbow_terms();
        (k + p.hypot(q)).sqrt()
    }

    /// |O2 − O6|² = k + p·cos q4 + q·sin q4.
    fn elbow_terms(&self) -> (f64, f64, f64) {
        let Self { d3, a4, a5, d5, .. } = *self;
        let k = a4 * a4 + d3 * d3 + a5 * a5 + d5 * d5;
        let p = 2.0 * (a4 * a5 + d3 * d5);
        let q = 2.0 * (a5 * d3 - a4 * d5);
        (k, p, q)
    }

    /// The shoulder centre O2 in the base frame.
    pub fn shoulder(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.d1)
    }
}

/// Every solution inside `limits` that puts `panda_link8` at `flange` with joint 7 at `q7`.
///
/// `q1_hint` is used for q1 where the shoulder is singular (q2 = 0, q1 and q3 coupled).
pub fn solve_flange(
    model: &PandaModel,
    dims: &PandaDims,
    limits: &JointLimits,
    flange: &Isometry3<f64>,
    q7: f64,
    q1_hint: f64,
) -> AnalyticSolutions {
    let mut out = AnalyticSolutions::new();
    if !(limits.q_min[6]..=limits.q_max[6]).contains(&q7) {
        return out;
    }
    let r7: Matrix3<f64> = *flange.rotation.to_rotation_matrix().matrix();
    let o7 = flange.translation.vector - dims.d_flange * r7.column(2);
    let r6 = r7 * rot_z(-q7) * rot_x(-std::f64::consts::FRAC_PI_2);
    let o6 = o7 - dims.a7 * r6.column(0);
    let v = dims.shoulder() - o6;

    // q4 from the elbow triangle.
    let (k, p, q) = dims.elbow_terms();
    let r = p.hypot(q);
    let rhs = v.norm_squared() - k;
    if rhs.abs() > r {
        return out;
    }
    let phi = q.atan2(p);
    let spread = (rhs / r).clamp(-1.0, 1.0).acos();
    let v6 = r6.transpose() * v;
    let r_xy = v6.x.hypot(v6.y);
    if r_xy < 1e-9 {
        return out;
    }
    let psi = v6.y.atan2(v6.x);
    for q4_raw in [phi + spread, phi - spread] {
        let Some(q4) = wrap_into(q4_raw, limits.q_min[3], limits.q_max[3]) else {
            continue;
        };
        let (s4, c4) = q4.sin_cos();
        let alpha = -dims.a4 * c4 - dims.d3 * s4 - dims.a5;
        let d = dims.a4 * s4 - dims.d3 * c4 - dims.d5;
        if d.abs() > r_xy || alpha.abs() < 1e-9 {
            continue;
        }
        let beta = (d / r_xy).asin();
        for q6_raw in [beta - psi, std::f64::consts::PI - beta - psi] {
            let Some(q6) = wrap_into(q6_raw, limits.q_min[5], limits.q_max[5]) else {
                continue;
            };
            let (s6, c6) = q6.sin_cos();
            let y4 = r6 * Vector3::new(s6, c6, 0.0);
            let x4 = (v - d * y4).normalize() * alpha.signum();
            let z4 = x4.cross(&y4);
            let x5 = r6 * (rot_z(-q6) * rot_x(-std::f64::consts::FRAC_PI_2)).column(0);
            let q5_raw = (-z4.dot(&x5)).atan2(x4.dot(&x5));
            let Some(q5) = wrap_into(q5_raw, limits.q_min[4], limits.q_max[4]) else {
                continue;
            };
            let z3 = s4 * x4 + c4 * y4;
            let x3 = c4 * x4 - s4 * y4;
            push_shoulder(
                model,
                limits,
                flange,
                [q4, q5, q6, q7],
                z3,
                x3,
                q1_hint,
                &mut out,
            );
        }
    }
    out
}

/// Adds the shoulder solutions (q1, q2, q3) for one elbow/wrist solution.
#[allow(clippy::too_many_arguments)]
fn push_shoulder(
    model: &PandaModel,
    limits: &JointLimits,
    flange: &Isometry3<f64>,
    [q4, q5, q6, q7]: [f64; 4],
    z3: Vector3<f64>,
    x3: Vector3<f64>,
    q1_hint: f64,
    out: &mut AnalyticSolutions,
) {
    let sxy = z3.x.hypot(z3.y);
    let branches: [(f64, f64); 2] = if sxy < 1e-9 {
        // Singular shoulder: q2 = 0 and q1 + q3 is all that matters.
        [(q1_hint, 0.0), (f64::NAN, f64::NAN)]
    } else {
        let q2 = z3.z.clamp(-1.0, 1.0).acos();
        [(z3.y.atan2(z3.x), q2), ((-z3.y).atan2(-z3.x), -q2)]
    };
    for (q1_raw, q2) in branches {
        if q2.is_nan() || !(limits.q_min[1]..=limits.q_max[1]).contains(&q2) {
            continue;
        }
        let Some(q1) = wrap_into(q1_raw, limits.q_min[0], limits.q_max[0]) else {
            continue;
        };
        let (s1, c1) = q1.sin_cos();
        let (s2, c2) = q2.sin_cos();
        let x2 = Vector3::new(c1 * c2, s1 * c2, -s2);
        let z2 = Vector3::new(-s1, c1, 0.0);
        let q3_raw = z2.dot(&x3).atan2(x2.dot(&x3));
        let Some(q3) = wrap_into(q3_raw, limits.q_min[2], limits.q_max[2]) else {
            continue;
        };
        let q = [q1, q2, q3, q4, q5, q6, q7];
        let (dp, dr) = pose_error(&model.flange_pose(&q), flange);
        if dp < VERIFY_TOLERANCE && dr < VERIFY_TOLERANCE {
            out.push(q);
        }
    }
}
