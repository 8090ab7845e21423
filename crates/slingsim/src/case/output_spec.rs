//! `[output]`: flow pictures of a coupled run (docs/pictures.md): how often to write a
//! snapshot, which plane, and whether the whole field and the body surface go too.

use serde::Deserialize;

use super::error::Problem;

/// The plane of a snapshot, named by the world axis it is normal to (CONVENTIONS
/// frames); it passes through the load's CG at the snapshot's time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SnapshotPlane {
    /// The y–z plane x_W = x_CG (across the wind).
    X,
    /// The x–z plane y_W = y_CG: along the wind and vertical, the paper's vorticity
    /// slices.
    #[default]
    Y,
    /// The x–y plane z_W = z_CG (horizontal).
    Z,
}

impl SnapshotPlane {
    /// The axis index normal to the plane (0 = x, 1 = y, 2 = z; the same in W and in
    /// the lattice frame, which only flips the signs of x and z).
    pub fn axis(self) -> usize {
        match self {
            SnapshotPlane::X => 0,
            SnapshotPlane::Y => 1,
            SnapshotPlane::Z => 2,
        }
    }

    /// The axis letter, as written in the case.
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.axis()]
    }
}

fn d_true() -> bool {
    true
}

/// Interval between the flow snapshots of a coupled run when the case names none, s:
/// a few pictures a second show the wake without extra flags.
pub const DEFAULT_SNAPSHOT_EVERY_S: f64 = 0.25;

/// `[output]` of a case. A coupled run writes snapshots every
/// [`DEFAULT_SNAPSHOT_EVERY_S`] unless `snapshot_every` says otherwise (0: none).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Interval between flow snapshots, s of simulated time after the release
    /// (rounded to whole flow steps, at least one); 0: none; absent:
    /// [`DEFAULT_SNAPSHOT_EVERY_S`]. Only for `aero.model = "lbm"`.
    #[serde(default)]
    pub snapshot_every: Option<f64>,
    /// Plane written every snapshot (`.vti` and a `.png` of |ω|); default `"y"`.
    #[serde(default)]
    pub snapshot_plane: SnapshotPlane,
    /// Also write the whole flow field as `.vti` (large: `check` says how large).
    #[serde(default)]
    pub snapshot_whole: bool,
    /// Also write the body surface with C_p as `.vtp`; default true.
    #[serde(default = "d_true")]
    pub snapshot_surface: bool,
    /// Top of the PNG colour scale of |ω|, 1/s; default: the 99th percentile of the
    /// first snapshot's plane. Fixed over the run so frames compare.
    #[serde(default)]
    pub snapshot_vorticity_max: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            snapshot_every: None,
            snapshot_plane: SnapshotPlane::Y,
            snapshot_whole: false,
            snapshot_surface: true,
            snapshot_vorticity_max: None,
        }
    }
}

impl OutputSpec {
    /// The interval between snapshots of a coupled run, s (0: none).
    pub fn every(&self) -> f64 {
        self.snapshot_every.unwrap_or(DEFAULT_SNAPSHOT_EVERY_S)
    }

    /// Whether a coupled run writes snapshots.
    pub fn snapshots(&self) -> bool {
        self.every() > 0.0
    }

    /// Every problem with the section; `coupled` says whether the case runs the flow
    /// solver (`aero.model = "lbm"`), whose field the snapshots show. The flow step the
    /// cadence is rounded to is known only to the coupled run, which checks it there.
    pub fn problems(&self, coupled: bool, out: &mut Vec<Problem>) {
        // Only a named interval is a problem for a quasi-steady case: the default is
        // the coupled runs'.
        let every = self.every();
        let named = self.snapshot_every.is_some();
        if !(every.is_finite() && every >= 0.0) {
            out.push(Problem::new(
                "output.snapshot_every",
                format!("must be a time ≥ 0 in s (0 turns snapshots off), got {every}"),
            ));
        } else if every > 0.0 && named && !coupled {
            out.push(Problem::new(
                "output.snapshot_every",
                format!(
                    "{every} s asks for flow snapshots, but only aero.model = \"lbm\" has a flow field; set it to 0 or use the lbm model"
                ),
            ));
        }
        if let Some(m) = self.snapshot_vorticity_max {
            if !(m.is_finite() && m > 0.0) {
                out.push(Problem::new(
                    "output.snapshot_vorticity_max",
                    format!(
                        "must be a positive vorticity in 1/s (the top of the PNG colour scale), got {m}; or leave it out to take the first snapshot's 99th percentile"
                    ),
                ));
            }
        }
    }

    /// Flow steps between snapshots of a coupled run with flow step `dt` (s); 0 when
    /// off. An interval shorter than `dt` is refused, naming the field.
    pub fn snapshot_stride(&self, dt: f64) -> Result<u64, Problem> {
        if !self.snapshots() {
            return Ok(0);
        }
        let every = self.every();
        if every < dt * (1.0 - 1e-9) {
            return Err(Problem::new(
                "output.snapshot_every",
                format!(
                    "{every} s is shorter than the flow step dt = {dt:.4e} s of this lbm case; use at least dt, or 0 for none"
                ),
            ));
        }
        Ok((every / dt).round().max(1.0) as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_every_quarter_second_plane_y_surface_on() {
        let o: OutputSpec = toml::from_str("").unwrap();
        assert_eq!(o, OutputSpec::default());
        assert!(o.snapshots());
        // 0.25 s at 1e-4 s flow steps.
        assert_eq!(o.snapshot_stride(1e-4).unwrap(), 2500);
        // The default is no problem for a quasi-steady case; 0 turns them off.
        let mut p = Vec::new();
        o.problems(false, &mut p);
        assert!(p.is_empty(), "{p:?}");
        let off: OutputSpec = toml::from_str("snapshot_every = 0").unwrap();
        assert!(!off.snapshots());
        assert_eq!(off.snapshot_stride(1e-4).unwrap(), 0);
        let o: OutputSpec =
            toml::from_str("snapshot_every = 0.05\nsnapshot_plane = \"z\"").unwrap();
        assert_eq!(o.snapshot_plane.axis(), 2);
        // 0.05 s at 1.9e-4 s flow steps: 263.2 rounds to 263.
        assert_eq!(o.snapshot_stride(1.9e-4).unwrap(), 263);
        assert!(toml::from_str::<OutputSpec>("snapshot_plane = \"w\"").is_err());
    }

    #[test]
    fn bad_values_are_named_with_a_fix() {
        let named = |o: &OutputSpec, coupled: bool| {
            let mut p = Vec::new();
            o.problems(coupled, &mut p);
            p
        };
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let o = OutputSpec {
                snapshot_every: Some(bad),
                ..OutputSpec::default()
            };
            let p = named(&o, true);
            assert_eq!(p.len(), 1, "{p:?}");
            assert_eq!(p[0].field, "output.snapshot_every");
        }
        let on = OutputSpec {
            snapshot_every: Some(0.05),
            ..OutputSpec::default()
        };
        assert!(named(&on, true).is_empty());
        let p = named(&on, false);
        assert!(p.len() == 1 && p[0].message.contains("lbm"), "{p:?}");
        let bad_max = OutputSpec {
            snapshot_vorticity_max: Some(0.0),
            ..on.clone()
        };
        assert_eq!(
            named(&bad_max, true)[0].field,
            "output.snapshot_vorticity_max"
        );
        let e = on.snapshot_stride(0.1).unwrap_err();
        assert!(e.field == "output.snapshot_every" && e.message.contains("at least dt"));
    }
}
