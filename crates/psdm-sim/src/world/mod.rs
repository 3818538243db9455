//! The world: the arena file and its geometry, the robot's body, pose and
//! contact, and its sensors.

pub mod arena;
pub mod body;
pub mod config;
pub mod drive;
pub mod geometry;
pub mod pose;
pub mod robot;
pub mod sensors;
