//! Errors for bad geometry and bad coefficient tables; each names what to fix.

/// A box dimension that cannot be used as a reference length.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A dimension is zero, negative or not finite.
    #[error("box {field} = {value} m: must be a finite length > 0 m")]
    NotPositive {
        /// Which dimension (`length`, `width`, `height`).
        field: &'static str,
        /// The rejected value, m.
        value: f64,
    },
}

/// A coefficient table that cannot be read or does not describe a box over 0–90°.
///
/// Lines are 1-based physical lines of the file (comment lines counted), columns are
/// named by their header and numbered from 1.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The table's path or name.
        file: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV structure is broken (e.g. a row with the wrong number of fields).
    #[error("{file}:{line}: malformed CSV: {message}")]
    Csv {
        /// The table's path or name.
        file: String,
        /// Line of the problem.
        line: u64,
        /// What the CSV reader reported.
        message: String,
    },
    /// A required column is absent from the header.
    #[error(
        "{file}:{line}: missing column `{column}` in header; a table needs `yaw_deg,cd,cy,cn`"
    )]
    MissingColumn {
        /// The table's path or name.
        file: String,
        /// Line of the header.
        line: u64,
        /// The missing column.
        column: &'static str,
    },
    /// A column name appears twice in the header.
    #[error("{file}:{line}: column `{column}` appears twice in the header; keep one")]
    DuplicateColumn {
        /// The table's path or name.
        file: String,
        /// Line of the header.
        line: u64,
        /// The repeated column.
        column: String,
    },
    /// The table has a header but no data rows (or no header at all).
    #[error("{file}: no data rows; a table needs rows from yaw_deg = 0 to 90")]
    Empty {
        /// The table's path or name.
        file: String,
    },
    /// A field is not a number.
    #[error("{file}:{line}: column `{column}` (col {index}): `{text}` is not a number")]
    NotANumber {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// Column number, from 1.
        index: usize,
        /// The offending text.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("{file}:{line}: column `{column}` (col {index}): value {value} is not finite")]
    NotFinite {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// Column number, from 1.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An rms (standard deviation) column holds a negative value.
    #[error("{file}:{line}: column `{column}` (col {index}): rms {value} is negative; an rms is a standard deviation, >= 0")]
    NegativeRms {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// Column number, from 1.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Yaw angles do not strictly increase.
    #[error("{file}:{line}: column `yaw_deg` (col {index}): {value}° does not exceed the previous row's {previous}°; sort the rows and remove duplicates")]
    NotIncreasing {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column number of `yaw_deg`, from 1.
        index: usize,
        /// The previous angle, deg.
        previous: f64,
        /// This row's angle, deg.
        value: f64,
    },
    /// Two consecutive yaw angles are further apart than the allowed maximum.
    #[error("{file}:{line}: column `yaw_deg` (col {index}): gap from {previous}° to {value}° exceeds the maximum {max}°; add rows in between")]
    Gap {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column number of `yaw_deg`, from 1.
        index: usize,
        /// The previous angle, deg.
        previous: f64,
        /// This row's angle, deg.
        value: f64,
        /// The largest allowed gap, deg.
        max: f64,
    },
    /// The angles do not run exactly from 0° to 90°.
    #[error("{file}:{line}: column `yaw_deg` (col {index}): table must {which} at exactly {required}°, found {value}°")]
    Coverage {
        /// The table's path or name.
        file: String,
        /// Line of the first or last row.
        line: u64,
        /// Column number of `yaw_deg`, from 1.
        index: usize,
        /// `start` or `end`.
        which: &'static str,
        /// The required angle, deg.
        required: f64,
        /// The angle found, deg.
        value: f64,
    },
    /// A coefficient that the box's mirror symmetry forces to zero at 0° or 90° is not
    /// near zero there, so the table's angle or sign convention is likely wrong.
    #[error("{file}:{line}: column `{column}` (col {index}): {value} at {yaw_deg}° must be 0 by the box's mirror symmetry (|value| <= {tolerance}: 0.02, or the row's `{column}_rms` where that is larger); check the table's yaw and sign conventions")]
    Symmetry {
        /// The table's path or name.
        file: String,
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// Column number, from 1.
        index: usize,
        /// The yaw of the row, deg (0 or 90).
        yaw_deg: f64,
        /// The offending value.
        value: f64,
        /// The accepted magnitude.
        tolerance: f64,
    },
}
