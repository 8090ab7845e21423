//! `slingsim sweep CASE --speeds A:B:STEP [--param key.path=A:B:STEP ...] [--out DIR]`:
//! one run per point of the cartesian product, in parallel (rayon, each run single
//! threaded; a coupled `aero.model = "lbm"` case one point at a time, each flow on all
//! threads, after a cost estimate per point), writing `sweep.csv` and `sweep.png`. `--speeds` is in the case's own speed
//! unit (`speed_mph` → mph, `speed_kn` → knots, `speed` or none → m/s).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rayon::prelude::*;
use toml::Value;

use super::coupled::FlowPlan;
use super::driver::simulate_any;
use super::progress::ProgressLog;
use super::run::parse_overrides;
use super::simulate::{Discard, SimOptions};
use crate::case::air::SpeedUnit;
use crate::case::{AeroSpec, Case, CaseSource, Override};
use crate::output::plots::{self, SweepSeries};
use crate::output::sweep_table::{self, SweepRow};

/// The case and its grid of points, shared by `sweep` and `envelope`.
#[derive(Debug, clap::Args)]
pub struct PointArgs {
    /// Case file (TOML).
    pub case: PathBuf,
    /// Speeds A:B:STEP (inclusive), in the case's speed unit.
    #[arg(long)]
    pub speeds: Option<String>,
    /// A swept field key.path=A:B:STEP (at most two; cartesian product with the speeds).
    #[arg(long = "param", value_name = "KEY=A:B:STEP")]
    pub param: Vec<String>,
    /// Override a field for every point: key.path=value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Arguments of `sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub points: PointArgs,
    /// Output folder; default out/<case stem>-sweep.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parses `A:B:STEP` into the inclusive list A, A+STEP, …, B.
pub fn parse_range(what: &str, text: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
    let (a, b, step) = match (parts.len(), nums) {
        (3, Ok(n)) => (n[0], n[1], n[2]),
        (1, Ok(n)) => (n[0], n[0], 1.0),
        _ => bail!("{what} `{text}`: expected A:B:STEP with three numbers (or one value)"),
    };
    if !(a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && b >= a) {
        bail!("{what} `{text}`: need finite A ≤ B and STEP > 0");
    }
    // Whole steps from A; B is included when it is a step from A to rounding.
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        bail!(
            "{what} `{text}`: {} points is too many (at most 10 000)",
            n + 1
        );
    }
    Ok((0..=n).map(|k| a + k as f64 * step).collect())
}

/// Runs the `sweep` command.
pub fn sweep(sweep_args: &SweepArgs) -> anyhow::Result<()> {
    let args = &sweep_args.points;
    let source = CaseSource::read(&args.case)?;
    let base = parse_overrides(&args.set)?;
    // The base case must be valid on its own (and tells the speed unit).
    let case0 = Case::from_source(&source, &base)?;
    let grid = Grid::new(&case0, args.speeds.as_deref(), &args.param)?;
    let unit = grid.unit;
    let jobs: Vec<Point> = grid
        .points
        .iter()
        .map(|point| Point {
            speed: point.0,
            params: point.1.clone(),
            overrides: grid.overrides(&base, point),
        })
        .collect();
    let started = std::time::Instant::now();
    let rows: Vec<SweepRow> = if let AeroSpec::Lbm(_) = case0.file.aero {
        // Each coupled point is a flow that already uses every thread (and much
        // memory): one at a time, after the cost estimate of each.
        sweep_coupled(&source, &jobs, unit.label())
    } else {
        jobs.par_iter()
            .map(|p| run_point(&source, p, &mut |_| {}))
            .collect()
    };
    let wall = started.elapsed().as_secs_f64();
    let out = sweep_args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(format!("{}-sweep", source.stem())));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let names = grid.names();
    sweep_table::write(&out.join("sweep.csv"), &names, &rows).context("cannot write sweep.csv")?;
    let series = plot_series(&rows, &names);
    let x_label = format!("free-stream speed, {}", unit.label());
    if let Err(e) = plots::sweep_png(&out.join("sweep.png"), &x_label, &series) {
        tracing::warn!("sweep.png not written: {e}");
    }
    for r in &rows {
        let f = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3}"));
        println!(
            "speed {:>7} {}{}: mean trailing {} deg, NS→BS {} s, max tension {:.3} N{}",
            r.speed,
            unit.label(),
            names
                .iter()
                .zip(&r.params)
                .map(|(n, v)| format!(", {n} = {v}"))
                .collect::<String>(),
            f(r.mean_trailing_deg),
            f(r.ns_bs_transition_s),
            r.max_tension_n,
            r.error
                .as_ref()
                .map(|e| format!(" [{e}]"))
                .unwrap_or_default()
        );
    }
    println!(
        "{} runs in {:.3} s wall on {} threads → {}",
        rows.len(),
        wall,
        rayon::current_num_threads(),
        out.display()
    );
    let failed: Vec<&SweepRow> = rows.iter().filter(|r| r.error.is_some()).collect();
    if let Some(r) = failed.first() {
        bail!(
            "{} of {} sweep points failed; first at speed {}: {}",
            failed.len(),
            rows.len(),
            r.speed,
            r.error.as_deref().unwrap_or("")
        );
    }
    Ok(())
}

/// The points of a sweep: the speeds (in the case's unit) crossed with the `--param`
/// values, speed outermost, then the params in the order given.
#[derive(Debug, Clone)]
pub struct Grid {
    /// The case's speed unit (the unit of `--speeds`).
    pub unit: SpeedUnit,
    /// The swept fields and their values.
    pub params: Vec<(String, Vec<f64>)>,
    /// (speed, one value per param) for every point.
    pub points: Vec<(f64, Vec<f64>)>,
}

impl Grid {
    /// Parses `--speeds A:B:STEP` (None: the case's own speed) and at most two
    /// `--param key.path=A:B:STEP` against the base case `case0`.
    pub fn new(case0: &Case, speeds: Option<&str>, param: &[String]) -> anyhow::Result<Self> {
        let unit = case0.air.unit;
        let speeds = match speeds {
            Some(s) => parse_range("--speeds", s)?,
            None => vec![case0.air.speed / unit.to_si()],
        };
        if param.len() > 2 {
            bail!("--param: at most two swept fields, got {}", param.len());
        }
        let mut params: Vec<(String, Vec<f64>)> = Vec::new();
        for p in param {
            let (key, range) = p
                .split_once('=')
                .with_context(|| format!("--param {p}: expected key.path=A:B:STEP"))?;
            params.push((
                key.trim().to_string(),
                parse_range(&format!("--param {key}"), range)?,
            ));
        }
        let mut points: Vec<(f64, Vec<f64>)> = speeds.iter().map(|&s| (s, Vec::new())).collect();
        for (_, values) in &params {
            points = points
                .into_iter()
                .flat_map(|(s, pv)| {
                    values.iter().map(move |&v| {
                        let mut pv = pv.clone();
                        pv.push(v);
                        (s, pv)
                    })
                })
                .collect();
        }
        Ok(Self {
            unit,
            params,
            points,
        })
    }

    /// The overrides of one point: `base`, then the speed in the case's unit, then the
    /// params.
    pub fn overrides(&self, base: &[Override], point: &(f64, Vec<f64>)) -> Vec<Override> {
        let mut ov = base.to_vec();
        ov.push(Override::new(
            &format!("air.{}", self.unit.key()),
            number(point.0),
        ));
        for ((key, _), v) in self.params.iter().zip(&point.1) {
            ov.push(Override::new(key, number(*v)));
        }
        ov
    }

    /// The names of the swept fields.
    pub fn names(&self) -> Vec<String> {
        self.params.iter().map(|(k, _)| k.clone()).collect()
    }
}

/// A whole number as a TOML integer (so integer fields such as `integrator.substeps`
/// can be swept; float fields accept integers too), anything else as a float.
pub fn number(v: f64) -> Value {
    if v.fract() == 0.0 && v.abs() < 9.0e15 {
        Value::Integer(v as i64)
    } else {
        Value::Float(v)
    }
}

/// One point of a sweep: its speed (case unit), swept values and the overrides that
/// make its case.
struct Point {
    speed: f64,
    params: Vec<f64>,
    overrides: Vec<Override>,
}

/// Runs one point through the same time loop as `run` (the case's own aerodynamic
/// model: quasi-steady or the coupled flow), dropping the history rows.
fn run_point(source: &CaseSource, p: &Point, progress: &mut dyn FnMut(f64)) -> SweepRow {
    let failed = |e: String| SweepRow {
        speed: p.speed,
        params: p.params.clone(),
        mean_trailing_deg: None,
        ns_bs_transition_s: None,
        max_tension_n: f64::NAN,
        error: Some(e),
    };
    let case = match Case::from_source(source, &p.overrides) {
        Ok(c) => c,
        Err(e) => return failed(e.to_string()),
    };
    let opts = SimOptions {
        keep_rows: false,
        max_steps: None,
    };
    match simulate_any(&case, &mut Discard, &opts, progress, None) {
        Ok(o) => SweepRow {
            speed: p.speed,
            params: p.params.clone(),
            mean_trailing_deg: o.summary.mean_trailing_deg,
            ns_bs_transition_s: o.summary.ns_bs_transition_s,
            max_tension_n: o.summary.max_tension_n,
            error: o.error,
        },
        Err(e) => failed(format!("{e:#}")),
    }
}

/// The points of a coupled (`aero.model = "lbm"`) sweep, one after the other: first
/// every point's `check`-style flow cost estimate (stdout), then each run with its
/// progress logged.
fn sweep_coupled(source: &CaseSource, jobs: &[Point], unit: &str) -> Vec<SweepRow> {
    let n = jobs.len();
    let label = |k: usize, p: &Point| format!("point {}/{n} (speed {} {unit})", k + 1, p.speed);
    for (k, p) in jobs.iter().enumerate() {
        println!("{}:", label(k, p));
        let lines = Case::from_source(source, &p.overrides)
            .map_err(anyhow::Error::from)
            .and_then(|case| match &case.file.aero {
                AeroSpec::Lbm(s) => FlowPlan::new(&case, s)?.report(&case, s),
                _ => Ok(Vec::new()),
            });
        match lines {
            Ok(lines) => lines.iter().for_each(|l| println!("{l}")),
            Err(e) => println!("  cannot estimate: {e:#}"),
        }
    }
    jobs.iter()
        .enumerate()
        .map(|(k, p)| {
            let name = label(k, p);
            tracing::info!("{name}: started");
            let mut log = ProgressLog::new(&name);
            let row = run_point(source, p, &mut |f| log.update(f));
            match &row.error {
                None => tracing::info!(
                    "{name}: done in {:.1} s, max tension {:.3} N",
                    log.elapsed(),
                    row.max_tension_n
                ),
                Some(e) => tracing::warn!("{name}: failed after {:.1} s: {e}", log.elapsed()),
            }
            row
        })
        .collect()
}

/// One plot series per combination of the `--param` values, trailing angle vs speed.
fn plot_series(rows: &[SweepRow], names: &[String]) -> Vec<SweepSeries> {
    let mut series: Vec<(Vec<f64>, SweepSeries)> = Vec::new();
    for r in rows {
        let idx = match series.iter().position(|(k, _)| *k == r.params) {
            Some(i) => i,
            None => {
                let label = names
                    .iter()
                    .zip(&r.params)
                    .map(|(n, v)| format!("{n} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                series.push((
                    r.params.clone(),
                    SweepSeries {
                        label,
                        points: Vec::new(),
                        transitions: Vec::new(),
                    },
                ));
                series.len() - 1
            }
        };
        let y = r.mean_trailing_deg.unwrap_or(f64::NAN);
        let s = &mut series[idx].1;
        s.points.push((r.speed, y));
        if r.ns_bs_transition_s.is_some() {
            s.transitions.push((r.speed, y));
        }
    }
    series.into_iter().map(|(_, s)| s).collect()
}

#[cfg(test)]
mod tests {
    use super::parse_range;

    #[test]
    fn ranges_include_their_end() {
        assert_eq!(
            parse_range("x", "10:45:5").unwrap(),
            vec![10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
        );
        assert_eq!(parse_range("x", "0.1:0.3:0.1").unwrap().len(), 3);
        assert!(parse_range("x", "5:1:1").is_err());
        assert!(parse_range("x", "1:2").is_err());
    }
}
