//! Tests of the envelope against analytic values (docs/envelope.md).

use std::path::Path;

use super::trim::trim;
use super::Model;
use crate::case::Case;
use crate::cmd::run::parse_overrides;

/// A shipped case with `key=value` overrides.
fn case(name: &str, sets: &[&str]) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let ov = parse_overrides(&sets).expect("overrides parse");
    Case::load(&path, &ov).expect("case loads")
}

/// The CONEX sling made rigid and undamped: legs 1000× stiffer than shipped (the
/// bounce at ~2000 rad/s is then 600× the swing, so the pendulum values of an
/// inextensible sling hold to ~3e-6) and no cable damping.
const RIGID_UNDAMPED: [&str; 9] = [
    // The stiff legs' mode (3500 rad/s) needs RK4 steps below 8e-4 s in the time loop.
    "integrator.substeps=4",
    "sling.legs.0.stiffness=1.5e6",
    "sling.legs.1.stiffness=1.5e6",
    "sling.legs.2.stiffness=1.5e6",
    "sling.legs.3.stiffness=1.5e6",
    "sling.legs.0.damping=0",
    "sling.legs.1.damping=0",
    "sling.legs.2.damping=0",
    "sling.legs.3.damping=0",
];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    RIGID_UNDAMPED
        .iter()
        .copied()
        .chain(extra.iter().copied())
        .collect()
}

#[test]
fn drag_only_trim_trails_at_atan_drag_over_weight() {
    // Constant C_D = 1 through the CG: the sling lines up with weight + drag, so the
    // trailing angle is atan(D/W), D = q S C_D, to the trim's tolerance.
    let c = case(
        "conex-25mph.toml",
        &with(&["aero.table=\"../data/tables/box-drag-only.csv\""]),
    );
    let model = Model::new(&c).unwrap();
    let report = trim(&model);
    let t = report.ns.expect("drag-only trim exists");
    let u = c.air.speed;
    let drag = 0.5 * c.air.rho * u * u * c.geometry.reference_area();
    let expected = (drag / (c.body.mass() * c.g)).atan().to_degrees();
    assert!(
        (t.trailing_deg - expected).abs() < 1e-6,
        "{} vs {expected}",
        t.trailing_deg
    );
    assert!(t.beta_folded_deg < 1e-6);
    assert_eq!(report.note, "narrow side forward");
}

#[test]
fn weathercock_stable_table_trims_narrow_side_forward() {
    // The provisional table has C_N < 0 just past NS (a restoring yaw moment): the trim
    // is NS and statically stable, reported as such.
    let c = case(
        "conex-25mph.toml",
        &["aero.table=\"../data/tables/box-provisional.csv\""],
    );
    let model = Model::new(&c).unwrap();
    let r = trim(&model);
    assert_eq!(r.note, "narrow side forward");
    assert!(r.ns.is_ok_and(|t| t.yaw_stiffness < 0.0));
}
