//! Tests of the objective: its gradient and Hessian against finite differences, and its terms.

use super::*;
use kinopath_grid::{Cell, GridSpec, OccupancyGrid};
use kinopath_voronoi_field::FieldConfig;

fn field() -> VoronoiField {
    let spec = GridSpec::new(Point2::new(0.0, 0.0), 0.2, 100, 60).unwrap();
    let mut grid = OccupancyGrid::new_free(spec);
    for x in 0..100 {
        grid.set(Cell { ix: x, iy: 0 }, true);
        grid.set(Cell { ix: x, iy: 59 }, true);
    }
    for y in 20..40 {
        grid.set(Cell { ix: 50, iy: y }, true);
    }
    VoronoiField::build(&grid, &FieldConfig::default()).unwrap()
}

fn wavy(n: usize) -> Vec<P> {
    (0..n + 3)
        .map(|p| {
            // Off the cell edges, where bilinear interpolation has kinks.
            let x = 1.037 + 0.5 * p as f64;
            [x, 3.013 + 1.2 * (0.9 * x).sin() + if p % 3 == 0 { 0.17 } else { 0.0 }]
        })
        .collect()
}

/// Ghosts and ends pinned, and inner point `inner`, all with direction `tangent`.
fn pinned_at(len: usize, inner: usize, tangent: P) -> (Vec<bool>, Vec<P>) {
    let mut pinned = vec![false; len];
    for p in [0, 1, inner, len - 2, len - 1] {
        pinned[p] = true;
    }
    (pinned, vec![tangent; len])
}

fn test_objective<'a>(field: &'a VoronoiField, pinned: &'a [bool], tangents: &'a [P]) -> Objective<'a> {
    let body = Body { offsets_m: &[-0.6, 0.8, 2.7], reverse: false };
    Objective { field, terms: Terms::new([1.0, 3.0, 20.0, 2.0], 0.5, 2.5, 0.1), pinned, tangents, body }
}

#[test]
fn gradient_matches_finite_differences() {
    for reverse in [false, true] {
        gradient_matches_finite_differences_in(reverse);
    }
}

fn gradient_matches_finite_differences_in(reverse: bool) {
    let field = field();
    let pts = wavy(24);
    let (pinned, tangents) = pinned_at(pts.len(), 9, [0.6, 0.8]);
    let mut objective = test_objective(&field, &pinned, &tangents);
    objective.body.reverse = reverse;
    let m = unknowns(pts.len());
    let mut g = vec![0.0; m];
    objective.value_and_gradient(&pts, &mut g);
    let eps = 1e-6;
    for i in 0..m {
        let (p, k) = (2 + i / 2, i % 2);
        if pinned[p] {
            assert_eq!(g[i], 0.0);
            continue;
        }
        let mut plus = pts.clone();
        plus[p][k] += eps;
        let mut minus = pts.clone();
        minus[p][k] -= eps;
        let fd = (objective.value(&plus) - objective.value(&minus)) / (2.0 * eps);
        // Bilinear interpolation has kinks at cell edges; a central
        // difference across one is off by a little.
        assert!((fd - g[i]).abs() < 1e-3 * (1.0 + fd.abs()), "unknown {i}: {fd} vs {}", g[i]);
    }
}

#[test]
fn curvature_of_points_on_a_circle() {
    let r = 5.0;
    let at = |a: f64| [r * a.cos(), r * a.sin()];
    let (k, ..) = turn_curvature(at(0.0), at(0.1), at(0.2), 0.0).unwrap();
    // The turn is 0.1 rad over chords of 2r·sin(0.05).
    assert!((k - 0.1 / (2.0 * r * 0.05_f64.sin())).abs() < 1e-12);
    assert!(turn_curvature([0.0, 0.0], [0.0, 0.0], [1.0, 0.0], 0.0).is_none());
    // A floor a per cent over it: none; just under it: the curvature.
    assert!(turn_curvature(at(0.0), at(0.1), at(0.2), 1.01 * k).is_none());
    assert_eq!(turn_curvature(at(0.0), at(0.1), at(0.2), 0.999 * k).map(|t| t.0), Some(k));
    // A turn past a right angle is not told by its tangent.
    let sharp = turn_curvature([0.0, 0.0], [1.0, 0.0], [0.0, 0.1], 1.0).unwrap().0;
    assert!(sharp > 1.0);
}

#[test]
fn the_obstacle_term_sees_the_front_of_the_body() {
    let field = field();
    // Along y = 6 m towards the wall whose cell centres are at x = 10.1 m:
    // the last free vertex (x = 6 m) is 4.1 m from it, beyond d_max =
    // 2.5 m, but a body point 3 m ahead of it is 1.1 m from it.
    let pts: Vec<P> = (0..7).map(|i| [2.0 + f64::from(i), 6.0]).collect();
    let (pinned, tangents) = pinned_at(pts.len(), 1, [1.0, 0.0]);
    let terms = Terms::new([0.0, 3.0, 0.0, 0.0], 1.0, 2.5, 0.1);
    let rear_axle_only = Objective {
        field: &field,
        terms,
        pinned: &pinned,
        tangents: &tangents,
        body: Body { offsets_m: &[0.0], reverse: false },
    };
    assert_eq!(rear_axle_only.value(&pts), 0.0);
    let body = Body { offsets_m: &[0.0, 3.0], reverse: false };
    let objective = Objective { field: &field, terms, pinned: &pinned, tangents: &tangents, body };
    let mut g = vec![0.0; unknowns(pts.len())];
    let value = objective.value_and_gradient(&pts, &mut g);
    // 3·(2.5 − 1.1)² from the front point of the vertex at x = 6 m, and
    // 3·(2.5 − 2.1)² from that of the vertex at x = 5 m.
    assert!((value - 3.0 * (1.4 * 1.4 + 0.4 * 0.4)).abs() < 1e-5, "{value}");
    // Moving the vertex towards the wall raises J; descent moves it back.
    assert!(g[2 * (4 - 2)] > 0.0);
    // Driven in reverse the same offset points backwards, away from the wall.
    let reversed = Objective { body: Body { reverse: true, ..body }, ..objective };
    assert_eq!(reversed.value(&pts), 0.0);
}

#[test]
fn points_skipped_by_the_distance_bound_add_nothing() {
    // Far from the walls and near them: the term over a body of three
    // points is the sum over each point alone.
    let field = field();
    let pts = wavy(24);
    let (pinned, tangents) = pinned_at(pts.len(), 9, [0.6, 0.8]);
    let terms = Terms::new([0.0, 3.0, 0.0, 0.0], 0.5, 2.5, 0.1);
    let offsets = [-0.4, 0.1, 0.6];
    let with = |offsets: &[f64]| {
        Objective {
            field: &field,
            terms,
            pinned: &pinned,
            tangents: &tangents,
            body: Body { offsets_m: offsets, reverse: false },
        }
        .value(&pts)
    };
    let alone: f64 = offsets.iter().map(|a| with(std::slice::from_ref(a))).sum();
    assert!(alone > 0.0);
    assert!((with(&offsets) - alone).abs() <= 1e-12 * alone, "{} vs {alone}", with(&offsets));
}

#[test]
fn the_ends_count_the_curvature_of_a_circle() {
    // Vertices on a circle of radius 5, 0.2 rad apart, ghosts on the tangents.
    let field = field();
    let r = 5.0;
    let at = |a: f64| [14.0 + r * a.sin(), 6.0 - r * a.cos()];
    let h = 2.0 * r * 0.1_f64.sin();
    let mut pts: Vec<P> = vec![[at(0.0)[0] - h, at(0.0)[1]]];
    pts.extend((0..8).map(|i| at(0.2 * f64::from(i))));
    let end = 1.4_f64;
    pts.push([at(end)[0] + h * end.cos(), at(end)[1] + h * end.sin()]);
    let (pinned, tangents) = pinned_at(pts.len(), 1, [1.0, 0.0]);
    let terms = Terms::new([0.0, 0.0, 1.0, 0.0], 1.0, 2.5, 0.15);
    let objective = Objective {
        field: &field,
        terms,
        pinned: &pinned,
        tangents: &tangents,
        body: Body { offsets_m: &[], reverse: false },
    };
    // Every vertex, the two ends included, reads about 1/r = 0.2 /m.
    let inner = 0.2 / h;
    let expected = 6.0 * (inner - 0.15).powi(2) + 2.0 * (2.0 * 0.1 / h - 0.15).powi(2);
    assert!((objective.value(&pts) - expected).abs() < 1e-9, "{} vs {expected}", objective.value(&pts));
    assert!((2.0 * 0.1 / h - 0.2).abs() < 1e-3);
}

#[test]
fn the_linear_share_and_the_rest_make_the_whole_matrix() {
    // Short enough to be evaluated in one piece, and long enough for two halves.
    for n in [24, 2 * SPLIT_POINTS] {
        the_linear_share_and_the_rest_make_the_whole_matrix_at(n);
    }
}

fn the_linear_share_and_the_rest_make_the_whole_matrix_at(n: usize) {
    let field = field();
    let pts = wavy(n);
    let (pinned, tangents) = pinned_at(pts.len(), 9, [0.6, 0.8]);
    let objective = test_objective(&field, &pinned, &tangents);
    let m = unknowns(pts.len());
    let (mut whole, mut linear, mut split) = (Band::new(m), Band::new(m), Band::new(m));
    let (mut g_whole, mut g_split) = (vec![0.0; m], vec![0.0; m]);
    let sink = Sink { gradient: Some(&mut g_whole), hessian: Some(&mut whole), part: Part::All };
    let value = objective.evaluate(&pts, sink);
    for p in [0, 1, 9, pts.len() - 2, pts.len() - 1] {
        if (2..pts.len() - 2).contains(&p) {
            whole.add_diagonal(2 * (p - 2), 1.0);
            whole.add_diagonal(2 * (p - 2) + 1, 1.0);
        }
    }
    objective.linear_hessian(&pts, &mut linear);
    let value_split = objective.normal_equations(&pts, &linear, &mut g_split, &mut split, &mut Half::new(m));
    assert!((value_split - value).abs() <= 1e-12 * value, "{value_split} vs {value}");
    for (a, b) in g_split.iter().zip(&g_whole) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
    let mut differs = false;
    for row in 0..m {
        for col in row.saturating_sub(crate::banded::HALF_BANDWIDTH)..=row {
            let (w, s) = (whole.entry(row, col), split.entry(row, col));
            assert!((w - s).abs() <= 1e-12 * w.abs().max(1.0), "({row}, {col}): {w} vs {s}");
            differs |= (w - linear.entry(row, col)).abs() > 1e-6;
        }
    }
    // The field and curvature terms count: the linear share alone is not the matrix.
    assert!(differs);
}

#[test]
fn normal_equations_are_positive_definite_with_fixed_ends() {
    let field = field();
    let pts = wavy(10);
    let (pinned, tangents) = pinned_at(pts.len(), 5, [1.0, 0.0]);
    let objective = test_objective(&field, &pinned, &tangents);
    let m = unknowns(pts.len());
    let (mut linear, mut a) = (Band::new(m), Band::new(m));
    let mut g = vec![0.0; m];
    objective.linear_hessian(&pts, &mut linear);
    objective.normal_equations(&pts, &linear, &mut g, &mut a, &mut Half::new(m));
    crate::banded::BandedSpd::new(m).unwrap().solve(&a, &mut g).unwrap();
    assert!(g.iter().all(|v| v.is_finite()));
}
