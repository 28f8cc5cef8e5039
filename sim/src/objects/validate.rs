//! What makes a shape's dimensions valid: each family's ranges, an OBJ file that exists.

use std::path::Path;

use nalgebra::Point3;

use super::shapes;
use super::spec::MeshSpec;

impl MeshSpec {
    /// Checks the dimensions; the error is `(field, reason)` relative to the spec.
    pub fn validate(&self, base: &Path) -> std::result::Result<(), (String, String)> {
        let positive = |name: &str, v: f64| -> std::result::Result<(), (String, String)> {
            if v.is_finite() && v > 0.0 && v <= 1.0 {
                Ok(())
            } else {
                Err((
                    name.to_string(),
                    format!("{v} must be a finite length in (0, 1] m"),
                ))
            }
        };
        match self {
            MeshSpec::Box { size } => {
                for (k, v) in size.iter().enumerate() {
                    positive(&format!("box.size[{k}]"), *v)?;
                }
            }
            MeshSpec::Cylinder { radius, height } => {
                positive("cylinder.radius", *radius)?;
                positive("cylinder.height", *height)?;
            }
            MeshSpec::Bottle {
                radius,
                height,
                neck_radius,
                neck_height,
            } => {
                positive("bottle.radius", *radius)?;
                positive("bottle.height", *height)?;
                positive("bottle.neck_radius", *neck_radius)?;
                positive("bottle.neck_height", *neck_height)?;
                if neck_radius >= radius {
                    return Err((
                        "bottle.neck_radius".into(),
                        "must be smaller than the radius".into(),
                    ));
                }
                if *neck_height + 0.01 >= *height {
                    return Err((
                        "bottle.neck_height".into(),
                        "leaves no room for the body".into(),
                    ));
                }
            }
            MeshSpec::Bowl {
                radius,
                height,
                thickness,
            }
            | MeshSpec::Mug {
                radius,
                height,
                thickness,
            } => {
                let kind = self.kind();
                positive(&format!("{kind}.radius"), *radius)?;
                positive(&format!("{kind}.height"), *height)?;
                positive(&format!("{kind}.thickness"), *thickness)?;
                if *thickness * 3.0 >= radius.min(*height) {
                    return Err((
                        format!("{kind}.thickness"),
                        "is too thick for the size".into(),
                    ));
                }
            }
            MeshSpec::Superquadric { axes, exponents } => {
                for (k, v) in axes.iter().enumerate() {
                    positive(&format!("superquadric.axes[{k}]"), *v)?;
                }
                for (k, e) in exponents.iter().enumerate() {
                    if !(e.is_finite() && (0.1..=2.0).contains(e)) {
                        return Err((
                            format!("superquadric.exponents[{k}]"),
                            format!("{e} must lie in [0.1, 2]"),
                        ));
                    }
                }
            }
            MeshSpec::Blob {
                radius,
                stretch,
                bumps,
            } => {
                positive("blob.radius", *radius)?;
                for (k, v) in stretch.iter().enumerate() {
                    if !(v.is_finite() && (0.1..=10.0).contains(v)) {
                        return Err((
                            format!("blob.stretch[{k}]"),
                            format!("{v} must lie in [0.1, 10]"),
                        ));
                    }
                }
                for (k, b) in bumps.iter().enumerate() {
                    let norm = b.direction.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(norm.is_finite() && norm > 1e-6) {
                        return Err((
                            format!("blob.bumps[{k}].direction"),
                            "must be a finite, non-zero vector".into(),
                        ));
                    }
                    if !(b.amplitude.is_finite() && b.amplitude.abs() <= 1.0) {
                        return Err((
                            format!("blob.bumps[{k}].amplitude"),
                            format!("{} must lie in [-1, 1]", b.amplitude),
                        ));
                    }
                    if !(b.sharpness.is_finite() && (0.0..=50.0).contains(&b.sharpness)) {
                        return Err((
                            format!("blob.bumps[{k}].sharpness"),
                            format!("{} must lie in [0, 50]", b.sharpness),
                        ));
                    }
                }
            }
            MeshSpec::Polytope { points } => {
                if points
                    .iter()
                    .flatten()
                    .any(|v| !v.is_finite() || v.abs() > 1.0)
                {
                    return Err((
                        "polytope.points".into(),
                        "every coordinate must be finite and within 1 m".into(),
                    ));
                }
                let points: Vec<Point3<f64>> = points.iter().map(|p| Point3::from(*p)).collect();
                if shapes::hull_mesh(&points).is_none() {
                    return Err(("polytope.points".into(), "span no volume".into()));
                }
            }
            MeshSpec::Union { parts } => {
                if parts.is_empty() {
                    return Err(("union.parts".into(), "is empty".into()));
                }
                for (k, p) in parts.iter().enumerate() {
                    let kind = serde_json::to_value(p.shape)
                        .ok()
                        .and_then(|v| v.as_object().and_then(|m| m.keys().next().cloned()))
                        .unwrap_or_default();
                    for (name, v) in p.shape.lengths() {
                        positive(&format!("union.parts[{k}].shape.{kind}.{name}"), v)?;
                    }
                    if p.position.iter().any(|v| !v.is_finite() || v.abs() > 1.0) {
                        return Err((
                            format!("union.parts[{k}].position"),
                            "must be finite and within 1 m".into(),
                        ));
                    }
                    let norm = p.quaternion.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !norm.is_finite() || (norm - 1.0).abs() > 1e-3 {
                        return Err((
                            format!("union.parts[{k}].quaternion"),
                            format!("has norm {norm}, not 1"),
                        ));
                    }
                }
            }
            MeshSpec::Extrusion { parts, height } => {
                positive("extrusion.height", *height)?;
                if parts.is_empty() {
                    return Err(("extrusion.parts".into(), "is empty".into()));
                }
                for (k, p) in parts.iter().enumerate() {
                    if let Some(problem) = shapes::convex_polygon_problem(p) {
                        return Err((format!("extrusion.parts[{k}]"), problem));
                    }
                }
            }
            MeshSpec::Torus { ring, tube } => {
                positive("torus.ring", *ring)?;
                positive("torus.tube", *tube)?;
                if tube >= ring {
                    return Err(("torus.tube".into(), "must be smaller than the ring".into()));
                }
            }
            MeshSpec::Obj { path, scale } => {
                if !(scale.is_finite() && *scale > 0.0 && *scale <= 1000.0) {
                    return Err(("obj.scale".into(), format!("{scale} must lie in (0, 1000]")));
                }
                let full = base.join(path);
                if !full.is_file() {
                    return Err((
                        "obj.path".into(),
                        format!("{} does not exist", full.display()),
                    ));
                }
            }
        }
        Ok(())
    }
}
