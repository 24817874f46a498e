//! Which directions of the field the data have shown, as 24 bins on the unit
//! sphere: the six faces of a cube, each cut into quadrants. Binning costs a
//! few comparisons; bins are not of equal area, which is fine for a fraction
//! that only has to grow with coverage.

use super::model::Calibration;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Direction bins of the coverage figure.
pub const BINS: usize = 24;

/// The bin of a direction (need not be unit length); `None` for zero.
pub fn bin_of(v: &Vector3<f64>) -> Option<usize> {
    let a = v.abs();
    if !(a.max() > 0.0) {
        return None;
    }
    // dominant axis, then the signs of the other two
    let (axis, u, w) = if a.x >= a.y && a.x >= a.z {
        (0, v.y, v.z)
    } else if a.y >= a.z {
        (1, v.z, v.x)
    } else {
        (2, v.x, v.y)
    };
    let face = axis * 2 + usize::from(v[axis] < 0.0);
    Some(face * 4 + usize::from(u < 0.0) * 2 + usize::from(w < 0.0))
}

/// The centre direction of each bin (unit vectors), for probing a calibration.
/// Made once (every solve and every tick asks for them).
pub fn centres() -> [Vector3<f64>; BINS] {
    static CENTRES: std::sync::OnceLock<[Vector3<f64>; BINS]> = std::sync::OnceLock::new();
    *CENTRES.get_or_init(make_centres)
}

fn make_centres() -> [Vector3<f64>; BINS] {
    let mut out = [Vector3::zeros(); BINS];
    let d = 0.5; // tangential offset toward the quadrant's middle
    for (i, slot) in out.iter_mut().enumerate() {
        let face = i / 4;
        let (axis, neg) = (face / 2, face % 2 == 1);
        let su = if (i / 2) % 2 == 1 { -1.0 } else { 1.0 };
        let sw = if i % 2 == 1 { -1.0 } else { 1.0 };
        let mut v = Vector3::zeros();
        v[axis] = if neg { -1.0 } else { 1.0 };
        let (iu, iw) = match axis {
            0 => (1, 2),
            1 => (2, 0),
            _ => (0, 1),
        };
        v[iu] = su * d;
        v[iw] = sw * d;
        *slot = v.normalize();
    }
    out
}

/// A sparse memory of where raw samples have been: one representative per
/// cell of a grid over normalised raw space, with how many samples fell in
/// it. Coverage is judged by binning these points with the *current*
/// calibration, so early, wrong calibrations leave no trace in it. The counts
/// let an estimator refuse near-duplicates (a vehicle parked for an hour must
/// not outweigh the rest). Adding is one hash look-up; judging walks at most
/// [`MAX_CELLS`] points and is done once a second.
#[derive(Clone, Debug, Default)]
pub struct Coverage {
    cells: HashMap<[i32; 3], (Vector3<f64>, u32), BuildHasherDefault<CellHasher>>,
    /// The last [`Coverage::fraction_at`], with the bit patterns of the
    /// calibration and scale it was judged at; forgotten when a point is
    /// added (counts alone do not move it).
    memo: Option<([u64; 13], f64)>,
}

/// Two memories are equal when they hold the same points and counts.
impl PartialEq for Coverage {
    fn eq(&self, other: &Coverage) -> bool {
        self.cells == other.cells
    }
}

/// A cell key's hash: a multiply-rotate over its bytes, a few instructions
/// where the default SipHash takes about two hundred a sample. Nothing
/// depends on the map's order (the fraction counts bins, the saved rows
/// are sorted), and the map never holds more than [`MAX_CELLS`].
#[derive(Clone, Copy, Debug, Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// Cell edge in normalised units (the field's radius is about 1).
const CELL: f64 = 0.1;
/// Bound on memory: a sphere of radius 1 touches about 1,300 cells.
pub const MAX_CELLS: usize = 4096;

fn key(h: &Vector3<f64>) -> [i32; 3] {
    [0, 1, 2].map(|i| floor(h[i] / CELL).clamp(-1e6, 1e6) as i32)
}

/// `y.floor()` without the software routine baseline x86_64 calls for it:
/// below 2⁵² the truncation and `t − 1` are exact (the sign of a zero is
/// lost, which the key's integer does not keep anyway); larger values,
/// infinities and NaN take `floor` itself.
#[inline]
fn floor(y: f64) -> f64 {
    if y.abs() < 4_503_599_627_370_496.0 {
        let t = (y as i64) as f64;
        if t > y {
            t - 1.0
        } else {
            t
        }
    } else {
        y.floor()
    }
}

impl Coverage {
    /// Remembers a normalised raw sample: its cell's first point, and one
    /// more in its count.
    pub fn add(&mut self, h: &Vector3<f64>) {
        if !h.iter().all(|v| v.is_finite()) {
            return;
        }
        let k = key(h);
        if let Some(c) = self.cells.get_mut(&k) {
            c.1 = c.1.saturating_add(1);
        } else if self.cells.len() < MAX_CELLS {
            self.cells.insert(k, (*h, 1));
            self.memo = None;
        }
    }

    /// Samples already remembered in the cell of `h`.
    pub fn count(&self, h: &Vector3<f64>) -> u32 {
        self.cells.get(&key(h)).map_or(0, |c| c.1)
    }

    /// Fraction of the 24 direction bins reached by the remembered points
    /// once `to_body` (the current calibration) maps them to field vectors.
    pub fn fraction(&self, to_body: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> f64 {
        let mut hit = [false; BINS];
        for (p, _) in self.cells.values() {
            if let Some(b) = bin_of(&to_body(p)) {
                hit[b] = true;
            }
        }
        hit.iter().filter(|&&h| h).count() as f64 / BINS as f64
    }

    /// [`Coverage::fraction`] with the points scaled by `scale` and
    /// calibrated by `cal`; the figure depends on nothing else, so while
    /// the points, `cal` and `scale` stay bit for bit the same the last one
    /// is given again.
    pub fn fraction_at(&mut self, cal: &Calibration, scale: f64) -> f64 {
        let mut key = [0u64; 13];
        key[..12].copy_from_slice(&cal.bits());
        key[12] = scale.to_bits();
        if let Some((k, v)) = &self.memo {
            if *k == key {
                return *v;
            }
        }
        let v = self.fraction(|h| cal.apply(&(h * scale)));
        self.memo = Some((key, v));
        v
    }

    /// Cells of raw space holding a remembered point.
    pub fn points(&self) -> usize {
        self.cells.len()
    }

    /// The cells as `[x, y, z, count]` rows, for saving.
    pub fn to_rows(&self) -> Vec<[f64; 4]> {
        let mut rows: Vec<[f64; 4]> = self
            .cells
            .values()
            .map(|(p, n)| [p.x, p.y, p.z, f64::from(*n)])
            .collect();
        rows.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        rows
    }

    /// The coverage of saved rows (what [`Coverage::to_rows`] gave).
    pub fn from_rows(rows: &[[f64; 4]]) -> Coverage {
        let mut c = Coverage::default();
        for r in rows {
            let p = Vector3::new(r[0], r[1], r[2]);
            if p.iter().all(|v| v.is_finite()) && c.cells.len() < MAX_CELLS {
                c.cells
                    .insert(key(&p), (p, r[3].clamp(0.0, f64::from(u32::MAX)) as u32));
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cell_floor_is_floor() {
        let mut rng = crate::rng::Rng::new(3);
        let edges = [
            0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 1e-300, -1e-300, 4.5e15, -4.5e15,
        ];
        let big = [1e16, -1e16, f64::INFINITY, f64::NEG_INFINITY];
        for y in edges.into_iter().chain(big) {
            assert_eq!(floor(y), y.floor(), "{y:e}");
        }
        assert!(floor(f64::NAN).is_nan());
        for i in 0..100_000 {
            let y = (rng.uniform() - 0.5) * 10f64.powi(i % 20 - 4);
            assert_eq!(floor(y), y.floor(), "{y:e}");
            let k = floor(y).clamp(-1e6, 1e6) as i32;
            assert_eq!(k, y.floor().clamp(-1e6, 1e6) as i32, "{y:e}");
        }
    }

    #[test]
    fn every_centre_falls_in_its_own_bin() {
        for (i, c) in centres().iter().enumerate() {
            assert_eq!(bin_of(c), Some(i));
        }
    }

    #[test]
    fn a_horizontal_circle_covers_a_third_of_the_sphere() {
        let mut cov = Coverage::default();
        let centre = Vector3::new(0.3, -0.2, 0.1);
        for k in 0..3600 {
            let a = (f64::from(k) / 10.0).to_radians();
            cov.add(&(centre + Vector3::new(a.cos(), a.sin(), 0.01)));
        }
        // judged around the right centre: four side faces, upper quadrants
        assert_eq!(cov.fraction(|p| p - centre), 8.0 / 24.0);
        // repeated points cost no memory
        let n = cov.points();
        for k in 0..3600 {
            let a = (f64::from(k) / 10.0).to_radians();
            cov.add(&(centre + Vector3::new(a.cos(), a.sin(), 0.01)));
        }
        assert_eq!(cov.points(), n);
        assert!(n < 200, "{n}");
        assert!(cov.count(&(centre + Vector3::new(1.0, 0.0, 0.01))) >= 2);
        assert_eq!(Coverage::from_rows(&cov.to_rows()), cov);
        assert_eq!(bin_of(&Vector3::zeros()), None);
    }
}
