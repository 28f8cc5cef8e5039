//! Clutter scene generation: seeded objects of the chosen families, with random masses and
//! frictions, at stable resting poses, placed by rejection sampling without
//! interpenetration (loose), side by side touching (packed, as on a shelf), or dropped one
//! above the other onto a small patch (a pile), then settled with rapier3d on their convex
//! pieces. The same configuration gives the same scene.

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::query;
use parry3d::shape::{ConvexPolyhedron, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

use super::{PoseSpec, SCENE_VERSION, Scene, SceneObject, Table};
use crate::error::{Result, SimError};
use crate::objects::{Family, MeshSpec};

/// What scene to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateConfig {
    /// Number of objects.
    pub objects: usize,
    /// How the objects are arranged.
    pub layout: Layout,
    /// The table.
    pub table: Table,
    /// The families objects are drawn from, uniformly.
    pub families: Vec<Family>,
    /// Seed of every random choice.
    pub seed: u64,
}

impl GenerateConfig {
    /// `objects` loose objects of every family on the default table.
    pub fn new(seed: u64, objects: usize) -> Self {
        Self {
            objects,
            layout: Layout::Loose,
            table: Table::default(),
            families: Family::ALL.to_vec(),
            seed,
        }
    }
}

/// How a scene's objects are arranged on the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Scattered over the table, apart.
    #[default]
    Loose,
    /// Side by side and touching in rows, standing square to them, as on a shelf.
    Packed,
    /// Dropped one above the other over a square of [`PILE_DROP`] around the table's
    /// centre: they settle touching and stacked, in a pile about twice as wide.
    Pile,
}

impl Layout {
    /// The layout's name, as the command line and the reports spell it.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Loose => "loose",
            Layout::Packed => "packed",
            Layout::Pile => "pile",
        }
    }
}

/// Side of the square around the table's centre over which a pile's objects are dropped (m).
pub const PILE_DROP: f64 = 0.06;
/// How far above the pile so far the next object of a pile is dropped from (m).
const PILE_GAP: f64 = 0.005;

/// Margin kept between objects and the table's edge (m).
const EDGE_MARGIN: f64 = 0.06;
/// Smallest gap between loose objects (m): wide enough to tell them apart in a cloud.
const LOOSE_GAP: f64 = 0.02;
/// Densities objects' masses are drawn with (kg/m³): foam to wood.
const DENSITY: std::ops::Range<f64> = 200.0..900.0;
/// Masses objects are kept within (kg).
const MASS: (f64, f64) = (0.03, 1.2);
/// Frictions objects are drawn from.
const FRICTION: std::ops::Range<f64> = 0.5..1.0;

/// An object being placed: its spec, mass and friction, mesh, convex pieces, orientation and
/// hull.
struct Candidate {
    spec: MeshSpec,
    mass: f64,
    friction: f64,
    mesh: TriangleMesh,
    pieces: Vec<ConvexPolyhedron>,
    rotation: UnitQuaternion<f64>,
    hull: ConvexPolyhedron,
    /// Height of the object's frame above its lowest point once rotated.
    lift: f64,
    /// Half-extents of the rotated mesh's bounding box in x and y, and its centre offset.
    half: [f64; 2],
    offset: [f64; 2],
}

/// A resting orientation for the spec: boxes on any face, cylinders, bottles and
/// extrusions upright or on their side, bowls, mugs and tori upright, the rounder families
/// any way up (the settling finds where they rest); any yaw.
fn resting_rotation(spec: &MeshSpec, rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let tip = match spec {
        MeshSpec::Box { .. } => match rng.random_range(0..3) {
            0 => UnitQuaternion::identity(),
            1 => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
            _ => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
        },
        MeshSpec::Cylinder { .. } | MeshSpec::Bottle { .. } | MeshSpec::Extrusion { .. }
            if rng.random_bool(0.3) =>
        {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2)
        }
        MeshSpec::Superquadric { .. }
        | MeshSpec::Blob { .. }
        | MeshSpec::Polytope { .. }
        | MeshSpec::Union { .. } => {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            match nalgebra::Unit::try_new(axis, 1e-3) {
                Some(axis) => UnitQuaternion::from_axis_angle(&axis, rng.random_range(0.0..PI)),
                None => UnitQuaternion::identity(),
            }
        }
        _ => UnitQuaternion::identity(),
    };
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rng.random_range(-PI..PI));
    yaw * tip
}

/// A random object of `config`'s families with its mass and friction, turned to a resting
/// orientation by `turn`.
fn draw(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
    turn: impl FnOnce(UnitQuaternion<f64>, &mut ChaCha8Rng) -> UnitQuaternion<f64>,
) -> Result<Candidate> {
    if config.families.is_empty() {
        return Err(SimError::Generation {
            reason: "no object family to draw from".into(),
        });
    }
    let family = config.families[rng.random_range(0..config.families.len())];
    let spec = family.sample(rng);
    let density = rng.random_range(DENSITY);
    let friction = rng.random_range(FRICTION);
    let rotation = resting_rotation(&spec, rng);
    let c = candidate(spec, density, friction, rotation, base)?;
    // The rounder families fall from any way up: let each come to rest alone first, so
    // that it lies still where it is placed instead of rolling into its neighbours.
    let rotation = if matches!(
        c.spec,
        MeshSpec::Superquadric { .. }
            | MeshSpec::Blob { .. }
            | MeshSpec::Polytope { .. }
            | MeshSpec::Union { .. }
    ) {
        let at = Isometry3::from_parts(
            Translation3::new(
                config.table.center[0],
                config.table.center[1],
                config.table.top_height + c.lift + 0.001,
            ),
            UnitQuaternion::identity(),
        );
        let rest = drop_onto_table(&config.table, &[(&c, at)])?;
        rest[0].rotation * c.rotation
    } else {
        c.rotation
    };
    let rotation = turn(rotation, rng);
    c.turned(rotation)
}

fn candidate(
    spec: MeshSpec,
    density: f64,
    friction: f64,
    rotation: UnitQuaternion<f64>,
    base: &std::path::Path,
) -> Result<Candidate> {
    let mesh = spec.mesh(base)?;
    let pieces = spec.convex_pieces(base)?;
    let mass = (mesh_volume(&mesh) * density).clamp(MASS.0, MASS.1);
    let (hull, lift, half, offset) = extents(&mesh, &rotation)?;
    Ok(Candidate {
        spec,
        mass,
        friction,
        mesh,
        pieces,
        rotation,
        hull,
        lift,
        half,
        offset,
    })
}

impl Candidate {
    /// The candidate turned to `rotation`: its hull and extents recomputed, its mesh and
    /// pieces kept.
    fn turned(self, rotation: UnitQuaternion<f64>) -> Result<Candidate> {
        let (hull, lift, half, offset) = extents(&self.mesh, &rotation)?;
        Ok(Candidate {
            rotation,
            hull,
            lift,
            half,
            offset,
            ..self
        })
    }
}

/// The hull of `mesh` turned by `rotation`, the height of its frame above its lowest point,
/// and the half-extents and centre offset of its bounding box in x and y.
fn extents(
    mesh: &TriangleMesh,
    rotation: &UnitQuaternion<f64>,
) -> Result<(ConvexPolyhedron, f64, [f64; 2], [f64; 2])> {
    let rotated: Vec<Point3<f64>> = mesh.vertices.iter().map(|v| rotation * v).collect();
    let hull = ConvexPolyhedron::from_convex_hull(&rotated).ok_or_else(|| SimError::Object {
        reason: "the mesh has no volume".into(),
    })?;
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for v in &rotated {
        lo = lo.inf(&v.coords);
        hi = hi.sup(&v.coords);
    }
    Ok((
        hull,
        -lo.z,
        [0.5 * (hi.x - lo.x), 0.5 * (hi.y - lo.y)],
        [0.5 * (hi.x + lo.x), 0.5 * (hi.y + lo.y)],
    ))
}

/// Volume of a closed, outward-facing mesh (m³).
pub fn mesh_volume(mesh: &TriangleMesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum::<f64>()
        .abs()
}

/// Generates a scene; an error when the objects do not fit on the table.
pub fn generate(config: &GenerateConfig) -> Result<Scene> {
    if config.objects == 0 || config.objects > 40 {
        return Err(SimError::Generation {
            reason: format!(
                "{} objects: between 1 and 40 fit on a table",
                config.objects
            ),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let base = std::path::PathBuf::from(".");
    for _attempt in 0..10 {
        let placed = match config.layout {
            Layout::Loose => place_loose(config, &mut rng, &base)?,
            Layout::Packed => place_packed(config, &mut rng, &base)?,
            Layout::Pile => place_pile(config, &mut rng, &base)?,
        };
        let Some(placed) = placed else { continue };
        if let Some(scene) = settle(config, placed)? {
            return Ok(scene);
        }
    }
    Err(SimError::Generation {
        reason: format!(
            "could not place {} objects on a {}×{} m table in 10 attempts",
            config.objects, config.table.size[0], config.table.size[1]
        ),
    })
}

/// Candidates and their body poses (the pieces carry each candidate's rotation).
type Placed = Vec<(Candidate, Isometry3<f64>)>;

fn place_loose(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    for _ in 0..config.objects {
        let c = draw(config, rng, base, |r, _| r)?;
        let mut ok = None;
        for _ in 0..300 {
            let hx = 0.5 * t.size[0] - EDGE_MARGIN - c.half[0];
            let hy = 0.5 * t.size[1] - EDGE_MARGIN - c.half[1];
            if hx <= 0.0 || hy <= 0.0 {
                break;
            }
            let x = t.center[0] + rng.random_range(-hx..hx) - c.offset[0];
            let y = t.center[1] + rng.random_range(-hy..hy) - c.offset[1];
            let pose = Isometry3::translation(x, y, t.top_height + c.lift + 0.001);
            let clear = apart(&placed, &c, &pose, LOOSE_GAP);
            if clear {
                ok = Some(pose);
                break;
            }
        }
        match ok {
            Some(pose) => placed.push((c, pose)),
            None => return Ok(None),
        }
    }
    Ok(Some(placed))
}

/// Whether `c` at `pose` keeps at least `gap` from every object `placed` (bodies not yet
/// turned: the hulls are of the rotated meshes).
fn apart(placed: &Placed, c: &Candidate, pose: &Isometry3<f64>, gap: f64) -> bool {
    placed.iter().all(|(other, other_pose)| {
        query::distance(pose, &c.hull, other_pose, &other.hull).is_ok_and(|d| d >= gap)
    })
}

/// A pile built one object at a time: each dropped from just above the pile so far, over a
/// random point of the drop square, and everything settled before the next.
fn place_pile(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    for _ in 0..config.objects {
        let c = draw(config, rng, base, |r, _| r)?;
        let top = placed
            .iter()
            .flat_map(|(o, body)| {
                o.mesh
                    .vertices
                    .iter()
                    .map(move |v| (body * (o.rotation * v)).z)
            })
            .fold(t.top_height, f64::max);
        let x = t.center[0] + PILE_DROP * rng.random_range(-0.5..0.5) - c.offset[0];
        let y = t.center[1] + PILE_DROP * rng.random_range(-0.5..0.5) - c.offset[1];
        let z = top + c.lift + PILE_GAP;
        placed.push((c, Isometry3::translation(x, y, z)));
        let refs: Vec<(&Candidate, Isometry3<f64>)> = placed.iter().map(|(c, p)| (c, *p)).collect();
        let rest = drop_onto_table(t, &refs)?;
        for ((_, body), at_rest) in placed.iter_mut().zip(rest) {
            *body = at_rest;
        }
    }
    Ok(Some(placed))
}

fn place_packed(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    let y_min = t.center[1] - 0.5 * t.size[1] + EDGE_MARGIN;
    let y_max = t.center[1] + 0.5 * t.size[1] - EDGE_MARGIN;
    let x_far = t.center[0] + 0.5 * t.size[0] - EDGE_MARGIN;
    let mut row_x = t.center[0] + 0.05;
    let mut y = y_min;
    let mut row_depth: f64 = 0.0;
    for _ in 0..config.objects {
        // Packed objects stand square to the row, as on a shelf.
        let c = draw(config, rng, base, |r, rng| {
            let (roll, pitch, _) = r.euler_angles();
            let yaw = if rng.random_bool(0.5) {
                0.0
            } else {
                std::f64::consts::FRAC_PI_2
            };
            UnitQuaternion::from_euler_angles(roll, pitch, yaw)
        })?;
        let gap = rng.random_range(0.001..0.004);
        if y + 2.0 * c.half[1] > y_max {
            // Next row, behind the first.
            row_x -= row_depth + gap;
            y = y_min;
            row_depth = 0.0;
        }
        let x = row_x - c.half[0] - c.offset[0];
        if x - c.half[0] < t.center[0] - 0.5 * t.size[0] + EDGE_MARGIN || x + c.half[0] > x_far {
            return Ok(None);
        }
        let cy = y + c.half[1] - c.offset[1];
        let pose = Isometry3::translation(x, cy, t.top_height + c.lift + 0.001);
        y += 2.0 * c.half[1] + gap;
        row_depth = row_depth.max(2.0 * c.half[0]);
        placed.push((c, pose));
    }
    Ok(Some(placed))
}

/// Drops the candidates at their body poses onto the table `t` in rapier3d until they rest
/// (or four seconds pass); each one's body pose then (its pieces carry the candidate's
/// rotation, the body the rest).
fn drop_onto_table(
    t: &Table,
    placed: &[(&Candidate, Isometry3<f64>)],
) -> Result<Vec<Isometry3<f64>>> {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let table = ColliderBuilder::cuboid(0.5 * t.size[0], 0.5 * t.size[1], 0.05)
        .translation(vector![t.center[0], t.center[1], t.top_height - 0.05])
        .friction(0.8)
        .build();
    colliders.insert(table);
    let mut handles = Vec::with_capacity(placed.len());
    for (c, pose) in placed {
        // The pieces are turned into the candidate's rotation; the body carries the pose.
        let body = RigidBodyBuilder::dynamic().pose(*pose).build();
        let h = bodies.insert(body);
        let volume: f64 = c.pieces.iter().map(|p| p.mass_properties(1.0).mass()).sum();
        let density = c.mass / volume.max(1e-12);
        for piece in &c.pieces {
            let turned: Vec<Point3<f64>> = piece.points().iter().map(|p| c.rotation * p).collect();
            let collider = ColliderBuilder::convex_hull(&turned)
                .ok_or_else(|| SimError::Object {
                    reason: "convex hull failed".into(),
                })?
                .density(density)
                .friction(c.friction)
                .build();
            colliders.insert_with_parent(collider, h, &mut bodies);
        }
        handles.push(h);
    }
    let params = IntegrationParameters {
        dt: 1.0 / 240.0,
        ..Default::default()
    };
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad = DefaultBroadPhase::new();
    let mut narrow = NarrowPhase::new();
    let mut impulse = ImpulseJointSet::new();
    let mut multibody = MultibodyJointSet::new();
    let mut ccd = CCDSolver::new();
    let gravity = vector![0.0, 0.0, -9.81];
    for step in 0..960 {
        pipeline.step(
            &gravity,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut impulse,
            &mut multibody,
            &mut ccd,
            &(),
            &(),
        );
        if step > 60
            && handles.iter().all(|h| {
                bodies[*h].is_sleeping()
                    || bodies[*h].linvel().norm() < 1e-3 && bodies[*h].angvel().norm() < 1e-2
            })
        {
            break;
        }
    }
    Ok(handles.iter().map(|h| *bodies[*h].position()).collect())
}

/// Drops the objects onto the table in rapier3d and returns the scene at rest, or `None`
/// when an object ends up off the table.
fn settle(config: &GenerateConfig, placed: Placed) -> Result<Option<Scene>> {
    let t = &config.table;
    let refs: Vec<(&Candidate, Isometry3<f64>)> = placed.iter().map(|(c, p)| (c, *p)).collect();
    let rest = drop_onto_table(t, &refs)?;
    let mut objects = Vec::with_capacity(placed.len());
    for (i, ((c, _), body)) in placed.into_iter().zip(&rest).enumerate() {
        let pose = Isometry3::from_parts(body.translation, body.rotation * c.rotation);
        // Lift out of any contact penetration so the lowest point is on the table.
        let lowest = c
            .mesh
            .vertices
            .iter()
            .map(|v| (pose * v).z)
            .fold(f64::INFINITY, f64::min);
        let pose = Translation3::new(0.0, 0.0, (t.top_height - lowest).max(0.0)) * pose;
        let p = pose.translation.vector;
        let on_table = (p.x - t.center[0]).abs() < 0.5 * t.size[0]
            && (p.y - t.center[1]).abs() < 0.5 * t.size[1]
            && lowest > t.top_height - 0.01;
        if !on_table {
            return Ok(None);
        }
        objects.push(SceneObject {
            id: i as u32 + 1,
            mesh: c.spec,
            pose: PoseSpec::from_isometry(&pose),
            mass: c.mass,
            friction: c.friction,
        });
    }
    let scene = Scene {
        version: SCENE_VERSION,
        table: t.clone(),
        objects,
        base: std::path::PathBuf::from("."),
    };
    Ok(Some(scene))
}
