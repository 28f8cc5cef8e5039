//! Reading and writing cell files: TOML whose every error names the file, the key and why.

use std::path::Path;

use super::Cell;
use super::error::CellError;

/// The 1-based line of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses and checks a cell; `file` names it in errors.
fn parse(text: &str, file: &Path) -> Result<Cell, CellError> {
    let de = toml::Deserializer::parse(text).map_err(|e| CellError::Syntax {
        file: file.to_path_buf(),
        line: e.span().map_or(1, |s| line_of(text, s.start)),
        reason: e.message().trim().to_string(),
    })?;
    let cell: Cell = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        CellError::Key {
            file: file.to_path_buf(),
            key: if key == "." {
                "(top level)".into()
            } else {
                key
            },
            line: inner.span().map(|s| line_of(text, s.start)),
            reason: inner.message().trim().to_string(),
        }
    })?;
    cell.check().map_err(|(key, reason)| CellError::Key {
        file: file.to_path_buf(),
        line: line_of_key(text, &key),
        key,
        reason,
    })?;
    Ok(cell)
}

/// The line of `key`'s last part (before any ` (axis)`) inside its table, when it is written
/// out in `text`.
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let key = key.split(' ').next()?;
    let (table, name) = key.rsplit_once('.').unwrap_or(("", key));
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if let Some(header) = line.strip_prefix('[') {
            current = header.split(']').next().unwrap_or("").trim().to_string();
        } else if current == table
            && line
                .split('=')
                .next()
                .is_some_and(|k| k.trim() == name && line.contains('='))
        {
            return Some(i + 1);
        }
    }
    None
}

impl Cell {
    /// Parses and checks the cell file `text`; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Cell, CellError> {
        parse(text, file)
    }

    /// The simulated cell, `cells/sim.toml` as shipped (built in).
    pub fn sim() -> Cell {
        // The shipped file is parsed by this crate's tests; it cannot fail here.
        parse(
            include_str!("../../../cells/sim.toml"),
            "cells/sim.toml".as_ref(),
        )
        .expect("cells/sim.toml is valid (checked by kinematics' tests)")
    }

    /// Reads and checks the cell file at `path`; a relative `robot.urdf` is taken relative
    /// to the file's folder.
    pub fn load(path: &Path) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(path).map_err(|e| CellError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut cell = parse(&text, path)?;
        if let Some(urdf) = &cell.robot.urdf
            && urdf.is_relative()
        {
            let folder = path.parent().unwrap_or(Path::new("."));
            cell.robot.urdf = Some(folder.join(urdf));
        }
        Ok(cell)
    }

    /// Writes the cell to `path` atomically, with `comment` as its first line; a relative
    /// `robot.urdf` is written as an absolute path, so the copy reads the same from anywhere.
    pub fn save(&self, path: &Path, comment: &str) -> Result<(), CellError> {
        let io = |e: std::io::Error| CellError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        };
        let mut cell = self.clone();
        if let Some(urdf) = &cell.robot.urdf {
            cell.robot.urdf = Some(std::path::absolute(urdf).map_err(io)?);
        }
        let body = toml::to_string(&cell).map_err(|e| CellError::Io {
            file: path.to_path_buf(),
            reason: format!("cannot write the cell as TOML: {e}"),
        })?;
        let text = format!("# {comment}\n\n{body}");
        crate::files::write_atomically(path, text.as_bytes()).map_err(io)
    }
}
