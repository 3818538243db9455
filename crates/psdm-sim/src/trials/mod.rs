//! Trials: a trial's spec, outcome and record, one trial step by step (the
//! episode), whole trials run in parallel, and the controllers they run natively.

pub mod driver;
pub mod episode;
pub mod trial;
pub mod trial_record;
