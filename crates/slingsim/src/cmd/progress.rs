//! Progress lines for logs (stderr not a terminal): what a long command prints so a
//! log shows it is alive, how far it got and how long it still needs.

use std::time::Instant;

/// Log lines for a run reporting its fraction done: at most one per 10 % of the run
/// and per 2 s of wall time, so short runs stay quiet.
pub struct ProgressLog {
    /// Prefix of each line (empty: none).
    label: String,
    started: Instant,
    next: f64,
    last: f64,
}

impl ProgressLog {
    /// Starts the clock; `label` prefixes each line (e.g. `point 2/5 (speed 25 mph)`).
    pub fn new(label: &str) -> Self {
        ProgressLog {
            label: label.to_string(),
            started: Instant::now(),
            next: 0.1,
            last: 0.0,
        }
    }

    /// Wall time since [`Self::new`], s.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Takes the fraction done (0–1) and logs a line when one is due.
    pub fn update(&mut self, f: f64) {
        let el = self.elapsed();
        if f + 1e-12 >= self.next && el - self.last >= 2.0 {
            let prefix = if self.label.is_empty() {
                String::new()
            } else {
                format!("{}: ", self.label)
            };
            tracing::info!(
                "{prefix}{:.0}% done, {:.1} s elapsed, ETA {:.1} s",
                f * 100.0,
                el,
                el * (1.0 - f) / f.max(1e-9)
            );
            self.last = el;
            self.next = (f * 10.0).floor() / 10.0 + 0.1;
        }
    }
}
