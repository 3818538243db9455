//! The annealing schedule of the temperature lambda over the training steps.

use crate::error::{CoreError, Result};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScheduleKind {
    /// lambda_s = start * (end / start)^(s / (S - 1)): equal ratios per step.
    Geometric,
    /// lambda_s = start + (end - start) * s / (S - 1).
    Linear,
}

impl ScheduleKind {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "geometric" => Ok(ScheduleKind::Geometric),
            "linear" => Ok(ScheduleKind::Linear),
            other => Err(CoreError::parameter("schedule", format!("'{other}'"), "'geometric' or 'linear'")),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ScheduleKind::Geometric => "geometric",
            ScheduleKind::Linear => "linear",
        }
    }

    /// The temperature at step `s` of `total` steps (s in 0..total). With one step, `start`.
    pub fn temperature(self, start: f64, end: f64, s: u64, total: u64) -> f64 {
        if total <= 1 || start == end {
            return start;
        }
        if s + 1 >= total {
            return end; // exactly `end` at the last step, whatever the rounding
        }
        let f = s as f64 / (total - 1) as f64;
        match self {
            ScheduleKind::Geometric => start * (end / start).powf(f),
            ScheduleKind::Linear => start + (end - start) * f,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_ends_and_ratio() {
        let k = ScheduleKind::Geometric;
        assert_eq!(k.temperature(8.0, 0.5, 0, 5), 8.0);
        assert_eq!(k.temperature(8.0, 0.5, 4, 5), 0.5);
        assert!((k.temperature(8.0, 0.5, 2, 5) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn linear_midpoint() {
        let k = ScheduleKind::Linear;
        assert!((k.temperature(1.0, 3.0, 1, 3) - 2.0).abs() < 1e-12);
        assert_eq!(k.temperature(1.0, 3.0, 0, 1), 1.0);
    }
}
