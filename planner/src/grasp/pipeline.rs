//! One target's grasp planning from one observation: clouds, proposals, scores, ranking.
//! The learned cascade is the default; the geometric baselines stay for comparison.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use kinematics::gripper::Gripper;
use std::time::Instant;

use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Point3};
use perception::cloud::depth_to_cloud;
use perception::observation::{TargetClouds, TargetConfig, perceive_target};
use perception::visibility::View;

use super::collision::voxel::{VoxelChecker, VoxelConfig};
use super::learned::refine::Refinement;
use super::learned::sampler::OPEN;
use super::learned::{Clouds, Models, Need};
use super::quality::{BetweenFingers, GatePoints};
use super::ranking::{ScoredGrasp, rank};
use super::sampler::SurfaceNormalSampler;
use super::standoff::TableStandoff;
use crate::error::{PlannerError, Result};
use crate::threads::{cores, in_shares};

/// A grasp-planning method: sampler + scorers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's cascade: VAE sampler (with surface-normal proposals beside its own),
    /// evaluator, Metropolis–Hastings, CollisionNet.
    Cascaded,
    /// The cascade with the voxel checker in place of CollisionNet.
    CascadedVoxel,
    /// The cascade with the surface-normal sampler in place of the VAE.
    SurfaceNormalCollisionNet,
    /// VAE sampler, one evaluator P(S, ¬C | X, g) with the target mask, refinement.
    SingleStage,
    /// A VAE on the whole scene crop and P(S, ¬C | X, g) without the mask, refinement.
    InstanceAgnostic,
    /// Geometric baseline: surface-normal sampler, points-between-fingers quality, voxel
    /// checker on the clutter (target excluded).
    Geometric,
    /// As `Geometric`, with the target's own cubes in the checker too.
    GeometricWithTarget,
    /// Surface-normal sampler and quality, no collision check.
    GeometricFree,
}

impl Method {
    /// Every method, in the order of the command line.
    pub const ALL: [Method; 8] = [
        Method::Cascaded,
        Method::CascadedVoxel,
        Method::SurfaceNormalCollisionNet,
        Method::SingleStage,
        Method::InstanceAgnostic,
        Method::Geometric,
        Method::GeometricWithTarget,
        Method::GeometricFree,
    ];

    /// The method's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Cascaded => "cascaded",
            Method::CascadedVoxel => "voxel",
            Method::SurfaceNormalCollisionNet => "surface-normal",
            Method::SingleStage => "single-stage",
            Method::InstanceAgnostic => "instance-agnostic",
            Method::Geometric => "geometric",
            Method::GeometricWithTarget => "geometric-target",
            Method::GeometricFree => "geometric-free",
        }
    }

    /// The method called `name`.
    pub fn from_name(name: &str) -> Result<Method> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| PlannerError::InvalidInput {
                what: "method".into(),
                reason: format!(
                    "unknown method {name:?}; known: {}",
                    Self::ALL.map(|m| m.name()).join(", ")
                ),
            })
    }

    /// The networks the method runs.
    pub fn needs(self) -> &'static [Need] {
        match self {
            Method::Cascaded => &[Need::Sampler, Need::Evaluator, Need::CollisionNet],
            Method::CascadedVoxel => &[Need::Sampler, Need::Evaluator],
            Method::SurfaceNormalCollisionNet => &[Need::Evaluator, Need::CollisionNet],
            Method::SingleStage => &[Need::Sampler, Need::SingleStage],
            Method::InstanceAgnostic => &[Need::SamplerAgnostic, Need::SingleStageAgnostic],
            Method::Geometric | Method::GeometricWithTarget | Method::GeometricFree => &[],
        }
    }

    /// Loads the networks of every method in `methods` from `dir` (none for geometric ones).
    pub fn load_models(methods: &[Method], dir: &std::path::Path) -> Result<Models> {
        let mut unique: Vec<Need> = Vec::new();
        for n in methods.iter().flat_map(|m| m.needs()) {
            if !unique.contains(n) {
                unique.push(*n);
            }
        }
        Models::load(dir, &unique)
    }
}

/// How far apart the seeds of successive sampling rounds are.
const ROUND_SEED_STEP: u64 = 0x9E37_79B9_7F4A_7C15;

/// Settings of the learned cascade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnedConfig {
    /// Latents sampled (one batch).
    pub samples: usize,
    /// Surface-normal proposals added to the VAE's for the methods that sample with it on
    /// the target (cascaded, voxel, single-stage): proposals square to the faces the camera
    /// sees, for the shapes whose grasps the VAE never learned; the evaluator ranks both.
    pub surface_normal_proposals: usize,
    /// Metropolis–Hastings refinement.
    pub refinement: Refinement,
    /// Grasps whose evaluator probability is below this are dropped before the collision
    /// scorer. The ranking puts the better grasps first either way; the threshold decides
    /// which of the rest may still be chosen when the clutter rules those out. On low
    /// objects (plates and polytopes 1–3 cm tall) the grasps from above that the table
    /// standoff moved up to the table score 0.3–0.5, and held in 76 % of their trials where
    /// they held the target across (seed 1, `clutch eval --families polytope`).
    pub quality_threshold: f64,
    /// Most rounds of sampling, refinement and collision scoring: while fewer than
    /// `enough_kept` of the grasps so far pass `quality_threshold` and stay under
    /// `collision_threshold`, another round samples `samples` latents and
    /// `surface_normal_proposals` more with another seed (1: one round only).
    pub rounds: usize,
    /// Grasps kept and clear of the clutter that end the sampling rounds.
    pub enough_kept: usize,
    /// Grasps whose collision probability is at or above this score 0: the collision scorer
    /// classes them as colliding (they keep their collision score, which blocker ranking
    /// reads).
    pub collision_threshold: f64,
}

impl LearnedConfig {
    /// True for a grasp the evaluator keeps (`quality` at or above `quality_threshold`) and
    /// the collision scorer finds clear (`collision` under `collision_threshold`).
    pub fn keeps_clear(&self, quality: f64, collision: f64) -> bool {
        quality >= self.quality_threshold && collision < self.collision_threshold
    }
}

impl Default for LearnedConfig {
    fn default() -> Self {
        LearnedConfig {
            samples: 200,
            surface_normal_proposals: 100,
            refinement: Refinement::default(),
            quality_threshold: 0.3,
            rounds: 3,
            enough_kept: 20,
            collision_threshold: 0.5,
        }
    }
}

/// One observation from the wrist camera.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Depth image.
    pub depth: &'a DepthImage,
    /// Instance labels of the same size.
    pub labels: &'a LabelImage,
    /// The camera's intrinsics.
    pub intrinsics: &'a Intrinsics,
    /// World ← optical frame.
    pub camera: Isometry3<f64>,
}

/// Settings of grasp planning.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GraspPlanConfig {
    /// Clouds of the target.
    pub target: TargetConfig,
    /// The sampler.
    pub sampler: SurfaceNormalSampler,
    /// The quality score.
    pub quality: BetweenFingers,
    /// The voxel checker.
    pub voxel: VoxelConfig,
    /// The learned cascade.
    pub learned: LearnedConfig,
    /// Grasps moved clear of the table.
    pub standoff: TableStandoff,
}

impl GraspPlanConfig {
    /// The lowest quality of the grasps whose collision `method` scores: the learned methods
    /// pass the collision scorer only the grasps their evaluator keeps (the others carry a
    /// collision of 1, unscored); the geometric ones check every grasp.
    pub fn collision_scored_from(&self, method: Method) -> f64 {
        if method.needs().is_empty() {
            0.0
        } else {
            self.learned.quality_threshold
        }
    }
}

/// Where planning time went (s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanTiming {
    /// Depth image → cloud → table plane, target cloud and scene crop.
    pub perception: f64,
    /// Proposals (the sampler's encoder and decoder, or the surface-normal sampler); the
    /// learned scorers' encoders run beside them, on a second thread.
    pub sampling: f64,
    /// The evaluator: first scores, the refinement's iterations, the openings and the
    /// table standoff, and the further sampling rounds of a target with few grasps kept.
    pub evaluation: f64,
    /// The collision scorer's head on the surviving grasps, and the final ranking.
    pub collision: f64,
}

/// What grasp planning produced.
#[derive(Debug, Clone)]
pub struct GraspPlan {
    /// The target's clouds.
    pub clouds: TargetClouds,
    /// Every proposal with its scores, best first.
    pub ranked: Vec<ScoredGrasp>,
    /// Where the time went.
    pub timing: PlanTiming,
    /// What the camera saw, to tell where a grasp's fingers would go into space it could not
    /// see; None where that is not known (every place counts as seen).
    pub view: Option<View>,
}

/// Plans grasps for the object labelled `target` in `observation` with `method`, whose
/// networks `models` holds (see [`Method::load_models`]).
pub fn plan_grasps(
    observation: &Observation<'_>,
    target: u16,
    method: Method,
    gripper: &Gripper,
    config: &GraspPlanConfig,
    models: &Models,
) -> Result<GraspPlan> {
    let started = Instant::now();
    let cloud = depth_to_cloud(
        observation.depth,
        Some(observation.labels),
        observation.intrinsics,
        &observation.camera,
    )
    .map_err(|e| PlannerError::InvalidInput {
        what: "observation".into(),
        reason: e.to_string(),
    })?;
    let clouds = perceive_target(&cloud, target, &config.target).map_err(|e| {
        PlannerError::InvalidInput {
            what: "target".into(),
            reason: e.to_string(),
        }
    })?;
    let eye: Point3<f32> = Point3::from(observation.camera.translation.vector.cast::<f32>());
    let mut timing = PlanTiming {
        perception: started.elapsed().as_secs_f64(),
        ..PlanTiming::default()
    };
    let ranked = match method {
        Method::Geometric | Method::GeometricWithTarget | Method::GeometricFree => {
            plan_geometric(&clouds, target, method, gripper, config, &eye, &mut timing)
        }
        _ => plan_learned(
            &clouds,
            target,
            method,
            gripper,
            config,
            models,
            &eye,
            &mut timing,
        )?,
    };
    Ok(GraspPlan {
        clouds,
        ranked,
        timing,
        view: Some(View::new(
            observation.depth,
            observation.intrinsics,
            &observation.camera,
        )),
    })
}

/// The geometric baselines.
fn plan_geometric(
    clouds: &TargetClouds,
    target: u16,
    method: Method,
    gripper: &Gripper,
    config: &GraspPlanConfig,
    eye: &Point3<f32>,
    timing: &mut PlanTiming,
) -> Vec<ScoredGrasp> {
    let mut clock = Instant::now();
    let object = GatePoints::new(&clouds.object);
    let grasps: Vec<_> = config
        .sampler
        .sample(&clouds.object, eye)
        .iter()
        .map(|g| {
            let g = config.quality.preshape(g, &object);
            config.standoff.apply(gripper, &g, &clouds.plane)
        })
        .collect();
    timing.sampling = lap(&mut clock);
    let quality: Vec<f64> = grasps
        .iter()
        .map(|g| config.quality.score(g, &object))
        .collect();
    timing.evaluation = lap(&mut clock);
    let collision: Vec<f64> = match method {
        Method::GeometricFree => vec![0.0; grasps.len()],
        _ => {
            let checker = VoxelChecker::new(&clouds.cloud, target, &clouds.plane, &config.voxel);
            let with_target = method == Method::GeometricWithTarget;
            grasps
                .iter()
                .map(|g| checker.collision(gripper, g, with_target))
                .collect()
        }
    };
    // The voxel checker's collision is 0 or 1: a colliding grasp scores 0 either way.
    let ranked = rank(&grasps, &quality, &collision, 1.0);
    timing.collision = lap(&mut clock);
    ranked
}

/// Seconds since `clock`, which restarts.
fn lap(clock: &mut Instant) -> f64 {
    let s = clock.elapsed().as_secs_f64();
    *clock = Instant::now();
    s
}

/// The network `need` of `models`, or an error that says how to get it.
fn loaded<T>(model: &Option<T>, need: Need, method: Method) -> Result<&T> {
    model.as_ref().ok_or_else(|| PlannerError::Model {
        path: need.name().into(),
        reason: format!(
            "method {} needs this network and it was not loaded (Method::load_models)",
            method.name()
        ),
    })
}

/// The learned cascade and its ablations.
#[allow(clippy::too_many_arguments)]
fn plan_learned(
    clouds: &TargetClouds,
    target: u16,
    method: Method,
    gripper: &Gripper,
    config: &GraspPlanConfig,
    models: &Models,
    eye: &Point3<f32>,
    timing: &mut PlanTiming,
) -> Result<Vec<ScoredGrasp>> {
    let mut clock = Instant::now();
    let view = Clouds::of(clouds, target);
    let object = GatePoints::new(&clouds.object);
    let lc = &config.learned;
    let seed = config.sampler.seed;
    let surface_normal = |samples: usize, seed: u64| -> Vec<Grasp> {
        SurfaceNormalSampler {
            samples,
            seed,
            ..config.sampler
        }
        .sample(&clouds.object, eye)
        .into_iter()
        .map(|g| Grasp { width: OPEN, ..g })
        .collect()
    };
    let sample = |seed: u64| -> Result<Vec<Grasp>> {
        Ok(match method {
            Method::SurfaceNormalCollisionNet => surface_normal(config.sampler.samples, seed),
            Method::InstanceAgnostic => {
                loaded(&models.sampler_agnostic, Need::SamplerAgnostic, method)?
                    .sample(&view, lc.samples, seed)?
            }
            _ => {
                let mut vae = loaded(&models.sampler, Need::Sampler, method)?
                    .sample(&view, lc.samples, seed)?;
                vae.extend(surface_normal(lc.surface_normal_proposals, seed));
                vae
            }
        })
    };
    let evaluator = match method {
        Method::SingleStage => loaded(&models.single_stage, Need::SingleStage, method)?,
        Method::InstanceAgnostic => loaded(
            &models.single_stage_agnostic,
            Need::SingleStageAgnostic,
            method,
        )?,
        _ => loaded(&models.evaluator, Need::Evaluator, method)?,
    };
    let collision_net = match method {
        Method::Cascaded | Method::SurfaceNormalCollisionNet => {
            Some(loaded(&models.collision_net, Need::CollisionNet, method)?)
        }
        _ => None,
    };
    // The scorers' encoders read the clouds only: the collision scorer's (or, without one,
    // the evaluator's) runs on a second thread beside the sampler, and the evaluator's after
    // the sampler, before the second thread is waited for.
    let (proposals, context, collision_context) = std::thread::scope(|scope| -> Result<_> {
        let beside = scope.spawn(|| match collision_net {
            Some(c) => c.context(&view).map(|c| (None, Some(c))),
            None => evaluator.context(&view).map(|e| (Some(e), None)),
        });
        let proposals = sample(seed);
        let after = collision_net.map(|_| evaluator.context(&view));
        let (early, collision_context) = beside.join().unwrap_or_else(|_| {
            Err(PlannerError::Model {
                path: "encoders".into(),
                reason: "the encoders' thread panicked".into(),
            })
        })?;
        let context = match early {
            Some(context) => context,
            None => after.unwrap_or_else(|| evaluator.context(&view))?,
        };
        Ok((proposals?, context, collision_context))
    })?;
    timing.sampling = lap(&mut clock);
    // The evaluator is not trusted where the observed cloud rules a grasp out (the gate is
    // cheap and most proposals fail it, so the network scores only the rest).
    let gated = |gs: &[Grasp]| context.gated(&config.quality, &object, gs);
    // The chains split over the cores, each group scoring its own proposals on its thread.
    let serial = context.on_one_thread();
    let finish = |proposals: &[Grasp], seed: u64| -> Result<(Vec<Grasp>, Vec<f64>)> {
        let initial = gated(proposals)?;
        let refinement = Refinement {
            seed,
            ..lc.refinement
        };
        let (refined, mut quality, _) = refinement.run(proposals, &initial, cores(), |gs| {
            serial.gated(&config.quality, &object, gs)
        })?;
        // Opened to fit and moved clear of the table, on the cores; a moved grasp is scored
        // again where it is now.
        let finished = in_shares(&refined, cores(), 1, "preshaping", |_, part| {
            Ok(part
                .iter()
                .map(|g| {
                    let shaped = config.quality.preshape(g, &object);
                    let kept = config.standoff.apply(gripper, &shaped, &clouds.plane);
                    (kept, kept != shaped)
                })
                .collect::<Vec<_>>())
        })?
        .concat();
        let grasps: Vec<Grasp> = finished.iter().map(|(g, _)| *g).collect();
        let moved: Vec<usize> = (0..finished.len()).filter(|&i| finished[i].1).collect();
        let rescored = gated(&moved.iter().map(|&i| grasps[i]).collect::<Vec<_>>())?;
        for (&i, q) in moved.iter().zip(rescored) {
            quality[i] = q;
        }
        Ok((grasps, quality))
    };
    // The collision scorer on the grasps the evaluator keeps; the others carry 1, unscored.
    let collisions = |grasps: &[Grasp], quality: &[f64]| -> Result<Vec<f64>> {
        let survivors: Vec<usize> = (0..grasps.len())
            .filter(|&i| quality[i] >= lc.quality_threshold)
            .collect();
        let kept: Vec<Grasp> = survivors.iter().map(|&i| grasps[i]).collect();
        let scores: Vec<f64> = match (method, &collision_context) {
            (_, Some(context)) => context.score(&kept)?,
            (Method::CascadedVoxel, None) => {
                let checker =
                    VoxelChecker::new(&clouds.cloud, target, &clouds.plane, &config.voxel);
                kept.iter()
                    .map(|g| checker.collision(gripper, g, false))
                    .collect()
            }
            _ => vec![0.0; kept.len()],
        };
        let mut collision = vec![1.0; grasps.len()];
        for (&i, c) in survivors.iter().zip(scores) {
            collision[i] = c;
        }
        Ok(collision)
    };
    let (mut grasps, mut quality) = finish(&proposals, seed)?;
    timing.evaluation = lap(&mut clock);
    let mut collision = collisions(&grasps, &quality)?;
    timing.collision = lap(&mut clock);
    // A target few of whose grasps are kept and clear of the clutter is sampled again, with
    // other seeds.
    for round in 1..lc.rounds {
        let clear = (0..grasps.len())
            .filter(|&i| lc.keeps_clear(quality[i], collision[i]))
            .count();
        if clear >= lc.enough_kept {
            break;
        }
        let seed = seed.wrapping_add(ROUND_SEED_STEP.wrapping_mul(round as u64));
        let (more, scored) = finish(&sample(seed)?, seed)?;
        timing.evaluation += lap(&mut clock);
        collision.extend(collisions(&more, &scored)?);
        timing.collision += lap(&mut clock);
        grasps.extend(more);
        quality.extend(scored);
    }
    let ranked = rank(&grasps, &quality, &collision, lc.collision_threshold);
    timing.collision += lap(&mut clock);
    Ok(ranked)
}
