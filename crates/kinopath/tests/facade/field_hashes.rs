//! The field's values, pinned: a hash of every array the field holds on the
//! paper's scenes, TPCAP and a SLAM map. A change to the field's code that
//! is meant to keep its values (a faster pass, an update path) must leave
//! these alone; one that changes a definition changes them here, on purpose.

use super::fixture;
use kinopath::LoadOptions;
use kinopath::grid::Cell;
use kinopath::voronoi_field::VoronoiField;

/// FNV-1a, 64 bits: stable across platforms and compiler versions.
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// `d_O`, `ρ_V` and `d_V` as bits, then per cell its GVD mark and nearest
/// obstacle cell, and the obstacle count.
fn field_hash(field: &VoronoiField) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for values in [field.obstacle_distances(), field.field_values(), &field.voronoi_distances()] {
        for v in values {
            h.bytes(&v.to_bits().to_le_bytes());
        }
    }
    let spec = *field.spec();
    for iy in 0..spec.height() {
        for ix in 0..spec.width() {
            let cell = Cell { ix, iy };
            h.bytes(&[u8::from(field.is_gvd(cell))]);
            let nearest = field.nearest_obstacle_cell(cell).map_or(u64::MAX, |c| (c.iy * spec.width() + c.ix) as u64);
            h.bytes(&nearest.to_le_bytes());
        }
    }
    h.bytes(&(field.obstacle_count() as u64).to_le_bytes());
    h.0
}

#[test]
fn the_field_values_are_pinned() {
    let cases: &[(&str, u64)] = &[
        ("random-100:1", 0x8887_ae3d_ee98_4550),
        ("random-100:7", 0x812d_0e42_7b64_9ede),
        ("parking", 0x621d_918e_af56_f242),
        ("tpcap/Case1.csv", 0x79e4_1da0_caa9_9a4d),
        ("tpcap/Case4.csv", 0xae9a_16a4_d132_3ca7),
        ("tpcap/Case12.csv", 0xf4c4_7bca_bafa_82aa),
        ("tpcap/Case20.csv", 0xe03c_a5a8_6018_2e29),
        ("ros/warehouse.ron", 0x7cf3_0c59_c9f1_8516),
    ];
    let mut wrong = Vec::new();
    for &(source, pinned) in cases {
        let source = if source.contains('/') { fixture(source) } else { source.to_owned() };
        let world = kinopath::load_world(&source, &LoadOptions::default()).unwrap();
        let field = VoronoiField::build(&world.map.grid, &world.field_config()).unwrap();
        let hash = field_hash(&field);
        if hash != pinned {
            wrong.push(format!("{source}: {hash:#018x} (pinned {pinned:#018x})"));
        }
    }
    assert!(wrong.is_empty(), "the field's values changed:\n{}", wrong.join("\n"));
}
