//! What the subcommands share: their error type, the arm and cell they plan in, the default
//! grasp planner and the layout flags.

use std::path::Path;

use kinematics::PandaModel;
use kinematics::cell::Cell;

/// The grasp planner of `clutch demo`, `plan`, `serve` and `bench clear` unless `--method`
/// names another.
pub const DEFAULT_METHOD: &str = "cascaded";

/// The help of their `--method`.
pub const METHOD_HELP: &str = "Grasp planner: cascaded (the learned cascade, the default), its \
ablations (voxel, surface-normal, single-stage, instance-agnostic), or the geometric \
baselines (geometric, geometric-target, geometric-free)";

/// The error type of a subcommand: anything printable.
pub type CliError = Box<dyn std::error::Error>;

/// What the commands that plan work with: the arm's URDF and the cell.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The URDF (`--urdf`, else the cell's `robot.urdf`; `None`: the shipped Panda).
    pub urdf: Option<&'a Path>,
    /// The cell.
    pub cell: &'a Cell,
}

impl Setup<'_> {
    /// The Panda model of the URDF.
    pub fn model(&self) -> Result<kinematics::PandaModel, CliError> {
        load_model(self.urdf)
    }
}

/// Loads the Panda model from `urdf`, or the shipped one.
pub fn load_model(urdf: Option<&Path>) -> Result<PandaModel, CliError> {
    Ok(match urdf {
        Some(p) => PandaModel::load(p)?,
        None => PandaModel::load_default()?,
    })
}

/// How generated scenes arrange their objects (`--packed`, `--pile`; loose without either).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct LayoutArgs {
    /// Objects side by side and touching, as on a shelf.
    #[arg(long, conflicts_with = "pile")]
    packed: bool,
    /// Objects dropped one above the other around the table's centre: touching and stacked.
    #[arg(long)]
    pile: bool,
}

impl LayoutArgs {
    /// The layout the flags ask for.
    pub fn layout(&self) -> sim::scene::generate::Layout {
        use sim::scene::generate::Layout;
        match (self.packed, self.pile) {
            (true, _) => Layout::Packed,
            (_, true) => Layout::Pile,
            _ => Layout::Loose,
        }
    }
}
