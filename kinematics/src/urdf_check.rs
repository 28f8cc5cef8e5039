//! A pass over the URDF's XML before urdf-rs reads it, so that a malformed file is reported
//! with the element and line at fault (urdf-rs's own errors name neither).

use std::path::Path;

use crate::error::{KinematicsError, Result};

/// Attributes that must hold this many finite numbers.
const VECTOR_ATTRIBUTES: [(&str, usize); 4] = [("xyz", 3), ("rpy", 3), ("scale", 3), ("rgba", 4)];

/// Attributes that must hold one finite number, on the elements that carry them.
const SCALAR_ATTRIBUTES: [(&str, &[&str]); 4] = [
    ("limit", &["lower", "upper", "effort", "velocity"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("mimic", &["multiplier", "offset"]),
];

/// Checks that `text` is well-formed XML with a `<robot>` root, that every link and joint has
/// a name, and that numeric attributes hold finite numbers.
pub fn check_urdf_text(text: &str, file: &Path) -> Result<()> {
    let fail = |element: String, reason: String| KinematicsError::UrdfElement {
        file: file.to_path_buf(),
        element,
        reason,
    };
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        fail(
            format!("line {} column {}", pos.row, pos.col),
            e.to_string(),
        )
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(fail(
            format!("<{}>", root.tag_name().name()),
            "the root element must be <robot>".into(),
        ));
    }
    for node in root.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name().name();
        let line = doc.text_pos_at(node.range().start).row;
        let path = element_path(&node);
        if matches!(tag, "link" | "joint")
            && node.parent_element() == Some(root)
            && node.attribute("name").is_none()
        {
            return Err(fail(format!("{tag} (line {line})"), "has no name".into()));
        }
        for (attr, n) in VECTOR_ATTRIBUTES {
            if let Some(value) = node.attribute(attr) {
                let numbers: Vec<Option<f64>> = value
                    .split_whitespace()
                    .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
                    .collect();
                if numbers.len() != n || numbers.iter().any(Option::is_none) {
                    return Err(fail(
                        format!("{path} @{attr} (line {line})"),
                        format!("\"{value}\" must be {n} finite numbers"),
                    ));
                }
            }
        }
        for (on, attrs) in SCALAR_ATTRIBUTES {
            if tag != on {
                continue;
            }
            for attr in attrs {
                if let Some(value) = node.attribute(*attr)
                    && !value.trim().parse::<f64>().is_ok_and(f64::is_finite)
                {
                    return Err(fail(
                        format!("{path} @{attr} (line {line})"),
                        format!("\"{value}\" is not a finite number"),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// `joint panda_joint1/origin`: the named top-level element, then the tags below it.
fn element_path(node: &roxmltree::Node) -> String {
    let mut parts = Vec::new();
    let mut cur = Some(*node);
    while let Some(n) = cur {
        if n.parent_element().is_none() {
            break;
        }
        let tag = n.tag_name().name();
        match (
            n.parent_element().and_then(|p| p.parent_element()),
            n.attribute("name"),
        ) {
            (None, Some(name)) => parts.push(format!("{tag} {name}")),
            _ => parts.push(tag.to_string()),
        }
        cur = n.parent_element();
    }
    parts.reverse();
    parts.join("/")
}
