//! X̂_j, the scene without object j, as the paper builds it: j's points projected onto the
//! table plane and its label merged into the table's.

use kinematics::camera::LabelImage;

use crate::cloud::LabeledCloud;
use crate::plane::Plane;

/// The cloud with every point labelled `label` flattened onto `plane` and relabelled table.
pub fn without_object(cloud: &LabeledCloud, label: u16, plane: &Plane) -> LabeledCloud {
    let mut out = cloud.clone();
    for (p, l) in out.points.iter_mut().zip(out.labels.iter_mut()) {
        if *l == label {
            *p = plane.project(p);
            *l = LabelImage::TABLE;
        }
    }
    out
}
