//! Case files: a TOML description of one sling-load simulation (body, sling, air,
//! aerodynamic model, integrator, initial conditions, run length), its `--set`
//! overrides, its validation (every problem at once, each naming its field) and its
//! resolution into the objects the time loop uses. Documented in docs/cases.md.

pub mod aero_force;
pub mod aero_model;
pub mod air;
pub mod body;
pub mod error;
pub mod files;
pub mod initial;
pub mod lbm_settings;
pub mod limits;
pub mod locate;
pub mod modes;
pub mod output_spec;
pub mod overrides;
pub mod resolved;
pub mod run_length;

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Value;

pub use aero_model::AeroSpec;
pub use air::AirSpec;
pub use body::BodySpec;
pub use error::{CaseError, Problem};
pub use initial::InitialSpec;
pub use limits::LimitsSpec;
pub use output_spec::OutputSpec;
pub use overrides::Override;
pub use resolved::Case;
pub use run_length::RunSpec;

/// `[gravity]` of a case.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpec {
    /// Gravitational acceleration along +z_W, m/s²; default 9.80665.
    #[serde(default = "standard_gravity")]
    pub g: f64,
}

fn standard_gravity() -> f64 {
    dynamics::STANDARD_GRAVITY
}

impl Default for GravitySpec {
    fn default() -> Self {
        Self {
            g: standard_gravity(),
        }
    }
}

/// A case file as written (after `--set` overrides), before resolution to SI objects.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Free-text description, shown by `check`.
    #[serde(default)]
    pub title: Option<String>,
    /// The load.
    pub body: BodySpec,
    /// The sling (cables crate spec).
    pub sling: cables::SlingSpec,
    /// The free stream; default still ISA air.
    #[serde(default)]
    pub air: AirSpec,
    /// Gravity; default standard.
    #[serde(default)]
    pub gravity: GravitySpec,
    /// The aerodynamic model; default none.
    #[serde(default)]
    pub aero: AeroSpec,
    /// Time integration (dynamics crate's settings: scheme, dt, substeps).
    #[serde(default)]
    pub integrator: dynamics::StepSettings,
    /// Initial conditions; default hanging at rest.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Run length and output cadence.
    pub run: RunSpec,
    /// Flow snapshots of a coupled run; default none.
    #[serde(default)]
    pub output: OutputSpec,
    /// What `envelope` judges against; defaults in docs/envelope.md.
    #[serde(default)]
    pub limits: LimitsSpec,
}

/// A case file read from disk as a TOML tree, ready to take overrides.
#[derive(Debug, Clone)]
pub struct CaseSource {
    /// The case file.
    pub path: PathBuf,
    /// The parsed tree.
    pub tree: Value,
}

impl CaseSource {
    /// Reads and parses `path` (TOML syntax only; fields are checked by [`Self::parse`]).
    pub fn read(path: &Path) -> Result<Self, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let tree = text.parse::<toml::Table>().map_err(|e| CaseError::Syntax {
            path: path.to_path_buf(),
            line: e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1))
                .unwrap_or(1),
            message: one_line(e.message()),
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            tree: Value::Table(tree),
        })
    }

    /// The folder relative paths in the case are resolved against.
    pub fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    }

    /// The file name without extension (`conex-25mph`), the default output folder name.
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "case".into())
    }

    /// Applies `overrides` in order and deserialises the result; a schema error names
    /// the field (`air.speed_kmh: unknown field ...`).
    pub fn parse(&self, overrides: &[Override]) -> Result<CaseFile, CaseError> {
        let mut tree = self.tree.clone();
        for o in overrides {
            o.apply(&mut tree)?;
        }
        // Deserialising from text (not from the tree) gives spans, which name the field.
        let text = toml::to_string(&tree).map_err(|e| {
            CaseError::Invalid(vec![Problem::new(
                "case",
                format!("cannot be re-serialised: {e}"),
            )])
        })?;
        toml::from_str::<CaseFile>(&text).map_err(|e| {
            // An empty span at 0 or one over the whole document is the top-level table
            // (a missing section).
            let field = e
                .span()
                .filter(|s| !(s.start == 0 && (s.end == 0 || s.end + 1 >= text.len())))
                .map(|s| locate::path_at(&text, s.start))
                .filter(|f| !f.is_empty())
                .unwrap_or_else(|| "case".into());
            CaseError::Invalid(vec![Problem::new(field, one_line(e.message()))])
        })
    }
}

/// Collapses a multi-line parser message into one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(text: &str) -> CaseSource {
        CaseSource {
            path: PathBuf::from("cases/x.toml"),
            tree: Value::Table(text.parse::<toml::Table>().unwrap()),
        }
    }

    const MIN: &str = r#"
[body]
shape = "box"
length = 0.2
width = 0.1
height = 0.1
mass = 1.0
inertia = { ixx = 1e-3, iyy = 1e-3, izz = 1e-3 }
[[sling.legs]]
length = 1.0
stiffness = 1000.0
load = { kind = "body", point = [0.0, 0.0, -0.05] }
anchor = { kind = "fixed", point = [0.0, 0.0, 0.0] }
[run]
duration = 1.0
"#;

    fn field_of(text: &str) -> (String, String) {
        match source(text).parse(&[]) {
            Err(CaseError::Invalid(p)) => (p[0].field.clone(), p[0].message.clone()),
            other => panic!("expected a problem, got {other:?}"),
        }
    }

    #[test]
    fn schema_errors_name_their_field() {
        assert!(source(MIN).parse(&[]).is_ok());
        let (f, m) = field_of(&MIN.replace("[run]", "[air]\nspeed_kmh = 3\n[run]"));
        assert_eq!(f, "air.speed_kmh", "{m}");
        let (f, m) = field_of(&MIN.replace("mass = 1.0", "mass = \"heavy\""));
        assert_eq!(f, "body.mass", "{m}");
        let (f, m) = field_of(&MIN.replace("shape = \"box\"\n", ""));
        assert!(f == "body" && m.contains("shape"), "{f}: {m}");
        let (f, m) = field_of(&MIN.replace(
            "[run]",
            "[aero]\nmodel = \"quasi-steady\"\ntabel = \"x\"\n[run]",
        ));
        assert!(f.starts_with("aero"), "{f}: {m}");
        let (f, m) = field_of(&MIN.replace("[run]", "[aero]\nmodel = \"cfd\"\n[run]"));
        assert!(f.starts_with("aero"), "{f}: {m}");
        let no_body = format!(
            "{}{}",
            &MIN[..MIN.find("[body]").unwrap()],
            &MIN[MIN.find("[[sling").unwrap()..]
        );
        let text = toml::to_string(&source(&no_body).tree).unwrap();
        assert!(toml::from_str::<CaseFile>(&text).is_err());
        let (f, m) = field_of(&no_body);
        assert!(f == "case" && m.contains("`body`"), "{f}: {m}");
        let (f, m) = field_of(&MIN.replace("ixx = 1e-3", "ixx = 1e-3, ixq = 2"));
        assert_eq!(f, "body.inertia.ixq", "{m}");
    }

    #[test]
    fn overrides_reach_the_parsed_case() {
        let o = Override::parse("air.speed_mph=40").unwrap();
        let c = source(MIN).parse(&[o]).unwrap();
        assert_eq!(c.air.speed_mph, Some(40.0));
    }
}
