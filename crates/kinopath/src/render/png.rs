//! The occupancy grid and the Voronoi field as PNG images, one pixel per cell.

use kinopath_grid::{Cell, OccupancyGrid};
use kinopath_voronoi_field::VoronoiField;

/// The occupancy as a 1-bit indexed PNG (occupied dark, free transparent), row 0 at the top.
#[must_use]
pub fn occupancy_png(grid: &OccupancyGrid) -> Vec<u8> {
    let spec = grid.spec();
    let (w, h) = (spec.width().max(1), spec.height().max(1));
    let stride = w.div_ceil(8);
    let mut data = vec![0u8; stride * h];
    for iy in 0..spec.height() {
        let row = grid.row(iy).expect("row in range");
        let out = &mut data[(spec.height() - 1 - iy) * stride..][..stride];
        for ix in row.occupied_columns() {
            out[ix / 8] |= 0x80 >> (ix % 8);
        }
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w as u32, h as u32);
        encoder.set_color(png::ColorType::Indexed);
        encoder.set_depth(png::BitDepth::One);
        encoder.set_palette(vec![255, 255, 255, 0x44, 0x4b, 0x55]);
        encoder.set_trns(vec![0, 255]);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder.write_header().expect("writing a PNG header to memory");
        writer.write_image_data(&data).expect("writing PNG data to memory");
    }
    bytes
}

/// Stops of the colour map for `ρ_V` (0 → 1): the viridis palette's ends and
/// three inner points, interpolated linearly.
const FIELD_COLOURS: [(f32, [u8; 3]); 5] =
    [(0.0, [68, 1, 84]), (0.25, [59, 82, 139]), (0.5, [33, 145, 140]), (0.75, [94, 201, 98]), (1.0, [253, 231, 37])];

pub(super) fn field_colour(rho: f32) -> [u8; 3] {
    let rho = rho.clamp(0.0, 1.0);
    for pair in FIELD_COLOURS.windows(2) {
        let ((a, ca), (b, cb)) = (pair[0], pair[1]);
        if rho <= b {
            let t = (rho - a) / (b - a);
            return std::array::from_fn(|k| {
                (f32::from(ca[k]) + t * (f32::from(cb[k]) - f32::from(ca[k]))).round() as u8
            });
        }
    }
    FIELD_COLOURS[FIELD_COLOURS.len() - 1].1
}

/// The Voronoi field as an RGB PNG, one pixel per cell, row 0 at the top:
/// `ρ_V` in viridis colours, occupied cells black, GVD cells white.
#[must_use]
pub fn field_png(grid: &OccupancyGrid, field: &VoronoiField) -> Vec<u8> {
    let spec = grid.spec();
    let (w, h) = (spec.width(), spec.height());
    let mut data = Vec::with_capacity(3 * w * h);
    for row in (0..h).rev() {
        for col in 0..w {
            let cell = Cell { ix: col, iy: row };
            let rgb = if grid.is_occupied(cell) {
                [0, 0, 0]
            } else if field.is_gvd(cell) {
                [255, 255, 255]
            } else {
                field_colour(field.field_values()[row * w + col])
            };
            data.extend_from_slice(&rgb);
        }
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w.max(1) as u32, h.max(1) as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        // Field pictures are large and smooth; fast compression is enough.
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().expect("writing a PNG header to memory");
        if data.is_empty() {
            data = vec![0; 3];
        }
        writer.write_image_data(&data).expect("writing PNG data to memory");
    }
    bytes
}
