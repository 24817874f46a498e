//! Which directions of the field the data have shown, as 24 bins on the unit
//! sphere: the six faces of a cube, each cut into quadrants. Binning costs a
//! few comparisons; bins are not of equal area, which is fine for a fraction
//! that only has to grow with coverage.

use nalgebra::Vector3;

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
pub fn centres() -> [Vector3<f64>; BINS] {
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

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Coverage {
    counts: [u32; BINS],
}

impl Coverage {
    pub fn add(&mut self, dir: &Vector3<f64>) -> Option<usize> {
        let b = bin_of(dir)?;
        self.counts[b] = self.counts[b].saturating_add(1);
        Some(b)
    }

    /// Fraction of bins with at least one sample.
    pub fn fraction(&self) -> f64 {
        self.counts.iter().filter(|&&c| c > 0).count() as f64 / BINS as f64
    }

    pub fn count(&self, bin: usize) -> u32 {
        self.counts[bin]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_centre_falls_in_its_own_bin() {
        for (i, c) in centres().iter().enumerate() {
            assert_eq!(bin_of(c), Some(i));
        }
    }

    #[test]
    fn a_horizontal_circle_covers_a_third_of_the_sphere() {
        let mut cov = Coverage::default();
        for k in 0..360 {
            let a = f64::from(k).to_radians();
            cov.add(&Vector3::new(a.cos(), a.sin(), 0.01));
        }
        // four side faces, upper quadrants only
        assert_eq!(cov.fraction(), 8.0 / 24.0);
        assert_eq!(bin_of(&Vector3::zeros()), None);
    }
}
