//! The memories: the [`Memory`] trait a navigator drives, Kanerva's SDM, the
//! self-organizing and predictive SDMs and the lookup table.

pub mod kanerva;
pub mod memory;
pub mod nearest;
pub mod predictive;
pub mod self_organizing;
