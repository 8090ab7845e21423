//! Static coefficient tables in the `static.csv` format, validated and interpolated.

use std::io::Read;
use std::path::Path;

use crate::error::TableError;
use crate::monotone_cubic::MonotoneCubic;
use crate::symmetry::{fold_yaw, Parity};

/// Largest allowed step between consecutive table angles, deg. Coarser tables cannot
/// resolve the yaw-moment peaks of Fig. 4 (which sit ~20° apart).
pub const MAX_GAP_DEG: f64 = 15.0;

/// Largest |value| accepted at 0° or 90° for a coefficient the mirror symmetry forces
/// to zero there. Such values are time-averaging noise and are set to exactly 0 (so the
/// mirrored curve stays continuous); larger ones mean a wrong yaw or sign convention.
/// A row that carries the coefficient's unsteadiness (`cy_rms` for `cy`, as
/// `slingsim static` writes) is allowed its rms instead where that is larger: a mean
/// within one rms of zero is zero within what the run resolved.
pub const SYMMETRY_TOLERANCE: f64 = 0.02;

/// Nondimensional loads at one yaw (docs/conventions.md "Aerodynamic coefficients").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    /// Drag, along the relative wind (downstream), per q∞S.
    pub cd: f64,
    /// Side force, along +y_W for a level box, per q∞S.
    pub cy: f64,
    /// Yaw moment about +z_B through the box centre (nose right positive), per q∞Sℓ.
    pub cn: f64,
    /// Lift, perpendicular to drag and side force (up for a level box), per q∞S.
    pub cl: f64,
    /// Pitch moment about +y_B (nose up positive), per q∞Sℓ.
    pub cm: f64,
    /// Roll moment about +x_B (right side down positive), per q∞Sℓ.
    pub croll: f64,
}

/// One column the model reads: header name, parities about 0° and 90°, required?
struct Column {
    name: &'static str,
    about_0: Parity,
    about_90: Parity,
    required: bool,
}

use Parity::{Even, Odd};
const COLUMNS: [Column; 6] = [
    Column {
        name: "cd",
        about_0: Even,
        about_90: Even,
        required: true,
    },
    Column {
        name: "cy",
        about_0: Odd,
        about_90: Odd,
        required: true,
    },
    Column {
        name: "cn",
        about_0: Odd,
        about_90: Odd,
        required: true,
    },
    Column {
        name: "cl",
        about_0: Even,
        about_90: Even,
        required: false,
    },
    Column {
        name: "cm",
        about_0: Even,
        about_90: Odd,
        required: false,
    },
    Column {
        name: "croll",
        about_0: Odd,
        about_90: Even,
        required: false,
    },
];

/// A validated yaw table (0–90°) extended to all yaws by the box's mirror symmetries
/// and interpolated by a shape-preserving cubic (docs/aero.md).
#[derive(Debug, Clone, PartialEq)]
pub struct CoefficientTable {
    source: String,
    yaw_deg: Vec<f64>,
    /// One interpolant per entry of `COLUMNS`; `None` for an absent optional column.
    curves: Vec<Option<MonotoneCubic>>,
    /// The validated node values per entry of `COLUMNS` (after symmetry zeroing).
    values: Vec<Option<Vec<f64>>>,
}

impl CoefficientTable {
    /// Reads and validates a table file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, TableError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|source| TableError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_reader(&file, f)
    }

    /// Reads and validates a table from text; `name` labels errors.
    pub fn from_csv_str(name: &str, text: &str) -> Result<Self, TableError> {
        Self::from_reader(name, text.as_bytes())
    }

    /// Reads and validates a table from any reader; `name` labels errors.
    pub fn from_reader(name: &str, mut reader: impl Read) -> Result<Self, TableError> {
        let file = name.to_string();
        // Tables are a few kB: reading them whole lets errors name the header's line.
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .map_err(|source| TableError::Io {
                file: file.clone(),
                source,
            })?;
        let header_line = text
            .lines()
            .position(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map_or(1, |i| i as u64 + 1);
        let mut rdr = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .has_headers(true)
            .from_reader(text.as_bytes());
        let csv_err = |e: csv::Error| match e.kind() {
            csv::ErrorKind::Io(_) => TableError::Io {
                file: file.clone(),
                source: std::io::Error::other(e.to_string()),
            },
            _ => TableError::Csv {
                file: file.clone(),
                line: e.position().map_or(0, |p| p.line()),
                message: e.to_string(),
            },
        };
        let header = rdr.headers().map_err(csv_err)?.clone();
        if header.is_empty() || header.iter().all(str::is_empty) {
            return Err(TableError::Empty { file });
        }
        for (i, h) in header.iter().enumerate() {
            if header.iter().skip(i + 1).any(|o| o == h) {
                return Err(TableError::DuplicateColumn {
                    file,
                    line: header_line,
                    column: h.to_string(),
                });
            }
        }
        let find = |name: &str| header.iter().position(|h| h == name);
        let yaw_col = find("yaw_deg").ok_or(TableError::MissingColumn {
            file: file.clone(),
            line: header_line,
            column: "yaw_deg",
        })?;
        // Only the coefficients the mirror symmetry zeroes somewhere use their rms.
        let rms_cols: Vec<Option<usize>> = COLUMNS
            .iter()
            .map(|c| {
                let odd = c.about_0 == Odd || c.about_90 == Odd;
                odd.then(|| find(&format!("{}_rms", c.name))).flatten()
            })
            .collect();
        let mut cols = Vec::with_capacity(COLUMNS.len());
        for c in &COLUMNS {
            let idx = find(c.name);
            if idx.is_none() && c.required {
                return Err(TableError::MissingColumn {
                    file,
                    line: header_line,
                    column: c.name,
                });
            }
            cols.push(idx);
        }

        let mut lines = Vec::new();
        let mut yaw = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); COLUMNS.len()];
        let mut rms: Vec<Vec<f64>> = vec![Vec::new(); COLUMNS.len()];
        for rec in rdr.records() {
            let rec = rec.map_err(csv_err)?;
            let line = rec.position().map_or(0, |p| p.line());
            let number = |idx: usize| -> Result<f64, TableError> {
                let text = rec.get(idx).unwrap_or("");
                let v: f64 = text.parse().map_err(|_| TableError::NotANumber {
                    file: file.clone(),
                    line,
                    column: header[idx].to_string(),
                    index: idx + 1,
                    text: text.to_string(),
                })?;
                if !v.is_finite() {
                    return Err(TableError::NotFinite {
                        file: file.clone(),
                        line,
                        column: header[idx].to_string(),
                        index: idx + 1,
                        value: v,
                    });
                }
                Ok(v)
            };
            let b = number(yaw_col)?;
            if let Some(&prev) = yaw.last() {
                if b <= prev {
                    return Err(TableError::NotIncreasing {
                        file,
                        line,
                        index: yaw_col + 1,
                        previous: prev,
                        value: b,
                    });
                }
                if b - prev > MAX_GAP_DEG {
                    return Err(TableError::Gap {
                        file,
                        line,
                        index: yaw_col + 1,
                        previous: prev,
                        value: b,
                        max: MAX_GAP_DEG,
                    });
                }
            } else if b != 0.0 {
                return Err(TableError::Coverage {
                    file,
                    line,
                    index: yaw_col + 1,
                    which: "start",
                    required: 0.0,
                    value: b,
                });
            }
            for (k, idx) in cols.iter().enumerate() {
                if let Some(idx) = *idx {
                    values[k].push(number(idx)?);
                }
                if let Some(idx) = rms_cols[k] {
                    let r = number(idx)?;
                    if r < 0.0 {
                        return Err(TableError::NegativeRms {
                            file,
                            line,
                            column: header[idx].to_string(),
                            index: idx + 1,
                            value: r,
                        });
                    }
                    rms[k].push(r);
                }
            }
            yaw.push(b);
            lines.push(line);
        }
        let (Some(&last), Some(&last_line)) = (yaw.last(), lines.last()) else {
            return Err(TableError::Empty { file });
        };
        if last != 90.0 {
            return Err(TableError::Coverage {
                file,
                line: last_line,
                index: yaw_col + 1,
                which: "end",
                required: 90.0,
                value: last,
            });
        }

        let n = yaw.len();
        let mut curves = Vec::with_capacity(COLUMNS.len());
        let mut kept = Vec::with_capacity(COLUMNS.len());
        for (k, c) in COLUMNS.iter().enumerate() {
            let Some(idx) = cols[k] else {
                curves.push(None);
                kept.push(None);
                continue;
            };
            let mut v = std::mem::take(&mut values[k]);
            for (end, parity) in [(0, c.about_0), (n - 1, c.about_90)] {
                if parity == Odd {
                    let tolerance = rms[k]
                        .get(end)
                        .map_or(SYMMETRY_TOLERANCE, |r| r.max(SYMMETRY_TOLERANCE));
                    if v[end].abs() > tolerance {
                        return Err(TableError::Symmetry {
                            file,
                            line: lines[end],
                            column: c.name.to_string(),
                            index: idx + 1,
                            yaw_deg: yaw[end],
                            value: v[end],
                            tolerance,
                        });
                    }
                    v[end] = 0.0;
                }
            }
            curves.push(Some(MonotoneCubic::new(
                yaw.clone(),
                v.clone(),
                c.about_0,
                c.about_90,
            )));
            kept.push(Some(v));
        }
        Ok(Self {
            source: file,
            yaw_deg: yaw,
            curves,
            values: kept,
        })
    }

    /// The file or name the table was read from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The table's yaw nodes, deg, from 0 to 90.
    pub fn yaw_nodes_deg(&self) -> &[f64] {
        &self.yaw_deg
    }

    /// Node values of a column (`cd`, `cy`, `cn`, `cl`, `cm`, `croll`) as used by the
    /// interpolant (odd coefficients zeroed at 0°/90°); `None` if absent or unknown.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = COLUMNS.iter().position(|c| c.name == name)?;
        self.values[k].as_deref()
    }

    /// Coefficients and their yaw derivatives (per degree) at any yaw, deg.
    pub fn coefficients_and_slopes_deg(&self, yaw_deg: f64) -> (Coefficients, Coefficients) {
        let mut v = [0.0; 6];
        let mut d = [0.0; 6];
        for (k, c) in COLUMNS.iter().enumerate() {
            if let Some(curve) = &self.curves[k] {
                let (folded, sign) = fold_yaw(yaw_deg, c.about_0, c.about_90);
                let (value, slope) = curve.value_and_slope(folded);
                // Folding maps yaw → ±yaw + const; the slope picks up the orientation
                // of that map (−1 for each reflection) and the parity sign.
                let reflections = fold_orientation(yaw_deg);
                v[k] = sign * value;
                d[k] = sign * reflections * slope;
            }
        }
        let pack = |a: [f64; 6]| Coefficients {
            cd: a[0],
            cy: a[1],
            cn: a[2],
            cl: a[3],
            cm: a[4],
            croll: a[5],
        };
        (pack(v), pack(d))
    }

    /// Coefficients at any yaw, deg.
    ///
    /// Bit-identical to the values of [`CoefficientTable::coefficients_and_slopes_deg`],
    /// with the work shared between columns: the yaw is folded once (the folded angle is
    /// the same for every parity, only the sign differs), the interval found once (all
    /// curves share the yaw nodes) and no derivatives are computed.
    pub fn coefficients_deg(&self, yaw_deg: f64) -> Coefficients {
        let (folded, _) = fold_yaw(yaw_deg, Even, Even);
        let b = yaw_deg.rem_euclid(360.0);
        // Which mirrors `fold_yaw` applied: the y-mirror when b > 180°, then the x-mirror
        // when the (possibly reflected) angle exceeds 90°.
        let y_mirror = b > 180.0;
        let x_mirror = (if y_mirror { 360.0 - b } else { b }) > 90.0;
        let mut v = [0.0; 6];
        let mut interval = None;
        for (k, c) in COLUMNS.iter().enumerate() {
            if let Some(curve) = &self.curves[k] {
                let i = *interval.get_or_insert_with(|| curve.interval(folded));
                let mut sign = 1.0;
                if y_mirror {
                    sign *= c.about_0.sign();
                }
                if x_mirror {
                    sign *= c.about_90.sign();
                }
                v[k] = sign * curve.value_in(i, folded);
            }
        }
        Coefficients {
            cd: v[0],
            cy: v[1],
            cn: v[2],
            cl: v[3],
            cm: v[4],
            croll: v[5],
        }
    }
}

/// +1 where `fold_yaw` maps yaw to folded yaw preserving direction, −1 where reversing.
fn fold_orientation(yaw_deg: f64) -> f64 {
    let b = yaw_deg.rem_euclid(360.0);
    let mut o = 1.0;
    let b = if b > 180.0 {
        o = -o;
        360.0 - b
    } else {
        b
    };
    if b > 90.0 {
        o = -o;
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table with every column, uniform 10° nodes, values of each column's symmetry.
    fn full_table() -> CoefficientTable {
        let mut text = String::from("yaw_deg,cd,cy,cn,cl,cm,croll\n");
        for k in 0..=9 {
            let b = (10 * k) as f64;
            let r = b.to_radians();
            text += &format!(
                "{b},{},{},{},{},{},{}\n",
                0.9 + 0.1 * (4.0 * r).cos(),
                -0.1 * (4.0 * r).sin(),
                -0.05 * (2.0 * r).sin() * (1.0 + 0.3 * r),
                0.02 * (2.0 * r).cos(),
                0.03 * r.cos(),
                0.01 * r.sin()
            );
        }
        CoefficientTable::from_csv_str("full", &text).unwrap()
    }

    #[test]
    fn shared_fold_and_interval_give_the_same_bits_as_per_column_lookup() {
        // The value-only path must reproduce the per-column path exactly (to the bit), on
        // every branch of the fold: negative yaws, each quadrant, the mirror angles
        // themselves and beyond one turn.
        let t = full_table();
        let mut yaws: Vec<f64> = (-7200..=7200).map(|k| k as f64 * 0.1 + 0.013).collect();
        for m in [
            -360.0, -270.0, -180.0, -90.0, 0.0, 90.0, 180.0, 270.0, 360.0f64,
        ] {
            yaws.extend([m, m.next_up(), m.next_down(), m + 10.0, m - 10.0]);
        }
        for y in yaws {
            let a = t.coefficients_deg(y);
            let (b, _) = t.coefficients_and_slopes_deg(y);
            for (p, q) in [
                (a.cd, b.cd),
                (a.cy, b.cy),
                (a.cn, b.cn),
                (a.cl, b.cl),
                (a.cm, b.cm),
                (a.croll, b.croll),
            ] {
                assert_eq!(p.to_bits(), q.to_bits(), "yaw {y}: {p} vs {q}");
            }
        }
    }
}
