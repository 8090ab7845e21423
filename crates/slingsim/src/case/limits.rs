//! `[limits]`: what `slingsim envelope` judges a point against (docs/envelope.md). Each
//! default is an assumption to be replaced by the operator's own numbers.

use serde::Deserialize;

use super::error::Problem;

/// `[limits]` of a case.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest trailing angle, at trim and over the time-domain run, deg. Default 30.
    #[serde(default = "default_trailing")]
    pub max_trailing_deg: f64,
    /// Largest yaw away from the trim's over the time-domain run, deg. Default 30.
    #[serde(default = "default_yaw")]
    pub max_yaw_amplitude_deg: f64,
    /// Largest leg tension over the time-domain run, N. Default: 2.5 × the heaviest leg's
    /// tension hanging at rest (a 2.5 g load factor on the sling).
    #[serde(default)]
    pub max_tension_n: Option<f64>,
    /// Shortest time to double amplitude allowed for a growing linear mode, s. Default 12
    /// (the spiral-mode minimum of MIL-F-8785C, Level 1).
    #[serde(default = "default_double")]
    pub min_time_to_double_s: f64,
}

fn default_trailing() -> f64 {
    30.0
}
fn default_yaw() -> f64 {
    30.0
}
fn default_double() -> f64 {
    12.0
}

/// Load factor on the rest tension of the default `max_tension_n`.
pub const DEFAULT_TENSION_FACTOR: f64 = 2.5;

impl Default for LimitsSpec {
    fn default() -> Self {
        Self {
            max_trailing_deg: default_trailing(),
            max_yaw_amplitude_deg: default_yaw(),
            max_tension_n: None,
            min_time_to_double_s: default_double(),
        }
    }
}

impl LimitsSpec {
    /// Every problem with the limits, each naming its field.
    pub fn problems(&self, out: &mut Vec<Problem>) {
        let mut check = |field: &str, v: f64, what: &str| {
            if !(v.is_finite() && v > 0.0) {
                out.push(Problem::new(
                    format!("limits.{field}"),
                    format!("must be a positive {what}, got {v}"),
                ));
            }
        };
        check("max_trailing_deg", self.max_trailing_deg, "angle in deg");
        check(
            "max_yaw_amplitude_deg",
            self.max_yaw_amplitude_deg,
            "angle in deg",
        );
        if let Some(t) = self.max_tension_n {
            check("max_tension_n", t, "tension in N");
        }
        check(
            "min_time_to_double_s",
            self.min_time_to_double_s,
            "time in s",
        );
    }
}
