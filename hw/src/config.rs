//! `clutch-hw`'s settings: a JSON file (`--config FILE`, every field optional; docs/hw.md)
//! and command-line flags, which override it. Errors name the file, the field and why.

use std::path::{Path, PathBuf};

use kinematics::JointVector;
use kinematics::cell::Cell;
use serde::Deserialize;

use crate::adapter::AdapterConfig;
use crate::driver::faults::Fault;
use crate::driver::franka::{FrankaConfig, LimitsFrom};
use crate::driver::mock::{LinkTiming, MockConfig};
use crate::driver::wrist_camera::CameraSetup;
use crate::error::HwError;

/// The Panda's ready pose, where both drivers start unless told otherwise.
pub const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Which robot the adapter drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriverKind {
    /// The simulated robot (physics and camera).
    Sim,
    /// The mock Franka driver.
    Mock,
    /// A real Panda or FR3 over FCI (or franka-sim).
    Franka,
}

/// A fault in the file: `{"cycle": 3000, "fault": "estop"}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEntry {
    /// The cycle it happens at.
    pub cycle: u64,
    /// `estop`, `reflex`, `collision`, `link`, `frozen` or `frame`.
    pub fault: FaultName,
}

/// A fault's name in files and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultName {
    /// The emergency stop.
    Estop,
    /// A reflex.
    Reflex,
    /// A reflex in the first motion from the cycle on.
    Collision,
    /// The link to the controller drops.
    Link,
    /// The driver freezes.
    Frozen,
    /// A camera frame never comes.
    Frame,
}

impl FaultName {
    /// Parses `estop`, `reflex`, `collision`, `link`, `frozen` or `frame`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "estop" => Ok(Self::Estop),
            "reflex" => Ok(Self::Reflex),
            "collision" => Ok(Self::Collision),
            "link" => Ok(Self::Link),
            "frozen" => Ok(Self::Frozen),
            "frame" => Ok(Self::Frame),
            other => Err(format!(
                "unknown fault {other}; estop, reflex, collision, link, frozen or frame"
            )),
        }
    }

    fn fault(self) -> Fault {
        match self {
            Self::Estop => Fault::EmergencyStop,
            Self::Reflex => Fault::Reflex,
            Self::Collision => Fault::Collision,
            Self::Link => Fault::LinkLost,
            Self::Frozen => Fault::Frozen,
            Self::Frame => Fault::FrameLost,
        }
    }
}

/// The mock driver's section.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MockSection {
    /// Cycles a command takes to reach the robot.
    pub latency_cycles: u32,
    /// A late command takes up to this many more cycles …
    pub jitter_cycles: u32,
    /// … and a command is late with this probability.
    pub jitter_probability: f64,
    /// Probability that a command is lost.
    pub packet_loss: f64,
    /// Seed of the draws.
    pub seed: Option<u64>,
    /// Width of a pretend object between the fingers (m).
    pub held_width: Option<f64>,
}

/// Where the Franka driver takes the joint limits from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitsName {
    /// The URDF the robot serves.
    Robot,
    /// The Panda's published limits.
    Panda,
}

/// The Franka driver's section.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrankaSection {
    /// The robot's address (also `--robot HOST`).
    pub robot: Option<String>,
    /// `robot` (the URDF it serves) or `panda` (also `--robot-limits`).
    pub limits: LimitsName,
    /// Connect and home the Franka Hand.
    pub gripper: bool,
}

impl Default for FrankaSection {
    fn default() -> Self {
        Self {
            robot: None,
            limits: LimitsName::Robot,
            gripper: true,
        }
    }
}

/// The sim driver's section.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// Scene file on the table (relative to the config file); an empty table if absent.
    pub scene: Option<PathBuf>,
    /// One physics step every this many cycles.
    pub physics_every: u32,
    /// Add depth noise to camera frames.
    pub camera_noise: bool,
    /// Send the rendered instance masks with each frame; without them (as from a real
    /// depth camera) the executive segments the frames itself.
    pub camera_masks: bool,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            scene: None,
            physics_every: 4,
            camera_noise: true,
            camera_masks: true,
        }
    }
}

/// Everything `clutch-hw` is told, from the file and the flags.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HwConfig {
    /// The driver.
    pub driver: Option<DriverKind>,
    /// Run the loop under SCHED_FIFO at this priority.
    pub realtime_priority: Option<i32>,
    /// Stop after this many cycles.
    pub cycles: Option<u64>,
    /// Start configuration of the arm (rad).
    pub start: Option<JointVector>,
    /// The fault schedule (sim and mock drivers).
    pub faults: Vec<FaultEntry>,
    /// A scene file the wrist camera of the mock or Franka driver renders (relative to the
    /// config file; also `--camera sim:SCENE`); no camera if absent.
    pub camera_scene: Option<PathBuf>,
    /// The cell file (relative to the config file; also `--cell FILE`) whose `[camera]` the
    /// rendered frames come through: intrinsics and mount on the hand. Default: the simulated
    /// cell, cells/sim.toml.
    pub cell: Option<PathBuf>,
    /// Mock driver settings.
    pub mock: MockSection,
    /// Franka driver settings.
    pub franka: FrankaSection,
    /// Sim driver settings.
    pub sim: SimSection,
}

impl HwConfig {
    /// Reads a config file; relative paths in it resolve against its folder.
    pub fn load(path: &Path) -> Result<Self, HwError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| HwError::Config(format!("config {name}: {e}")))?;
        Self::from_json(&text, path)
    }

    /// Parses and checks the config file `text` of `path` (which names it in errors and
    /// whose folder relative paths resolve against).
    pub fn from_json(text: &str, path: &Path) -> Result<Self, HwError> {
        let name = path.display().to_string();
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut config: HwConfig = serde_path_to_error::deserialize(de)
            .map_err(|e| HwError::Config(format!("config {name}: {}: {}", e.path(), e.inner())))?;
        for file in [
            config.sim.scene.as_mut(),
            config.camera_scene.as_mut(),
            config.cell.as_mut(),
        ]
        .into_iter()
        .flatten()
        {
            if file.is_relative() {
                *file = path.parent().unwrap_or(Path::new(".")).join(&*file);
            }
        }
        config
            .check()
            .map_err(|e| HwError::Config(format!("config {name}: {e}")))?;
        Ok(config)
    }

    /// Checks the values' ranges; the field and why otherwise.
    pub fn check(&self) -> Result<(), String> {
        for (name, p) in [
            ("mock.packet_loss", self.mock.packet_loss),
            ("mock.jitter_probability", self.mock.jitter_probability),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{name}: {p} outside 0–1"));
            }
        }
        if self.sim.physics_every == 0 || self.sim.physics_every > 20 {
            return Err(format!(
                "sim.physics_every: {} outside 1–20",
                self.sim.physics_every
            ));
        }
        if let Some(q) = self.start
            && !q.iter().all(|v| v.is_finite())
        {
            return Err("start: not finite".into());
        }
        Ok(())
    }

    /// The wrist camera of the cell file (or of the simulated cell).
    pub fn camera(&self) -> Result<CameraSetup, HwError> {
        let cell = match &self.cell {
            Some(path) => Cell::load(path).map_err(|e| HwError::Config(e.to_string()))?,
            None => Cell::sim(),
        };
        Ok((&cell).into())
    }

    /// Adds a fault from the command line (`CYCLE:KIND`).
    pub fn add_fault(&mut self, spec: &str) -> Result<(), String> {
        let (cycle, kind) = spec
            .split_once(':')
            .ok_or_else(|| format!("--fault {spec}: expected CYCLE:KIND"))?;
        let cycle: u64 = cycle.parse().map_err(|e| format!("--fault {spec}: {e}"))?;
        let fault = FaultName::parse(kind).map_err(|e| format!("--fault {spec}: {e}"))?;
        self.faults.push(FaultEntry { cycle, fault });
        Ok(())
    }

    /// The adapter loop's settings.
    pub fn adapter(&self) -> AdapterConfig {
        AdapterConfig {
            max_cycles: self.cycles,
            realtime_priority: self.realtime_priority,
        }
    }

    /// The fault schedule as (cycle, fault).
    pub fn fault_schedule(&self) -> Vec<(u64, Fault)> {
        self.faults
            .iter()
            .map(|f| (f.cycle, f.fault.fault()))
            .collect()
    }

    /// The Franka driver's settings; an error when no robot is named.
    pub fn franka_config(&self) -> Result<FrankaConfig, String> {
        Ok(FrankaConfig {
            host: self
                .franka
                .robot
                .clone()
                .ok_or("the franka driver needs the robot's address: --robot HOST")?,
            limits: match self.franka.limits {
                LimitsName::Robot => LimitsFrom::Robot,
                LimitsName::Panda => LimitsFrom::Panda,
            },
            gripper: self.franka.gripper,
        })
    }

    /// The mock driver's settings.
    pub fn mock_config(&self) -> MockConfig {
        let defaults = LinkTiming::default();
        MockConfig {
            start: self.start.unwrap_or(READY),
            faults: self.fault_schedule(),
            timing: LinkTiming {
                latency_cycles: self.mock.latency_cycles,
                jitter_cycles: self.mock.jitter_cycles,
                jitter_probability: self.mock.jitter_probability,
                packet_loss: self.mock.packet_loss,
                seed: self.mock.seed.unwrap_or(defaults.seed),
            },
            held_width: self.mock.held_width,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<HwConfig, String> {
        let dir = std::env::temp_dir().join(format!("clutch-hw-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("hw.json");
        std::fs::write(&path, text).unwrap();
        HwConfig::load(&path).map_err(|e| e.to_string())
    }

    #[test]
    fn files_are_read_and_errors_name_the_field() {
        let c = parse(
            r#"{"driver": "mock", "realtime_priority": 80,
                "faults": [{"cycle": 3000, "fault": "estop"}], "mock": {"latency_cycles": 2},
                "sim": {"scene": "scene.json"}, "franka": {"robot": "172.16.0.2", "limits": "panda"}}"#,
        )
        .unwrap();
        assert_eq!(c.driver, Some(DriverKind::Mock));
        assert_eq!(c.adapter().realtime_priority, Some(80));
        let mock = c.mock_config();
        assert_eq!(mock.timing.latency_cycles, 2);
        assert_eq!(mock.faults, [(3000, Fault::EmergencyStop)]);
        let franka = c.franka_config().unwrap();
        assert_eq!(franka.host, "172.16.0.2");
        assert_eq!((franka.limits, franka.gripper), (LimitsFrom::Panda, true));
        let e = HwConfig::default().franka_config().unwrap_err();
        assert!(e.contains("--robot"), "{e}");
        assert!(c.sim.scene.unwrap().ends_with(
            "clutch-hw-config-".to_string() + &std::process::id().to_string() + "/scene.json"
        ));
        let e = parse(r#"{"faults": [{"cycle": 1, "fault": "boom"}]}"#).unwrap_err();
        assert!(e.contains("faults[0].fault"), "{e}");
        let e = parse(r#"{"watchdog_ms": 3}"#).unwrap_err();
        assert!(e.contains("unknown field"), "{e}");
        let e = parse(r#"{"mock": {"packet_loss": 2.0}}"#).unwrap_err();
        assert!(e.contains("mock.packet_loss"), "{e}");
        let e = parse(r#"{"driver": "sim""#).unwrap_err();
        assert!(e.contains("EOF"), "{e}");
    }
}
