//! Vehicle parameters: a plain [`VehicleSpec`] as users write it, and the
//! validated [`VehicleParams`] the planner uses.

use crate::Real;
use crate::check::{Invalid, within};

/// Why a vehicle specification was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// A field is not finite or outside its allowed range (named as in
    /// [`VehicleSpec`]).
    #[error("vehicle field {0}")]
    InvalidField(#[from] Invalid),
    /// A preset name that does not exist.
    #[error("unknown vehicle preset `{0}`; known presets: {known}", known = VehicleParams::PRESETS.join(", "))]
    UnknownPreset(String),
}

/// A vehicle as the user writes it: every length in metres, angles in radians,
/// speeds in m/s, accelerations in m/s². Validated by [`VehicleParams::new`].
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct VehicleSpec {
    /// Distance between the rear and front axles, m (0.01 … 100).
    pub wheelbase_m: Real,
    /// From the front axle to the front bumper, m (0.001 … 100).
    pub front_overhang_m: Real,
    /// From the rear axle to the rear bumper, m (0.001 … 100).
    pub rear_overhang_m: Real,
    /// Body width, m (0.01 … 100).
    pub width_m: Real,
    /// Largest front-wheel steering angle either way, rad (0.05 … 1.5).
    pub max_steer_rad: Real,
    /// Largest steering rate, rad/s (0.01 … 100).
    pub max_steer_rate_radps: Real,
    /// Largest forward speed, m/s (0.01 … 100).
    pub max_forward_speed_mps: Real,
    /// Largest reverse speed (a magnitude), m/s (0.01 … 100).
    pub max_reverse_speed_mps: Real,
    /// Largest acceleration, m/s² (0.01 … 100).
    pub max_accel_mps2: Real,
    /// Largest deceleration (a magnitude), m/s² (0.01 … 100).
    pub max_decel_mps2: Real,
    /// Largest lateral acceleration in a bend, m/s² (0.01 … 100).
    pub max_lat_accel_mps2: Real,
}

/// A validated vehicle. There is no `Default`: there is no sensible default
/// vehicle, only the named presets and specifications the user gives.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    spec: VehicleSpec,
    name: String,
}

/// A field's plausible range, inclusive, and the requirement an error states.
struct Range {
    field: &'static str,
    min: Real,
    max: Real,
    requirement: &'static str,
}

/// Every field's range: physical plausibility, from a toy robot to a road
/// train, and within what the planner can represent and finish (a steering
/// angle of 10⁻¹² rad would make a turning circle of 10¹² m, a search step
/// of nothing and shots of light-minutes). Documented in
/// `docs/scenario-format.md`.
const RANGES: [Range; 11] = [
    Range { field: "wheelbase_m", min: 0.01, max: 100.0, requirement: "must be finite and in [0.01, 100] m" },
    Range { field: "front_overhang_m", min: 0.001, max: 100.0, requirement: "must be finite and in [0.001, 100] m" },
    Range { field: "rear_overhang_m", min: 0.001, max: 100.0, requirement: "must be finite and in [0.001, 100] m" },
    Range { field: "width_m", min: 0.01, max: 100.0, requirement: "must be finite and in [0.01, 100] m" },
    Range { field: "max_steer_rad", min: 0.05, max: 1.5, requirement: "must be finite and in [0.05, 1.5] rad" },
    Range {
        field: "max_steer_rate_radps",
        min: 0.01,
        max: 100.0,
        requirement: "must be finite and in [0.01, 100] rad/s",
    },
    Range {
        field: "max_forward_speed_mps",
        min: 0.01,
        max: 100.0,
        requirement: "must be finite and in [0.01, 100] m/s",
    },
    Range {
        field: "max_reverse_speed_mps",
        min: 0.01,
        max: 100.0,
        requirement: "must be finite and in [0.01, 100] m/s",
    },
    Range { field: "max_accel_mps2", min: 0.01, max: 100.0, requirement: "must be finite and in [0.01, 100] m/s²" },
    Range { field: "max_decel_mps2", min: 0.01, max: 100.0, requirement: "must be finite and in [0.01, 100] m/s²" },
    Range {
        field: "max_lat_accel_mps2", min: 0.01, max: 100.0, requirement: "must be finite and in [0.01, 100] m/s²"
    },
];

impl VehicleSpec {
    /// The fields in [`RANGES`]' order.
    fn values(&self) -> [Real; 11] {
        [
            self.wheelbase_m,
            self.front_overhang_m,
            self.rear_overhang_m,
            self.width_m,
            self.max_steer_rad,
            self.max_steer_rate_radps,
            self.max_forward_speed_mps,
            self.max_reverse_speed_mps,
            self.max_accel_mps2,
            self.max_decel_mps2,
            self.max_lat_accel_mps2,
        ]
    }
}

impl VehicleParams {
    /// Validates a specification: every length, angle and limit finite and in
    /// its plausible range (the field's doc on [`VehicleSpec`]).
    pub fn new(spec: VehicleSpec) -> Result<Self, VehicleError> {
        Self::named("custom", spec)
    }

    /// Like [`VehicleParams::new`], with a name kept for reports.
    pub fn named(name: impl Into<String>, spec: VehicleSpec) -> Result<Self, VehicleError> {
        for (range, value) in RANGES.iter().zip(spec.values()) {
            within(range.field, value, range.min, range.max, range.requirement)?;
        }
        Ok(Self { spec, name: name.into() })
    }

    /// A preset by name: `gaz_a65r32`, `tpcap` or `delivery_robot`.
    pub fn preset(name: &str) -> Result<Self, VehicleError> {
        match name {
            "gaz_a65r32" => Ok(Self::gaz_a65r32()),
            "tpcap" => Ok(Self::tpcap()),
            "delivery_robot" => Ok(Self::delivery_robot()),
            other => Err(VehicleError::UnknownPreset(other.to_owned())),
        }
    }

    /// The names [`VehicleParams::preset`] accepts.
    pub const PRESETS: [&'static str; 3] = ["gaz_a65r32", "tpcap", "delivery_robot"];

    /// A small car-like delivery robot for indoor maps: 0.8 m × 0.5 m,
    /// wheelbase 0.5 m with the axles 0.15 m in from either end, steering
    /// 0.5 rad (turning radius 0.92 m), at walking pace.
    #[must_use]
    pub fn delivery_robot() -> Self {
        let spec = VehicleSpec {
            wheelbase_m: 0.5,
            front_overhang_m: 0.15,
            rear_overhang_m: 0.15,
            width_m: 0.5,
            max_steer_rad: 0.5,
            max_steer_rate_radps: 1.0,
            max_forward_speed_mps: 1.5,
            max_reverse_speed_mps: 0.5,
            max_accel_mps2: 0.5,
            max_decel_mps2: 1.0,
            max_lat_accel_mps2: 0.5,
        };
        Self { spec, name: "delivery_robot".to_owned() }
    }

    /// The paper's GAZ-A65R32 bus (a `GAZelle NEXT`). These are approximations from
    /// public specifications, not manufacturer data: length 7.14 m, width 2.07 m,
    /// wheelbase 3.745 m, front overhang 1.2 m (so the rear overhang is 2.195 m),
    /// steering 35°; lateral acceleration 0.5 m/s² as in the paper's simulation.
    /// Speeds, accelerations and the steering rate are our choices for a city bus.
    #[must_use]
    pub fn gaz_a65r32() -> Self {
        let spec = VehicleSpec {
            wheelbase_m: 3.745,
            front_overhang_m: 1.2,
            // 7.14 m overall less the wheelbase and the front overhang.
            rear_overhang_m: 2.195,
            width_m: 2.07,
            max_steer_rad: 35.0_f64.to_radians(),
            max_steer_rate_radps: 0.6,
            max_forward_speed_mps: 60.0 / 3.6,
            max_reverse_speed_mps: 2.0,
            max_accel_mps2: 1.5,
            max_decel_mps2: 2.0,
            max_lat_accel_mps2: 0.5,
        };
        // A unit test validates every preset through `VehicleParams::named`.
        Self { spec, name: "gaz_a65r32".to_owned() }
    }

    /// The TPCAP competition's vehicle: wheelbase 2.8 m, front overhang 0.96 m,
    /// rear overhang 0.929 m, width 1.942 m, |φ| ≤ 0.7 rad, |ω| ≤ 0.5 rad/s,
    /// |v| ≤ 2.5 m/s, |a| ≤ 1 m/s². The competition sets no lateral limit; ours is
    /// 1 m/s².
    #[must_use]
    pub fn tpcap() -> Self {
        let spec = VehicleSpec {
            wheelbase_m: 2.8,
            front_overhang_m: 0.96,
            rear_overhang_m: 0.929,
            width_m: 1.942,
            max_steer_rad: 0.7,
            max_steer_rate_radps: 0.5,
            max_forward_speed_mps: 2.5,
            max_reverse_speed_mps: 2.5,
            max_accel_mps2: 1.0,
            max_decel_mps2: 1.0,
            max_lat_accel_mps2: 1.0,
        };
        Self { spec, name: "tpcap".to_owned() }
    }

    /// The preset's name, or `custom`.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The validated specification.
    #[must_use]
    pub fn spec(&self) -> &VehicleSpec {
        &self.spec
    }

    /// Wheelbase, m.
    #[must_use]
    pub fn wheelbase_m(&self) -> Real {
        self.spec.wheelbase_m
    }
    /// Front overhang (front axle to bumper), m.
    #[must_use]
    pub fn front_overhang_m(&self) -> Real {
        self.spec.front_overhang_m
    }
    /// Rear overhang (rear axle to bumper), m.
    #[must_use]
    pub fn rear_overhang_m(&self) -> Real {
        self.spec.rear_overhang_m
    }
    /// Width, m.
    #[must_use]
    pub fn width_m(&self) -> Real {
        self.spec.width_m
    }
    /// Maximum steering angle, rad.
    #[must_use]
    pub fn max_steer_rad(&self) -> Real {
        self.spec.max_steer_rad
    }
    /// Maximum steering rate, rad/s.
    #[must_use]
    pub fn max_steer_rate_radps(&self) -> Real {
        self.spec.max_steer_rate_radps
    }
    /// Maximum forward speed, m/s.
    #[must_use]
    pub fn max_forward_speed_mps(&self) -> Real {
        self.spec.max_forward_speed_mps
    }
    /// Maximum reverse speed (magnitude), m/s.
    #[must_use]
    pub fn max_reverse_speed_mps(&self) -> Real {
        self.spec.max_reverse_speed_mps
    }
    /// Maximum acceleration, m/s².
    #[must_use]
    pub fn max_accel_mps2(&self) -> Real {
        self.spec.max_accel_mps2
    }
    /// Maximum deceleration (magnitude), m/s².
    #[must_use]
    pub fn max_decel_mps2(&self) -> Real {
        self.spec.max_decel_mps2
    }
    /// Maximum lateral acceleration, m/s².
    #[must_use]
    pub fn max_lat_accel_mps2(&self) -> Real {
        self.spec.max_lat_accel_mps2
    }

    /// Overall length, bumper to bumper, m.
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.spec.rear_overhang_m + self.spec.wheelbase_m + self.spec.front_overhang_m
    }

    /// Minimum turning radius of the rear-axle centre, m: wheelbase / tan(max steer).
    #[must_use]
    pub fn min_turning_radius_m(&self) -> Real {
        self.spec.wheelbase_m / self.spec.max_steer_rad.tan()
    }

    /// Largest path curvature, 1/m: the inverse of the minimum turning radius.
    #[must_use]
    pub fn kappa_max(&self) -> Real {
        self.spec.max_steer_rad.tan() / self.spec.wheelbase_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn presets_have_documented_geometry() {
        let bus = VehicleParams::gaz_a65r32();
        assert!((bus.length_m() - 7.14).abs() < 1e-12);
        assert!((bus.min_turning_radius_m() - 3.745 / 35.0_f64.to_radians().tan()).abs() < 1e-12);
        let car = VehicleParams::tpcap();
        // The TPCAP README quotes 3.324 m.
        assert!((car.min_turning_radius_m() - 3.324).abs() < 1e-3);
        assert!((car.kappa_max() * car.min_turning_radius_m() - 1.0).abs() < 1e-12);
        assert_eq!(VehicleParams::preset("tpcap").unwrap(), car);
        for name in VehicleParams::PRESETS {
            let preset = VehicleParams::preset(name).unwrap();
            assert_eq!(VehicleParams::named(name, preset.spec().clone()).unwrap(), preset);
        }
    }

    #[test]
    fn every_field_is_validated_by_name() {
        type Setter = fn(&mut VehicleSpec, f64);
        let good = VehicleParams::tpcap().spec().clone();
        let cases: [(&str, Setter); 11] = [
            ("wheelbase_m", |s, v| s.wheelbase_m = v),
            ("front_overhang_m", |s, v| s.front_overhang_m = v),
            ("rear_overhang_m", |s, v| s.rear_overhang_m = v),
            ("width_m", |s, v| s.width_m = v),
            ("max_steer_rad", |s, v| s.max_steer_rad = v),
            ("max_steer_rate_radps", |s, v| s.max_steer_rate_radps = v),
            ("max_forward_speed_mps", |s, v| s.max_forward_speed_mps = v),
            ("max_reverse_speed_mps", |s, v| s.max_reverse_speed_mps = v),
            ("max_accel_mps2", |s, v| s.max_accel_mps2 = v),
            ("max_decel_mps2", |s, v| s.max_decel_mps2 = v),
            ("max_lat_accel_mps2", |s, v| s.max_lat_accel_mps2 = v),
        ];
        for (name, set) in cases {
            for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300, 1e300, 101.0] {
                let mut spec = good.clone();
                set(&mut spec, bad);
                match VehicleParams::new(spec) {
                    Err(VehicleError::InvalidField(Invalid { field, .. })) => assert_eq!(field, name),
                    other => panic!("{name} = {bad}: expected an error, got {other:?}"),
                }
            }
        }
        for (steer, ok) in
            [(FRAC_PI_2, false), (1.5, true), (1.51, false), (0.05, true), (0.049, false), (1e-12, false)]
        {
            let mut spec = good.clone();
            spec.max_steer_rad = steer;
            match VehicleParams::new(spec) {
                Ok(_) => assert!(ok, "max_steer_rad = {steer} passed"),
                Err(err) => {
                    assert!(!ok, "max_steer_rad = {steer}: {err}");
                    let message = err.to_string();
                    assert!(message.contains("max_steer_rad") && message.contains(&format!("{steer:?}")), "{message}");
                }
            }
        }
    }

    #[test]
    fn unknown_preset_names_the_choices() {
        let message = VehicleParams::preset("tractor").unwrap_err().to_string();
        assert!(message.contains("`tractor`"), "{message}");
        for name in VehicleParams::PRESETS {
            assert!(message.contains(name), "{message} leaves out {name}");
            VehicleParams::preset(name).expect("every listed preset loads");
        }
    }
}
