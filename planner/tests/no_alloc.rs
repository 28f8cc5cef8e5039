//! Sampling a motion allocates nothing: the 1 kHz path may not touch the heap.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use kinematics::{IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use planner::motion::pick::{PickRequest, plan_pick};
use planner::motion::{LineSampling, MotionLimits};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

#[test]
fn sampling_a_pick_motion_does_not_allocate() {
    let limits = MotionLimits::default();
    let ik = IkSolver::new(
        PandaModel::load_default().unwrap(),
        limits.joint,
        IkConfig::default(),
    )
    .unwrap();
    let grasp = Isometry3::from_parts(
        Translation3::new(0.5, 0.0, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let motion = plan_pick(
        &ik,
        &limits,
        &LineSampling::default(),
        &PickRequest::new(READY, grasp),
    )
    .unwrap()
    .motion;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut checksum = 0.0;
    for sp in motion.stream() {
        checksum += sp.q[0] + sp.dq[1] + sp.ddq[2];
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "{} allocations over {} samples",
        after - before,
        motion.cycles()
    );
}
