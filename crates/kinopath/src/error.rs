//! Why a scenario could not be loaded or is invalid: the facade's two error
//! types, and how their messages quote the user's text.

use kinopath_grid::GridError;
use kinopath_hybrid_astar::FailureKind;
use kinopath_smoother::SmoothError;
use kinopath_tracker::TrackError;
use kinopath_vehicle_model::VehicleError;
use kinopath_velocity_profile::ProfileError;
use kinopath_voronoi_field::FieldError;
use std::path::PathBuf;

/// Why a scenario could not be loaded. Every message names the file, the line
/// where the format has lines, and the bad value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A RON scenario that does not parse.
    #[error("{}:{line}:{col}: {message}", path.display())]
    Ron {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// A TPCAP case CSV that does not parse.
    #[error("{}:{line}: value {position} ({what}): {message}", path.display())]
    Tpcap {
        /// The file.
        path: PathBuf,
        /// 1-based line (the format has one line).
        line: usize,
        /// 1-based index of the value in the flat vector (0 when the whole file is at fault).
        position: usize,
        /// What the value should be.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// A ROS map YAML that does not parse or has a bad value.
    #[error("{}{}: {message}", path.display(), at_line(*line))]
    Yaml {
        /// The file.
        path: PathBuf,
        /// 1-based line (0 when a required key is missing).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A Moving AI `.map` or `.scen` file that does not parse.
    #[error("{}{}: {message}", path.display(), at_line(*line))]
    MovingAi {
        /// The file.
        path: PathBuf,
        /// 1-based line (0 when the file ends early).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A PGM image that does not parse.
    #[error("{}: {message}", path.display())]
    Pgm {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A scenario that parses but has invalid values.
    #[error("{}: {source}", path.display())]
    Scenario {
        /// The file (or built-in name).
        path: PathBuf,
        /// What is invalid.
        source: ScenarioError,
    },
    /// A path whose extension is not a known format, and not a built-in name.
    #[error("{}: unknown scenario format; expected a .ron, .csv (TPCAP), .yaml (ROS map), .map or .scen (Moving AI) file, or a built-in name (parking, parking:BAY, random-100, random-100:SEED)", path.display())]
    UnknownFormat {
        /// The path given.
        path: PathBuf,
    },
    /// A built-in name with a bad argument.
    #[error("built-in scenario `{name}`: {message}")]
    Builtin {
        /// The name given.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// A map file (ROS or Moving AI), which has no start, goal or vehicle,
    /// without that override.
    #[error("{}: a map file (ROS or Moving AI) has no {which} of its own; give one with --{which}", path.display())]
    MissingField {
        /// The file.
        path: PathBuf,
        /// `start`, `goal` or `vehicle`.
        which: &'static str,
    },
}

/// `:LINE` after a file's name, or nothing for line 0 (the whole file: a
/// missing key, an early end).
fn at_line(line: usize) -> String {
    if line == 0 { String::new() } else { format!(":{line}") }
}

/// Why a scenario is invalid. Each message names the field and the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A field with a bad value.
    #[error("scenario field `{field}` = {value} is invalid: {requirement}")]
    InvalidField {
        /// Path of the field, such as `map.obstacles[3].radius_m`.
        field: String,
        /// The value given, as text.
        value: String,
        /// What it must satisfy.
        requirement: String,
    },
    /// The vehicle specification or preset is invalid.
    #[error("scenario field `vehicle`: {0}")]
    Vehicle(#[from] VehicleError),
    /// The grid the scenario asks for cannot be made.
    #[error("scenario grid: {0}")]
    Grid(#[from] GridError),
    /// The Voronoi field settings are invalid.
    #[error("scenario field `planner.field`: {0}")]
    Field(#[from] FieldError),
    /// The search settings are invalid.
    #[error("scenario field `planner.search`: {0}")]
    Search(#[from] FailureKind),
    /// The smoother settings are invalid.
    #[error("scenario field `planner.smoother`: {0}")]
    Smoother(#[from] SmoothError),
    /// The speed profile settings are invalid.
    #[error("scenario field `planner.profile`: {0}")]
    Profile(#[from] ProfileError),
    /// The tracker settings are invalid.
    #[error("scenario field `planner.tracker`: {0}")]
    Tracker(#[from] TrackError),
    /// The ROS map the scenario names could not be read.
    #[error("scenario map: {0}")]
    Map(#[from] Box<LoadError>),
}

/// Text from a file as an error quotes it: at most [`EXCERPT_CHARS`]
/// characters, then `…`, with control characters, quotes and backslashes
/// escaped, so that no message carries more than a glimpse of the file.
pub(crate) fn excerpt(text: &str) -> String {
    let mut out: String = text.chars().take(EXCERPT_CHARS).flat_map(char::escape_debug).collect();
    if text.chars().nth(EXCERPT_CHARS).is_some() {
        out.push('…');
    }
    out
}

/// How many characters of a file an error quotes.
pub(crate) const EXCERPT_CHARS: usize = 40;
