//! The navigator: a memory (any [`Memory`]) behind its perception and motor
//! scalers, the controller that `psdm train` builds, and how it is fitted on
//! demonstrations.
//!
//! The memory's address is built per step by [`Address`]: the scaled perception,
//! with `context_lag` L > 0 the one L steps back, and with destinations a code of
//! the destination: the one the route belief infers from the perceptions alone
//! ("belief"), or the one the goal names ("goal", the navigator told the goal).
//!
//! docs/memories.md gives the equations.

pub mod address;
pub mod destination;
pub mod file;
pub mod landmarks;
pub mod localiser;
pub mod route_graph;
pub mod scaler;

use std::sync::Arc;

use psdm_core::{Demo, Memory, OwnedDemo};
use rayon::prelude::*;

use crate::control::controller::{Controller, Localised, Observation};
use crate::error::{Result, SimError};
use crate::navigator::address::Address;
pub use crate::navigator::address::address_dim;
use crate::navigator::destination::{
    Destination, DestinationConfig, RouteBelief, destinations_for, group_ends, noise_floor,
};
use crate::navigator::landmarks::{Landmarks, SensorModel};
use crate::navigator::localiser::Localiser;
use crate::navigator::route_graph::{DemoRows, GraphConfig, Nodes, RouteGraph};
use crate::navigator::scaler::Scaler;
use crate::world::arena::Region;
use crate::world::body::Layout;
use crate::world::pose::wrap;

/// The lowest log-belief a code carries (a destination a goal rules out: weight
/// e^(-1000 kappa), nothing).
const LOG_FLOOR: f64 = 1000.0;

/// A demonstration as the navigator trains on it: raw perceptions (T x n, n the
/// perception's values) and motors (T x 2), row-major, where it ended (needed by the destinations) and the
/// route it followed, if known (names the destination).
#[derive(Clone, Debug, Default)]
pub struct TrainingDemo {
    pub perception: Vec<f64>,
    pub motor: Vec<f64>,
    pub end: Option<[f64; 2]>,
    pub route: Option<String>,
    /// Where the robot was at each step (T x 2, row-major), if known: the navigator
    /// then knows where on the routes each of its locations was learned.
    pub xy: Option<Vec<f64>>,
    /// The robot's heading at each step (T, rad), if known: the graph
    /// navigator's landmarks are fitted facing it (else facing the nodes'
    /// direction of travel).
    pub heading: Option<Vec<f64>>,
    /// What its perception's values are, if it says: fitting checks it is the
    /// navigator's.
    pub layout: Option<Layout>,
}

impl TrainingDemo {
    /// A demonstration whose poses (T x 3, row-major, one per perception) give
    /// where it ended and where it was at each step.
    pub fn with_poses(
        perception: Vec<f64>,
        motor: Vec<f64>,
        poses: &[f64],
        route: Option<String>,
        what: &str,
    ) -> Result<TrainingDemo> {
        let (t, tp) = (motor.len() / 2, poses.len() / 3);
        if tp == 0 || tp != t || poses.len() % 3 != 0 {
            let want = format!("{t} rows of 3 (one per motor command)");
            return Err(psdm_core::CoreError::dimension(what, want, format!("{} values", poses.len())).into());
        }
        let xy: Vec<f64> = poses.chunks(3).flat_map(|r| [r[0], r[1]]).collect();
        let end = Some([xy[2 * (tp - 1)], xy[2 * (tp - 1) + 1]]);
        let heading = Some(poses.chunks(3).map(|r| r[2]).collect());
        Ok(TrainingDemo { perception, motor, end, route, xy: Some(xy), heading, layout: None })
    }
}

/// What a navigator recalled at one step (a replay's summary, bounded in size).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepRecall {
    /// The locations with the highest saliency, highest first: (index, saliency).
    pub top: Vec<(usize, f64)>,
    /// For a predictive memory, the terms equation 6 fused, newest first: (weight,
    /// bank i's estimate of (speed, steering) from the perception i steps back,
    /// unscaled). One term (weight 1) for the other memories.
    pub terms: Vec<(f64, [f64; 2])>,
    /// The command the navigator gave.
    pub command: [f64; 2],
}

/// [`StepRecall`]s of a whole sequence packed into rectangular arrays (row-major):
/// `top` (T x k location indices, -1 where fewer than k had saliency > 0),
/// `saliency` (T x k), `at` (T x k x 2, where each was learned, NaN if not known),
/// `weights` (T x h) and `estimates` (T x h x 2, the fused terms, NaN while the
/// history fills), `commands` (T x 2); h is the most terms of any step (at least 1).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecallTable {
    pub steps: usize,
    pub k: usize,
    pub h: usize,
    pub top: Vec<i64>,
    pub saliency: Vec<f64>,
    pub at: Vec<f64>,
    pub weights: Vec<f64>,
    pub estimates: Vec<f64>,
    pub commands: Vec<f64>,
}

impl RecallTable {
    /// Packs `steps`, each with at most `k` locations; `xy` is where each location
    /// was learned (m x 2), if known.
    pub fn pack(steps: &[StepRecall], k: usize, xy: Option<&[f64]>) -> RecallTable {
        let t = steps.len();
        let h = steps.iter().map(|s| s.terms.len()).max().unwrap_or(1).max(1);
        let mut out = RecallTable {
            steps: t,
            k,
            h,
            top: vec![-1; t * k],
            saliency: vec![0.0; t * k],
            at: vec![f64::NAN; t * k * 2],
            weights: vec![f64::NAN; t * h],
            estimates: vec![f64::NAN; t * h * 2],
            commands: vec![0.0; t * 2],
        };
        for (i, s) in steps.iter().enumerate() {
            for (r, &(j, v)) in s.top.iter().take(k).enumerate() {
                out.top[i * k + r] = j as i64;
                out.saliency[i * k + r] = v;
                if let Some(xy) = xy {
                    out.at[(i * k + r) * 2..(i * k + r) * 2 + 2].copy_from_slice(&xy[2 * j..2 * j + 2]);
                }
            }
            for (r, &(w, e)) in s.terms.iter().enumerate() {
                out.weights[i * h + r] = w;
                out.estimates[(i * h + r) * 2..(i * h + r) * 2 + 2].copy_from_slice(&e);
            }
            out.commands[i * 2..i * 2 + 2].copy_from_slice(&s.command);
        }
        out
    }
}

/// The navigator's scalers fitted on demonstrations (row-major perceptions with
/// `dim` columns and motors with 2), and every demonstration scaled by them:
/// (scaled perceptions, scaled motors). An error names a demonstration whose
/// perceptions are not `dim` per motor command.
pub fn scale_demonstrations(demos: &[TrainingDemo], dim: usize) -> Result<(Scaler, Scaler, Vec<OwnedDemo>)> {
    for (i, d) in demos.iter().enumerate() {
        if d.perception.len() != dim * (d.motor.len() / 2) {
            return Err(SimError::argument(
                "demonstrations",
                format!(
                    "demonstration {i} has {} perception values for {} motor commands; the memory's address takes perceptions of {dim} values",
                    d.perception.len(),
                    d.motor.len() / 2
                ),
            ));
        }
    }
    let all_p: Vec<f64> = demos.iter().flat_map(|d| d.perception.iter().copied()).collect();
    let all_m: Vec<f64> = demos.iter().flat_map(|d| d.motor.iter().copied()).collect();
    let ps = Scaler::fit(&all_p, dim, "demonstrations: perceptions")?;
    let ms = Scaler::fit(&all_m, 2, "demonstrations: motors")?;
    let scaled = demos.iter().map(|d| (ps.forward_rows(&d.perception), ms.forward_rows(&d.motor))).collect();
    Ok((ps, ms, scaled))
}

/// The longest context lag a navigator takes: 100,000 steps (hours at the usual
/// dt). The navigator keeps the last context_lag + 1 perceptions, so a lag read
/// from a file must not ask for a buffer the size of the address space.
pub const MAX_CONTEXT_LAG: usize = 100_000;

fn check_lag(context_lag: usize) -> Result<()> {
    if context_lag > MAX_CONTEXT_LAG {
        return Err(SimError::argument(
            "context_lag",
            format!("{context_lag}: expected at most {MAX_CONTEXT_LAG} steps"),
        ));
    }
    Ok(())
}

/// Rows [p_t, p_{t-L}] of a scaled sequence (`dim` columns), with p_0 in place
/// of p_{t-L} while t < L: the addresses the navigator builds step by step in
/// `act` (the same builder). With L = 0 the rows are returned as they are.
pub fn context_rows(scaled: &[f64], dim: usize, lag: usize) -> Vec<f64> {
    Address::new(dim, lag, 0).rows(scaled, None)
}

/// Where the destination code in the address comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DestinationMode {
    /// Inferred from the perceptions alone by the route belief.
    Belief,
    /// Told: the destinations the trial's goal names (method names end in "-goal").
    Goal,
    /// Told, and with the route graph: the robot localises itself on the
    /// demonstrations and follows the shortest path over them to the goal, and
    /// acts as `Goal` where it is lost (method names end in "-graph").
    Graph,
    /// A baseline, not told: the route belief for the first
    /// `DestinationConfig::recognise_steps` steps, while the destination nearest
    /// each perception gets a vote; then the winner held, acted on as if told
    /// (method names end in "-recognise").
    Recognise,
}

impl DestinationMode {
    pub fn name(self) -> &'static str {
        match self {
            DestinationMode::Belief => "belief",
            DestinationMode::Goal => "goal",
            DestinationMode::Graph => "graph",
            DestinationMode::Recognise => "recognise",
        }
    }

    /// Whether the trial's goal is told (goal and graph).
    pub fn told(self) -> bool {
        matches!(self, DestinationMode::Goal | DestinationMode::Graph)
    }

    pub fn parse(s: &str) -> Result<DestinationMode> {
        match s {
            "belief" => Ok(DestinationMode::Belief),
            "goal" => Ok(DestinationMode::Goal),
            "graph" => Ok(DestinationMode::Graph),
            "recognise" => Ok(DestinationMode::Recognise),
            other => Err(SimError::argument(
                "destination",
                format!("'{other}': expected 'belief', 'goal', 'graph' or 'recognise'"),
            )),
        }
    }

    /// The destinations to fit with, as a caller names them: a mode's name (None:
    /// none), and the radius that groups demonstration ends (None: the default),
    /// which only a mode uses.
    pub fn chosen(mode: Option<&str>, radius_m: Option<f64>) -> Result<Option<(DestinationMode, DestinationConfig)>> {
        let Some(mode) = mode else {
            return match radius_m {
                None => Ok(None),
                Some(_) => Err(SimError::argument(
                    "destination_radius_m",
                    "only used with destination='belief', 'goal' or 'graph'",
                )),
            };
        };
        let d = DestinationConfig::default();
        Ok(Some((DestinationMode::parse(mode)?, DestinationConfig { radius_m: radius_m.unwrap_or(d.radius_m), ..d })))
    }
}

/// A navigator's destinations: what it was shown, how it picks one, and its belief.
#[derive(Clone, Debug)]
pub struct Destinations {
    pub mode: DestinationMode,
    pub list: Vec<Destination>,
    pub config: DestinationConfig,
    belief: RouteBelief,
    /// Goal mode: the destinations the goal names (None: no goal told yet).
    told: Option<Vec<usize>>,
    /// Recognise mode: the votes so far and the steps voted (the vote is over, and
    /// its winner held by the belief's restriction, once `recognise_steps` voted).
    votes: Vec<usize>,
    voted: usize,
}

impl Destinations {
    pub fn noise_floor(&self) -> f64 {
        self.belief.tau()
    }

    /// Per destination, the scaled training perceptions the belief measures against.
    pub fn index(&self) -> &[Vec<f64>] {
        self.belief.index()
    }

    /// The belief over destinations after the last step.
    pub fn probabilities(&self) -> Vec<f64> {
        self.belief.probabilities()
    }
}

/// A memory behind its scalers: perception -> scaled (-> with context, -> with the
/// destination code) -> memory -> unscaled motor.
#[derive(Clone, Debug)]
pub struct Navigator {
    pub memory: Box<dyn Memory>,
    pub perception: Scaler,
    pub motor: Scaler,
    context_lag: usize,
    destinations: Option<Destinations>,
    address: Address,
    action: Vec<f64>,
    /// Where on the training routes each location was learned (m x 2): the position
    /// of the training step whose address is nearest the location's. None when the
    /// demonstrations had no positions.
    location_xy: Option<Vec<f64>>,
    /// The graph navigator's route graph and where it believes it is.
    graph: Option<Box<GraphState>>,
    /// What the perception's values are (model files record it).
    layout: Layout,
    /// Recall every step, even one the graph's pursuit drives (what
    /// [`Self::recall`] reports); otherwise such a step only extends the memory's
    /// history ([`Memory::observe`]), the same commands for less work.
    recall_every_step: bool,
}

/// The route graph, the localiser on it, and the plan to the told goal.
#[derive(Clone, Debug)]
pub struct GraphState {
    pub graph: RouteGraph,
    /// The light and beacons as the demonstrations show them.
    /// None: the perception has no photoreceptor ring and IR receivers.
    pub landmarks: Option<Landmarks>,
    localiser: Localiser,
    /// The cost-to-go of every node to the told goal (empty before one is told).
    ctg: Arc<Vec<f64>>,
    /// The cost-to-go to each destination alone (the others' ends avoided),
    /// computed once with the graph: telling a goal of one destination costs no
    /// search.
    ctg_each: Vec<Arc<Vec<f64>>>,
    /// The plan of the last step: the nodes it aims along (empty: lost).
    plan: Vec<usize>,
    /// The last confident estimate, and for how many steps in a row the estimate
    /// has been confident and where the one before it said.
    last: Option<[f64; 3]>,
    settled: usize,
    /// Where the demonstrations of the destinations not told ended, and per
    /// such destination a circle that holds them.
    avoid: Vec<[f64; 2]>,
    avoid_circles: Vec<Circle>,
    /// The demonstrations' mean speed and their largest steering.
    cruise: f64,
    full_lock: f64,
}

/// The guard keeps the robot this far from where another destination's
/// demonstrations ended.
const KEEP_CLEAR_M: f64 = 0.6;

/// How far along its path the guard rolls a command out, in steps of GUARD_STEP_M.
const GUARD_AHEAD_M: f64 = 0.8;
const GUARD_STEP_M: f64 = 0.1;
/// The particles' weight at risk that makes the guard turn a command away.
const GUARD_WEIGHT: f64 = 0.25;

/// The graph navigator follows its plan once its estimate has been confident and
/// steady for this many steps in a row (until then, it acts as told the goal).
const SETTLE_STEPS: usize = 5;

/// `pose` moved by `odometry` (forward, leftward, turn in its frame).
fn shift(pose: [f64; 3], odometry: [f64; 3]) -> [f64; 3] {
    let (s, c) = pose[2].sin_cos();
    let [f, l, t] = odometry;
    [pose[0] + c * f - s * l, pose[1] + s * f + c * l, wrap(pose[2] + t)]
}

impl GraphState {
    /// The localiser's estimate after the last step and the weight behind it.
    pub fn estimate(&self) -> Option<([f64; 3], f64)> {
        self.localiser.estimate()
    }
    /// The nodes of the last step's plan (empty where the robot was lost).
    pub fn plan(&self) -> &[usize] {
        &self.plan
    }

    /// `command`, unless the particles holding at least GUARD_WEIGHT of the weight
    /// say that driving it for GUARD_AHEAD_M (forward or back, as its speed says)
    /// brings the robot nearer than KEEP_CLEAR_M to where another destination's
    /// demonstrations ended (and nearer than it is); then, of full lock either way
    /// forward (the side away from that end first, by the estimate), straight back
    /// and full lock either way back, the first the particles put below
    /// GUARD_WEIGHT, else the one they put least at risk.
    fn guard(&self, command: [f64; 2]) -> [f64; 2] {
        if self.avoid.is_empty() {
            return command;
        }
        // The particles that a command could bring near an end, and the circles of
        // ends each could come near: within GUARD_AHEAD_M (the farthest a rollout
        // moves) plus KEEP_CLEAR_M of one.
        let reach = GUARD_AHEAD_M + KEEP_CLEAR_M;
        let ps = self.localiser.particles();
        let near: Vec<(usize, u64)> = (0..ps.len())
            .filter_map(|i| {
                let p = ps[i];
                let mask = (self.avoid_circles.iter().enumerate())
                    .filter(|(_, k)| {
                        (k.centre[0] - p[0]).powi(2) + (k.centre[1] - p[1]).powi(2) < (reach + k.radius).powi(2)
                    })
                    .fold(0u64, |m, (j, _)| m | 1 << j.min(63));
                (mask != 0).then_some((i, mask))
            })
            .collect();
        if near.is_empty() {
            return command;
        }
        let w = self.localiser.weights();
        // No command puts more at risk than the near particles hold.
        if near.iter().map(|(i, _)| w[*i]).sum::<f64>() < GUARD_WEIGHT {
            return command;
        }
        let (turns, k) = (self.localiser.turns(), self.graph.steer_per_curvature());
        let risk = |c: [f64; 2]| -> f64 {
            near.iter()
                .filter(|(i, mask)| enters(ps[*i], turns[*i], c, &self.avoid, &self.avoid_circles, *mask, k))
                .map(|(i, _)| w[*i])
                .sum()
        };
        if risk(command) < GUARD_WEIGHT {
            return command;
        }
        let (v, lock) = (self.cruise.abs(), self.full_lock);
        let pose = self.localiser.estimate().map_or(ps[near[0].0], |e| e.0);
        let nearest = self.avoid.iter().min_by(|a, b| {
            let d = |e: &[f64; 2]| (e[0] - pose[0]).hypot(e[1] - pose[1]);
            d(a).total_cmp(&d(b))
        });
        // Positive steering turns left; the end's bearing says which side it is on.
        let left_of = nearest.is_some_and(|e| wrap((e[1] - pose[1]).atan2(e[0] - pose[0]) - pose[2]) > 0.0);
        let away = if left_of { -lock } else { lock };
        let mut best = ([-v, 0.0], f64::INFINITY);
        for c in [[v, away], [v, -away], [-v, 0.0], [-v, away], [-v, -away]] {
            let r = risk(c);
            if r < GUARD_WEIGHT {
                return c;
            }
            if r < best.1 {
                best = (c, r);
            }
        }
        best.0
    }

    /// The state around `graph`, whose nodes' perceptions (of `layout`)
    /// `perception` scaled, with `landmarks` (None: fitted on the nodes where the
    /// layout has the seed's photoreceptors and IR receivers).
    fn new(
        graph: RouteGraph,
        perception: &Scaler,
        layout: &Layout,
        landmarks: Option<Landmarks>,
    ) -> Result<GraphState> {
        if graph.steer_per_curvature() <= 0.0 {
            return Err(SimError::argument(
                "demonstrations",
                "they never turn, so the graph navigator cannot learn how steering bends the path",
            ));
        }
        let localiser = Localiser::new(&graph);
        let landmarks = landmarks.or_else(|| fit_landmarks(&graph.nodes, None, perception, layout));
        let cruise = graph.nodes.motor.iter().map(|m| m[0]).sum::<f64>() / graph.nodes.len() as f64;
        let full_lock = graph.nodes.motor.iter().map(|m| m[1].abs()).fold(0.0, f64::max);
        Ok(GraphState {
            graph,
            landmarks,
            localiser,
            ctg: Arc::default(),
            ctg_each: Vec::new(),
            plan: Vec::new(),
            last: None,
            settled: 0,
            avoid: Vec::new(),
            avoid_circles: Vec::new(),
            cruise,
            full_lock,
        })
    }

    /// Localises on the graph; where the estimate is confident and a path to the
    /// goal starts near it, the command that pursues the path: the steering that
    /// bends the path through the point `lookahead_m` along it (the demonstrations'
    /// steering per curvature times 2 sin(alpha) / distance, alpha its bearing),
    /// at the speed the demonstration was driven at there. None: lost.
    fn follow(&mut self, raw: &[f64], scaled: &[f64], odometry: Option<[f64; 3]>, tau: f64) -> Option<[f64; 2]> {
        self.localiser.step(&self.graph, self.landmarks.as_ref(), raw, scaled, odometry, tau);
        self.plan.clear();
        let (pose, weight) = self.localiser.estimate()?;
        // Confident, and where it was a step ago (moved as the odometry says).
        let moved = self.last.map(|l| shift(l, odometry.unwrap_or([0.0; 3])));
        let steady = moved.is_some_and(|m| {
            (m[0] - pose[0]).hypot(m[1] - pose[1]) <= self.graph.config.cluster_radius_m
                && wrap(m[2] - pose[2]).abs() <= self.graph.config.cluster_heading_rad
        });
        let confident = weight >= self.graph.config.confidence;
        self.settled = if confident && steady { self.settled + 1 } else { 0 };
        self.last = confident.then_some(pose);
        if self.settled < SETTLE_STEPS || self.ctg.is_empty() {
            return None;
        }
        let look = self.graph.config.lookahead_m;
        let (u, target) = match self.graph.entry(pose, &self.ctg) {
            Some(u) => {
                self.plan = self.graph.plan(u, &self.ctg, look);
                (u, self.graph.nodes.pose[*self.plan.last()?])
            }
            // Off the routes: toward the node where driving there and on costs least.
            None => {
                let u = self.graph.approach(pose, &self.ctg, &self.avoid)?;
                let q = self.graph.nodes.pose[u];
                self.plan = vec![u];
                if (q[0] - pose[0]).hypot(q[1] - pose[1]) > look {
                    (u, q)
                } else {
                    self.plan = self.graph.plan(u, &self.ctg, look);
                    (u, self.graph.nodes.pose[*self.plan.last()?])
                }
            }
        };
        let speed = self.graph.nodes.motor[u][0];
        let (dx, dy) = (target[0] - pose[0], target[1] - pose[1]);
        let d = dx.hypot(dy);
        if d < 1e-6 {
            return Some(self.graph.nodes.motor[u]);
        }
        // Pure pursuit bends the path through the target; a target behind gets the
        // tightest bend of one beside (sin alpha would fall to 0 and drive away).
        let alpha = wrap(dy.atan2(dx) - pose[2]);
        let bend = if alpha.abs() > std::f64::consts::FRAC_PI_2 { alpha.signum() } else { alpha.sin() };
        Some([speed, self.graph.steer_per_curvature() * 2.0 * bend / d])
    }
}

/// Where one destination's demonstrations ended (a range of the avoided ends),
/// and a circle that holds them.
#[derive(Clone, Debug)]
struct Circle {
    centre: [f64; 2],
    radius: f64,
    ends: std::ops::Range<usize>,
}

/// Where the demonstrations of the destinations not in `hit` ended
/// ([`ends_but`]), and a [`Circle`] per such destination with ends: their
/// range, their mean and the largest distance from it.
fn ends_and_circles_but(list: &[Destination], hit: &[usize]) -> (Vec<[f64; 2]>, Vec<Circle>) {
    let ends = ends_but(list, hit);
    let mut at = 0;
    let circles = (0..list.len())
        .filter(|h| !hit.contains(h))
        .filter_map(|h| {
            let range = at..at + list[h].ends.len();
            at = range.end;
            let own = &ends[range.clone()];
            if own.is_empty() {
                return None;
            }
            let n = own.len() as f64;
            let c = own.iter().fold([0.0, 0.0], |a, e| [a[0] + e[0] / n, a[1] + e[1] / n]);
            let radius = own.iter().map(|e| (e[0] - c[0]).hypot(e[1] - c[1])).fold(0.0, f64::max);
            Some(Circle { centre: c, radius, ends: range })
        })
        .collect();
    (ends, circles)
}

/// Whether driving `command` from `pose` (its heading's sine and cosine `turn`)
/// for GUARD_AHEAD_M, steering `k` per unit of curvature, comes nearer than
/// KEEP_CLEAR_M, and nearer than `pose` is, to one of `ends` in the circles in
/// `mask` (bit j: circle j; bit 63 also every later one).
fn enters(
    pose: [f64; 3],
    turn: (f64, f64),
    command: [f64; 2],
    ends: &[[f64; 2]],
    circles: &[Circle],
    mask: u64,
    k: f64,
) -> bool {
    // The least squared distance to an end, where it is below `limit` (a circle
    // farther than that costs no look at its ends); else `limit`.
    let d = |x: f64, y: f64, limit: f64| {
        let mut best = limit;
        for (j, c) in circles.iter().enumerate() {
            if mask & (1 << j.min(63)) == 0 {
                continue;
            }
            let reach = best.sqrt() + c.radius;
            if (c.centre[0] - x).powi(2) + (c.centre[1] - y).powi(2) < reach * reach {
                for e in &ends[c.ends.clone()] {
                    best = best.min((e[0] - x).powi(2) + (e[1] - y).powi(2));
                }
            }
        }
        best
    };
    let limit = d(pose[0], pose[1], KEEP_CLEAR_M * KEEP_CLEAR_M);
    let ds = if command[0] < 0.0 { -GUARD_STEP_M } else { GUARD_STEP_M };
    // The heading turns by the same angle each step: a rotation of (sine, cosine).
    let (sd, cd) = (ds * command[1] / k).sin_cos();
    let ((mut s, mut c), (mut x, mut y)) = (turn, (pose[0], pose[1]));
    for _ in 0..(GUARD_AHEAD_M / GUARD_STEP_M).round() as usize {
        (x, y) = (x + ds * c, y + ds * s);
        (s, c) = (s * cd + c * sd, c * cd - s * sd);
        if d(x, y, limit) < limit {
            return true;
        }
    }
    false
}

/// Where the demonstrations of the destinations not in `hit` ended.
fn ends_but(list: &[Destination], hit: &[usize]) -> Vec<[f64; 2]> {
    (0..list.len()).filter(|h| !hit.contains(h)).flat_map(|h| list[h].ends.iter().copied()).collect()
}

/// The landmarks fitted on the nodes' raw perceptions (`perception` scaled them)
/// where `layout` has the seed's photoreceptors and IR receivers; at the nodes'
/// positions, facing `facing` (the recorded headings, [`Nodes::facings`]) where
/// given, else the nodes' headings. None for another layout.
fn fit_landmarks(nodes: &Nodes, facing: Option<&[f64]>, perception: &Scaler, layout: &Layout) -> Option<Landmarks> {
    let model = SensorModel::seed(layout)?;
    let raw: Vec<Vec<f64>> = (0..nodes.len())
        .map(|u| {
            let mut o = vec![0.0; nodes.dim];
            perception.inverse(nodes.perception_of(u), &mut o);
            o
        })
        .collect();
    let views: Vec<&[f64]> = raw.iter().map(Vec::as_slice).collect();
    let poses: Vec<[f64; 3]> = match facing {
        Some(h) => nodes.pose.iter().zip(h).map(|(p, &h)| [p[0], p[1], h]).collect(),
        None => nodes.pose.clone(),
    };
    Some(Landmarks::fit(model, &poses, &views))
}

/// What a navigator with destinations is built from: the destinations (`list`),
/// how it picks one (`mode`) and the belief's settings (`config`), `index[g]` the
/// scaled training perceptions of destination g (rows of the perception's values) and `noise_floor`
/// tau of the route belief (docs/memories.md).
pub struct DestinationSetup {
    pub mode: DestinationMode,
    pub list: Vec<Destination>,
    pub config: DestinationConfig,
    pub index: Vec<Vec<f64>>,
    pub noise_floor: f64,
}

impl Navigator {
    /// `context_lag` = 0 addresses the memory with the perception alone (the seed);
    /// L > 0 with [p_t, p_{t-L}], and then the memory's input_dim must be 2 x n (n
    /// the perception scaler's dimension). The layout is the seed's for n = 16,
    /// else one group of n values (see [`Self::set_layout`]).
    pub fn new(memory: Box<dyn Memory>, perception: Scaler, motor: Scaler, context_lag: usize) -> Result<Navigator> {
        Navigator::build(memory, perception, motor, context_lag, None)
    }

    /// A memory that drives `arena`'s robot as it is: identity scalers, no
    /// context, and the robot's perception layout when the memory reads as many
    /// values.
    pub fn bare(memory: Box<dyn Memory>, arena: &crate::world::arena::Arena) -> Result<Navigator> {
        let n = memory.dims().0;
        let mut nav = Navigator::new(memory, Scaler::identity(n), Scaler::identity(2), 0)?;
        if n == arena.body.layout.dim() {
            nav.set_layout(arena.body.layout.clone())?;
        }
        Ok(nav)
    }

    /// A navigator whose address ends in a destination code (see [`DestinationSetup`]).
    pub fn with_destinations(
        memory: Box<dyn Memory>,
        scalers: (Scaler, Scaler),
        context_lag: usize,
        setup: DestinationSetup,
    ) -> Result<Navigator> {
        let DestinationSetup { mode, list, config, index, noise_floor } = setup;
        config.validate()?;
        // The memory's input_dim against the destinations is checked by `build`.
        let g = list.len();
        if g == 0 || index.len() != g {
            return Err(SimError::argument(
                "destinations",
                format!("{g} destinations and an index of {}; expected as many, at least one", index.len()),
            ));
        }
        let belief = RouteBelief::new(index, scalers.0.center.len(), noise_floor, config.cap)?;
        let votes = vec![0; list.len()];
        let dest = Destinations { mode, list, config, belief, told: None, votes, voted: 0 };
        Navigator::build(memory, scalers.0, scalers.1, context_lag, Some(dest))
    }

    fn build(
        memory: Box<dyn Memory>,
        perception: Scaler,
        motor: Scaler,
        context_lag: usize,
        destinations: Option<Destinations>,
    ) -> Result<Navigator> {
        check_lag(context_lag)?;
        let (n, k) = memory.dims();
        let dim = perception.center.len();
        let codes = destinations.as_ref().map_or(0, |d| d.list.len());
        let want = address_dim(dim, context_lag) + codes;
        if n != want {
            let why = if context_lag == 0 && codes == 0 {
                format!("the robot's perception has {dim} values")
            } else if codes == 0 {
                format!(
                    "a navigator with context_lag {context_lag} addresses it with {want} values (the perception and the one {context_lag} steps back)"
                )
            } else {
                format!(
                    "a navigator with context_lag {context_lag} and {codes} destinations addresses it with {want} values"
                )
            };
            return Err(SimError::argument("memory", format!("input_dim is {n}; {why}")));
        }
        if k != 2 {
            return Err(SimError::argument(
                "memory",
                format!("output_dim is {k}; the robot takes 2 (speed, steering)"),
            ));
        }
        if dim == 0 || motor.center.len() != k {
            return Err(SimError::argument(
                "scaler",
                format!("{dim} perception and {} motor dimensions; expected at least 1 and {k}", motor.center.len()),
            ));
        }
        Ok(Navigator {
            memory,
            perception,
            motor,
            context_lag,
            destinations,
            address: Address::new(dim, context_lag, codes),
            layout: Layout::for_dim(dim),
            action: vec![0.0; k],
            location_xy: None,
            graph: None,
            recall_every_step: false,
        })
    }

    /// Where on the training routes each location was learned (m x 2, row-major).
    pub fn location_xy(&self) -> Option<&[f64]> {
        self.location_xy.as_deref()
    }

    /// Sets where each location was learned (m x 2): a navigator file stores it.
    pub fn set_location_xy(&mut self, xy: Option<Vec<f64>>) -> Result<()> {
        if let Some(v) = &xy
            && v.len() != 2 * self.locations()
        {
            return Err(SimError::argument(
                "location_xy",
                format!("{} values for {} locations; expected 2 per location", v.len(), self.locations()),
            ));
        }
        self.location_xy = xy;
        Ok(())
    }

    /// The memory's number of locations (pairs, for the lookup table).
    pub fn locations(&self) -> usize {
        self.memory.locations()
    }

    /// For each location, the position of the training step (rows of `addressed`, the
    /// memory's training addresses, with `xy` their positions) nearest to it.
    fn learned_where(&self, addressed: &[f64], xy: &[f64], n: usize) -> Vec<f64> {
        let tree = psdm_core::KdTree::new(addressed, n);
        self.memory
            .addresses()
            .par_chunks(n)
            .flat_map_iter(|w| {
                let (_, j) = tree.nearest_index(w);
                [xy[2 * j], xy[2 * j + 1]]
            })
            .collect()
    }

    /// Fits scalers on the demonstrations, then a fresh copy of `memory` on the
    /// scaled data (with context and destination codes as asked), and returns the
    /// navigator around it. `memory`'s input_dim must be
    /// `address_dim(n, context_lag)`, n the values of a perception (of
    /// `layout`); with destinations the fitted memory has one more dimension per
    /// destination.
    pub fn fit(
        memory: &dyn Memory,
        demos: &[TrainingDemo],
        epochs: usize,
        context_lag: usize,
        destinations: Option<(DestinationMode, DestinationConfig)>,
        layout: &Layout,
    ) -> Result<Navigator> {
        check_lag(context_lag)?;
        let (n, k) = memory.dims();
        let dim = layout.dim();
        let want = address_dim(dim, context_lag);
        if n != want || k != 2 {
            let ctx = if context_lag > 0 { format!(" with context_lag {context_lag}") } else { String::new() };
            return Err(SimError::argument(
                "memory",
                format!(
                    "input_dim {n} and output_dim {k}; a navigator{ctx} of perceptions of {dim} values ({}) needs {want} and 2",
                    layout.describe()
                ),
            ));
        }
        for (i, d) in demos.iter().enumerate() {
            if let Some(own) = d.layout.as_ref().filter(|own| *own != layout) {
                let (a, b) = (own.describe(), layout.describe());
                let e = format!("its perception is {a}; the navigator's is {b}");
                return Err(SimError::argument(&format!("demonstrations[{i}]"), e));
            }
        }
        let (ps, ms, scaled) = scale_demonstrations(demos, dim)?;
        // The positions of every training step, when every demonstration has them.
        let xy: Option<Vec<f64>> = demos
            .iter()
            .map(|d| d.xy.as_ref().filter(|v| v.len() == d.motor.len()))
            .collect::<Option<Vec<_>>>()
            .map(|v| v.into_iter().flatten().copied().collect());
        let Some((mode, config)) = destinations else {
            // The memory's addresses: the scaled perceptions, with the context if asked.
            let mut builder = Address::new(dim, context_lag, 0);
            let addressed: Vec<OwnedDemo> = scaled.iter().map(|(p, m)| (builder.rows(p, None), m.clone())).collect();
            let mut mem = memory.clone_box();
            mem.fit(&borrowed(&addressed, want)?, epochs)?;
            let mut nav = Navigator::new(mem, ps, ms, context_lag)?;
            nav.set_layout(layout.clone())?;
            if let Some(xy) = xy {
                let rows: Vec<f64> = addressed.iter().flat_map(|(p, _)| p.iter().copied()).collect();
                nav.location_xy = Some(nav.learned_where(&rows, &xy, want));
            }
            return Ok(nav);
        };
        config.validate()?;
        let mut ends = Vec::with_capacity(demos.len());
        for (i, d) in demos.iter().enumerate() {
            ends.push(d.end.ok_or_else(|| {
                SimError::argument(
                    "demonstrations",
                    format!("demonstration {i} has no final position; the destination navigator groups demonstrations by where they end"),
                )
            })?);
        }
        let routes: Vec<Option<String>> = demos.iter().map(|d| d.route.clone()).collect();
        let (list, of) = group_ends(&ends, &routes, config.radius_m);
        let g = list.len();
        let views: Vec<&[f64]> = scaled.iter().map(|(p, _)| p.as_slice()).collect();
        let tau = noise_floor(&views, dim, &of, config.noise_quantile)?;
        let mut builder = Address::new(dim, context_lag, g);
        let coded: Vec<OwnedDemo> = scaled
            .iter()
            .zip(&of)
            .map(|((p, m), &d)| (builder.rows(p, Some((d, config.code_scale))), m.clone()))
            .collect();
        let mut mem = memory.with_input_dim(want + g)?;
        mem.fit(&borrowed(&coded, want + g)?, epochs)?;
        let mut index = vec![Vec::new(); g];
        for ((p, _), &d) in scaled.iter().zip(&of) {
            index[d].extend_from_slice(p);
        }
        let setup = DestinationSetup { mode, list, config, index, noise_floor: tau };
        let mut nav = Navigator::with_destinations(mem, (ps, ms), context_lag, setup)?;
        nav.set_layout(layout.clone())?;
        if mode == DestinationMode::Graph {
            let mut rows = Vec::with_capacity(demos.len());
            for (i, (d, (p, _))) in demos.iter().zip(&scaled).enumerate() {
                let xy = d.xy.as_deref().filter(|v| v.len() == d.motor.len());
                let xy = xy.ok_or_else(|| {
                    SimError::argument(
                        "demonstrations",
                        format!("demonstration {i} has no positions (one x, y per step); the graph navigator builds its graph from where the demonstrations went"),
                    )
                })?;
                let heading = d.heading.as_deref().filter(|v| v.len() * 2 == d.motor.len());
                rows.push(DemoRows { perception: p, motor: &d.motor, xy, heading, destination: of[i] });
            }
            let graph = GraphConfig::default();
            let nodes = Nodes::sample(&rows, graph.node_spacing_m);
            let facing = Nodes::facings(&rows, graph.node_spacing_m);
            let landmarks = fit_landmarks(&nodes, facing.as_deref(), &nav.perception, layout);
            nav.set_graph(nodes, graph, landmarks)?;
        }
        if let Some(xy) = xy {
            let rows: Vec<f64> = coded.iter().flat_map(|(p, _)| p.iter().copied()).collect();
            nav.location_xy = Some(nav.learned_where(&rows, &xy, want + g));
        }
        Ok(nav)
    }

    /// What the perception's values are.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Names the perception's values (a model file records them); an error if
    /// the layout's dimension is not the navigator's.
    pub fn set_layout(&mut self, layout: Layout) -> Result<()> {
        let n = self.perception.center.len();
        if layout.dim() != n {
            return Err(SimError::argument(
                "layout",
                format!("{} ({} values); the navigator's perceptions have {n}", layout.describe(), layout.dim()),
            ));
        }
        self.layout = layout;
        Ok(())
    }

    pub fn context_lag(&self) -> usize {
        self.context_lag
    }

    /// The graph navigator's route graph and localiser (None for the others).
    pub fn graph(&self) -> Option<&GraphState> {
        self.graph.as_deref()
    }

    /// Gives a graph-mode navigator its route graph and landmarks (a navigator
    /// file stores both; None: the landmarks are fitted on the nodes); an error for
    /// the other modes.
    pub fn set_graph(&mut self, nodes: Nodes, config: GraphConfig, landmarks: Option<Landmarks>) -> Result<()> {
        let graph_mode = self.destinations.as_ref().is_some_and(|d| d.mode == DestinationMode::Graph);
        if !graph_mode {
            return Err(SimError::argument("graph", "only a navigator with destination 'graph' has a route graph"));
        }
        let g = self.destinations.as_ref().map_or(0, |d| d.list.len());
        if let Some(&bad) = nodes.destination.iter().find(|&&x| x >= g) {
            return Err(SimError::argument("graph", format!("a node of destination {bad}; there are {g}")));
        }
        let graph = RouteGraph::new(nodes, config)?;
        let mut state = GraphState::new(graph, &self.perception, &self.layout, landmarks)?;
        if let Some(d) = self.destinations.as_ref() {
            state.ctg_each = (0..g).map(|h| Arc::new(state.graph.cost_to_go(&[h], &ends_but(&d.list, &[h])))).collect();
        }
        self.graph = Some(Box::new(state));
        Ok(())
    }

    pub fn destinations(&self) -> Option<&Destinations> {
        self.destinations.as_ref()
    }

    /// Tells a goal-mode navigator the goal: the destinations whose demonstrations
    /// end in or next to `goal`. A belief-mode navigator, or one without
    /// destinations, is not told (it ignores the goal).
    pub fn set_goal(&mut self, goal: &Region) -> Result<()> {
        if let Some(d) = self.destinations.as_mut()
            && d.mode.told()
        {
            let hit = destinations_for(&d.list, goal, d.config.radius_m)?;
            d.belief.restrict(Some(&hit));
            if let Some(g) = self.graph.as_mut() {
                let (avoid, circles) = ends_and_circles_but(&d.list, &hit);
                g.ctg = match hit[..] {
                    [h] if h < g.ctg_each.len() => g.ctg_each[h].clone(),
                    _ => Arc::new(g.graph.cost_to_go(&hit, &avoid)),
                };
                g.avoid = avoid;
                g.avoid_circles = circles;
            }
            d.told = Some(hit);
        }
        Ok(())
    }

    /// The motor command for a raw perception; extends the perception history.
    pub fn act(&mut self, perception: &[f64]) -> Result<[f64; 2]> {
        self.act_moved(perception, None)
    }

    /// [`Self::act`] with what the wheel odometry measured of the last step
    /// (forward m, leftward m, turn rad), which the graph navigator integrates;
    /// None: not known (the graph navigator's particles then diffuse).
    pub fn act_moved(&mut self, perception: &[f64], odometry: Option<[f64; 3]>) -> Result<[f64; 2]> {
        let dim = self.layout.dim();
        if perception.len() != dim {
            return Err(SimError::argument(
                "perception",
                format!("expected {dim} values ({}), got {}", self.layout.describe(), perception.len()),
            ));
        }
        if let Some(d) = &self.destinations
            && d.mode.told()
            && d.told.is_none()
        {
            return Err(SimError::argument(
                "goal",
                "this navigator is told the goal: call set_goal((x, y, radius)) or run it with run_trial(goal=...)",
            ));
        }
        let mut now = vec![0.0; dim];
        self.perception.forward(perception, &mut now);
        self.address.push(&now);
        if let Some(d) = self.destinations.as_mut() {
            if d.mode == DestinationMode::Recognise && d.voted < d.config.recognise_steps {
                if let Some(nearest) = d.belief.nearest(&now) {
                    d.votes[nearest] += 1;
                }
                d.voted += 1;
                if d.voted >= d.config.recognise_steps {
                    // The most votes, the first on a tie; then acted on as if told.
                    let most = d.votes.iter().copied().max().unwrap_or(0);
                    let h = d.votes.iter().position(|&v| v == most).unwrap_or(0);
                    d.belief.restrict(Some(&[h]));
                }
            }
            let g = d.belief.update(&now);
            let beta = d.config.code_scale;
            let code = self.address.code_mut();
            match self.memory.recall_temperature() {
                // The saliency of location j of destination h becomes proportional to
                // b_h^kappa exp(-d_j^2 / lambda): with the code q_h = lambda kappa s_h /
                // (2 beta), ||q - beta e_h||^2 = ||q||^2 + beta^2 - lambda kappa s_h
                // (docs/memories.md).
                Some(lambda) => {
                    let k = d.config.sharpness;
                    for (c, s) in code.iter_mut().zip(d.belief.scores()) {
                        *c = lambda * k * s.max(-LOG_FLOOR) / (2.0 * beta);
                    }
                }
                // A nearest-neighbour table has no temperature: the believed code.
                None => {
                    for (h, c) in code.iter_mut().enumerate() {
                        *c = if h == g { beta } else { 0.0 };
                    }
                }
            }
        }
        // The graph's pursuit where it is localised; the memory otherwise.
        let pursued = match (self.graph.as_mut(), self.destinations.as_ref()) {
            (Some(g), Some(d)) => g.follow(perception, &now, odometry, d.noise_floor()),
            _ => None,
        };
        let mut out = [0.0; 2];
        match pursued {
            Some(c) if !self.recall_every_step => {
                self.memory.observe(self.address.value())?;
                out = c;
            }
            _ => {
                self.memory.act_into(self.address.value(), &mut self.action)?;
                self.motor.inverse(&self.action, &mut out);
                out = pursued.unwrap_or(out);
            }
        }
        if let (Some(g), Some(_)) = (self.graph.as_mut(), self.destinations.as_ref()) {
            out = g.guard(out);
        }
        Ok(out)
    }
}

impl Navigator {
    /// The commands (T x 2, row-major) for raw perceptions (T x n, row-major) from
    /// an empty history, told `goal` if given; `self` is left untouched.
    pub fn predict(&self, perceptions: &[f64], goal: Option<&Region>) -> Result<Vec<f64>> {
        let steps = self.run_from_empty(perceptions, goal, |_, command| Ok(command))?;
        Ok(steps.into_iter().flatten().collect())
    }

    /// [`Self::predict`] with what the navigator recalled at every step: the `k`
    /// locations of highest saliency (for the lookup table, the nearest pair with
    /// saliency 1) and the terms it fused (see [`StepRecall`]).
    pub fn recall(&self, perceptions: &[f64], goal: Option<&Region>, k: usize) -> Result<Vec<StepRecall>> {
        let mut nav = self.clone();
        nav.recall_every_step = true;
        nav.run_from_empty(perceptions, goal, |nav, command| nav.last_recall(k, command))
    }

    /// [`Self::recall`] packed into a [`RecallTable`], with where each location was learned.
    pub fn recall_table(&self, perceptions: &[f64], goal: Option<&Region>, k: usize) -> Result<RecallTable> {
        Ok(RecallTable::pack(&self.recall(perceptions, goal, k)?, k, self.location_xy()))
    }

    /// Runs a copy of the navigator over raw perceptions (rows of n) from an empty
    /// history, told `goal` if given, and keeps `each(copy, command)` of every step.
    fn run_from_empty<T>(
        &self,
        perceptions: &[f64],
        goal: Option<&Region>,
        mut each: impl FnMut(&Navigator, [f64; 2]) -> Result<T>,
    ) -> Result<Vec<T>> {
        let mut nav = self.clone();
        Controller::reset(&mut nav);
        if let Some(g) = goal {
            nav.set_goal(g)?;
        }
        let dim = self.layout.dim();
        let mut out = Vec::with_capacity(perceptions.len() / dim);
        for row in perceptions.chunks(dim) {
            psdm_core::cancel::check()?;
            let command = nav.act(row)?;
            out.push(each(&nav, command)?);
        }
        Ok(out)
    }

    fn last_recall(&self, k: usize, command: [f64; 2]) -> Result<StepRecall> {
        let unscale = |e: &[f64]| {
            let mut o = [0.0; 2];
            self.motor.inverse(e, &mut o);
            o
        };
        let recalled = self.memory.recall(self.address.value(), k)?;
        let terms = if recalled.terms.is_empty() {
            vec![(1.0, command)]
        } else {
            recalled.terms.iter().map(|(w, e)| (*w, unscale(e))).collect()
        };
        let top = recalled.top;
        Ok(StepRecall { top, terms, command })
    }

    /// `predict` for many sequences, each from an empty history, in parallel (each
    /// sequence on its own copy, so the results do not depend on the threads).
    pub fn predict_many(&self, sequences: &[&[f64]], goals: Option<&[Region]>) -> Result<Vec<Vec<f64>>> {
        if let Some(g) = goals
            && g.len() != sequences.len()
        {
            return Err(SimError::argument(
                "goals",
                format!("expected one goal per sequence ({}), got {}", sequences.len(), g.len()),
            ));
        }
        sequences.par_iter().enumerate().map(|(i, p)| self.predict(p, goals.map(|g| &g[i]))).collect()
    }
}

fn borrowed(rows: &[OwnedDemo], n: usize) -> Result<Vec<Demo<'_>>> {
    Ok(rows.iter().enumerate().map(|(i, (p, m))| Demo::new(p, m, n, 2, i)).collect::<psdm_core::Result<_>>()?)
}

impl Controller for Navigator {
    fn reset(&mut self) {
        self.address.reset();
        self.memory.reset();
        if let Some(g) = self.graph.as_mut() {
            g.localiser.reset(&g.graph);
            g.plan.clear();
            g.last = None;
            g.settled = 0;
        }
        if let Some(d) = self.destinations.as_mut() {
            if d.mode == DestinationMode::Recognise {
                d.votes.iter_mut().for_each(|v| *v = 0);
                d.voted = 0;
                d.belief.restrict(None);
            }
            d.belief.reset();
        }
    }
    fn set_goal(&mut self, goal: &Region) -> Result<()> {
        Navigator::set_goal(self, goal)
    }
    fn command(&mut self, obs: &Observation) -> Result<[f64; 2]> {
        self.act_moved(obs.perception, Some(obs.odometry))
    }
    fn belief(&self) -> Option<Vec<f64>> {
        self.destinations.as_ref().map(|d| d.probabilities())
    }
    fn layout(&self) -> Option<&Layout> {
        Some(&self.layout)
    }
    /// The graph navigator's confident estimate and its plan's nodes.
    fn localised(&self) -> Option<Localised> {
        let g = self.graph.as_deref()?;
        let estimate = g.estimate().filter(|(_, w)| *w >= g.graph.config.confidence).map(|(p, _)| p);
        let plan = g.plan().iter().map(|&u| [g.graph.nodes.pose[u][0], g.graph.nodes.pose[u][1]]).collect();
        Some(Localised { estimate, plan })
    }
}
