//! Trials: from a start pose, a controller drives under the reflex layers until the
//! goal, another goal, too many collisions, the time limit, or being stuck.

use rayon::prelude::*;

use crate::control::controller::{Controller, Observation};
use crate::error::Result;
use crate::trials::episode::Episode;
pub use crate::trials::trial_record::{Outcome, TrialResult, TrialSpec};
use crate::world::arena::Arena;

/// Runs one trial. The controller is reset first.
pub fn run_trial(arena: &Arena, controller: &mut dyn Controller, spec: &TrialSpec) -> Result<TrialResult> {
    crate::control::controller::check_body(arena, controller)?;
    let mut ep = Episode::start(arena, spec)?;
    controller.reset();
    controller.set_goal(&spec.goal)?;
    while !ep.done() {
        psdm_core::cancel::check()?;
        let step = ep.steps();
        let pose = *ep.pose();
        let odometry = ep.odometry();
        let (readings, perception) = ep.sense(arena);
        let nav = controller.command(&Observation { step, pose: &pose, readings, perception, odometry })?;
        if let Some(b) = controller.belief() {
            ep.push_belief(b);
        }
        if let Some(l) = controller.localised() {
            ep.push_localised(l);
        }
        ep.act(arena, nav, true)?;
    }
    Ok(ep.finish(arena))
}

/// Runs trials in parallel, each with its own copy of the controller. Every trial
/// depends only on its spec (and its seed), so the results are the same whatever
/// the number of threads.
pub fn run_trials<C: Controller + Clone + Send + Sync>(
    arena: &Arena,
    controller: &C,
    specs: &[TrialSpec],
) -> Result<Vec<TrialResult>> {
    specs
        .par_iter()
        .map(|s| {
            let mut c = controller.clone();
            run_trial(arena, &mut c, s)
        })
        .collect()
}
