//! psdm-sim: the simulated car-like robot of Rao & Fuentes' section 5 in an enclosed
//! arena: geometry (parry2d), sensors, layered behaviours, the teacher, trials.
//! It knows nothing of Python.

pub mod arena;
pub mod behaviour;
pub mod body;
pub mod config;
pub mod controller;
pub mod demo;
pub mod destination;
pub mod episode;
pub mod error;
pub mod landmarks;
pub mod localiser;
pub mod navigator;
pub mod navigator_file;
pub mod pose;
pub mod robot;
pub mod route_graph;
pub mod scaler;
pub mod sensors;
pub mod teacher;
pub mod trial;
pub mod trial_record;
pub mod world;

pub use arena::{Arena, Region, Route};
pub use behaviour::Behaviour;
pub use body::{Body, PERCEPTION_DIM};
pub use controller::{Controller, Observation};
pub use demo::{Demonstration, RecordReport, record};
pub use destination::{Destination, DestinationConfig, RouteBelief};
pub use episode::{Episode, StepReport};
pub use error::{Result, SimError};
pub use navigator::{DestinationMode, NavMemory, Navigator, TrainingDemo};
pub use pose::Pose;
pub use scaler::Scaler;
pub use sensors::{Readings, sense};
pub use teacher::PurePursuit;
pub use trial::{Outcome, TrialResult, TrialSpec, run_trial, run_trials};
