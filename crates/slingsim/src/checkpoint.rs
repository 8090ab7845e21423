//! Checkpoint files: a versioned, checksummed container of named binary sections, written
//! atomically, read back with every kind of damage refused by name.
//!
//! Byte layout, the write protocol and what is refused: `docs/checkpoint.md`. In short
//! (all integers little-endian):
//!
//! ```text
//! magic "SLNGCKPT" (8) | version u32 | total_len u64 | header_len u64 | header JSON
//! | n_sections u32 | n × (name_len u16 | name UTF-8 | data_len u64 | data)
//! | FNV-1a-64 of every preceding byte, u64
//! ```
//!
//! The run loop decides what goes into sections (e.g. `dynamics` as exact JSON of the
//! integrator and states, `flow` as raw f32 populations); this module only guarantees
//! that what comes back is bit-for-bit what went in, or an error saying why not.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// First 8 bytes of every checkpoint file.
pub const MAGIC: [u8; 8] = *b"SLNGCKPT";
/// The container layout this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
/// The current checkpoint in a run directory.
pub const CURRENT_FILE: &str = "checkpoint.bin";
/// The previous good checkpoint, kept until a newer one is complete.
pub const PREVIOUS_FILE: &str = "checkpoint.prev.bin";
/// Where a checkpoint is written before it is renamed into place (the atomic-write
/// helper's temporary of `checkpoint.bin`); never read.
pub const TEMP_FILE: &str = ".tmp.checkpoint.bin";
/// Case keys (JSON pointers) a resumed run may change: only the run length, so a run
/// can be extended. Everything else must match for the restart to be the same run.
pub const RESUMABLE_CASE_KEYS: &[&str] = &["/run/duration"];

/// magic + version + total_len + header_len
const PREAMBLE_LEN: usize = 8 + 4 + 8 + 8;
const CHECKSUM_LEN: usize = 8;

/// Why a checkpoint could not be written or used; each says what to do next.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// A file-system operation failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// what was being done, e.g. "writing"
        action: &'static str,
        /// the file or directory
        path: PathBuf,
        /// the OS error
        source: std::io::Error,
    },
    /// The file ends before its declared length (an interrupted copy or a full disk).
    #[error("truncated: {actual} bytes, the file declares {declared}")]
    Truncated {
        /// bytes present
        actual: u64,
        /// bytes the preamble declares (0 if the preamble itself is cut)
        declared: u64,
    },
    /// The file is longer than it declares (appended to, or two files concatenated).
    #[error("{actual} bytes, but the file declares {declared}: extra bytes at the end")]
    TrailingBytes {
        /// bytes present
        actual: u64,
        /// bytes declared
        declared: u64,
    },
    /// Not a slingsim checkpoint.
    #[error("not a slingsim checkpoint: the first bytes are {found:02x?}, expected \"SLNGCKPT\"")]
    BadMagic {
        /// the bytes found
        found: Vec<u8>,
    },
    /// Written by a build with another container layout.
    #[error(
        "checkpoint format version {found}, this build reads version {supported}: \
         resume with the slingsim that wrote it, or restart the run"
    )]
    UnsupportedVersion {
        /// version in the file
        found: u32,
        /// version this build reads
        supported: u32,
    },
    /// The contents changed after writing (bit rot, a partial overwrite).
    #[error(
        "checksum mismatch: stored {stored:016x}, computed {computed:016x}: the file is corrupt"
    )]
    ChecksumMismatch {
        /// FNV-1a-64 stored in the file
        stored: u64,
        /// FNV-1a-64 of the bytes read
        computed: u64,
    },
    /// The checksum is right but the structure is not: a writer bug, not damage.
    #[error("malformed checkpoint: {0}")]
    Malformed(String),
    /// A section the caller needs is absent.
    #[error("checkpoint has no section {name:?} (it has: {present}); it was written by a run without it")]
    MissingSection {
        /// the requested name
        name: String,
        /// the names present, comma separated
        present: String,
    },
    /// A section was added twice, or its name is empty or longer than 65535 bytes.
    #[error("section name {name:?} is invalid: {reason}")]
    BadSectionName {
        /// the name
        name: String,
        /// what is wrong
        reason: &'static str,
    },
    /// A section's byte length is not a whole number of its elements.
    #[error("section {name:?} has {len} bytes, not a whole number of {elem}-byte values")]
    SectionSize {
        /// the section
        name: String,
        /// its length, bytes
        len: usize,
        /// element size, bytes
        elem: usize,
    },
    /// A JSON section or value could not be (de)serialised.
    #[error("section {name:?}: {source}")]
    Json {
        /// the section
        name: String,
        /// serde_json's reason
        source: serde_json::Error,
    },
    /// The case being resumed differs from the checkpointed one.
    #[error(
        "the case differs from the checkpointed one (case hash {case} vs {checkpoint}): \
         only {allowed} may change on resume; undo the other edits or start a new run"
    )]
    CaseMismatch {
        /// hash stored in the checkpoint
        checkpoint: String,
        /// hash of the case given now
        case: String,
        /// the keys that may differ
        allowed: String,
    },
    /// Neither checkpoint file exists.
    #[error(
        "no {CURRENT_FILE} or {PREVIOUS_FILE} in {dir}: nothing to resume; run without --resume"
    )]
    NoCheckpoint {
        /// the run directory
        dir: PathBuf,
    },
    /// Both checkpoint files are unusable.
    #[error("{CURRENT_FILE}: {current}; {PREVIOUS_FILE}: {previous}; restart the run")]
    BothUnusable {
        /// why the current file was refused
        current: Box<CheckpointError>,
        /// why the previous file was refused
        previous: Box<CheckpointError>,
    },
    /// An output file is shorter than at the checkpoint, so its rows cannot be trusted.
    #[error(
        "{path} has {actual} bytes, fewer than the {recorded} it had at the checkpoint: \
         it was modified since; restore it or restart the run"
    )]
    OutputShorter {
        /// the output file
        path: PathBuf,
        /// its length now, bytes
        actual: u64,
        /// its length at the checkpoint, bytes
        recorded: u64,
    },
    /// An output name in the header is not a plain file name in the run directory.
    #[error(
        "checkpoint lists output {name:?}, which is not a plain file name in the run \
         directory: the checkpoint was edited or damaged; restart the run"
    )]
    OutputName {
        /// the name as recorded
        name: String,
    },
}

/// The JSON header: what the run loop needs to decide whether and where to resume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointHeader {
    /// [`case_hash`] of the case with [`RESUMABLE_CASE_KEYS`] removed, 16 hex digits
    pub case_hash: String,
    /// completed coupling steps
    pub step: u64,
    /// simulated time after `step` steps, s (restored bit for bit)
    pub time: f64,
    /// byte length of each output file (name relative to the run directory, e.g.
    /// `history.csv`) when the checkpoint was taken; resume truncates to these
    pub outputs: BTreeMap<String, u64>,
    /// the slingsim version that wrote the file (informational)
    pub written_by: String,
}

impl CheckpointHeader {
    /// A header for `case_hash` (from [`case_hash`]) after `step` steps at `time` s,
    /// with no outputs recorded yet.
    pub fn new(case_hash: u64, step: u64, time: f64) -> Self {
        Self {
            case_hash: format!("{case_hash:016x}"),
            step,
            time,
            outputs: BTreeMap::new(),
            written_by: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// A checkpoint in memory: the header and named sections in insertion order.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// the JSON header
    pub header: CheckpointHeader,
    sections: Vec<(String, Vec<u8>)>,
}

impl Checkpoint {
    /// An empty checkpoint with `header`.
    pub fn new(header: CheckpointHeader) -> Self {
        Self {
            header,
            sections: Vec::new(),
        }
    }

    // For the coupled run's `flow` section (f32 populations) and the tests.
    #[allow(dead_code)]
    /// The sections, (name, bytes), in the order they were added.
    pub fn sections(&self) -> &[(String, Vec<u8>)] {
        &self.sections
    }

    /// Adds section `name` (non-empty, unique, ≤ 65535 bytes of UTF-8) holding `data`.
    pub fn put(&mut self, name: &str, data: Vec<u8>) -> Result<(), CheckpointError> {
        let bad = |reason| CheckpointError::BadSectionName {
            name: name.to_string(),
            reason,
        };
        if name.is_empty() {
            return Err(bad("it is empty"));
        }
        if name.len() > usize::from(u16::MAX) {
            return Err(bad("it is longer than 65535 bytes"));
        }
        if self.sections.iter().any(|(n, _)| n == name) {
            return Err(bad("a section of that name was already added"));
        }
        self.sections.push((name.to_string(), data));
        Ok(())
    }

    // For the coupled run's `flow` section (f32 populations) and the tests.
    #[allow(dead_code)]
    /// Adds `values` as raw little-endian f32 (exact, NaN payloads included).
    pub fn put_f32s(&mut self, name: &str, values: &[f32]) -> Result<(), CheckpointError> {
        self.put(name, values.iter().flat_map(|v| v.to_le_bytes()).collect())
    }

    /// Adds `values` as raw little-endian f64 (exact).
    pub fn put_f64s(&mut self, name: &str, values: &[f64]) -> Result<(), CheckpointError> {
        self.put(name, values.iter().flat_map(|v| v.to_le_bytes()).collect())
    }

    /// Adds `value` as compact JSON. f64 fields restore bit for bit (serde_json's
    /// `float_roundtrip`, enabled through the `dynamics` crate; see `dynamics::exact_json`).
    pub fn put_json<T: Serialize>(&mut self, name: &str, value: &T) -> Result<(), CheckpointError> {
        let bytes = dynamics::to_exact_json(value).map_err(|source| CheckpointError::Json {
            name: name.to_string(),
            source,
        })?;
        self.put(name, bytes)
    }

    /// The bytes of section `name`.
    pub fn get(&self, name: &str) -> Result<&[u8], CheckpointError> {
        self.sections
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, d)| d.as_slice())
            .ok_or_else(|| CheckpointError::MissingSection {
                name: name.to_string(),
                present: self
                    .sections
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    // For the coupled run's `flow` section (f32 populations) and the tests.
    #[allow(dead_code)]
    /// Section `name` read as little-endian f32 values.
    pub fn get_f32s(&self, name: &str) -> Result<Vec<f32>, CheckpointError> {
        let d = self.get(name)?;
        check_multiple(name, d.len(), 4)?;
        Ok(d.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// Section `name` read as little-endian f64 values.
    pub fn get_f64s(&self, name: &str) -> Result<Vec<f64>, CheckpointError> {
        let d = self.get(name)?;
        check_multiple(name, d.len(), 8)?;
        Ok(d.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect())
    }

    /// Section `name` parsed as JSON into `T`.
    pub fn get_json<T: DeserializeOwned>(&self, name: &str) -> Result<T, CheckpointError> {
        dynamics::from_exact_json(self.get(name)?).map_err(|source| CheckpointError::Json {
            name: name.to_string(),
            source,
        })
    }

    /// Refuses a resume of a case whose [`case_hash`] differs from the checkpointed one.
    pub fn check_case(&self, case_hash: u64) -> Result<(), CheckpointError> {
        let case = format!("{case_hash:016x}");
        if case == self.header.case_hash {
            Ok(())
        } else {
            Err(CheckpointError::CaseMismatch {
                checkpoint: self.header.case_hash.clone(),
                case,
                allowed: RESUMABLE_CASE_KEYS.join(", "),
            })
        }
    }

    /// The file image (see the module doc for the layout).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CheckpointError> {
        let header = serde_json::to_vec(&self.header).map_err(|source| CheckpointError::Json {
            name: "header".into(),
            source,
        })?;
        let body: usize = self
            .sections
            .iter()
            .map(|(n, d)| 2 + n.len() + 8 + d.len())
            .sum();
        let total = PREAMBLE_LEN + header.len() + 4 + body + CHECKSUM_LEN;
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(total as u64).to_le_bytes());
        out.extend_from_slice(&(header.len() as u64).to_le_bytes());
        out.extend_from_slice(&header);
        let n = u32::try_from(self.sections.len())
            .map_err(|_| CheckpointError::Malformed("more than 2³² sections".into()))?;
        out.extend_from_slice(&n.to_le_bytes());
        for (name, data) in &self.sections {
            // `put` bounds the name to u16.
            out.extend_from_slice(&(name.len() as u16).to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&(data.len() as u64).to_le_bytes());
            out.extend_from_slice(data);
        }
        let sum = fnv1a64(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        debug_assert_eq!(out.len(), total);
        Ok(out)
    }

    /// Parses a file image, refusing (in this order) a wrong magic, a wrong version, a
    /// truncated or over-long file, a checksum mismatch and a malformed structure.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        let actual = bytes.len() as u64;
        // Magic first, on whatever is present: a short non-checkpoint is "not a
        // checkpoint", a short prefix of one is "truncated".
        let m = bytes.len().min(MAGIC.len());
        if bytes[..m] != MAGIC[..m] {
            return Err(CheckpointError::BadMagic {
                found: bytes[..m].to_vec(),
            });
        }
        if bytes.len() < PREAMBLE_LEN {
            let declared = if bytes.len() >= 20 {
                u64_at(bytes, 12)
            } else {
                0
            };
            return Err(CheckpointError::Truncated { actual, declared });
        }
        let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if version != FORMAT_VERSION {
            return Err(CheckpointError::UnsupportedVersion {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let declared = u64_at(bytes, 12);
        if actual < declared {
            return Err(CheckpointError::Truncated { actual, declared });
        }
        if actual > declared {
            return Err(CheckpointError::TrailingBytes { actual, declared });
        }
        if bytes.len() < PREAMBLE_LEN + 4 + CHECKSUM_LEN {
            return Err(CheckpointError::Malformed(format!(
                "declared length {declared} is shorter than an empty checkpoint"
            )));
        }
        let split = bytes.len() - CHECKSUM_LEN;
        let stored = u64_at(bytes, split);
        let computed = fnv1a64(&bytes[..split]);
        if stored != computed {
            return Err(CheckpointError::ChecksumMismatch { stored, computed });
        }
        let mut r = Reader {
            bytes: &bytes[..split],
            pos: PREAMBLE_LEN,
        };
        let header_len = usize::try_from(u64_at(bytes, 20))
            .map_err(|_| CheckpointError::Malformed("header length overflows".into()))?;
        let header: CheckpointHeader = serde_json::from_slice(r.take(header_len, "header")?)
            .map_err(|e| CheckpointError::Malformed(format!("header JSON: {e}")))?;
        let n = u32::from_le_bytes(r.take(4, "section count")?.try_into().unwrap_or([0; 4]));
        let mut ckpt = Checkpoint::new(header);
        for i in 0..n {
            let len = u16::from_le_bytes(
                r.take(2, "section name length")?
                    .try_into()
                    .unwrap_or([0; 2]),
            );
            let name = std::str::from_utf8(r.take(usize::from(len), "section name")?)
                .map_err(|_| CheckpointError::Malformed(format!("section {i} name is not UTF-8")))?
                .to_string();
            let data_len =
                u64::from_le_bytes(r.take(8, "section length")?.try_into().unwrap_or([0; 8]));
            let data_len = usize::try_from(data_len).map_err(|_| {
                CheckpointError::Malformed(format!("section {name:?} length overflows"))
            })?;
            let data = r.take(data_len, "section data")?.to_vec();
            ckpt.put(&name, data)
                .map_err(|e| CheckpointError::Malformed(e.to_string()))?;
        }
        if r.pos != split {
            return Err(CheckpointError::Malformed(format!(
                "{} unaccounted bytes after the last section",
                split - r.pos
            )));
        }
        Ok(ckpt)
    }
}

/// Bounds-checked cursor over a checksummed image.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CheckpointError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(CheckpointError::Malformed(format!(
                "{what} ({n} bytes at offset {}) runs past the end",
                self.pos
            ))),
        }
    }
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    u64::from_le_bytes(b)
}

fn check_multiple(name: &str, len: usize, elem: usize) -> Result<(), CheckpointError> {
    if len.checked_rem(elem) == Some(0) {
        Ok(())
    } else {
        Err(CheckpointError::SectionSize {
            name: name.to_string(),
            len,
            elem,
        })
    }
}

/// FNV-1a, 64-bit (Fowler–Noll–Vo): h ← (h ⊕ byte) · 0x100000001b3 from 0xcbf29ce484222325.
/// Every single-byte change is detected (each step is a bijection of h); it is not a
/// defence against deliberate tampering.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Hash identifying a case for resume: FNV-1a-64 of its canonical JSON (object keys
/// sorted, compact) with the keys at the JSON pointers `excluded` removed (normally
/// [`RESUMABLE_CASE_KEYS`]). Independent of key order and formatting of the case file.
pub fn case_hash<T: Serialize>(case: &T, excluded: &[&str]) -> Result<u64, CheckpointError> {
    let mut value = serde_json::to_value(case).map_err(|source| CheckpointError::Json {
        name: "case".into(),
        source,
    })?;
    for pointer in excluded {
        let (parent, key) = pointer.rsplit_once('/').unwrap_or(("", pointer));
        if let Some(serde_json::Value::Object(map)) = value.pointer_mut(parent) {
            map.remove(key);
        }
    }
    let mut text = String::new();
    canonical_json(&value, &mut text);
    Ok(fnv1a64(text.as_bytes()))
}

/// The fields where case `now` differs from the checkpointed case `stored` (both the JSON
/// of a case tree), ignoring the keys at the JSON pointers `excluded`, each as
/// `dotted.path: <stored> in the checkpoint, <now> now` (absent values as `absent`).
pub fn case_differences(
    stored: &serde_json::Value,
    now: &serde_json::Value,
    excluded: &[&str],
) -> Vec<String> {
    use serde_json::Value;
    fn walk(a: Option<&Value>, b: Option<&Value>, at: &str, ex: &[&str], out: &mut Vec<String>) {
        if ex.contains(&at) || a == b {
            return;
        }
        match (a, b) {
            (Some(Value::Object(x)), Some(Value::Object(y))) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    walk(x.get(k), y.get(k), &format!("{at}/{k}"), ex, out);
                }
            }
            (Some(Value::Array(x)), Some(Value::Array(y))) if x.len() == y.len() => {
                for (i, (p, q)) in x.iter().zip(y).enumerate() {
                    walk(Some(p), Some(q), &format!("{at}/{i}"), ex, out);
                }
            }
            _ => {
                let show = |v: Option<&Value>| v.map_or("absent".to_string(), |v| v.to_string());
                let field = at.trim_start_matches('/').replace('/', ".");
                out.push(format!(
                    "{field}: {} in the checkpoint, {} now",
                    show(a),
                    show(b)
                ));
            }
        }
    }
    let mut out = Vec::new();
    walk(Some(stored), Some(now), "", excluded, &mut out);
    out
}

fn canonical_json(v: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*k).clone()).to_string());
                out.push(':');
                canonical_json(&map[*k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(item, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

fn io(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError {
    let path = path.to_path_buf();
    move |source| CheckpointError::Io {
        action,
        path,
        source,
    }
}

/// Writes `ckpt` into `dir` so that a crash at any instant leaves a complete, readable
/// checkpoint (the newest or the one before), through the one atomic-write helper
/// ([`lbm::output::write_atomic`]):
///
/// 1. write [`TEMP_FILE`] and fsync it (readers never look at it);
/// 2. if `checkpoint.bin` exists, rename it to `checkpoint.prev.bin` (replacing the
///    older previous one) and fsync the directory;
/// 3. rename the temporary file to `checkpoint.bin` and fsync the directory.
///
/// Between 2 and 3 only `checkpoint.prev.bin` exists, and it is the latest good one;
/// [`load`] falls back to it.
pub fn write_atomic(dir: &Path, ckpt: &Checkpoint) -> Result<(), CheckpointError> {
    let bytes = ckpt.to_bytes()?;
    let current = dir.join(CURRENT_FILE);
    let previous = dir.join(PREVIOUS_FILE);
    lbm::output::write_atomic(&current, |w| {
        w.write_all(&bytes)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        // Step 2 inside the write: the new image is durable before anything is renamed.
        if current.exists() {
            fs::rename(&current, &previous)?;
            File::open(dir)?.sync_all()?;
        }
        Ok(())
    })
    .map_err(|e| CheckpointError::Io {
        action: "writing",
        path: current.clone(),
        source: std::io::Error::other(e),
    })
}

/// Which file a resume uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `checkpoint.bin`
    Current,
    /// `checkpoint.prev.bin`, because the current one was missing or damaged
    Previous,
}

/// A checkpoint found for resume.
#[derive(Debug)]
pub struct Loaded {
    /// the checkpoint, already checked against the case hash
    pub checkpoint: Checkpoint,
    /// which file it came from
    pub source: Source,
    /// when `source` is `Previous`: why the current file was not used, to tell the user
    pub warning: Option<String>,
}

fn read_file(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let bytes = fs::read(path).map_err(io("reading", path))?;
    Checkpoint::from_bytes(&bytes)
}

/// Loads the checkpoint of run directory `dir` for the case with hash `case_hash`.
///
/// Uses `checkpoint.bin`; if it is missing or damaged and `checkpoint.prev.bin` is good,
/// uses that and says so in `warning`. The temporary file is never read (it may be a
/// half-written file). A case mismatch is refused outright, without fallback: the previous
/// file belongs to the same run and would mismatch too.
pub fn load(dir: &Path, case_hash: u64) -> Result<Loaded, CheckpointError> {
    let current_path = dir.join(CURRENT_FILE);
    let previous_path = dir.join(PREVIOUS_FILE);
    let current = if current_path.exists() {
        Some(read_file(&current_path))
    } else {
        None
    };
    let (checkpoint, source, warning) = match current {
        Some(Ok(c)) => (c, Source::Current, None),
        other => {
            if !previous_path.exists() {
                return Err(match other {
                    Some(Err(e)) => e,
                    _ => CheckpointError::NoCheckpoint {
                        dir: dir.to_path_buf(),
                    },
                });
            }
            let why = match &other {
                Some(Err(e)) => format!("{CURRENT_FILE} is unusable ({e})"),
                _ => format!("{CURRENT_FILE} is missing (a write was interrupted)"),
            };
            match read_file(&previous_path) {
                Ok(p) => {
                    let warning = format!(
                        "{why}; resuming from {PREVIOUS_FILE} at step {} (t = {} s)",
                        p.header.step, p.header.time
                    );
                    (p, Source::Previous, Some(warning))
                }
                Err(prev_err) => {
                    return Err(match other {
                        Some(Err(e)) => CheckpointError::BothUnusable {
                            current: Box::new(e),
                            previous: Box::new(prev_err),
                        },
                        _ => prev_err,
                    })
                }
            }
        }
    };
    checkpoint.check_case(case_hash)?;
    Ok(Loaded {
        checkpoint,
        source,
        warning,
    })
}

/// Cuts each output file of `header.outputs` (relative to `dir`) back to its length at
/// the checkpoint, dropping rows written after it; refuses a file that is now shorter.
pub fn truncate_outputs(dir: &Path, header: &CheckpointHeader) -> Result<(), CheckpointError> {
    for (name, &recorded) in &header.outputs {
        // The checksum guards against damage, not edits: a name like "../x" or an
        // absolute path would truncate a file outside the run directory.
        let plain = {
            let mut parts = Path::new(name).components();
            matches!(
                (parts.next(), parts.next()),
                (Some(std::path::Component::Normal(_)), None)
            )
        };
        if !plain {
            return Err(CheckpointError::OutputName { name: name.clone() });
        }
        let path = dir.join(name);
        let f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(io("opening output", &path))?;
        let actual = f.metadata().map_err(io("inspecting", &path))?.len();
        if actual < recorded {
            return Err(CheckpointError::OutputShorter {
                path,
                actual,
                recorded,
            });
        }
        f.set_len(recorded).map_err(io("truncating", &path))?;
        f.sync_all().map_err(io("syncing", &path))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynamics::{BodyState, Gravity, Integrator, NoForce, RigidBody, Scheme, Vector3};

    fn scratch_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("slingsim-ckpt-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn xorshift(s: &mut u64) -> u64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        *s
    }

    /// A checkpoint with every kind of section: raw f32 (NaN payload, −0, subnormal),
    /// f64, JSON of a live ab5 integrator and its state, and opaque bytes.
    fn sample(step: u64) -> Checkpoint {
        let mut h = CheckpointHeader::new(0x0123_4567_89ab_cdef, step, 0.1 * step as f64);
        h.outputs.insert("history.csv".into(), 1234);
        let mut c = Checkpoint::new(h);
        let f32s = [
            1.5f32,
            -0.0,
            f32::from_bits(1),
            f32::from_bits(0x7fc0_1234),
            3.0e38,
        ];
        c.put_f32s("flow", &f32s).unwrap();
        c.put_f64s("cables", &[0.1, -2.5e-300, f64::from_bits(3)])
            .unwrap();
        let body = [RigidBody::cuboid(5.0, 0.3, 0.2, 0.1).unwrap()];
        let mut states = [BodyState::default()];
        states[0].omega_body = Vector3::new(0.3, 1.0, -2.0);
        let mut integ = Integrator::new(Scheme::Ab5, 1);
        for n in 0..7 {
            let t = n as f64 * 1e-3;
            integ
                .step(t, 1e-3, &body, &mut states, &NoForce, &Gravity::standard())
                .unwrap();
        }
        c.put_json("dynamics", &(&integ, &states)).unwrap();
        c.put("note", b"opaque".to_vec()).unwrap();
        c
    }

    #[test]
    fn container_round_trip_is_exact() {
        let c = sample(42);
        let bytes = c.to_bytes().unwrap();
        let back = Checkpoint::from_bytes(&bytes).unwrap();
        assert_eq!(back.header, c.header);
        assert_eq!(back.sections(), c.sections());
        let bits = |v: Vec<f32>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(back.get_f32s("flow").unwrap()),
            bits(c.get_f32s("flow").unwrap())
        );
        assert_eq!(back.get_f64s("cables").unwrap()[2].to_bits(), 3);
        let (integ, states): (Integrator, [BodyState; 1]) = back.get_json("dynamics").unwrap();
        assert_eq!(integ.history_len(), 4);
        let (_, orig): (Integrator, [BodyState; 1]) = c.get_json("dynamics").unwrap();
        assert_eq!(states, orig);
        assert_eq!(back.get("note").unwrap(), b"opaque");
        // Re-encoding the decoded checkpoint gives the same image.
        assert_eq!(back.to_bytes().unwrap(), bytes);
    }

    #[test]
    fn f64_in_header_and_json_sections_is_bit_exact_in_this_build() {
        // Guards the float_roundtrip feature reaching this crate: without it ~30 % fail.
        let mut seed = 0x2545_F491_4F6C_DD1D_u64;
        let values: Vec<f64> = (0..20_000)
            .map(|_| f64::from_bits(xorshift(&mut seed)))
            .filter(|v| v.is_finite())
            .collect();
        for &t in values.iter().take(200) {
            let c = Checkpoint::new(CheckpointHeader::new(1, 2, t));
            let back = Checkpoint::from_bytes(&c.to_bytes().unwrap()).unwrap();
            assert_eq!(back.header.time.to_bits(), t.to_bits());
        }
        let mut c = Checkpoint::new(CheckpointHeader::new(1, 2, 0.0));
        c.put_json("v", &values).unwrap();
        let back: Vec<f64> = c.get_json("v").unwrap();
        assert!(back
            .iter()
            .zip(&values)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn every_flipped_byte_is_refused_with_its_reason() {
        let bytes = sample(3).to_bytes().unwrap();
        let header_len = u64_at(&bytes, 20) as usize;
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            let e = Checkpoint::from_bytes(&b).unwrap_err();
            let ok = match i {
                0..=7 => matches!(e, CheckpointError::BadMagic { .. }),
                8..=11 => matches!(e, CheckpointError::UnsupportedVersion { .. }),
                12..=19 => matches!(
                    e,
                    CheckpointError::Truncated { .. } | CheckpointError::TrailingBytes { .. }
                ),
                // header_len, header, section table and data, and the checksum itself
                _ => matches!(e, CheckpointError::ChecksumMismatch { .. }),
            };
            assert!(
                ok,
                "byte {i} (header is bytes 28..{}): {e}",
                28 + header_len
            );
        }
    }

    #[test]
    fn every_truncation_is_refused_as_truncated() {
        let bytes = sample(3).to_bytes().unwrap();
        for len in 0..bytes.len() {
            match Checkpoint::from_bytes(&bytes[..len]) {
                Err(CheckpointError::Truncated { actual, .. }) => assert_eq!(actual, len as u64),
                other => panic!("cut at {len}: {other:?}"),
            }
        }
        let mut long = bytes.clone();
        long.push(0);
        assert!(matches!(
            Checkpoint::from_bytes(&long),
            Err(CheckpointError::TrailingBytes { .. })
        ));
    }

    /// Re-seals an edited image with a valid checksum, as another writer would.
    fn reseal(mut b: Vec<u8>) -> Vec<u8> {
        let split = b.len() - CHECKSUM_LEN;
        let sum = fnv1a64(&b[..split]);
        b[split..].copy_from_slice(&sum.to_le_bytes());
        b
    }

    #[test]
    fn wrong_version_and_magic_are_refused_even_when_checksummed() {
        let bytes = sample(3).to_bytes().unwrap();
        let mut v2 = bytes.clone();
        v2[8..12].copy_from_slice(&2u32.to_le_bytes());
        let e = Checkpoint::from_bytes(&reseal(v2)).unwrap_err();
        assert!(
            matches!(
                e,
                CheckpointError::UnsupportedVersion {
                    found: 2,
                    supported: 1
                }
            ),
            "{e}"
        );
        let mut png = bytes.clone();
        png[..8].copy_from_slice(b"\x89PNG\r\n\x1a\n");
        let e = Checkpoint::from_bytes(&reseal(png)).unwrap_err();
        assert!(
            e.to_string().starts_with("not a slingsim checkpoint"),
            "{e}"
        );
        // A checksummed image whose section table overruns: a writer bug, named as such.
        let mut bad = bytes;
        let at = 28 + u64_at(&bad, 20) as usize;
        bad[at..at + 4].copy_from_slice(&99u32.to_le_bytes());
        let e = Checkpoint::from_bytes(&reseal(bad)).unwrap_err();
        assert!(matches!(e, CheckpointError::Malformed(_)), "{e}");
    }

    #[test]
    fn missing_or_misshapen_sections_are_named() {
        let c = sample(3);
        let e = c.get("lbm").unwrap_err().to_string();
        assert!(
            e.contains("\"lbm\"") && e.contains("flow, cables, dynamics, note"),
            "{e}"
        );
        let e = c.get_f64s("note").unwrap_err();
        assert!(
            matches!(
                e,
                CheckpointError::SectionSize {
                    len: 6,
                    elem: 8,
                    ..
                }
            ),
            "{e}"
        );
        let mut c = c;
        assert!(matches!(
            c.put("flow", vec![]),
            Err(CheckpointError::BadSectionName { .. })
        ));
        assert!(matches!(
            c.put("", vec![]),
            Err(CheckpointError::BadSectionName { .. })
        ));
    }

    #[test]
    fn case_hash_ignores_key_order_and_run_duration_only() {
        let a: serde_json::Value = serde_json::from_str(
            r#"{"run":{"duration":10.0,"dt":0.001},"load":{"mass":45.0,"dims":[1,2,3]}}"#,
        )
        .unwrap();
        let reordered: serde_json::Value = serde_json::from_str(
            r#"{"load":{"dims":[1,2,3],"mass":45.0},"run":{"dt":0.001,"duration":20.0}}"#,
        )
        .unwrap();
        let mut heavier = a.clone();
        heavier["load"]["mass"] = 45.000001.into();
        let h = |v| case_hash(v, RESUMABLE_CASE_KEYS).unwrap();
        assert_eq!(h(&a), h(&reordered));
        assert_ne!(h(&a), h(&heavier));
        // Without the exclusion the extended duration would count.
        assert_ne!(
            case_hash(&a, &[]).unwrap(),
            case_hash(&reordered, &[]).unwrap()
        );
        let c = Checkpoint::new(CheckpointHeader::new(h(&a), 1, 0.0));
        c.check_case(h(&reordered)).unwrap();
        let e = c.check_case(h(&heavier)).unwrap_err().to_string();
        assert!(e.contains("/run/duration"), "{e}");
    }

    #[test]
    fn case_differences_name_each_changed_field_but_not_the_duration() {
        let a: serde_json::Value = serde_json::from_str(
            r#"{"run":{"duration":10.0},"body":{"mass":1.49,"dims":[1,2]},"air":{}}"#,
        )
        .unwrap();
        let b: serde_json::Value = serde_json::from_str(
            r#"{"run":{"duration":20.0},"body":{"mass":2.0,"dims":[1,3]},"air":{"rho":1.2}}"#,
        )
        .unwrap();
        let d = case_differences(&a, &b, RESUMABLE_CASE_KEYS);
        assert_eq!(
            d,
            [
                "air.rho: absent in the checkpoint, 1.2 now",
                "body.dims.1: 2 in the checkpoint, 3 now",
                "body.mass: 1.49 in the checkpoint, 2.0 now"
            ]
        );
        assert!(case_differences(&a, &a, &[]).is_empty());
    }

    #[test]
    fn atomic_write_survives_a_crash_at_each_stage() {
        let dir = scratch_dir("atomic");
        write_atomic(&dir, &sample(1)).unwrap();
        write_atomic(&dir, &sample(2)).unwrap();
        let l = load(&dir, 0x0123_4567_89ab_cdef).unwrap();
        assert_eq!((l.checkpoint.header.step, l.source), (2, Source::Current));
        assert_eq!(read_file(&dir.join(PREVIOUS_FILE)).unwrap().header.step, 1);

        // Crash during step 1 of the next write: a half-written tmp file is ignored.
        let next = sample(3).to_bytes().unwrap();
        fs::write(dir.join(TEMP_FILE), &next[..next.len() / 2]).unwrap();
        let l = load(&dir, 0x0123_4567_89ab_cdef).unwrap();
        assert_eq!((l.checkpoint.header.step, l.source), (2, Source::Current));

        // Crash between steps 2 and 3: only the previous file and a complete tmp exist.
        fs::write(dir.join(TEMP_FILE), &next).unwrap();
        fs::rename(dir.join(CURRENT_FILE), dir.join(PREVIOUS_FILE)).unwrap();
        let l = load(&dir, 0x0123_4567_89ab_cdef).unwrap();
        assert_eq!((l.checkpoint.header.step, l.source), (2, Source::Previous));
        assert!(l.warning.unwrap().contains("missing"));

        // The next write recovers: a stale tmp is overwritten. (The name is the one
        // the atomic-write helper uses.)
        assert_eq!(
            lbm::output::temp_path(&dir.join(CURRENT_FILE)),
            dir.join(TEMP_FILE)
        );
        write_atomic(&dir, &sample(4)).unwrap();
        let l = load(&dir, 0x0123_4567_89ab_cdef).unwrap();
        assert_eq!((l.checkpoint.header.step, l.source), (4, Source::Current));
        assert!(!dir.join(TEMP_FILE).exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn damaged_current_falls_back_to_previous_and_says_why() {
        let dir = scratch_dir("fallback");
        let hash = 0x0123_4567_89ab_cdef;
        assert!(matches!(
            load(&dir, hash),
            Err(CheckpointError::NoCheckpoint { .. })
        ));
        write_atomic(&dir, &sample(1)).unwrap();
        write_atomic(&dir, &sample(2)).unwrap();
        let path = dir.join(CURRENT_FILE);
        let mut b = fs::read(&path).unwrap();
        let mid = b.len() / 2;
        b[mid] ^= 1;
        fs::write(&path, &b).unwrap();
        let l = load(&dir, hash).unwrap();
        assert_eq!((l.checkpoint.header.step, l.source), (1, Source::Previous));
        let w = l.warning.unwrap();
        assert!(
            w.contains("checksum mismatch") && w.contains("step 1"),
            "{w}"
        );

        // A case mismatch is refused, not worked around with the previous file.
        let e = load(&dir, hash ^ 1).unwrap_err();
        assert!(matches!(e, CheckpointError::CaseMismatch { .. }), "{e}");

        let prev = dir.join(PREVIOUS_FILE);
        let p = fs::read(&prev).unwrap();
        fs::write(&prev, &p[..p.len() - 3]).unwrap();
        let e = load(&dir, hash).unwrap_err().to_string();
        assert!(
            e.contains("checksum mismatch") && e.contains("truncated"),
            "{e}"
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn outputs_are_cut_back_to_their_checkpointed_length() {
        let dir = scratch_dir("outputs");
        let rows = "t,x\n0,1\n1,2\n";
        fs::write(dir.join("history.csv"), format!("{rows}2,3\n3,4\n")).unwrap();
        let mut h = CheckpointHeader::new(1, 2, 1.0);
        h.outputs.insert("history.csv".into(), rows.len() as u64);
        truncate_outputs(&dir, &h).unwrap();
        assert_eq!(fs::read_to_string(dir.join("history.csv")).unwrap(), rows);
        h.outputs.insert("history.csv".into(), 1000);
        let e = truncate_outputs(&dir, &h).unwrap_err();
        assert!(
            matches!(e, CheckpointError::OutputShorter { recorded: 1000, .. }),
            "{e}"
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn output_names_outside_the_run_directory_are_refused() {
        let dir = scratch_dir("names");
        fs::write(dir.join("history.csv"), "t\n").unwrap();
        for bad in ["../history.csv", "/etc/passwd", "sub/history.csv", ""] {
            let mut h = CheckpointHeader::new(1, 2, 1.0);
            h.outputs.insert(bad.into(), 0);
            let e = truncate_outputs(&dir, &h).unwrap_err();
            assert!(
                matches!(e, CheckpointError::OutputName { .. }),
                "{bad}: {e}"
            );
        }
        assert_eq!(fs::read_to_string(dir.join("history.csv")).unwrap(), "t\n");
        fs::remove_dir_all(&dir).unwrap();
    }
}
