//! The map drawn as an SVG document: its frame, title, occupancy, obstacles,
//! the footprints at start and goal, extra layers, a scale bar and a legend.

use super::escape;
use super::png::occupancy_png;
use crate::scenario::{Map, Obstacle, World};
use base64::Engine as _;
use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{Footprint, Point2, Pose2, Real, Vector2};
use std::fmt::Write as _;

/// Longest side of the drawing area, px.
const CANVAS_PX: Real = 1000.0;
/// Room for the title above and the scale bar and legend below, px.
const HEADER_PX: Real = 56.0;
const FOOTER_PX: Real = 40.0;

/// Maps world metres to SVG pixels (y up in the world, down on screen).
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    min_x: Real,
    max_y: Real,
    px_per_m: Real,
    width_px: Real,
    height_px: Real,
}

impl Frame {
    /// A frame showing the grid's whole area.
    #[must_use]
    pub fn for_grid(grid: &OccupancyGrid) -> Self {
        let spec = grid.spec();
        let (w, h) = (spec.width_m().max(1e-9), spec.height_m().max(1e-9));
        let px_per_m = CANVAS_PX / w.max(h);
        Self {
            min_x: spec.origin().x,
            max_y: spec.origin().y + h,
            px_per_m,
            width_px: w * px_per_m,
            height_px: h * px_per_m,
        }
    }

    /// Screen position of a world point.
    #[must_use]
    pub fn px(&self, p: Point2) -> (Real, Real) {
        ((p.x - self.min_x) * self.px_per_m, HEADER_PX + (self.max_y - p.y) * self.px_per_m)
    }

    /// A length in pixels.
    #[must_use]
    pub fn len_px(&self, metres: Real) -> Real {
        metres * self.px_per_m
    }

    /// Points as an SVG `points` attribute.
    #[must_use]
    pub fn points(&self, pts: impl IntoIterator<Item = Point2>) -> String {
        pts.into_iter().map(|p| self.px(p)).map(|(x, y)| format!("{x:.2},{y:.2}")).collect::<Vec<_>>().join(" ")
    }
}

fn footprint_svg(out: &mut String, frame: &Frame, footprint: &Footprint, pose: &Pose2, colour: &str, label: &str) {
    let corners = footprint.corners_at(pose);
    let _ = writeln!(
        out,
        r#"<polygon points="{}" fill="{colour}" fill-opacity="0.25" stroke="{colour}" stroke-width="1.5"/>"#,
        frame.points(corners)
    );
    // An arrow from the rear axle to the front bumper shows the heading.
    let (x0, y0) = frame.px(pose.position());
    let (x1, y1) = frame.px(pose.transform_point(Point2::new(footprint.front_m(), 0.0)));
    let _ = writeln!(
        out,
        r#"<line x1="{x0:.2}" y1="{y0:.2}" x2="{x1:.2}" y2="{y1:.2}" stroke="{colour}" stroke-width="2" marker-end="url(#arrow-{label})"/>"#
    );
    let _ = writeln!(out, r#"<circle cx="{x0:.2}" cy="{y0:.2}" r="2.5" fill="{colour}"/>"#);
    let _ = writeln!(
        out,
        r#"<text x="{:.2}" y="{:.2}" font-size="13" fill="{colour}" font-weight="bold">{label}</text>"#,
        x0 + 6.0,
        y0 - 6.0
    );
}

fn obstacle_svg(out: &mut String, frame: &Frame, obstacle: &Obstacle) {
    const STYLE: &str = r##"fill="none" stroke="#c0392b" stroke-width="1""##;
    match obstacle {
        Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
            let pts = obstacle.polygon().expect("polygons and rectangles have outlines");
            let _ = writeln!(out, r#"<polygon points="{}" {STYLE}/>"#, frame.points(pts));
        }
        Obstacle::Segment { a, b } => {
            let _ = writeln!(
                out,
                r#"<polyline points="{}" {STYLE}/>"#,
                frame.points([Point2::new(a[0], a[1]), Point2::new(b[0], b[1])])
            );
        }
        Obstacle::Circle { centre, radius_m } => {
            let (cx, cy) = frame.px(Point2::new(centre[0], centre[1]));
            let _ = writeln!(out, r#"<circle cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" {STYLE}/>"#, frame.len_px(*radius_m));
        }
    }
}

/// A round scale-bar length near a fifth of the world's width.
pub(super) fn scale_bar_m(width_m: Real) -> Real {
    let target = width_m / 5.0;
    let magnitude = 10f64.powf(target.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|k| k * magnitude).take_while(|&v| v <= target).last().unwrap_or(magnitude)
}

/// The title line: the map's name, size, extent in the input's coordinates,
/// occupancy and the vehicle when there is one.
fn title_svg(out: &mut String, map: &Map, world: Option<&World>) {
    let spec = map.grid.spec();
    let occupied_pct = 100.0 * map.grid.occupied_count() as Real / spec.cell_count().max(1) as Real;
    // The extent in the input's coordinates, whatever frame the map is worked in.
    let lower = map.frame.point_to_input(spec.origin());
    let upper = map.frame.point_to_input(spec.origin() + Vector2::new(spec.width_m(), spec.height_m()));
    let vehicle = world.map_or_else(String::new, |w| format!(", vehicle {}", w.vehicle.name()));
    let _ = writeln!(
        out,
        r#"<text x="4" y="24" font-size="16"><tspan font-weight="bold">{}</tspan> — {} × {} cells at {} m over x {} … {} m, y {} … {} m, {:.1} % occupied{}</text>"#,
        escape(&map.name),
        spec.width(),
        spec.height(),
        spec.resolution_m(),
        metres(lower.x),
        metres(upper.x),
        metres(lower.y),
        metres(upper.y),
        occupied_pct,
        escape(&vehicle)
    );
}

/// A coordinate to the millimetre, without trailing zeros.
fn metres(v: Real) -> String {
    let text = format!("{v:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" { "0".to_owned() } else { text.to_owned() }
}

/// The world as an SVG document.
#[must_use]
pub fn render_world(world: &World) -> String {
    svg_document(&world.map, Some(world), &Layers::default())
}

/// A map alone as an SVG document: no footprints.
#[must_use]
pub fn render_map(map: &Map) -> String {
    svg_document(map, None, &Layers::default())
}

/// Draws extra SVG into a picture, given its frame.
pub type Overlay<'a> = &'a dyn Fn(&mut String, &Frame);

/// What a picture draws over the world.
#[derive(Default)]
pub struct Layers<'a> {
    /// A PNG drawn under the occupancy (one pixel per cell, row 0 at the top),
    /// such as [`field_png`](super::field_png).
    pub background_png: Option<Vec<u8>>,
    /// SVG drawn over the obstacles and under the start and goal, given the frame.
    pub overlay: Option<Overlay<'a>>,
    /// Extra legend entries: colour and text.
    pub legend: Vec<(&'static str, String)>,
    /// A second title line.
    pub subtitle: Option<String>,
}

/// The map with extra layers, as an SVG document: title, background, the
/// occupied cells, obstacles as given, the overlay, the start and goal
/// footprints of `world` when there is one, a scale bar and a legend.
#[must_use]
pub fn svg_document(map: &Map, world: Option<&World>, layers: &Layers<'_>) -> String {
    let grid = &map.grid;
    let spec = grid.spec();
    let frame = Frame::for_grid(grid);
    let (w, h) = (frame.width_px, frame.height_px);
    let mut legend: Vec<(&str, String)> = vec![("#444b55", "occupied cell".into())];
    if !map.obstacles.is_empty() {
        legend.push(("#c0392b", "obstacle outline".into()));
    }
    if world.is_some() {
        legend.extend([("#1e8449", "start footprint".into()), ("#2e86c1", "goal footprint".into())]);
    }
    legend.extend(layers.legend.iter().map(|(c, t)| (*c, t.clone())));
    let per_row = ((w - 20.0) / 190.0).floor().max(1.0) as usize;
    let legend_rows = legend.len().div_ceil(per_row);
    let footer = FOOTER_PX + 22.0 * legend_rows as Real;
    let total_h = HEADER_PX + h + footer;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{total_h:.0}" viewBox="0 0 {w:.2} {total_h:.2}" font-family="sans-serif">"#
    );
    out.push_str(r##"<defs><marker id="arrow-start" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#1e8449"/></marker><marker id="arrow-goal" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#2e86c1"/></marker></defs>"##);
    out.push('\n');
    title_svg(&mut out, map, world);
    let _ = writeln!(
        out,
        r##"<rect x="0" y="{HEADER_PX}" width="{w:.2}" height="{h:.2}" fill="#fbfcfc" stroke="#7f8c8d"/>"##
    );
    let image = |out: &mut String, png: &[u8], extra: &str| {
        let data = base64::engine::general_purpose::STANDARD.encode(png);
        let _ = writeln!(
            out,
            r#"<image x="0" y="{HEADER_PX}" width="{w:.2}" height="{h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated"{extra} href="data:image/png;base64,{data}"/>"#
        );
    };
    if let Some(png) = &layers.background_png {
        image(&mut out, png, r#" opacity="0.85""#);
    }
    image(&mut out, &occupancy_png(grid), "");
    // Obstacles and overlays may reach past the grid; clip them to it.
    let _ = writeln!(
        out,
        r#"<clipPath id="map"><rect x="0" y="{HEADER_PX}" width="{w:.2}" height="{h:.2}"/></clipPath><g clip-path="url(#map)">"#
    );
    for o in &map.obstacles {
        obstacle_svg(&mut out, &frame, o);
    }
    if let Some(overlay) = layers.overlay {
        overlay(&mut out, &frame);
    }
    out.push_str("</g>\n");
    if let Some(world) = world {
        let footprint = Footprint::of(&world.vehicle);
        footprint_svg(&mut out, &frame, &footprint, &world.start, "#1e8449", "start");
        footprint_svg(&mut out, &frame, &footprint, &world.goal, "#2e86c1", "goal");
    }
    if let Some(sub) = &layers.subtitle {
        let _ = writeln!(out, r#"<text x="4" y="46" font-size="13">{}</text>"#, escape(sub));
    }

    // Scale bar and legend along the bottom.
    let bar_m = scale_bar_m(spec.width_m());
    let (bx, by) = (10.0, HEADER_PX + h + 30.0);
    let bar_px = frame.len_px(bar_m);
    let _ = writeln!(
        out,
        r#"<g stroke="black" stroke-width="2"><line x1="{bx}" y1="{by}" x2="{:.2}" y2="{by}"/><line x1="{bx}" y1="{:.1}" x2="{bx}" y2="{:.1}"/><line x1="{:.2}" y1="{:.1}" x2="{:.2}" y2="{:.1}"/></g>"#,
        bx + bar_px,
        by - 5.0,
        by + 5.0,
        bx + bar_px,
        by - 5.0,
        bx + bar_px,
        by + 5.0
    );
    let _ = writeln!(out, r#"<text x="{:.2}" y="{:.1}" font-size="13">{bar_m} m</text>"#, bx + bar_px + 8.0, by + 4.0);
    for (i, (colour, text)) in legend.iter().enumerate() {
        let (row, col) = (i / per_row, i % per_row);
        let x = 10.0 + col as Real * 190.0;
        let y = by + 22.0 * (row + 1) as Real;
        let _ = writeln!(
            out,
            r##"<rect x="{x:.1}" y="{:.1}" width="14" height="14" fill="{colour}" stroke="#777" stroke-width="0.5"/><text x="{:.1}" y="{:.1}" font-size="13">{}</text>"##,
            y - 9.0,
            x + 20.0,
            y + 3.0,
            escape(text)
        );
    }
    out.push_str("</svg>\n");
    out
}
