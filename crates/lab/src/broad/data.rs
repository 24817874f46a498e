//! Loader for the BROAD benchmark trials (gzipped CSV, one file per trial).
//!
//! Each file has a header line
//! `t_s,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,opt_qw,opt_qx,opt_qy,opt_qz,movement`
//! and one row per sample. Units: s, rad/s, m/s², µT; the reference quaternion is
//! body → ENU as (w, x, y, z) and is `nan` where the motion capture lost the body.
//!
//! Only `std` and `flate2` are used, so this module can be copied as is.

use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader};
use std::path::{Path, PathBuf};

use flate2::read::GzDecoder;

/// The sampling rate of every BROAD trial, in Hz.
pub const BROAD_RATE_HZ: f64 = 285.714;

/// The column names expected in the header, in this order.
pub const COLUMNS: [&str; 15] = [
    "t_s", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z",
    "opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement",
];

/// One BROAD trial, all vectors of the same length (one entry per sample).
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// File name without `.csv.gz`, e.g. `01_undisturbed_slow_rotation_A`.
    pub name: String,
    /// Sampling rate in Hz ([`BROAD_RATE_HZ`]).
    pub rate_hz: f64,
    /// Sample time in seconds, from 0.
    pub t_s: Vec<f64>,
    /// Gyroscope, rad/s, body frame.
    pub gyr_rad_s: Vec<[f64; 3]>,
    /// Accelerometer (specific force), m/s², body frame.
    pub acc_m_s2: Vec<[f64; 3]>,
    /// Magnetometer, µT, body frame, calibrated by the dataset's authors.
    pub mag_ut: Vec<[f64; 3]>,
    /// Reference orientation body → ENU as (w, x, y, z); `None` where it is `nan`.
    pub ref_q: Vec<Option<[f64; 4]>>,
    /// `true` in the movement phase (the samples the metrics are computed over).
    pub movement: Vec<bool>,
}

impl Trial {
    /// A trial named `name` at `rate_hz`, with no samples yet.
    pub fn empty(name: &str, rate_hz: f64) -> Trial {
        Trial {
            name: name.to_owned(),
            rate_hz,
            t_s: Vec::new(),
            gyr_rad_s: Vec::new(),
            acc_m_s2: Vec::new(),
            mag_ut: Vec::new(),
            ref_q: Vec::new(),
            movement: Vec::new(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// `true` if the trial has no samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Sampling period in seconds (`1 / rate_hz`).
    pub fn ts(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// The trial as a module `k` times slower would have given it: each
    /// block of `k` rows becomes one, the mean of its gyro, accelerometer
    /// and magnetometer (a module's output filter over its period), with
    /// the block's last time, reference and movement flag. A last, partial
    /// block is dropped; `k` ≤ 1 returns the trial as it is.
    pub fn decimated(&self, k: usize) -> Trial {
        if k <= 1 {
            return self.clone();
        }
        let ends: Vec<usize> = (k - 1..self.len()).step_by(k).collect();
        let mean = |v: &[[f64; 3]], end: usize| {
            let mut m = [0.0; 3];
            for x in &v[end + 1 - k..=end] {
                for (a, b) in m.iter_mut().zip(x) {
                    *a += b / k as f64;
                }
            }
            m
        };
        Trial {
            name: self.name.clone(),
            rate_hz: self.rate_hz / k as f64,
            t_s: ends.iter().map(|&i| self.t_s[i]).collect(),
            gyr_rad_s: ends.iter().map(|&i| mean(&self.gyr_rad_s, i)).collect(),
            acc_m_s2: ends.iter().map(|&i| mean(&self.acc_m_s2, i)).collect(),
            mag_ut: ends.iter().map(|&i| mean(&self.mag_ut, i)).collect(),
            ref_q: ends.iter().map(|&i| self.ref_q[i]).collect(),
            movement: ends.iter().map(|&i| self.movement[i]).collect(),
        }
    }
}

/// The trial's number, the short name tables and charts use: the first
/// two characters of its name (`"01"` for `01_undisturbed_slow_rotation_A`).
pub fn short_name(name: &str) -> &str {
    name.get(..2).unwrap_or(name)
}

/// An error while loading a trial.
#[derive(Debug)]
pub enum LoadError {
    /// Reading or decompressing the file failed.
    Io(PathBuf, io::Error),
    /// The header does not match [`COLUMNS`].
    Header(PathBuf, String),
    /// A data line could not be parsed (1-based line number).
    Parse(PathBuf, usize, String),
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Io(p, e) => write!(f, "{}: {e}", p.display()),
            LoadError::Header(p, h) => write!(f, "{}: unexpected header {h:?}", p.display()),
            LoadError::Parse(p, line, msg) => write!(f, "{}:{line}: {msg}", p.display()),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::Io(_, e) => Some(e),
            _ => None,
        }
    }
}

/// Parses one CSV field as `f64` (`nan` is accepted by `str::parse`, case-insensitively).
fn field(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|e| format!("bad number {s:?}: {e}"))
}

/// Parses a trial from any reader of the (decompressed) CSV text.
///
/// `name` becomes [`Trial::name`]; `path` is only used in error messages.
pub fn parse_trial<R: BufRead>(reader: R, name: &str, path: &Path) -> Result<Trial, LoadError> {
    let mut lines = reader.lines();
    let header = match lines.next() {
        Some(h) => h.map_err(|e| LoadError::Io(path.to_owned(), e))?,
        None => return Err(LoadError::Header(path.to_owned(), String::new())),
    };
    let cols: Vec<&str> = header.trim().split(',').map(str::trim).collect();
    if cols != COLUMNS {
        return Err(LoadError::Header(path.to_owned(), header));
    }

    let mut trial = Trial::empty(name, BROAD_RATE_HZ);
    let mut v = [0.0f64; 15];
    for (i, line) in lines.enumerate() {
        let lineno = i + 2;
        let line = line.map_err(|e| LoadError::Io(path.to_owned(), e))?;
        if line.trim().is_empty() {
            continue;
        }
        let mut n = 0;
        for f in line.split(',') {
            if n == v.len() {
                return Err(LoadError::Parse(
                    path.to_owned(),
                    lineno,
                    "too many fields".into(),
                ));
            }
            v[n] = field(f).map_err(|m| LoadError::Parse(path.to_owned(), lineno, m))?;
            n += 1;
        }
        if n != v.len() {
            return Err(LoadError::Parse(
                path.to_owned(),
                lineno,
                format!("{n} fields, expected {}", v.len()),
            ));
        }
        trial.t_s.push(v[0]);
        trial.gyr_rad_s.push([v[1], v[2], v[3]]);
        trial.acc_m_s2.push([v[4], v[5], v[6]]);
        trial.mag_ut.push([v[7], v[8], v[9]]);
        let q = [v[10], v[11], v[12], v[13]];
        trial.ref_q.push(if q.iter().all(|x| x.is_finite()) {
            Some(q)
        } else {
            None
        });
        trial.movement.push(v[14] != 0.0);
    }
    Ok(trial)
}

/// Loads one trial from a `.csv.gz` file (a plain `.csv` is read uncompressed).
pub fn load_trial(path: &Path) -> Result<Trial, LoadError> {
    let file = File::open(path).map_err(|e| LoadError::Io(path.to_owned(), e))?;
    let fname = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = fname
        .strip_suffix(".csv.gz")
        .or_else(|| fname.strip_suffix(".csv"))
        .unwrap_or(&fname)
        .to_owned();
    if fname.ends_with(".gz") {
        parse_trial(
            BufReader::with_capacity(1 << 16, GzDecoder::new(file)),
            &name,
            path,
        )
    } else {
        parse_trial(BufReader::with_capacity(1 << 16, file), &name, path)
    }
}

/// Loads every `*.csv.gz` trial in `dir`, sorted by name.
pub fn load_dir(dir: &Path) -> Result<Vec<Trial>, LoadError> {
    let rd = std::fs::read_dir(dir).map_err(|e| LoadError::Io(dir.to_owned(), e))?;
    let mut paths = Vec::new();
    for entry in rd {
        let p = entry.map_err(|e| LoadError::Io(dir.to_owned(), e))?.path();
        if p.to_string_lossy().ends_with(".csv.gz") {
            paths.push(p);
        }
    }
    paths.sort();
    let mut trials = paths
        .iter()
        .map(|p| load_trial(p))
        .collect::<Result<Vec<_>, _>>()?;
    trials.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(trials)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "t_s,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,opt_qw,opt_qx,opt_qy,opt_qz,movement";

    #[test]
    fn parses_rows_and_nan_reference() {
        let text = format!(
            "{HEADER}\n0.0,0.1,0.2,0.3,0,0,9.81,1,2,3,1,0,0,0,0\n\
             0.0035,0,0,0,0,0,9.81,1,2,3,nan,nan,nan,nan,1\n"
        );
        let t = parse_trial(text.as_bytes(), "x", Path::new("x")).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.gyr_rad_s[0], [0.1, 0.2, 0.3]);
        assert_eq!(t.ref_q[0], Some([1.0, 0.0, 0.0, 0.0]));
        assert_eq!(t.ref_q[1], None);
        assert_eq!(t.movement, vec![false, true]);
    }

    #[test]
    fn decimated_rows_are_block_means_at_the_block_end() {
        let text = format!(
            "{HEADER}\n0.0,1,0,0,0,0,9,2,0,0,1,0,0,0,0\n\
             0.1,3,0,0,0,0,11,4,0,0,nan,nan,nan,nan,1\n\
             0.2,5,0,0,0,0,9,6,0,0,1,0,0,0,1\n"
        );
        let t = parse_trial(text.as_bytes(), "x", Path::new("x")).unwrap();
        let mut t = t;
        t.rate_hz = 10.0;
        let d = t.decimated(2);
        assert_eq!(d.len(), 1);
        assert_eq!(d.rate_hz, 5.0);
        assert_eq!(d.t_s, vec![0.1]);
        assert_eq!(d.gyr_rad_s[0], [2.0, 0.0, 0.0]);
        assert_eq!(d.acc_m_s2[0], [0.0, 0.0, 10.0]);
        assert_eq!(d.mag_ut[0], [3.0, 0.0, 0.0]);
        assert_eq!(d.ref_q[0], None);
        assert_eq!(d.movement, vec![true]);
        assert_eq!(t.decimated(1), t);
    }

    #[test]
    fn rejects_bad_header_and_short_rows() {
        assert!(matches!(
            parse_trial("a,b\n".as_bytes(), "x", Path::new("x")),
            Err(LoadError::Header(..))
        ));
        let text = format!("{HEADER}\n0,1,2\n");
        assert!(matches!(
            parse_trial(text.as_bytes(), "x", Path::new("x")),
            Err(LoadError::Parse(_, 2, _))
        ));
    }
}
