//! docs/architecture.md, "How to add a memory kind", followed step by step: a
//! memory kind that psdm does not have (the mean motor of the k nearest stored
//! addresses) implements `psdm_core::Memory`, and with nothing else changed it is
//! fitted by the navigator, drives the robot home, carries a destination code,
//! and is refused by name when saved, since the model file does not know it.

use std::path::PathBuf;

use psdm_core::{Demo, Memory, Model, Recall};
use psdm_sim::navigator::address_dim;
use psdm_sim::{
    Arena, DestinationConfig, DestinationMode, Layout, Navigator, Outcome, PERCEPTION_DIM, Pose, TrialSpec, record,
    run_trial,
};

/// Step 1: the type and its trait implementation.
#[derive(Clone, Debug)]
struct MeanOfNearest {
    k: usize,
    input_dim: usize,
    keys: Vec<f64>,
    values: Vec<f64>,
}

impl MeanOfNearest {
    fn new(k: usize, input_dim: usize) -> Self {
        MeanOfNearest { k, input_dim, keys: Vec::new(), values: Vec::new() }
    }

    /// The k stored rows nearest `address`, nearest first.
    fn nearest(&self, address: &[f64]) -> Vec<usize> {
        let d2 = |j: usize| -> f64 {
            let row = &self.keys[j * self.input_dim..(j + 1) * self.input_dim];
            row.iter().zip(address).map(|(a, b)| (a - b) * (a - b)).sum()
        };
        let mut idx: Vec<usize> = (0..self.locations()).collect();
        idx.sort_by(|&a, &b| d2(a).total_cmp(&d2(b)).then(a.cmp(&b)));
        idx.truncate(self.k);
        idx
    }
}

impl Memory for MeanOfNearest {
    fn kind(&self) -> &'static str {
        "mean-of-nearest"
    }
    fn dims(&self) -> (usize, usize) {
        (self.input_dim, 2)
    }
    fn fit(&mut self, demos: &[Demo<'_>], _epochs: usize) -> psdm_core::Result<()> {
        self.keys = demos.iter().flat_map(|d| d.perception.iter().copied()).collect();
        self.values = demos.iter().flat_map(|d| d.motor.iter().copied()).collect();
        Ok(())
    }
    fn act_into(&mut self, address: &[f64], out: &mut [f64]) -> psdm_core::Result<()> {
        let near = self.nearest(address);
        for (c, o) in out.iter_mut().enumerate() {
            *o = near.iter().map(|&j| self.values[2 * j + c]).sum::<f64>() / near.len() as f64;
        }
        Ok(())
    }
    fn locations(&self) -> usize {
        self.keys.len() / self.input_dim
    }
    fn addresses(&self) -> &[f64] {
        &self.keys
    }
    fn recall(&self, address: &[f64], k: usize) -> psdm_core::Result<Recall> {
        let near = self.nearest(address);
        let w = 1.0 / near.len() as f64;
        Ok(Recall { top: near.into_iter().take(k).map(|j| (j, w)).collect(), terms: Vec::new() })
    }
    fn with_input_dim(&self, input_dim: usize) -> psdm_core::Result<Box<dyn Memory>> {
        Ok(Box::new(MeanOfNearest::new(self.k, input_dim)))
    }
    /// Not in the model file's format: the navigator runs it, but cannot save it.
    fn to_model(&self) -> Option<Model> {
        None
    }
    fn clone_box(&self) -> Box<dyn Memory> {
        Box::new(self.clone())
    }
}

fn homing() -> Arena {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/arenas/homing.toml");
    Arena::load(&p).unwrap()
}

fn demos(arena: &Arena) -> Vec<psdm_sim::TrainingDemo> {
    let mut out = Vec::new();
    for (i, r) in arena.routes.iter().enumerate() {
        for k in 0..3 {
            let d = record(arena, r, None, Some(100 * i as u64 + k), None).unwrap().demonstration;
            let poses: Vec<f64> = d.pose.iter().flatten().copied().collect();
            let motor = d.motor.iter().flatten().copied().collect();
            let route = Some(r.name.clone());
            out.push(psdm_sim::TrainingDemo::with_poses(d.perception.clone(), motor, &poses, route, "demo").unwrap());
        }
    }
    out
}

/// Step 2: the navigator fits it and it drives the robot home from every route's start.
#[test]
fn a_new_memory_kind_drives_the_robot_home() {
    let arena = homing();
    let nav = Navigator::fit(
        &MeanOfNearest::new(5, address_dim(PERCEPTION_DIM, 0)),
        &demos(&arena),
        1,
        0,
        None,
        &Layout::seed(),
    )
    .unwrap();
    assert_eq!(nav.memory.kind(), "mean-of-nearest");
    assert!(nav.locations() > 1000, "one location per training pair: {}", nav.locations());
    let home = arena.home.unwrap();
    for (i, r) in arena.routes.iter().enumerate() {
        let w = &r.waypoints;
        let start = Pose::new(w[0][0], w[0][1], (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]));
        let spec = TrialSpec {
            start,
            goal: home,
            goal_name: "home".into(),
            other_goals: vec![],
            seed: Some(i as u64),
            max_steps: None,
            kidnap: None,
        };
        let r = run_trial(&arena, &mut nav.clone(), &spec).unwrap();
        assert_eq!(r.outcome, Outcome::Success, "from route {i}'s start");
    }
    // The recall the replay shows: its k nearest, weight 1/k each, no fused terms.
    let steps = nav.recall(&demos(&arena)[0].perception[..16 * 5], None, 3).unwrap();
    assert_eq!(steps.len(), 5);
    assert!(steps.iter().all(|s| s.top.len() == 3 && s.terms == vec![(1.0, s.command)]));
}

/// Step 3: the destination navigator widens it by its code through
/// `with_input_dim`; step 4: saving refuses it by its kind's name.
#[test]
fn a_new_memory_kind_takes_a_destination_code_and_is_refused_by_the_file() {
    let arena = homing();
    let dest = Some((DestinationMode::Belief, DestinationConfig::default()));
    let nav = Navigator::fit(
        &MeanOfNearest::new(5, address_dim(PERCEPTION_DIM, 0)),
        &demos(&arena),
        1,
        0,
        dest,
        &Layout::seed(),
    )
    .unwrap();
    let codes = nav.destinations().unwrap().list.len();
    assert_eq!(nav.memory.dims(), (address_dim(PERCEPTION_DIM, 0) + codes, 2));
    let path = std::env::temp_dir().join(format!("psdm-new-memory-{}.psdm", std::process::id()));
    let e = psdm_sim::navigator::file::save(&nav, &path, &serde_json::Value::Null).unwrap_err().to_string();
    assert!(e.contains("'mean-of-nearest'") && e.contains("cannot be saved"), "{e}");
    assert!(!path.exists(), "nothing is written");
}
