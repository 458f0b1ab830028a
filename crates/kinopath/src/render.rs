//! SVG pictures of a world: the occupancy grid (embedded as a 1-bit PNG), the
//! obstacles as given, the vehicle's footprint at start and goal (a map alone
//! has none), a scale bar and a legend. The title gives the map's extent in
//! the input's coordinates. The picture is built as a string; callers write it.
//!
//! The map and its layers are drawn by [`svg_document`], the grid and the
//! field as PNG images by [`occupancy_png`] and [`field_png`]; a planning run
//! is drawn over them by [`render_plan`], its drive charted by
//! [`render_profile`].

mod map;
mod plan;
mod png;
mod profile;
#[cfg(test)]
mod tests;

pub use map::{Frame, Layers, Overlay, render_map, render_world, svg_document};
pub use plan::render_plan;
pub use png::{field_png, occupancy_png};
pub use profile::render_profile;

/// The colour of driving forwards, in the plan picture and the profile chart.
const FORWARD: &str = "#1a5fb4";
/// The colour of driving in reverse (in the profile chart, of the raw polyline).
const REVERSE: &str = "#e66100";

/// `text` with the characters SVG gives a meaning escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
