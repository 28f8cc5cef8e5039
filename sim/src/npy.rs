//! NumPy `.npy` files (format 1.0, little-endian, C order): what the simulator's exports
//! write so that Python reads them with numpy alone, and a reader for tests and tools.

use std::path::Path;

use crate::error::{Result, SimError};

/// The element types written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    /// `<f4`
    F32,
    /// `<i4`
    I32,
    /// `|u1`
    U8,
}

impl Dtype {
    fn descr(self) -> &'static str {
        match self {
            Dtype::F32 => "<f4",
            Dtype::I32 => "<i4",
            Dtype::U8 => "|u1",
        }
    }

    fn size(self) -> usize {
        match self {
            Dtype::F32 | Dtype::I32 => 4,
            Dtype::U8 => 1,
        }
    }
}

/// The header and raw little-endian bytes of an array of `shape`.
fn encode(dtype: Dtype, shape: &[usize], raw: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {shape_text}, }}",
        dtype.descr()
    );
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + raw.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(raw);
    out
}

/// An f32 array of `shape`.
pub fn f32_array(shape: &[usize], data: &[f32]) -> Vec<u8> {
    encode(
        Dtype::F32,
        shape,
        &data
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
}

/// An i32 array of `shape`.
pub fn i32_array(shape: &[usize], data: &[i32]) -> Vec<u8> {
    encode(
        Dtype::I32,
        shape,
        &data
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
}

/// A u8 array of `shape`.
pub fn u8_array(shape: &[usize], data: &[u8]) -> Vec<u8> {
    encode(Dtype::U8, shape, data)
}

/// An array read back: type, shape and little-endian bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Element type.
    pub dtype: Dtype,
    /// Shape.
    pub shape: Vec<usize>,
    /// Raw bytes, C order.
    pub raw: Vec<u8>,
}

impl Array {
    /// The elements as f32 (for `<f4` arrays).
    pub fn as_f32(&self) -> Option<Vec<f32>> {
        (self.dtype == Dtype::F32).then(|| {
            self.raw
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect()
        })
    }

    /// The elements as i32 (for `<i4` arrays).
    pub fn as_i32(&self) -> Option<Vec<i32>> {
        (self.dtype == Dtype::I32).then(|| {
            self.raw
                .chunks_exact(4)
                .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect()
        })
    }
}

/// Reads a `.npy` file written by this module.
pub fn read(path: &Path) -> Result<Array> {
    let fail = |reason: String| SimError::Io {
        file: path.to_path_buf(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    if bytes.len() < 10 || &bytes[..8] != b"\x93NUMPY\x01\x00" {
        return Err(fail("not a version 1.0 .npy file".into()));
    }
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(
        bytes
            .get(10..10 + len)
            .ok_or_else(|| fail("truncated header".into()))?,
    )
    .map_err(|e| fail(e.to_string()))?;
    let dtype = [Dtype::F32, Dtype::I32, Dtype::U8]
        .into_iter()
        .find(|d| header.contains(&format!("'descr': '{}'", d.descr())))
        .ok_or_else(|| fail(format!("unsupported dtype in {header}")))?;
    let open = header
        .find("'shape': (")
        .ok_or_else(|| fail("no shape".into()))?
        + 10;
    let close = open
        + header[open..]
            .find(')')
            .ok_or_else(|| fail("no shape".into()))?;
    let shape: Vec<usize> = header[open..close]
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|e| fail(e.to_string())))
        .collect::<Result<_>>()?;
    let raw = bytes[10 + len..].to_vec();
    let expected = shape.iter().product::<usize>() * dtype.size();
    if raw.len() != expected {
        return Err(fail(format!(
            "{} data bytes, the shape needs {expected}",
            raw.len()
        )));
    }
    Ok(Array { dtype, shape, raw })
}
