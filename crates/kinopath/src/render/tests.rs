//! Tests of the pictures: the scale bar, the colour map and the PNG images.

use super::map::scale_bar_m;
use super::png::field_colour;
use super::{field_png, occupancy_png};
use kinopath_grid::Cell;
use kinopath_vehicle_model::Point2;
#[test]
fn scale_bar_is_round() {
    assert_eq!(scale_bar_m(200.0), 20.0);
    assert_eq!(scale_bar_m(60.0), 10.0);
    assert_eq!(scale_bar_m(7.0), 1.0);
}

#[test]
fn colour_map_runs_from_purple_to_yellow() {
    assert_eq!(field_colour(0.0), [68, 1, 84]);
    assert_eq!(field_colour(1.0), [253, 231, 37]);
    assert_eq!(field_colour(0.5), [33, 145, 140]);
    assert_eq!(field_colour(7.0), [253, 231, 37]);
}

#[test]
fn field_png_marks_obstacles_black_and_the_gvd_white() {
    let world = crate::generate::parking().resolve(std::path::Path::new("")).unwrap();
    let field = world.voronoi_field().unwrap();
    let bytes = field_png(&world.map.grid, &field);
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let spec = world.map.grid.spec();
    let pixel = |cell: Cell| {
        let row = spec.height() - 1 - cell.iy;
        let i = row * info.line_size + 3 * cell.ix;
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let wall = spec.cell_of(Point2::new(30.0, 0.1)).unwrap();
    assert_eq!(pixel(wall), [0, 0, 0]);
    let gvd = (0..spec.cell_count()).map(|i| spec.cell_at_index(i).unwrap()).find(|&c| field.is_gvd(c)).unwrap();
    assert_eq!(pixel(gvd), [255, 255, 255]);
}

#[test]
fn png_decodes_to_the_grid() {
    let world = crate::generate::parking().resolve(std::path::Path::new("")).unwrap();
    let bytes = occupancy_png(&world.map.grid);
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let spec = world.map.grid.spec();
    assert_eq!((info.width as usize, info.height as usize), (spec.width(), spec.height()));
    let mut count = 0;
    for row in 0..spec.height() {
        for col in 0..spec.width() {
            let bit = buf[row * info.line_size + col / 8] >> (7 - col % 8) & 1 == 1;
            assert_eq!(bit, world.map.grid.is_occupied(kinopath_grid::Cell { ix: col, iy: spec.height() - 1 - row }));
            count += usize::from(bit);
        }
    }
    assert_eq!(count, world.map.grid.occupied_count());
}
