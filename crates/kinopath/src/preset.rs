//! Named planner presets: the settings a kind of scene is planned with, given
//! once and used for every scene of that kind alike (never tuned per case).
//!
//! - `default`: [`PlannerSettings::default`], and the scenario's own grid.
//! - `parking`: for car parks and parking slots, with clearances down to
//!   0.15 m. The grid of an obstacle map is made at [`PARKING_RESOLUTION_M`],
//!   so that a cell is a third of the tightest clearance; the planner
//!   settings are the defaults, which were chosen on TPCAP's 20 cases (the
//!   gear-rate Reeds–Shepp heuristic from the goal, the goal-pocket escape,
//!   the search's 72 heading bins and ±2 steering steps). Of the variants
//!   measured on all 20 (48 heading bins, one steering step, a finer
//!   heuristic grid, other weights and switch penalties), none was better on
//!   every case, so none is the preset. `cargo xtask tpcap` and the built-in
//!   `parking` scene use it.
//!
//! A preset is applied on loading ([`crate::LoadOptions::preset`], the CLI's
//! `--preset`): it replaces the scenario's planner settings and, for a map of
//! obstacles, its grid resolution. A ROS map, an image, keeps its own cells.

use crate::scenario::{MapSource, PlannerSettings, Scenario};
use kinopath_vehicle_model::Real;

/// Grid resolution of the `parking` preset, m: TPCAP's goal footprints clear
/// their obstacles by as little as 0.17 m, and the grid's conservative outline
/// may take up to a cell of that.
pub const PARKING_RESOLUTION_M: Real = 0.05;

/// A named set of planner settings (and, for maps of obstacles, a grid
/// resolution).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PlannerPreset {
    /// The defaults; the scenario's own grid.
    Default,
    /// Car parks and parking slots; a 5 cm grid.
    Parking,
}

impl PlannerPreset {
    /// Every preset, in the order their names are listed.
    pub const ALL: &'static [Self] = &[Self::Default, Self::Parking];

    /// The preset's name, as the CLI takes it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Default => "default",
            Self::Parking => "parking",
        }
    }

    /// The preset of that name, if there is one.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|p| p.name() == name)
    }

    /// The names of all presets, for messages: "`default`, `parking`".
    #[must_use]
    pub fn names() -> String {
        Self::ALL.iter().map(|p| format!("`{}`", p.name())).collect::<Vec<_>>().join(", ")
    }

    /// The planner settings of the preset.
    #[must_use]
    pub fn settings(self) -> PlannerSettings {
        match self {
            Self::Default | Self::Parking => PlannerSettings::default(),
        }
    }

    /// Gives `scenario` the preset's planner settings and, when its map is
    /// one of obstacles and the preset has a resolution, that resolution. A
    /// ROS map keeps its image's cells.
    pub fn apply(self, scenario: &mut Scenario) {
        scenario.planner = self.settings();
        if let (MapSource::Obstacles { resolution_m, .. }, Some(r)) = (&mut scenario.map, self.resolution_m()) {
            *resolution_m = r;
        }
    }

    /// The grid resolution the preset makes a map of obstacles at, m; `None`
    /// keeps the scenario's.
    #[must_use]
    pub fn resolution_m(self) -> Option<Real> {
        match self {
            Self::Default => None,
            Self::Parking => Some(PARKING_RESOLUTION_M),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_none() {
        for &p in PlannerPreset::ALL {
            assert_eq!(PlannerPreset::from_name(p.name()), Some(p));
        }
        assert_eq!(PlannerPreset::from_name("Parking"), None);
        assert_eq!(PlannerPreset::from_name(""), None);
        assert_eq!(PlannerPreset::names(), "`default`, `parking`");
    }
}
