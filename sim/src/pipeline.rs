//! The rapier pipeline every simulation of the arm, the hand and grasps steps: stiff contacts
//! and joints, gravity along −z.

use rapier3d::prelude::*;

/// Natural frequency of the contacts' soft constraints (Hz; rapier's default 30): at 30 Hz
/// a 50 g finger pressing with 20 N sinks a centimetre into what it grips, through a bowl's
/// wall; at 120 Hz half a millimetre.
const CONTACT_FREQUENCY: f64 = 120.0;

/// Solver iterations per step (rapier's default 4). With 4, the fingers' slides gave under
/// the 20 N squeeze (each finger turned 0.007 rad on its joint), the pads stopped being
/// parallel, and a box gripped while the hand closed at 5 cm/s spun 0.26 rad in the hand in
/// two seconds; with 8 it spun 0.07, with 12 0.005.
const SOLVER_ITERATIONS: usize = 12;

/// The integration parameters of every simulation of grasps: steps of `dt`, stiff contacts
/// and joints.
pub(crate) fn integration(dt: f64) -> IntegrationParameters {
    IntegrationParameters {
        dt,
        num_solver_iterations: SOLVER_ITERATIONS,
        contact_softness: SpringCoefficients::new(
            CONTACT_FREQUENCY,
            SpringCoefficients::<f64>::contact_defaults().damping_ratio,
        ),
        ..Default::default()
    }
}

/// The rapier pipeline state.
#[derive(Default)]
pub(crate) struct Pipeline {
    pub(crate) pipeline: PhysicsPipeline,
    pub(crate) islands: IslandManager,
    pub(crate) broad: DefaultBroadPhase,
    pub(crate) narrow: NarrowPhase,
    pub(crate) multibody: MultibodyJointSet,
    pub(crate) ccd: CCDSolver,
}

impl Pipeline {
    /// One step of `dt` under gravity along −z.
    pub(crate) fn step(
        &mut self,
        params: &IntegrationParameters,
        gravity: f64,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut ImpulseJointSet,
    ) {
        self.pipeline.step(
            &vector![0.0, 0.0, gravity],
            params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            bodies,
            colliders,
            joints,
            &mut self.multibody,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}
