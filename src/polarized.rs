//! A pair of values for the s and p polarizations (a leaf module: every other module uses it).

/// A pair of values for the s (TE, ⊥) and p (TM, ∥) polarizations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Polarized<T> {
    /// s polarization (electric field perpendicular to the plane of incidence).
    pub s: T,
    /// p polarization (electric field in the plane of incidence).
    pub p: T,
}

impl<T> Polarized<T> {
    /// Both polarizations with the same value.
    pub fn both(value: T) -> Self
    where
        T: Clone,
    {
        Self {
            s: value.clone(),
            p: value,
        }
    }

    /// Applies `f` to each polarization.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> Polarized<U> {
        Polarized {
            s: f(self.s),
            p: f(self.p),
        }
    }
}

impl Polarized<f64> {
    /// The unpolarized value, the mean of s and p (paper, Eq. 5).
    #[inline]
    pub fn unpolarized(&self) -> f64 {
        0.5 * (self.s + self.p)
    }
}

impl Polarized<f32> {
    /// The unpolarized value, the mean of s and p (paper, Eq. 5).
    #[inline]
    pub fn unpolarized(&self) -> f32 {
        0.5 * (self.s + self.p)
    }
}
