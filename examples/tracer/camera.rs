//! A pinhole camera.

use crate::geometry::{Ray, Vec3};

/// A pinhole camera looking from `eye` toward a target, with a vertical field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    eye: Vec3,
    /// The image plane at distance 1: top-left corner and the spans of the whole image.
    corner: Vec3,
    horizontal: Vec3,
    vertical: Vec3,
}

impl Camera {
    /// A camera at `eye` looking at `target`, `up` roughly upward, vertical field of view
    /// `vfov_deg` degrees and image aspect ratio `aspect` = width / height.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, vfov_deg: f64, aspect: f64) -> Self {
        let forward = (target - eye).normalized();
        let right = forward.cross(up).normalized();
        let true_up = right.cross(forward);
        let half_h = (vfov_deg.to_radians() * 0.5).tan();
        let half_w = half_h * aspect;
        let horizontal = right * (2.0 * half_w);
        let vertical = true_up * (-2.0 * half_h);
        let corner = eye + forward - right * half_w + true_up * half_h;
        Self {
            eye,
            corner,
            horizontal,
            vertical,
        }
    }

    /// The primary ray through image position (u, v) ∈ [0, 1]², u to the right, v downward.
    pub fn ray(&self, u: f64, v: f64) -> Ray {
        let p = self.corner + self.horizontal * u + self.vertical * v;
        Ray::new(self.eye, p - self.eye)
    }
}
