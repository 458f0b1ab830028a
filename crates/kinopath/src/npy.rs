//! NumPy `.npy` files (format version 1.0): what users load into notebooks with
//! `numpy.load`. Arrays are written little-endian, in C (row-major) order.
//! [`GridJson`] says where a grid's arrays lie in the input's coordinates.

use crate::scenario::Map;
use kinopath_vehicle_model::Real;
use serde::Serialize;
use std::fmt::Write as _;

/// Where the cells of a map's arrays lie, in the input's coordinates:
/// `kinopath field` writes it as `grid.json` beside the arrays.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridJson {
    /// The map's name.
    pub name: String,
    /// The lower-left corner of cell (row 0, column 0), m, in the input's
    /// coordinates.
    pub origin_m: [Real; 2],
    /// Side of a cell, m.
    pub resolution_m: Real,
    /// Columns (cells along x).
    pub width: usize,
    /// Rows (cells along y).
    pub height: usize,
    /// How an array is indexed: `array[row][column]`, row along y from the
    /// origin, column along x; north (+y) is the last row.
    pub layout: &'static str,
}

impl GridJson {
    /// The record of `map`'s grid.
    #[must_use]
    pub fn of(map: &Map) -> Self {
        let spec = map.grid.spec();
        let origin = map.frame.point_to_input(spec.origin());
        Self {
            name: map.name.clone(),
            origin_m: [origin.x, origin.y],
            resolution_m: spec.resolution_m(),
            width: spec.width(),
            height: spec.height(),
            layout: "array[row][column]: row = y index from origin_m, column = x index; cell centre = origin_m + (column + 0.5, row + 0.5) * resolution_m",
        }
    }
}

/// An element type that `.npy` can hold.
pub trait Element: Copy {
    /// The NumPy dtype descriptor, such as `<f4`.
    const DESCR: &'static str;
    /// Appends the little-endian bytes.
    fn put(self, out: &mut Vec<u8>);
}

impl Element for f32 {
    const DESCR: &'static str = "<f4";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Element for u8 {
    const DESCR: &'static str = "|u1";
    fn put(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}

/// A 2-D array of `rows × cols` as the bytes of a `.npy` file. `data.len()` must
/// equal `rows * cols`; a mismatch is reported, not padded.
pub fn encode_2d<T: Element>(rows: usize, cols: usize, data: &[T]) -> Result<Vec<u8>, String> {
    if data.len() != rows * cols {
        return Err(format!("npy: {} values do not fill a {rows} x {cols} array", data.len()));
    }
    let mut header = String::new();
    let _ = write!(header, "{{'descr': '{}', 'fortran_order': False, 'shape': ({rows}, {cols}), }}", T::DESCR);
    // Magic (6) + version (2) + length (2) + header + newline, padded with
    // spaces to a multiple of 64 bytes so the data is aligned.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let header_len = u16::try_from(header.len()).map_err(|_| "npy: header too long".to_owned())?;
    let mut out = Vec::with_capacity(10 + header.len() + std::mem::size_of_val(data));
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&header_len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for &v in data {
        v.put(&mut out);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_well_formed() {
        let bytes = encode_2d(2, 3, &[1.0f32, 2.0, 3.0, 4.0, 5.0, f32::INFINITY]).unwrap();
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        assert_eq!(bytes.len(), 10 + len + 24);
        assert_eq!(&bytes[10 + len..10 + len + 4], &1.0f32.to_le_bytes());
        assert!(encode_2d::<u8>(2, 2, &[1, 2, 3]).is_err());
        let u = encode_2d::<u8>(1, 2, &[7, 9]).unwrap();
        assert!(std::str::from_utf8(&u[10..74]).unwrap().contains("'|u1'"));
    }
}
