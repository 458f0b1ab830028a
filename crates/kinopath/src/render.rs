//! SVG pictures of a world: the occupancy grid (embedded as a 1-bit PNG), the
//! obstacles as given, the vehicle's footprint at start and goal (a map alone
//! has none), a scale bar and a legend. The title gives the map's extent in
//! the input's coordinates. The picture is built as a string; callers write it.

use crate::scenario::{Map, Obstacle, World};
use base64::Engine as _;
use kinopath_grid::{Cell, OccupancyGrid};
use kinopath_vehicle_model::{Footprint, Point2, Pose2, Real, Vector2};
use kinopath_voronoi_field::VoronoiField;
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

fn field_colour(rho: f32) -> [u8; 3] {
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
fn scale_bar_m(width_m: Real) -> Real {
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

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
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
    /// such as [`field_png`].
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

/// Colours of the plan picture.
const FORWARD: &str = "#1a5fb4";
const REVERSE: &str = "#e66100";
const EXPLORED: &str = "#9a9996";
const BODY: &str = "#f6f5f4";
const DRIVEN: &str = "#26a269";

/// One polyline per run of the same direction, forward and reverse in their colours.
fn path_runs(out: &mut String, frame: &Frame, poses: &[(Pose2, bool)], style: &str) {
    let mut start = 0;
    while start + 1 < poses.len() {
        let reverse = poses[start + 1].1;
        let mut end = start + 1;
        while end + 1 < poses.len() && poses[end + 1].1 == reverse {
            end += 1;
        }
        let colour = if reverse { REVERSE } else { FORWARD };
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{colour}" {style} stroke-linejoin="round"/>"#,
            frame.points(poses[start..=end].iter().map(|p| p.0.position()))
        );
        start = end;
    }
}

/// A planning run as an SVG document: the Voronoi field as background, the
/// expanded nodes, the smoothed path (forward and reverse in their own
/// colours, cusps ringed) over the raw search path (dashed), and the
/// footprint every few metres.
#[must_use]
pub fn render_plan(world: &World, outcome: &crate::pipeline::Outcome) -> String {
    let footprint = Footprint::of(&world.vehicle);
    let overlay = |out: &mut String, frame: &Frame| {
        let stats = crate::pipeline::stats_of(&outcome.result);
        // At most a few thousand dots, evenly thinned.
        let every = stats.explored.len().div_ceil(4000).max(1);
        let _ = write!(out, r#"<g fill="{EXPLORED}" fill-opacity="0.6">"#);
        for p in stats.explored.iter().step_by(every) {
            let (x, y) = frame.px(*p);
            let _ = write!(out, r#"<circle cx="{x:.1}" cy="{y:.1}" r="1.2"/>"#);
        }
        out.push_str("</g>\n");
        let Ok(plan) = &outcome.result else { return };
        // The smoothed path when there is one, else the raw one, drives the
        // footprints and the solid lines; the raw path is then dashed.
        let raw: Vec<(Pose2, bool)> = plan.poses.iter().map(|p| (p.pose, p.reverse)).collect();
        let (main, main_cusps): (Vec<(Pose2, bool)>, &[usize]) = match &outcome.smoothed {
            Some(s) => (s.poses.iter().map(|p| (p.pose, p.reverse)).collect(), &s.cusps),
            None => (raw.clone(), &plan.cusps),
        };
        // Footprints every 3 m of travel, and at each cusp.
        let mut travelled = 0.0;
        let mut next_body = 0.0;
        for (i, w) in main.windows(2).enumerate() {
            travelled += w[0].0.distance_to(&w[1].0);
            if travelled >= next_body || main_cusps.contains(&(i + 1)) {
                let _ = writeln!(
                    out,
                    r#"<polygon points="{}" fill="none" stroke="{BODY}" stroke-opacity="0.7" stroke-width="0.8"/>"#,
                    frame.points(footprint.corners_at(&w[1].0))
                );
                next_body = travelled + 3.0;
            }
        }
        if outcome.smoothed.is_some() {
            path_runs(out, frame, &raw, r#"stroke-width="1.5" stroke-dasharray="6 4" stroke-opacity="0.9""#);
        }
        path_runs(out, frame, &main, r#"stroke-width="2.5""#);
        // The simulated drive along the smoothed path, thin on top.
        if let Some(d) = &outcome.driven {
            let _ = writeln!(
                out,
                r#"<polyline points="{}" fill="none" stroke="{DRIVEN}" stroke-width="1.2"/>"#,
                frame.points(d.drive.states.iter().map(|s| s.pose.position()))
            );
        }
        for &c in main_cusps {
            let (x, y) = frame.px(main[c].0.position());
            let _ = writeln!(
                out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="5" fill="none" stroke="black" stroke-width="1.5"/>"#
            );
        }
    };
    let t = &outcome.timings;
    let subtitle = match &outcome.result {
        Ok(p) => format!(
            "found: {:.1} m, {} cusp(s) · field {:.1} ms, heuristic + search {:.1} ms, smoothing {:.1} ms{}",
            p.length_m,
            p.cusps.len(),
            t.field * 1e3,
            (t.heuristic + t.search) * 1e3,
            t.smoothing * 1e3,
            outcome.driven.as_ref().map_or_else(String::new, |d| format!(
                " · driven in {:.1} s, max cross-track {:.0} mm",
                d.drive.metrics.travel_time_s,
                d.drive.metrics.max_cross_track_m * 1e3
            ))
        ),
        Err(f) => format!("{}", f.kind),
    };
    let layers = Layers {
        background_png: Some(field_png(&world.map.grid, &outcome.field)),
        overlay: Some(&overlay),
        legend: vec![
            (FORWARD, "smoothed path, forward".into()),
            (REVERSE, "smoothed path, reverse".into()),
            (FORWARD, "dashed: raw Hybrid A* path".into()),
            (DRIVEN, "simulated drive".into()),
            ("#000000", "ring: cusp (gear change)".into()),
            (EXPLORED, "expanded node".into()),
            (BODY, "footprint every 3 m".into()),
            ("#fde725", "Voronoi field near 1".into()),
            ("#440154", "field 0 (GVD: white)".into()),
        ],
        subtitle: Some(subtitle),
    };
    svg_document(&world.map, Some(world), &layers)
}

/// A tick spacing giving about `count` ticks over `range`: 1, 2 or 5 × 10ⁿ.
fn tick_step(range: Real, count: Real) -> Real {
    let raw = (range / count).max(1e-12);
    let unit = 10_f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * unit).find(|&s| s >= raw).unwrap_or(10.0 * unit)
}

/// One line of a chart: points `(t, value)`, colour and an SVG dash pattern.
struct Series<'a> {
    points: Vec<(Real, Real)>,
    colour: &'a str,
    dash: &'a str,
    label: &'a str,
}

/// A chart panel at `top` with its axes, ticks, grid lines and series.
fn chart_panel(out: &mut String, top: Real, t_max: Real, title: &str, series: &[Series<'_>]) {
    const LEFT: Real = 80.0;
    const WIDTH: Real = 800.0;
    const HEIGHT: Real = 170.0;
    let (mut lo, mut hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-6);
    let step = tick_step(hi - lo + 2.0 * pad, 4.0);
    let (lo, hi) = (((lo - pad) / step).floor() * step, ((hi + pad) / step).ceil() * step);
    let x = |t: Real| LEFT + WIDTH * t / t_max.max(1e-9);
    let y = |v: Real| top + HEIGHT * (hi - v) / (hi - lo).max(1e-12);
    let _ = writeln!(
        out,
        r#"<text x="{LEFT}" y="{:.1}" font-size="14" font-weight="bold">{}</text>"#,
        top - 8.0,
        escape(title)
    );
    let _ = writeln!(
        out,
        r##"<rect x="{LEFT}" y="{top:.1}" width="{WIDTH}" height="{HEIGHT}" fill="white" stroke="#555"/>"##
    );
    let mut v = lo;
    while v <= hi + 1e-9 * step {
        let yy = y(v);
        let _ = writeln!(
            out,
            r##"<line x1="{LEFT}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
            LEFT + WIDTH,
            LEFT - 6.0,
            yy + 4.0,
            format_tick(v, step)
        );
        v += step;
    }
    let t_step = tick_step(t_max, 10.0);
    let mut t = 0.0;
    while t <= t_max + 1e-9 {
        let xx = x(t);
        let _ = writeln!(
            out,
            r##"<line x1="{xx:.1}" y1="{top:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#eee"/><text x="{xx:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
            top + HEIGHT,
            top + HEIGHT + 14.0,
            format_tick(t, t_step)
        );
        t += t_step;
    }
    if lo < 0.0 && hi > 0.0 {
        let y0 = y(0.0);
        let _ =
            writeln!(out, r##"<line x1="{LEFT}" y1="{y0:.1}" x2="{:.1}" y2="{y0:.1}" stroke="#888"/>"##, LEFT + WIDTH);
    }
    for (k, s) in series.iter().enumerate() {
        let pts = s.points.iter().fold(String::new(), |mut acc, &(t, v)| {
            let _ = write!(acc, "{:.1},{:.1} ", x(t), y(v));
            acc
        });
        let _ = writeln!(
            out,
            r#"<polyline points="{pts}" fill="none" stroke="{}" stroke-width="1.6" stroke-dasharray="{}"/>"#,
            s.colour, s.dash
        );
        // Legends in the title's row, from the right.
        let lx = LEFT + WIDTH - 190.0 * (series.len() - k) as Real;
        let ly = top - 8.0;
        let _ = writeln!(
            out,
            r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2" stroke-dasharray="{}"/><text x="{:.1}" y="{ly:.1}" font-size="11">{}</text>"#,
            ly - 4.0,
            lx + 24.0,
            ly - 4.0,
            s.colour,
            s.dash,
            lx + 30.0,
            escape(s.label)
        );
    }
}

/// A tick label with as many decimals as the step needs.
fn format_tick(v: Real, step: Real) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// `profile.svg`: speed, front-wheel angle and cross-track error against time
/// for the drive along the smoothed path, with the raw polyline's drive
/// dashed for comparison; `None` without a drive (no path found).
#[must_use]
pub fn render_profile(world: &World, outcome: &crate::pipeline::Outcome) -> Option<String> {
    let driven = outcome.driven.as_ref()?;
    let polyline = outcome.polyline_driven.as_ref();
    // A drive of no time (start on the goal) still gets a one-second axis.
    let t_max =
        polyline.map_or(0.0, |p| p.drive.metrics.travel_time_s).max(driven.drive.metrics.travel_time_s).max(1.0);
    let states = |d: &crate::pipeline::Driven,
                  f: &dyn Fn(&kinopath_tracker::DrivenState) -> Real|
     -> Vec<(Real, Real)> { d.drive.states.iter().map(|s| (s.t_s, f(s))).collect() };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="900" height="760" viewBox="0 0 900 760" font-family="sans-serif"><rect width="900" height="760" fill="white"/>"#
    );
    let m = &driven.drive.metrics;
    let _ = writeln!(
        out,
        r#"<text x="10" y="22" font-size="16"><tspan font-weight="bold">{}</tspan> — simulated drive along the smoothed path, vehicle {}</text><text x="10" y="42" font-size="13">{:.1} s, {:.2} m/s on average, max cross-track error {:.0} mm, goal within {:.0} mm, {} direction corrections; the raw polyline's drive dashed</text>"#,
        escape(&world.scenario.name),
        escape(world.vehicle.name()),
        m.travel_time_s,
        m.average_speed_mps,
        m.max_cross_track_m * 1e3,
        m.goal_position_error_m * 1e3,
        m.direction_corrections
    );
    let mut speed = vec![
        Series {
            points: driven.trajectory.points.iter().map(|p| (p.t_s, p.v_mps)).collect(),
            colour: "#9a9996",
            dash: "4 3",
            label: "planned (no stops to steer)",
        },
        Series {
            points: states(driven, &|s| s.speed_mps.abs()),
            colour: FORWARD,
            dash: "none",
            label: "driven, smoothed",
        },
    ];
    let mut steer = vec![Series {
        points: states(driven, &|s| s.steer_rad.to_degrees()),
        colour: FORWARD,
        dash: "none",
        label: "smoothed path",
    }];
    let mut error = vec![Series {
        points: states(driven, &|s| s.cross_track_m * 1e3),
        colour: FORWARD,
        dash: "none",
        label: "smoothed path",
    }];
    if let Some(p) = polyline {
        speed.push(Series {
            points: states(p, &|s| s.speed_mps.abs()),
            colour: REVERSE,
            dash: "6 3",
            label: "driven, raw polyline",
        });
        steer.push(Series {
            points: states(p, &|s| s.steer_rad.to_degrees()),
            colour: REVERSE,
            dash: "6 3",
            label: "raw polyline",
        });
        error.push(Series {
            points: states(p, &|s| s.cross_track_m * 1e3),
            colour: REVERSE,
            dash: "6 3",
            label: "raw polyline",
        });
    }
    chart_panel(&mut out, 80.0, t_max, "speed, m/s", &speed);
    chart_panel(&mut out, 300.0, t_max, "front-wheel angle, degrees (positive: left)", &steer);
    chart_panel(&mut out, 530.0, t_max, "cross-track error, mm (positive: left of travel)", &error);
    let _ = writeln!(out, r#"<text x="480" y="750" font-size="12" text-anchor="middle">time, s</text></svg>"#);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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
                assert_eq!(
                    bit,
                    world.map.grid.is_occupied(kinopath_grid::Cell { ix: col, iy: spec.height() - 1 - row })
                );
                count += usize::from(bit);
            }
        }
        assert_eq!(count, world.map.grid.occupied_count());
    }
}
