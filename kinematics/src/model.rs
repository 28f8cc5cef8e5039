//! The Panda model loaded from its URDF: the arm's serial chain, the hand, and the collision
//! meshes each link carries.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{KinematicsError, Result};
use crate::limits::{DOF, FRANKA_LIMITS, JointLimits};

/// The links whose poses the model knows, in chain order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Link {
    /// The base, `panda_link0` (the world frame).
    Link0,
    /// `panda_link1`.
    Link1,
    /// `panda_link2`.
    Link2,
    /// `panda_link3`.
    Link3,
    /// `panda_link4`.
    Link4,
    /// `panda_link5`.
    Link5,
    /// `panda_link6`.
    Link6,
    /// `panda_link7`.
    Link7,
    /// The flange, `panda_link8`.
    Link8,
    /// The Franka Hand, `panda_hand`.
    Hand,
    /// `panda_leftfinger`.
    LeftFinger,
    /// `panda_rightfinger`.
    RightFinger,
    /// The tool centre point between the fingertips, `panda_grasptarget`.
    GraspTarget,
}

impl Link {
    /// Number of links.
    pub const COUNT: usize = 13;
    /// Every link, in chain order.
    pub const ALL: [Link; Link::COUNT] = [
        Link::Link0,
        Link::Link1,
        Link::Link2,
        Link::Link3,
        Link::Link4,
        Link::Link5,
        Link::Link6,
        Link::Link7,
        Link::Link8,
        Link::Hand,
        Link::LeftFinger,
        Link::RightFinger,
        Link::GraspTarget,
    ];

    /// The link's index in [`Link::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The link's name in the URDF.
    pub fn urdf_name(self) -> &'static str {
        match self {
            Link::Link0 => "panda_link0",
            Link::Link1 => "panda_link1",
            Link::Link2 => "panda_link2",
            Link::Link3 => "panda_link3",
            Link::Link4 => "panda_link4",
            Link::Link5 => "panda_link5",
            Link::Link6 => "panda_link6",
            Link::Link7 => "panda_link7",
            Link::Link8 => "panda_link8",
            Link::Hand => "panda_hand",
            Link::LeftFinger => "panda_leftfinger",
            Link::RightFinger => "panda_rightfinger",
            Link::GraspTarget => "panda_grasptarget",
        }
    }
}

/// A revolute joint of the arm: its fixed origin in the parent link and its axis.
#[derive(Debug, Clone)]
pub struct RevoluteJoint {
    /// The joint's name in the URDF.
    pub name: String,
    /// Pose of the child link at q = 0, in the parent link's frame.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the child link's frame.
    pub axis: Unit<Vector3<f64>>,
}

/// A prismatic finger joint: origin in the hand frame and the direction the finger opens.
#[derive(Debug, Clone)]
pub struct FingerJoint {
    /// The joint's name in the URDF.
    pub name: String,
    /// Pose of the finger at zero travel, in the hand frame.
    pub origin: Isometry3<f64>,
    /// Opening direction in the hand frame.
    pub axis: Unit<Vector3<f64>>,
}

/// A collision mesh of one link, as the URDF lists it.
#[derive(Debug, Clone)]
pub struct CollisionMesh {
    /// Resolved path of the mesh file.
    pub file: PathBuf,
    /// Pose of the mesh in the link frame.
    pub origin: Isometry3<f64>,
    /// Per-axis scale of the mesh.
    pub scale: Vector3<f64>,
}

/// The Panda as the URDF describes it.
#[derive(Debug, Clone)]
pub struct PandaModel {
    urdf: PathBuf,
    /// The seven arm joints, `panda_joint1` … `panda_joint7`.
    pub joints: [RevoluteJoint; DOF],
    /// `panda_link7` → `panda_link8`.
    pub flange: Isometry3<f64>,
    /// `panda_link8` → `panda_hand`.
    pub hand: Isometry3<f64>,
    /// The left and right finger joints.
    pub fingers: [FingerJoint; 2],
    /// Travel of each finger (m): the opening is twice this.
    pub finger_travel: f64,
    /// `panda_hand` → `panda_grasptarget`.
    pub grasp_target: Isometry3<f64>,
    /// Collision meshes per link, indexed by [`Link::index`].
    pub collision: Vec<Vec<CollisionMesh>>,
    /// Franka's position, velocity, acceleration, jerk and torque limits.
    pub limits: JointLimits,
}

/// Where the Panda URDF shipped with clutch lies in a source checkout.
pub fn default_urdf_path() -> PathBuf {
    if let Some(dir) = std::env::var_os("CLUTCH_ASSETS") {
        return PathBuf::from(dir).join("franka_panda/panda.urdf");
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/franka_panda/panda.urdf")
}

impl PandaModel {
    /// Loads the model from the URDF shipped in `assets/` (or under `$CLUTCH_ASSETS`).
    pub fn load_default() -> Result<Self> {
        Self::load(default_urdf_path())
    }

    /// Loads the model from a URDF file; mesh paths resolve relative to the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let file = path.as_ref().to_path_buf();
        let text = std::fs::read_to_string(&file).map_err(|e| KinematicsError::UrdfRead {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        crate::urdf_check::check_urdf_text(&text, &file)?;
        let robot = urdf_rs::read_from_string(&text).map_err(|e| KinematicsError::UrdfElement {
            file: file.clone(),
            element: "robot".into(),
            reason: e.to_string(),
        })?;
        Self::from_urdf(&robot, &file)
    }

    /// Builds the model from a parsed URDF whose file was `file`.
    pub fn from_urdf(robot: &urdf_rs::Robot, file: &Path) -> Result<Self> {
        let loader = UrdfReader { robot, file };
        let mut joints = Vec::with_capacity(DOF);
        for (i, pair) in Link::ALL[..=DOF].windows(2).enumerate() {
            let j = loader.joint(&format!("panda_joint{}", i + 1), pair[0], pair[1])?;
            loader.expect_type(j, urdf_rs::JointType::Revolute)?;
            joints.push(RevoluteJoint {
                name: j.name.clone(),
                origin: loader.pose(j)?,
                axis: loader.axis(j)?,
            });
        }
        let flange = loader.joint("panda_joint8", Link::Link7, Link::Link8)?;
        loader.expect_type(flange, urdf_rs::JointType::Fixed)?;
        let hand = loader.joint("panda_hand_joint", Link::Link8, Link::Hand)?;
        loader.expect_type(hand, urdf_rs::JointType::Fixed)?;
        let target = loader.joint("panda_grasptarget_hand", Link::Hand, Link::GraspTarget)?;
        loader.expect_type(target, urdf_rs::JointType::Fixed)?;
        let left = loader.joint("panda_finger_joint1", Link::Hand, Link::LeftFinger)?;
        let right = loader.joint("panda_finger_joint2", Link::Hand, Link::RightFinger)?;
        let mut fingers = Vec::with_capacity(2);
        for j in [left, right] {
            loader.expect_type(j, urdf_rs::JointType::Prismatic)?;
            fingers.push(FingerJoint {
                name: j.name.clone(),
                origin: loader.pose(j)?,
                axis: loader.axis(j)?,
            });
        }
        let finger_travel = left.limit.upper;
        if !(finger_travel.is_finite() && finger_travel > 0.0 && finger_travel < 0.2) {
            return Err(loader.element_error(
                &format!("joint {}/limit", left.name),
                format!("finger travel {finger_travel} m is not in (0, 0.2)"),
            ));
        }
        let collision = Link::ALL
            .iter()
            .map(|&l| loader.collision_meshes(l))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            urdf: file.to_path_buf(),
            joints: joints.try_into().expect("exactly seven joints were pushed"),
            flange: loader.pose(flange)?,
            hand: loader.pose(hand)?,
            fingers: fingers.try_into().expect("exactly two fingers were pushed"),
            finger_travel,
            grasp_target: loader.pose(target)?,
            collision,
            limits: FRANKA_LIMITS,
        })
    }

    /// The URDF file this model came from.
    pub fn urdf_path(&self) -> &Path {
        &self.urdf
    }

    /// The widest gripper opening (m), both fingers fully open.
    pub fn max_opening(&self) -> f64 {
        2.0 * self.finger_travel
    }

    /// Checks a gripper opening against the hand's range.
    pub fn check_opening(&self, opening: f64) -> Result<f64> {
        if !opening.is_finite() {
            return Err(KinematicsError::NonFinite {
                what: "gripper opening".into(),
                value: opening,
            });
        }
        if !(0.0..=self.max_opening()).contains(&opening) {
            return Err(KinematicsError::OpeningOutOfRange {
                value: opening,
                max: self.max_opening(),
            });
        }
        Ok(opening)
    }
}

/// Reads the parts of a URDF the model needs, naming the element in every error.
struct UrdfReader<'a> {
    robot: &'a urdf_rs::Robot,
    file: &'a Path,
}

impl UrdfReader<'_> {
    fn element_error(&self, element: &str, reason: String) -> KinematicsError {
        KinematicsError::UrdfElement {
            file: self.file.to_path_buf(),
            element: element.to_string(),
            reason,
        }
    }

    fn joint(&self, name: &str, parent: Link, child: Link) -> Result<&urdf_rs::Joint> {
        let joint = self
            .robot
            .joints
            .iter()
            .find(|j| j.name == name)
            .ok_or_else(|| self.element_error(&format!("joint {name}"), "missing".into()))?;
        if joint.parent.link != parent.urdf_name() || joint.child.link != child.urdf_name() {
            return Err(self.element_error(
                &format!("joint {name}"),
                format!(
                    "connects {} → {}, expected {} → {}",
                    joint.parent.link,
                    joint.child.link,
                    parent.urdf_name(),
                    child.urdf_name()
                ),
            ));
        }
        Ok(joint)
    }

    fn expect_type(&self, joint: &urdf_rs::Joint, kind: urdf_rs::JointType) -> Result<()> {
        if std::mem::discriminant(&joint.joint_type) != std::mem::discriminant(&kind) {
            return Err(self.element_error(
                &format!("joint {}", joint.name),
                format!("type is {:?}, expected {:?}", joint.joint_type, kind),
            ));
        }
        Ok(())
    }

    fn pose(&self, joint: &urdf_rs::Joint) -> Result<Isometry3<f64>> {
        origin_to_isometry(&joint.origin)
            .map_err(|reason| self.element_error(&format!("joint {}/origin", joint.name), reason))
    }

    fn axis(&self, joint: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>> {
        let v = Vector3::from(joint.axis.xyz.0);
        if !v.iter().all(|x| x.is_finite()) || v.norm() < 1e-9 {
            return Err(self.element_error(
                &format!("joint {}/axis", joint.name),
                format!("axis {:?} is not a usable direction", joint.axis.xyz.0),
            ));
        }
        Ok(Unit::new_normalize(v))
    }

    fn collision_meshes(&self, link: Link) -> Result<Vec<CollisionMesh>> {
        let name = link.urdf_name();
        let Some(l) = self.robot.links.iter().find(|l| l.name == name) else {
            return Err(self.element_error(&format!("link {name}"), "missing".into()));
        };
        let mut out = Vec::new();
        for c in &l.collision {
            let element = format!("link {name}/collision");
            let urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry else {
                return Err(self.element_error(
                    &element,
                    format!("only mesh geometry is supported, found {:?}", c.geometry),
                ));
            };
            let origin = origin_to_isometry(&c.origin)
                .map_err(|r| self.element_error(&format!("{element}/origin"), r))?;
            let scale = scale
                .as_ref()
                .map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0));
            if !scale.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(self.element_error(
                    &format!("{element}/geometry/mesh"),
                    format!("scale {scale:?} must be positive"),
                ));
            }
            let file = resolve_mesh_path(self.file, filename).ok_or_else(|| {
                self.element_error(
                    &format!("{element}/geometry/mesh"),
                    format!("mesh file {filename} not found next to the URDF"),
                )
            })?;
            out.push(CollisionMesh {
                file,
                origin,
                scale,
            });
        }
        Ok(out)
    }
}

/// Converts a URDF origin (xyz, roll-pitch-yaw) into an isometry.
fn origin_to_isometry(origin: &urdf_rs::Pose) -> std::result::Result<Isometry3<f64>, String> {
    let [x, y, z] = origin.xyz.0;
    let [r, p, yaw] = origin.rpy.0;
    if ![x, y, z, r, p, yaw].iter().all(|v| v.is_finite()) {
        return Err(format!(
            "xyz {:?} rpy {:?} must be finite",
            origin.xyz.0, origin.rpy.0
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    ))
}

/// Resolves a URDF mesh reference (`package://…`, `file://…` or a relative path) against the
/// URDF's folder; `None` when no such file exists.
fn resolve_mesh_path(urdf: &Path, reference: &str) -> Option<PathBuf> {
    let base = urdf.parent().unwrap_or(Path::new("."));
    let candidates: Vec<PathBuf> = if let Some(rest) = reference.strip_prefix("package://") {
        // Either relative to the URDF's folder, or `package://<pkg>/…` with the package
        // being that folder.
        let mut c = vec![base.join(rest)];
        if let Some((_, tail)) = rest.split_once('/') {
            c.push(base.join(tail));
        }
        c
    } else if let Some(abs) = reference.strip_prefix("file://") {
        vec![PathBuf::from(abs)]
    } else {
        vec![base.join(reference)]
    };
    candidates.into_iter().find(|p| p.is_file())
}
