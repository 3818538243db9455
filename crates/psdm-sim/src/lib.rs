//! psdm-sim: the simulated car-like robot of Rao & Fuentes' section 5 in an enclosed
//! arena: geometry (parry2d), sensors, layered behaviours, the teacher, trials.
//! It knows nothing of Python.

pub mod control;
pub mod error;
pub mod navigator;
pub mod trials;
pub mod world;

pub use control::behaviour::Behaviour;
pub use control::controller::{Controller, Localised, Observation};
pub use control::demo::{Demonstration, RecordReport, csv_columns, record};
pub use control::teacher::PurePursuit;
pub use error::{Result, SimError};
pub use navigator::destination::{Destination, DestinationConfig, RouteBelief};
pub use navigator::scaler::Scaler;
pub use navigator::{DestinationMode, Navigator, TrainingDemo};
pub use trials::driver::Driver;
pub use trials::episode::{Episode, StepReport};
pub use trials::trial::{Outcome, TrialResult, TrialSpec, run_trial, run_trials};
pub use trials::trial_record::{GoalArg, TrialSeeds, kidnap_of, kidnaps_of};
pub use world::arena::{Arena, DEFAULT_GOAL, MAX_ARENA_BYTES, Region, Route};
pub use world::body::{BUMPS, Body, Group, IRS, Layout, PERCEPTION_DIM, PHOTOS, Scanner, TILTED};
pub use world::config::{Drive, RangeConfig, SensorSpec};
pub use world::pose::Pose;
pub use world::sensors::{Readings, sense};
