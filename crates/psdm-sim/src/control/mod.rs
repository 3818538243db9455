//! Control: the `Controller` a trial drives, the layered behaviours that inhibit
//! it, the teacher, and recording demonstrations under the teacher.

pub mod behaviour;
pub mod controller;
pub mod demo;
pub mod teacher;
