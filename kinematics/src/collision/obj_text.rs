//! What clutch reads of an OBJ file before the OBJ parser sees it: objects, vertex positions
//! and faces by their position indices, each index checked against the vertices defined so
//! far. Normals, texture coordinates, materials and everything else are dropped, so that no
//! index of them reaches the parser (whose arithmetic on a huge index overflows).

/// The OBJ `text` reduced to `o`/`g`, `v` and `f` lines with position indices only; or the
/// line (1-based) at fault and why.
pub(super) fn positions_and_faces(text: &str) -> Result<String, (usize, String)> {
    let mut out = String::with_capacity(text.len());
    let mut vertices: i64 = 0;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                vertices += 1;
                out.push('v');
                for w in words.take(3) {
                    out.push(' ');
                    out.push_str(w);
                }
            }
            Some("f") => {
                out.push('f');
                for w in words {
                    let index = w.split('/').next().unwrap_or("");
                    let n: i64 = index
                        .parse()
                        .map_err(|_| (i + 1, format!("face index {w:?} is not a number")))?;
                    if n == 0 || n > vertices || n < -vertices {
                        return Err((
                            i + 1,
                            format!(
                                "face index {n} refers to none of the {vertices} vertices so far"
                            ),
                        ));
                    }
                    out.push(' ');
                    out.push_str(index);
                }
            }
            Some(kind @ ("o" | "g")) => {
                out.push_str(kind);
                for w in words {
                    out.push(' ');
                    out.push_str(w);
                }
            }
            _ => {}
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::positions_and_faces;

    #[test]
    fn only_positions_and_their_indices_pass() {
        let text =
            "mtllib x.mtl\no a\nv 0 0 0\nv 1 0 0\nvn 0 0 1\nvt 0 0\nv 0 1 0\nf 1/1/1 2//1 -1\n";
        assert_eq!(
            positions_and_faces(text).unwrap(),
            "\no a\nv 0 0 0\nv 1 0 0\n\n\nv 0 1 0\nf 1 2 -1\n"
        );
    }

    /// The fuzzer's find (fuzz/artifacts/obj_mesh/crash-7bcb…): a normal index near
    /// `usize::MAX / 3` made the OBJ parser's `vn * 3` overflow; indices out of range are
    /// refused with their line before it sees them.
    #[test]
    fn indices_out_of_range_are_refused_with_their_line() {
        let huge = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//6148914691236517206 2//1 3//1\n";
        assert!(
            positions_and_faces(huge).is_ok(),
            "normals are dropped, not checked"
        );
        for (text, line) in [
            ("v 0 0 0\nf 1 2 3\n", 2),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4),
            ("v 0 0 0\nf -2 1 1\n", 2),
            ("v 0 0 0\nf 99999999999999999999 1 1\n", 2),
            ("v 0 0 0\nf a 1 1\n", 2),
        ] {
            let (at, _) = positions_and_faces(text).unwrap_err();
            assert_eq!(at, line, "{text:?}");
        }
    }
}
