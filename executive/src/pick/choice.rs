//! Which grasp and which motion: planning the target from a frame and choosing its pick, or the
//! objects in its way.

use super::*;

impl Executive {
    /// The best grasp of `target` the arm reaches with a planned pick motion from the
    /// observation pose; or the objects in the way when every grasp collides.
    pub(super) fn plan(&mut self, view: &CameraView, target: u16, failed: &[Grasp]) -> Planned {
        let observation = Observation {
            depth: &view.depth,
            labels: &view.labels,
            intrinsics: &view.intrinsics,
            camera: view.camera,
        };
        let plan = match plan_grasps(
            &observation,
            target,
            self.method,
            &self.arms.gripper,
            &self.config,
            &self.models,
        ) {
            Ok(p) => p,
            Err(e) => return Planned::NoGrasp(format!("no grasps planned: {e}")),
        };
        let mut plan = plan;
        plan.ranked.retain(|s| {
            failed
                .iter()
                .all(|f| f.distance(&s.grasp) >= RETRY_DISTANCE)
        });
        let planned = self.choose(&plan, target);
        let chosen = match &planned {
            Planned::Pick(_, _, _, g) => Some(g),
            _ => None,
        };
        if let Some(r) = self.recording.as_mut() {
            let at = self.started.elapsed().as_secs_f64();
            let tcp = self.arms.gripper.tcp_depth;
            r.planning(at, &plan.clouds.cloud, target, &plan.ranked, chosen, tcp);
        }
        if let Some(dir) = &self.pictures {
            self.plans += 1;
            let name = format!("plan-{:03}-object-{}", self.plans, id_of_label(target));
            let cloud = &plan.clouds.cloud;
            let tcp = self.arms.gripper.tcp_depth;
            let mut written = write_grasps(
                &dir.join(format!("{name}-grasps.png")),
                cloud,
                target,
                &plan.ranked,
                chosen,
                tcp,
            );
            if let Planned::Blocked(blockers, _, _) = &planned {
                written = written.and(write_blockers(
                    &dir.join(format!("{name}-blockers.png")),
                    cloud,
                    target,
                    blockers,
                ));
            }
            if let Err(e) = written {
                tracing::warn!("planning picture not written: {e}");
            }
        }
        planned
    }

    /// The best candidate of `plan` the arm reaches without running into the scene, or why
    /// there is none.
    pub(super) fn choose(&self, plan: &GraspPlan, target: u16) -> Planned {
        let arm = self.arms.planning(self.observe_q, &self.config.quality);
        match first_pick(plan, target, &arm) {
            Candidate::Found(score, width, motion, grasp) => {
                // Better grasps than a pinch of the target's top, refused for the objects
                // around it: those objects are removed first.
                return match deeper_blockers(plan, target, &grasp, score, &arm) {
                    Ok(Some(blockers)) => Planned::Blocked(
                        blockers,
                        format!(
                            "only pinches of object {}'s top or edge are clear of the scene",
                            id_of_label(target)
                        ),
                        Some((score, width, motion, grasp)),
                    ),
                    Ok(None) => {
                        tracing::debug!(
                            position = ?grasp.pose.translation.vector,
                            rotation = ?grasp.pose.rotation.to_rotation_matrix().matrix(),
                            width = grasp.width,
                            "grasp chosen"
                        );
                        Planned::Pick(score, width, motion, grasp)
                    }
                    Err(e) => {
                        tracing::warn!("blockers of the deeper grasps not ranked: {e}");
                        Planned::Pick(score, width, motion, grasp)
                    }
                };
            }
            Candidate::NoScene(e) => {
                return Planned::NoGrasp(format!("no scene for the path check: {e}"));
            }
            Candidate::Colliding(refused) => {
                // The path check is the collision judgement the executive acts on: the
                // objects whose removal lets refused motions through are the blockers.
                let why = refused_summary(&refused);
                return match path_blockers(plan, target, &refused, &arm) {
                    Ok(blockers) if blockers.first().is_some_and(|b| b.alpha > 0.0) => {
                        Planned::Blocked(blockers, every_grasp_collides(target), None)
                    }
                    Ok(_) => Planned::NoGrasp(why),
                    Err(e) => Planned::NoGrasp(format!("{why}; blockers not ranked: {e}")),
                };
            }
            Candidate::Unreachable => {}
        }
        // Good grasps exist, and the clutter is what rules each of them out: of the grasps
        // whose collision was scored, not those the evaluator already dropped.
        let floor = MIN_SCORE.max(self.config.collision_scored_from(self.method));
        let mut good = plan.ranked.iter().filter(|s| s.quality >= floor);
        if good.clone().next().is_some() && good.all(|s| s.collision >= COLLIDES) {
            let net = self.models.collision_net.as_ref();
            return match rank_blockers(plan, target, &self.arms.gripper, &self.config, net) {
                Ok(blockers) => Planned::Blocked(blockers, every_grasp_collides(target), None),
                Err(e) => Planned::NoGrasp(format!("blockers not ranked: {e}")),
            };
        }
        Planned::NoGrasp(format!(
            "none of {} grasps is collision-free and reachable",
            plan.ranked.len()
        ))
    }
}

/// Why a target whose every good grasp collides counts as blocked.
fn every_grasp_collides(target: u16) -> String {
    format!("every grasp of object {} collides", id_of_label(target))
}
