//! A case resolved into the objects the time loop uses: the rigid body, the built sling,
//! the aerodynamic model, the air, gravity and the initial state; plus the checks that
//! need them built (attachments, Δt against the stiff cables).

use std::path::PathBuf;

use aero::{Aerodynamics, BoxReference, CoefficientTable, NoAero, QuasiSteady};
use cables::{Anchor, Sling};
use dynamics::{from_euler_zyx, BodyState, ForceModel, Gravity, RigidBody, StepSettings, Wrench};
use nalgebra::{UnitQuaternion, Vector3};

use super::air::Air;
use super::body::BodyGeometry;
use super::error::{CaseError, Problem};
use super::{AeroSpec, CaseFile, CaseSource, Override};

/// A validated case, ready to run.
pub struct Case {
    /// The case file.
    pub path: PathBuf,
    /// File stem, the default output folder name.
    pub stem: String,
    /// The case as written (after overrides).
    pub file: CaseFile,
    /// Air resolved to SI.
    pub air: Air,
    /// Gravity, m/s² along +z_W.
    pub g: f64,
    /// The load.
    pub body: RigidBody,
    /// The load's shape, size, CG and outline (box or STL mesh).
    pub geometry: BodyGeometry,
    /// The sling, built.
    pub sling: Sling,
    /// The aerodynamic model.
    pub aero: Box<dyn Aerodynamics>,
    /// Time stepping.
    pub step: StepSettings,
    /// State at t = 0.
    pub initial: BodyState,
    /// The rest state straight below the suspension (before `initial` moves it).
    pub rest: BodyState,
    /// Analytic small-amplitude swing period about the suspension point, s.
    pub swing_period: f64,
}

impl Case {
    /// Name of the aerodynamic model as the user chose it (`none`, `quasi-steady`,
    /// `lbm`); a coupled case's in-loop model slot holds no loads, so its own name
    /// would say `none`.
    pub fn aero_model_name(&self) -> &str {
        match self.file.aero {
            AeroSpec::Lbm(_) => "lbm",
            _ => self.aero.name(),
        }
    }

    /// Reads `path`, applies `overrides`, validates everything and builds the models.
    /// All problems found are returned together, each naming its field.
    pub fn load(path: &std::path::Path, overrides: &[Override]) -> Result<Self, CaseError> {
        let source = CaseSource::read(path)?;
        Self::from_source(&source, overrides)
    }

    /// As [`Case::load`] from an already read source (a sweep reads the file once).
    pub fn from_source(source: &CaseSource, overrides: &[Override]) -> Result<Self, CaseError> {
        let mut file = source.parse(overrides)?;
        file.sling.resolve_paths(&source.dir());
        let mut problems = Vec::new();
        let geometry = file.body.resolve(&source.dir(), &mut problems);
        let air = file.air.resolve(&mut problems);
        let g = file.gravity.g;
        if !(g.is_finite() && g >= 0.0) {
            problems.push(Problem::new(
                "gravity.g",
                format!("must be a finite acceleration ≥ 0 in m/s², got {g}"),
            ));
        }
        let step = file.integrator;
        if !(step.dt.is_finite() && step.dt > 0.0) {
            problems.push(Problem::new(
                "integrator.dt",
                format!("must be a positive time step in s, got {}", step.dt),
            ));
        }
        if step.substeps == 0 {
            problems.push(Problem::new("integrator.substeps", "must be at least 1"));
        }
        file.run.problems(step.dt, &mut problems);
        file.initial.problems(&mut problems);
        file.limits.problems(&mut problems);
        file.output
            .problems(matches!(file.aero, AeroSpec::Lbm(_)), &mut problems);

        let aero: Option<Box<dyn Aerodynamics>> = match &file.aero {
            AeroSpec::None => Some(Box::new(NoAero)),
            // The flow solver is built by the coupled loop; nothing live here.
            AeroSpec::Lbm(settings) => {
                settings.problems(&mut problems);
                Some(Box::new(NoAero))
            }
            AeroSpec::QuasiSteady { .. } => {
                let path = file.aero.table_path(&source.dir()).unwrap_or_default();
                // The reference dimensions are the body-axes bounding box's (the box
                // itself, or an STL body's); moments about its centre (CONVENTIONS).
                let reference = geometry.as_ref().map(|g| {
                    let e = g.extents();
                    (BoxReference::new(e.x, e.y, e.z), g.centre_from_cg())
                });
                match (CoefficientTable::from_path(&path), reference) {
                    (Ok(table), Some((Ok(r), centre))) => Some(Box::new(
                        QuasiSteady::new(table, r).with_centre_offset(centre),
                    )),
                    (Err(e), _) => {
                        problems.push(Problem::new("aero.table", e.to_string()));
                        None
                    }
                    // Already reported under body.
                    (_, _) => None,
                }
            }
        };

        // The remaining checks need a valid rigid body.
        let Some(geometry) = geometry.filter(|_| problems.is_empty()) else {
            return Err(CaseError::Invalid(problems));
        };
        let body = RigidBody::new(geometry.mass, geometry.inertia)
            .map_err(|e| CaseError::Invalid(vec![Problem::new("body", e.to_string())]))?;
        let b = &geometry;
        for (i, leg) in file.sling.legs.iter().enumerate() {
            if let cables::AnchorSpec::Body { point, .. } = &leg.load {
                if point.iter().all(|v| v.is_finite())
                    && !b.contains(
                        Vector3::from(*point),
                        cables::spec::ATTACHMENT_TOLERANCE + b.rounding(),
                    )
                {
                    problems.push(Problem::new(
                        format!("sling.legs.{i}.load.point"),
                        format!(
                            "[{}, {}, {}] m (body frame, from the CG) lies outside the {} m {}; attach the leg on the body",
                            point[0], point[1], point[2],
                            b.extents().iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" × "),
                            if matches!(b.outline, super::body::Outline::Box(_)) { "box" } else { "bounding box of the mesh" },
                        ),
                    ));
                }
            }
        }
        // The cables crate checks attachments against a box centred on the CG; the exact
        // check (with the CG offset) is the one above, so give it a box that contains it.
        let half = b.half_extents_about_cg();
        let sling = match file.sling.build(std::slice::from_ref(&body), &[half]) {
            Ok(s) => Some(s),
            // An attachment outside the box is already reported above, with its path.
            Err(cables::CableError::AttachmentOutsideBody { .. }) if !problems.is_empty() => None,
            Err(e) => {
                problems.push(Problem::new("sling", e.to_string()));
                None
            }
        };
        let (Some(sling), Some(aero)) = (sling, aero) else {
            return Err(CaseError::Invalid(problems));
        };
        if !problems.is_empty() {
            return Err(CaseError::Invalid(problems));
        }

        let attitude0 = from_euler_zyx(
            file.initial.yaw_deg.to_radians(),
            file.initial.pitch_deg.to_radians(),
            file.initial.roll_deg.to_radians(),
        );
        let rest_position = hanging_position(&sling, &body, g, attitude0)
            .map_err(|m| CaseError::Invalid(vec![Problem::new("sling", m)]))?;
        let rest = BodyState::new(rest_position, Vector3::zeros(), Vector3::zeros(), attitude0);
        let s = suspension_point(&sling, 0.0, &[rest]);
        let mut initial = rest;
        if let Some(p) = file.initial.position {
            initial.position_world = Vector3::from(p);
        } else if let Some(tr) = file.initial.trailing_deg {
            // Rotating about +y_W by −θ carries the load aft (towards −x_W) by θ.
            let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -tr.to_radians());
            initial.position_world = s + rot * (rest_position - s);
            initial.attitude = rot * attitude0;
        }
        initial.velocity_body = Vector3::from(file.initial.velocity_body);
        initial.omega_body = Vector3::from(file.initial.omega_body);

        let d = (rest_position - s).norm();
        let r = rest.rotation_matrix();
        let i_world = r * body.inertia() * r.transpose();
        let swing_period = if d > 1e-9 && g > 0.0 {
            crate::events::swing_period(d, i_world[(1, 1)], body.mass(), g)
        } else {
            f64::NAN
        };

        // Δt against the stiff cables, at the initial state (the cables crate's rule).
        if let Err(e) = cables::check_stability(
            &sling,
            0.0,
            std::slice::from_ref(&body),
            &[initial],
            step.scheme,
            step.substep_dt(),
        ) {
            problems.push(Problem::new("integrator.dt", e.to_string()));
            return Err(CaseError::Invalid(problems));
        }

        Ok(Self {
            path: source.path.clone(),
            stem: source.stem(),
            air,
            g,
            body,
            sling,
            aero,
            step,
            initial,
            rest,
            swing_period,
            geometry,
            file,
        })
    }

    /// Gravity as a force model.
    pub fn gravity(&self) -> Gravity {
        Gravity::down(self.g)
    }

    /// World position of the suspension point (hook, gimbal, or the fixed anchors' mean)
    /// at time t, s: the origin of the trailing angle.
    pub fn suspension_world(&self, t: f64, state: &BodyState) -> Vector3<f64> {
        suspension_point(&self.sling, t, std::slice::from_ref(state))
    }
}

/// The suspension point: the apex hook when there is one, else the mean of the legs'
/// upper anchors.
pub fn suspension_point(sling: &Sling, t: f64, states: &[BodyState]) -> Vector3<f64> {
    if let Some(apex) = sling.apex() {
        return apex.hook.kinematics(t, states).position_world;
    }
    let tops: Vec<Vector3<f64>> = sling
        .legs()
        .iter()
        .filter_map(|l| match &l.top {
            cables::LegTop::Anchor(a) if !matches!(a, Anchor::Body { .. }) => {
                Some(a.kinematics(t, states).position_world)
            }
            _ => None,
        })
        .collect();
    if tops.is_empty() {
        Vector3::zeros()
    } else {
        tops.iter().sum::<Vector3<f64>>() / tops.len() as f64
    }
}

/// CG position where the sling holds the load, at rest with the given attitude, against
/// gravity: Newton's method on the three force components with a finite-difference
/// Jacobian, starting below the suspension point where every cable is just taut.
/// The attitude is held, so the moments need not balance (they do for a symmetric sling).
fn hanging_position(
    sling: &Sling,
    body: &RigidBody,
    g: f64,
    attitude: UnitQuaternion<f64>,
) -> Result<Vector3<f64>, String> {
    let bodies = std::slice::from_ref(body);
    let state_at =
        |p: Vector3<f64>| BodyState::new(p, Vector3::zeros(), Vector3::zeros(), attitude);
    let net = |p: Vector3<f64>| -> Vector3<f64> {
        let s = [state_at(p)];
        let mut w = [Wrench::zero()];
        sling.add_wrenches(0.0, bodies, &s, &mut w);
        // Gravity in the world frame; the sling's force comes back in B.
        attitude * w[0].force_body + Vector3::new(0.0, 0.0, body.mass() * g)
    };
    let s0 = suspension_point(sling, 0.0, &[state_at(Vector3::zeros())]);
    // Deepest point at which some cable is still slack: below it all can pull.
    let reach = sling
        .legs()
        .iter()
        .map(|l| {
            let p_w = match &l.load {
                Anchor::Body { point_body, .. } => attitude * point_body,
                _ => Vector3::zeros(),
            };
            l.cable.length - p_w.z
        })
        .fold(0.0, f64::max)
        + sling
            .apex()
            .and_then(|a| a.pendant.as_ref())
            .map_or(0.0, |p| p.cable.length);
    let mut p = s0 + Vector3::new(0.0, 0.0, reach);
    let scale = reach.max(1e-3);
    let weight = body.mass() * g;
    for _ in 0..100 {
        let f = net(p);
        if f.norm() <= 1e-10 * (1.0 + weight) {
            return Ok(p);
        }
        let h = 1e-7 * scale;
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let mut dp = Vector3::zeros();
            dp[k] = h;
            j.set_column(k, &((net(p + dp) - net(p - dp)) / (2.0 * h)));
        }
        let step = match j.try_inverse() {
            Some(ji) => -(ji * f),
            // All slack: drop further.
            None => Vector3::new(0.0, 0.0, 0.01 * scale),
        };
        // Never move more than a tenth of the sling length per iteration.
        let n = step.norm();
        p += if n > 0.1 * scale {
            step * (0.1 * scale / n)
        } else {
            step
        };
    }
    let f = net(p);
    if f.norm() <= 1e-6 * (1.0 + weight) {
        Ok(p)
    } else {
        Err(format!(
            "no hanging equilibrium found below the suspension point (unbalanced force {:.3e} N); check the leg lengths and anchors, or give initial.position",
            f.norm()
        ))
    }
}
