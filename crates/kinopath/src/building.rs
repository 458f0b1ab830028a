//! Synthetic SLAM maps of office buildings, seeded: what a ROS user's map of
//! a floor looks like, for tests and benchmarks on maps nobody tuned for.
//!
//! A floor of rooms either side of a corridor (and, on larger floors, a
//! second corridor across), walls one or two pixels thick and a little
//! jagged, doors between rooms and into the corridors, scan gaps in the
//! walls (a few pixels: a point passes, a robot does not), furniture,
//! speckles of noise in free space, unknown space outside the walls and in
//! patches inside. Written as `map_server` trinary maps (254 free, 0
//! occupied, 205 unknown) at 5 cm.

use crate::formats::rosmap::{MapYaml, Pgm};
use crate::generate::SplitMix64;
use kinopath_vehicle_model::Real;
use std::path::PathBuf;

/// The maps' cell size, m.
pub const RESOLUTION_M: Real = 0.05;

const FREE: u16 = 254;
const OCCUPIED: u16 = 0;
const UNKNOWN: u16 = 205;

/// A greyscale image being drawn, row 0 at the top.
struct Canvas {
    width: usize,
    height: usize,
    samples: Vec<u16>,
}

impl Canvas {
    /// Pixel (column, row from the bottom), as the map's cells count.
    fn set(&mut self, x: i64, y: i64, value: u16) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let row = self.height - 1 - y as usize;
            self.samples[row * self.width + x as usize] = value;
        }
    }

    fn get(&self, x: i64, y: i64) -> Option<u16> {
        (x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height)
            .then(|| self.samples[(self.height - 1 - y as usize) * self.width + x as usize])
    }

    /// The cells of a rectangle in metres, `[x0, x1) × [y0, y1)`.
    fn fill(&mut self, x0: Real, y0: Real, x1: Real, y1: Real, value: u16) {
        let px = |m: Real| (m / RESOLUTION_M).round() as i64;
        for y in px(y0)..px(y1) {
            for x in px(x0)..px(x1) {
                self.set(x, y, value);
            }
        }
    }
}

/// A wall from `a` to `b` along x (`horizontal`) or y, at the other
/// coordinate `at`, m; `thickness` pixels; the `openings` ([from, to) m along
/// it) left free; each pixel shifted by one across it now and then.
struct Wall {
    horizontal: bool,
    at: Real,
    from: Real,
    to: Real,
    thickness: i64,
}

fn draw_wall(canvas: &mut Canvas, rng: &mut SplitMix64, wall: &Wall, openings: &[(Real, Real)]) {
    let px = |m: Real| (m / RESOLUTION_M).round() as i64;
    let (a, b, across) = (px(wall.from), px(wall.to), px(wall.at));
    let mut jag = 0;
    for along in a..b {
        let metres = along as Real * RESOLUTION_M;
        if openings.iter().any(|&(o0, o1)| metres >= o0 && metres < o1) {
            continue;
        }
        // A SLAM wall wanders by a pixel now and then.
        if rng.unit() < 0.03 {
            jag = (jag + if rng.unit() < 0.5 { 1 } else { -1 }).clamp(-1, 1);
        }
        for t in 0..wall.thickness {
            let (x, y) = if wall.horizontal { (along, across + t + jag) } else { (across + t + jag, along) };
            canvas.set(x, y, OCCUPIED);
        }
    }
}

/// A few scan gaps of 1–5 pixels along a wall from `from` to `to`, m, away
/// from its ends.
fn scan_gaps(rng: &mut SplitMix64, from: Real, to: Real) -> Vec<(Real, Real)> {
    let n = (rng.next_u64() % 3) as usize;
    (0..n)
        .map(|_| {
            let at = rng.uniform(from + 0.5, (to - 0.5).max(from + 0.5));
            (at, at + RESOLUTION_M * (1 + rng.next_u64() % 5) as Real)
        })
        .collect()
}

/// A door of 1.0–1.6 m somewhere along `[from, to)`, m, when it is long enough.
fn door(rng: &mut SplitMix64, from: Real, to: Real) -> Option<(Real, Real)> {
    let width = rng.uniform(1.0, 1.6);
    (to - from > width + 0.6).then(|| {
        let at = rng.uniform(from + 0.3, to - 0.3 - width);
        (at, at + width)
    })
}

/// One floor: its size, m, and its image.
#[derive(Clone, Debug)]
pub struct Building {
    /// The map's name, `building-SEED`.
    pub name: String,
    /// The map's YAML contents (the image named `NAME.pgm`).
    pub yaml: MapYaml,
    /// The image.
    pub image: Pgm,
}

/// The floor of seed `seed`: 25–45 m by 16–28 m (160 k–500 k cells).
#[must_use]
pub fn building(seed: u64) -> Building {
    let mut rng = SplitMix64::new(seed ^ 0x0B01_D1A6);
    let (w_m, h_m) = (rng.uniform(25.0, 45.0).round(), rng.uniform(16.0, 28.0).round());
    let margin = 1.0;
    let (width, height) =
        (((w_m + 2.0 * margin) / RESOLUTION_M) as usize, ((h_m + 2.0 * margin) / RESOLUTION_M) as usize);
    let mut canvas = Canvas { width, height, samples: vec![UNKNOWN; width * height] };
    let (x0, y0, x1, y1) = (margin, margin, margin + w_m, margin + h_m);
    canvas.fill(x0, y0, x1, y1, FREE);
    let thickness = |rng: &mut SplitMix64| 1 + (rng.next_u64() % 2) as i64;
    // The outer walls, with scan gaps.
    for (horizontal, at, from, to) in [(true, y0, x0, x1), (true, y1, x0, x1), (false, x0, y0, y1), (false, x1, y0, y1)]
    {
        let wall = Wall { horizontal, at, from, to, thickness: thickness(&mut rng) };
        let gaps = scan_gaps(&mut rng, from, to);
        draw_wall(&mut canvas, &mut rng, &wall, &gaps);
    }
    // A corridor along x, and on a long floor one across it.
    let corridor = rng.uniform(1.8, 2.6);
    let cy = rng.uniform(y0 + 5.0, y1 - 5.0 - corridor);
    let cross = (w_m > 32.0).then(|| {
        let cx = rng.uniform(x0 + 0.4 * w_m, x0 + 0.6 * w_m);
        (cx, cx + corridor)
    });
    for (below, (lo, hi)) in [(true, (y0, cy)), (false, (cy + corridor, y1))] {
        // Rooms 3–7 m wide along the corridor, cut by the cross corridor.
        let mut x = x0;
        while x < x1 - 1.0 {
            let mut right = (x + rng.uniform(3.0, 7.0)).min(x1);
            if x1 - right < 2.5 {
                right = x1;
            }
            if let Some((c0, c1)) = cross {
                if x < c0 && right > c0 {
                    right = c0;
                } else if x >= c0 && x < c1 {
                    x = c1;
                    continue;
                }
            }
            // The wall to the corridor, with a door; the wall to the next room,
            // with a door half the time.
            let corridor_side = if below { hi } else { lo };
            let mut openings = scan_gaps(&mut rng, x, right);
            openings.extend(door(&mut rng, x, right));
            let wall = Wall { horizontal: true, at: corridor_side, from: x, to: right, thickness: thickness(&mut rng) };
            draw_wall(&mut canvas, &mut rng, &wall, &openings);
            if right < x1 {
                let mut openings = scan_gaps(&mut rng, lo, hi);
                if rng.unit() < 0.5 {
                    openings.extend(door(&mut rng, lo, hi));
                }
                let wall = Wall { horizontal: false, at: right, from: lo, to: hi, thickness: thickness(&mut rng) };
                draw_wall(&mut canvas, &mut rng, &wall, &openings);
            }
            // Furniture: desks and cabinets off the walls, and unmapped
            // shadow behind some of them.
            for _ in 0..(rng.next_u64() % 4) {
                let (fw, fh) = (rng.uniform(0.6, 1.6), rng.uniform(0.5, 1.2));
                if right - x < fw + 1.0 || hi - lo < fh + 1.0 {
                    continue;
                }
                let fx = rng.uniform(x + 0.1, right - fw - 0.1);
                let fy = if rng.unit() < 0.5 { lo + 0.1 } else { hi - fh - 0.1 };
                canvas.fill(fx, fy, fx + fw, fy + fh, OCCUPIED);
                if rng.unit() < 0.3 {
                    canvas.fill(fx + 0.1, fy + 0.1, fx + fw - 0.1, fy + fh - 0.1, UNKNOWN);
                }
            }
            x = right;
        }
    }
    // The cross corridor's walls cut the rooms' rows; the corridor stays open.
    if let Some((c0, c1)) = cross {
        for at in [c0, c1] {
            for (lo, hi) in [(y0, cy), (cy + corridor, y1)] {
                let mut openings = scan_gaps(&mut rng, lo, hi);
                openings.extend(door(&mut rng, lo, hi));
                let wall = Wall { horizontal: false, at, from: lo, to: hi, thickness: thickness(&mut rng) };
                draw_wall(&mut canvas, &mut rng, &wall, &openings);
            }
        }
    }
    // Speckles: single occupied pixels in free space, about one per 4 m².
    let speckles = (w_m * h_m / 4.0) as usize;
    for _ in 0..speckles {
        let x = (rng.uniform(x0, x1) / RESOLUTION_M) as i64;
        let y = (rng.uniform(y0, y1) / RESOLUTION_M) as i64;
        if canvas.get(x, y) == Some(FREE) {
            canvas.set(x, y, OCCUPIED);
        }
    }
    let name = format!("building-{seed}");
    let yaml = MapYaml {
        image: PathBuf::from(format!("{name}.pgm")),
        resolution_m: RESOLUTION_M,
        origin: [-margin, -margin, 0.0],
        negate: false,
        occupied_thresh: 0.65,
        free_thresh: 0.196,
    };
    Building { name, yaml, image: Pgm { width, height, maxval: 255, samples: canvas.samples } }
}

impl Building {
    /// Writes `DIR/NAME.yaml` and `DIR/NAME.pgm`, and gives the YAML's path.
    pub fn write(&self, dir: &std::path::Path) -> std::io::Result<PathBuf> {
        std::fs::create_dir_all(dir)?;
        let pgm = dir.join(&self.yaml.image);
        std::fs::write(&pgm, self.image.to_p5())?;
        let yaml = dir.join(format!("{}.yaml", self.name));
        std::fs::write(&yaml, self.yaml.to_text())?;
        Ok(yaml)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floors_are_seeded_and_look_like_slam_maps() {
        let a = building(3);
        assert_eq!(a.image, building(3).image);
        assert_ne!(a.image, building(4).image);
        let count = |v: u16| a.image.samples.iter().filter(|&&s| s == v).count();
        let cells = a.image.samples.len();
        assert!((160_000..=600_000).contains(&cells), "{cells}");
        // Mostly free, walls a few per cent, unknown outside.
        assert!(count(FREE) > cells / 2 && count(OCCUPIED) > cells / 100 && count(UNKNOWN) > cells / 50);
        // It reads back through the ROS loader.
        let parsed = crate::formats::rosmap::parse_pgm(std::path::Path::new("b.pgm"), &a.image.to_p5()).unwrap();
        assert_eq!(parsed, a.image);
        let yaml = crate::formats::rosmap::parse_yaml(std::path::Path::new("b.yaml"), &a.yaml.to_text()).unwrap();
        assert_eq!(yaml, a.yaml);
    }
}
