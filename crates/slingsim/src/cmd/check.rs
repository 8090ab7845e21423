//! `slingsim check CASE [--set k=v ...]`: every problem at once, each naming its field;
//! for a valid case, the derived numbers (Reynolds number, natural frequencies, Δt
//! margin against the stiff cables, run cost; for a coupled case the flow's cost and
//! checkpoint size instead). Exits 0 only when the case can run.

use std::path::Path;

use anyhow::bail;
use dynamics::ForceModel;

use super::run::parse_overrides;
use super::simulate::{simulate, Discard, SimOptions};
use crate::case::{modes, Case};

/// Runs the `check` command.
pub fn check(path: &Path, set: &[String]) -> anyhow::Result<()> {
    let overrides = parse_overrides(set)?;
    let case = match Case::load(path, &overrides) {
        Ok(c) => c,
        Err(e) => {
            let problems = e.problems();
            for p in &problems {
                println!("problem: {p}");
            }
            bail!(
                "{}: {} problem(s); first: {}",
                path.display(),
                problems.len(),
                problems[0]
            );
        }
    };
    let f = &case.file;
    println!(
        "case {}{}",
        case.path.display(),
        f.title
            .as_ref()
            .map(|t| format!(" — {t}"))
            .unwrap_or_default()
    );
    println!("  body: {}", case.geometry.describe());
    println!(
        "  air: U = {:.4} m/s ({} {}), ρ = {} kg/m³, μ = {} Pa·s, q∞ = {:.3} Pa",
        case.air.speed,
        case.air.speed / case.air.unit.to_si(),
        case.air.unit.label(),
        case.air.rho,
        case.air.mu,
        0.5 * case.air.rho * case.air.speed * case.air.speed
    );
    let l = case.geometry.reference_length();
    println!(
        "  Reynolds number ρUℓ/μ = {:.0} (ℓ = (L+W)/2 = {:.5} m)",
        case.air.reynolds(l),
        l
    );
    println!(
        "  aerodynamic model: {} (reference area S = (W·H + L·H)/2 = {:.6} m²)",
        case.aero_model_name(),
        case.geometry.reference_area()
    );
    let s = case.suspension_world(0.0, &case.rest);
    let d = (case.rest.position_world - s).norm();
    let swing = if case.swing_period.is_finite() {
        format!(
            "swing period {:.4} s (compound pendulum)",
            case.swing_period
        )
    } else {
        "no swing (the CG is at the suspension point or g = 0): no mean trailing angle".into()
    };
    println!(
        "  rest: CG at [{:.4}, {:.4}, {:.4}] m, {:.4} m below the suspension point; {swing}",
        case.rest.position_world.x, case.rest.position_world.y, case.rest.position_world.z, d
    );
    let gravity = case.gravity();
    let forces: [&dyn ForceModel; 2] = [&gravity, &case.sling];
    println!("  natural frequencies at rest (linearised sling + gravity):");
    let found = modes::rest_modes(&case.body, &forces, &case.rest);
    if found.len() < 6 {
        println!(
            "    ({} of 6 rigid-body motions have no restoring stiffness: e.g. yaw when the legs meet at one point)",
            6 - found.len()
        );
    }
    for m in found {
        println!(
            "    {:<18} ω = {:10.4} rad/s  f = {:9.4} Hz  T = {:.5} s",
            m.label,
            m.omega,
            m.omega / std::f64::consts::TAU,
            std::f64::consts::TAU / m.omega
        );
    }
    let h = case.step.substep_dt();
    let rep = cables::stability_report(
        &case.sling,
        0.0,
        std::slice::from_ref(&case.body),
        &[case.initial],
        case.step.scheme,
        h,
    )?;
    if let Some(m) = rep.limiting_mode() {
        println!(
            "  cable axial modes: stiffest {} ω = {:.4} rad/s, ζ = {:.4}; with {} the step must be ≤ {:.4e} s",
            m.mode, m.omega, m.zeta, case.step.scheme.name(), m.dt_max
        );
        println!(
            "  time-step margin: Δt = {h:.4e} s is {:.1} % of the limit (factor {:.2} to spare)",
            100.0 * h / m.dt_max,
            m.dt_max / h
        );
    }
    if let crate::case::AeroSpec::Lbm(s) = &case.file.aero {
        for w in s.warnings() {
            println!("warning: {w}");
        }
        // The coupled run's cost is the flow's: the quasi-steady loop's sample (no
        // aerodynamics, integrator.dt steps) would say nothing about it.
        let plan = super::coupled::FlowPlan::new(&case, s)?;
        for line in plan.report(&case, s)? {
            println!("{line}");
        }
        for line in crate::output::snapshots::Snapshots::report(
            &f.output,
            &plan.spec,
            plan.units.dt,
            plan.run_steps,
            &case.geometry,
        )? {
            println!("{line}");
        }
        println!("ok: the case can run");
        return Ok(());
    }
    let n_steps = f.run.steps(case.step.dt);
    let sub_steps = n_steps * u64::from(case.step.substeps.max(1));
    // Time a short sample of the real loop to estimate the whole run.
    let sample = n_steps.min(2000);
    let o = simulate(
        &case,
        &mut Discard,
        &SimOptions {
            keep_rows: false,
            max_steps: Some(sample),
        },
        &mut |_| {},
    )?;
    let per_step = o.summary.wall_s / sample.max(1) as f64;
    println!(
        "  run cost: {} s simulated, {} coupling steps ({} dynamics steps), ~{:.3} s wall estimated ({:.2} µs per step from {} sample steps), {} history rows",
        f.run.duration,
        n_steps,
        sub_steps,
        per_step * n_steps as f64,
        per_step * 1e6,
        sample,
        n_steps / f.run.output_stride(case.step.dt) + 1
    );
    if let Some(e) = o.error {
        bail!("the first {sample} steps already diverge: {e}");
    }
    println!("ok: the case can run");
    Ok(())
}
