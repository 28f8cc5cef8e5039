//! What scene to generate, and the constants of placing objects.

use super::super::Table;
use crate::objects::Family;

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
pub(super) const PILE_GAP: f64 = 0.005;

/// Margin kept between objects and the table's edge (m).
pub(super) const EDGE_MARGIN: f64 = 0.06;
/// Smallest gap between loose objects (m): wide enough to tell them apart in a cloud.
pub(super) const LOOSE_GAP: f64 = 0.02;
/// Densities objects' masses are drawn with (kg/m³): foam to wood.
pub(super) const DENSITY: std::ops::Range<f64> = 200.0..900.0;
/// Masses objects are kept within (kg).
pub(super) const MASS: (f64, f64) = (0.03, 1.2);
/// Frictions objects are drawn from.
pub(super) const FRICTION: std::ops::Range<f64> = 0.5..1.0;
