//! The Rerun recording of a run (`clutch demo --rerun FILE`), on one timeline, `run`, in
//! seconds from the executive's start: every transition as a text log, each observation's
//! labelled cloud, each planning's grasps coloured by score with the chosen one, and the arm
//! as a skeleton through its links at 20 Hz while it moves. It is written to `FILE.part` and
//! renamed to `FILE` once complete, so a run that dies leaves no file that looks whole.

use std::path::{Path, PathBuf};

use hw::messages::RobotState;
use kinematics::camera::LabelImage;
use kinematics::fk::LinkPoses;
use kinematics::gripper::Grasp;
use kinematics::{Link, PandaModel};
use perception::cloud::LabeledCloud;
use planner::grasp::ranking::ScoredGrasp;
use re_sdk::{AsComponents, RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::{LineStrips3D, Points3D, TextLog};
use re_sdk_types::components::Color;

use crate::pick::report::Transition;
use crate::plan_pictures::{fingertips, score_colour};

/// The timeline every entry is logged on.
const TIMELINE: &str = "run";

/// Most points of a cloud logged per planning.
const CLOUD_POINTS: usize = 40_000;

/// Arm poses logged per second of motion.
const ARM_RATE: usize = 20;

/// What can go wrong writing the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// Rerun's SDK refused.
    #[error("rerun recording {path}: {reason}")]
    Rerun {
        /// The file being written.
        path: PathBuf,
        /// What the SDK said.
        reason: String,
    },
}

/// An open recording.
pub struct Recording {
    stream: RecordingStream,
    part: PathBuf,
    path: PathBuf,
    /// The first logging error, reported by [`Recording::finish`].
    failed: Option<String>,
}

impl Recording {
    /// Starts a recording that [`Recording::finish`] leaves at `path`.
    pub fn create(path: &Path) -> Result<Self, RecordingError> {
        let mut part = path.as_os_str().to_owned();
        part.push(".part");
        let part = PathBuf::from(part);
        let stream = RecordingStreamBuilder::new("clutch")
            .save(&part)
            .map_err(|e| RecordingError::Rerun {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })?;
        Ok(Self {
            stream,
            part,
            path: path.to_path_buf(),
            failed: None,
        })
    }

    /// Logs `what` at `at` seconds, keeping the first error.
    fn log(&mut self, at: f64, entity: &str, what: &impl AsComponents) {
        self.stream.set_duration_secs(TIMELINE, at);
        if let Err(e) = self.stream.log(entity, what)
            && self.failed.is_none()
        {
            self.failed = Some(e.to_string());
        }
    }

    /// A transition of the state machine.
    pub fn transition(&mut self, t: &Transition) {
        let text = format!("{:?} → {:?}: {}", t.from, t.to, t.reason);
        self.log(t.at, "executive/log", &TextLog::new(text));
    }

    /// One planning at `at`: the observed cloud (the target blue, the table grey, other
    /// objects by label; thinned to [`CLOUD_POINTS`]), the grasps of positive quality across their fingertips coloured
    /// from red (score 0) to green (1), and the chosen one white.
    pub fn planning(
        &mut self,
        at: f64,
        cloud: &LabeledCloud,
        target: u16,
        ranked: &[ScoredGrasp],
        chosen: Option<&Grasp>,
        tcp_depth: f64,
    ) {
        // Every k-th point, at most CLOUD_POINTS of them: the picture, not the data.
        let step = cloud.points.len().div_ceil(CLOUD_POINTS).max(1);
        let colours = cloud.labels.iter().step_by(step).map(|&l| match l {
            _ if l == target => Color::from_rgb(70, 110, 220),
            LabelImage::TABLE | LabelImage::NONE => Color::from_rgb(120, 120, 120),
            other => {
                let k = u32::from(other).wrapping_mul(2_654_435_761);
                Color::from_rgb((k >> 24) as u8 | 64, (k >> 16) as u8 | 64, 60)
            }
        });
        let points = Points3D::new(cloud.points.iter().step_by(step).map(|p| [p.x, p.y, p.z]))
            .with_colors(colours.collect::<Vec<_>>())
            .with_radii([0.002]);
        self.log(at, "world/cloud", &points);
        let shown: Vec<&ScoredGrasp> = ranked.iter().filter(|s| s.quality > 0.0).collect();
        let strips = LineStrips3D::new(shown.iter().map(|s| tips(&s.grasp, tcp_depth)))
            .with_colors(shown.iter().map(|s| {
                let [r, g, b] = score_colour(s.score);
                Color::from_rgb(r, g, b)
            }));
        self.log(at, "world/grasps", &strips);
        let chosen = LineStrips3D::new(chosen.map(|g| tips(g, tcp_depth)))
            .with_colors([Color::from_rgb(255, 255, 255)])
            .with_radii([0.003]);
        self.log(at, "world/chosen_grasp", &chosen);
    }

    /// A motion that started at `at` seconds: the arm's skeleton every 1/[`ARM_RATE`] s of
    /// the robot's `states` (one per 1 kHz cycle), its fingers at `opening`.
    pub fn motion(&mut self, at: f64, states: &[RobotState], model: &PandaModel, opening: f64) {
        let every = 1000 / ARM_RATE;
        for (k, state) in states.iter().enumerate() {
            if k % every != 0 && k + 1 != states.len() {
                continue;
            }
            let skeleton = skeleton(&model.link_poses(&state.q, opening));
            self.log(
                at + k as f64 * 1e-3,
                "world/arm",
                &LineStrips3D::new(skeleton).with_colors([Color::from_rgb(240, 160, 40)]),
            );
        }
    }

    /// Flushes the recording and moves it to its name.
    pub fn finish(self) -> Result<PathBuf, RecordingError> {
        let fail = |reason: String| RecordingError::Rerun {
            path: self.path.clone(),
            reason,
        };
        if let Some(reason) = self.failed.clone() {
            return Err(fail(reason));
        }
        self.stream
            .flush_blocking()
            .map_err(|e| fail(e.to_string()))?;
        drop(self.stream);
        std::fs::rename(&self.part, &self.path).map_err(|e| fail(e.to_string()))?;
        Ok(self.path)
    }
}

/// The arm as two strips: the chain of link origins from the base to the hand, and the
/// fingers across the hand.
fn skeleton(poses: &LinkPoses) -> [Vec<[f32; 3]>; 2] {
    let at = |l: Link| {
        let v = poses.get(l).translation.vector.cast::<f32>();
        [v.x, v.y, v.z]
    };
    let chain = Link::ALL
        .iter()
        .copied()
        .filter(|l| !matches!(l, Link::LeftFinger | Link::RightFinger))
        .map(at)
        .collect();
    let fingers = vec![at(Link::LeftFinger), at(Link::Hand), at(Link::RightFinger)];
    [chain, fingers]
}

/// The fingertip centres of `grasp` as a strip.
fn tips(grasp: &Grasp, tcp_depth: f64) -> [[f32; 3]; 2] {
    fingertips(grasp, tcp_depth).map(|p| [p.x as f32, p.y as f32, p.z as f32])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pick::Stage;

    #[test]
    fn a_finished_recording_is_a_rerun_file_and_nothing_else_is_left() {
        let dir = std::env::temp_dir().join(format!("clutch-recording-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.rrd");
        let mut r = Recording::create(&path).unwrap();
        r.transition(&Transition {
            from: Stage::Idle,
            to: Stage::Observe,
            reason: "attempt 1 on object 1".into(),
            at: 0.5,
            target: Some(2),
        });
        let model = PandaModel::load_default().unwrap();
        let states = vec![RobotState::zeroed(); 120];
        r.motion(1.0, &states, &model, 0.08);
        assert!(!path.exists(), "the file appears only when complete");
        assert_eq!(r.finish().unwrap(), path);
        let bytes = std::fs::read(&path).unwrap();
        assert!(
            bytes.len() > 100 && bytes.starts_with(b"RR"),
            "{:?}",
            &bytes[..8]
        );
        assert!(!dir.join("run.rrd.part").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
