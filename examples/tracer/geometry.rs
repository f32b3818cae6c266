//! Vectors, rays and the shapes of the scenes: spheres, ellipsoids, capped cylinders and planes.
//!
//! Every intersection returns the outward geometric normal; the shading code decides from the sign
//! of `ray · normal` whether the ray arrives from outside or from inside a solid.

use std::ops::{Add, Mul, Neg, Sub};

use crate::mesh::Mesh;

/// A 3-vector of f64 (positions and directions, in scene units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    pub fn dot(self, o: Self) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }

    /// The unit vector along `self` (the zero vector stays zero).
    pub fn normalized(self) -> Self {
        let l = self.length();
        if l > 0.0 { self * (1.0 / l) } else { self }
    }

    /// Component-wise product.
    pub fn scale(self, o: Self) -> Self {
        Self::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }

    /// Component-wise quotient.
    pub fn divide(self, o: Self) -> Self {
        Self::new(self.x / o.x, self.y / o.y, self.z / o.z)
    }
}

impl Add for Vec3 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f64> for Vec3 {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for Vec3 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

/// A ray: origin and unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
}

impl Ray {
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir: dir.normalized(),
        }
    }

    pub fn at(&self, t: f64) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// The nearest intersection of a ray with a shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f64,
    /// Outward unit (geometric) normal of the shape at the hit point.
    pub normal: Vec3,
    /// The unit shading normal (the geometric one except on meshes, where it is interpolated
    /// from the vertices' normals; on the same side as `normal`).
    pub shading: Vec3,
}

impl Hit {
    /// A hit on an analytic shape, whose shading normal is its geometric normal.
    pub fn exact(t: f64, normal: Vec3) -> Self {
        Self {
            t,
            normal,
            shading: normal,
        }
    }
}

/// The shapes a scene is made of.
#[derive(Debug, Clone)]
pub enum Shape {
    Sphere {
        centre: Vec3,
        radius: f64,
    },
    /// An axis-aligned ellipsoid with semi-axes `radii`.
    Ellipsoid {
        centre: Vec3,
        radii: Vec3,
    },
    /// A solid cylinder with both ends capped: base centre, unit axis, radius, height.
    Cylinder {
        base: Vec3,
        axis: Vec3,
        radius: f64,
        height: f64,
    },
    /// An infinite plane through `point` with unit normal `normal`.
    Plane {
        point: Vec3,
        normal: Vec3,
    },
    /// A triangle mesh with its bounding-volume hierarchy (the teapot).
    Mesh(std::sync::Arc<Mesh>),
}

/// The roots of a t² + 2 b t + c = 0 (a > 0), smaller first.
fn quadratic(a: f64, half_b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = half_b * half_b - a * c;
    if disc < 0.0 || a <= 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // Numerically stable pair of roots.
    let q = -(half_b + root.copysign(half_b));
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (q / a, c / q);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The first root in (t_min, t_max).
fn first_in(roots: (f64, f64), t_min: f64, t_max: f64) -> Option<f64> {
    [roots.0, roots.1]
        .into_iter()
        .find(|&t| t > t_min && t < t_max)
}

impl Shape {
    /// The nearest intersection with `ray` at a distance in (t_min, t_max).
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        match *self {
            Shape::Sphere { centre, radius } => {
                let oc = ray.origin - centre;
                let roots = quadratic(1.0, oc.dot(ray.dir), oc.dot(oc) - radius * radius)?;
                let t = first_in(roots, t_min, t_max)?;
                Some(Hit::exact(t, (ray.at(t) - centre) * (1.0 / radius)))
            }
            Shape::Ellipsoid { centre, radii } => {
                // Scale space so the ellipsoid becomes the unit sphere; t is unchanged.
                let o = (ray.origin - centre).divide(radii);
                let d = ray.dir.divide(radii);
                let roots = quadratic(d.dot(d), o.dot(d), o.dot(o) - 1.0)?;
                let t = first_in(roots, t_min, t_max)?;
                let p = ray.at(t) - centre;
                let normal = p.divide(radii.scale(radii)).normalized();
                Some(Hit::exact(t, normal))
            }
            Shape::Cylinder {
                base,
                axis,
                radius,
                height,
            } => cylinder(ray, base, axis, radius, height, t_min, t_max),
            Shape::Plane { point, normal } => {
                let denom = ray.dir.dot(normal);
                if denom.abs() < 1e-12 {
                    return None;
                }
                let t = (point - ray.origin).dot(normal) / denom;
                (t > t_min && t < t_max).then_some(Hit::exact(t, normal))
            }
            Shape::Mesh(ref mesh) => mesh.intersect(ray, t_min, t_max),
        }
    }

    /// Whether the shape meets `ray` anywhere in (t_min, t_max) (shadow rays).
    pub fn occludes(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        match self {
            Shape::Mesh(mesh) => mesh.occludes(ray, t_min, t_max),
            _ => self.intersect(ray, t_min, t_max).is_some(),
        }
    }
}

fn cylinder(
    ray: &Ray,
    base: Vec3,
    axis: Vec3,
    radius: f64,
    height: f64,
    t_min: f64,
    t_max: f64,
) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    let mut consider = |t: f64, normal: Vec3| {
        if t > t_min && t < t_max && best.is_none_or(|b| t < b.t) {
            best = Some(Hit::exact(t, normal));
        }
    };
    // The side: the components perpendicular to the axis.
    let oc = ray.origin - base;
    let d_perp = ray.dir - axis * ray.dir.dot(axis);
    let o_perp = oc - axis * oc.dot(axis);
    if let Some((t0, t1)) = quadratic(
        d_perp.dot(d_perp),
        o_perp.dot(d_perp),
        o_perp.dot(o_perp) - radius * radius,
    ) {
        for t in [t0, t1] {
            let h = (ray.at(t) - base).dot(axis);
            if (0.0..=height).contains(&h) {
                let p = ray.at(t) - base;
                consider(t, (p - axis * h) * (1.0 / radius));
            }
        }
    }
    // The two caps.
    let denom = ray.dir.dot(axis);
    if denom.abs() > 1e-12 {
        for (centre, normal) in [(base, -axis), (base + axis * height, axis)] {
            let t = (centre - ray.origin).dot(axis) / denom;
            let p = ray.at(t) - centre;
            if p.dot(p) <= radius * radius {
                consider(t, normal);
            }
        }
    }
    best
}

/// An orthonormal frame around a unit normal (z).
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    t: Vec3,
    b: Vec3,
    n: Vec3,
}

impl Frame {
    /// A frame whose z axis is the unit `n` (Duff et al.'s branchless basis).
    pub fn new(n: Vec3) -> Self {
        let sign = 1f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Self {
            t: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            b: Vec3::new(b, sign + n.y * n.y * a, -n.y),
            n,
        }
    }

    pub fn to_local(self, v: Vec3) -> [f64; 3] {
        [v.dot(self.t), v.dot(self.b), v.dot(self.n)]
    }

    pub fn to_world(self, v: [f64; 3]) -> Vec3 {
        self.t * v[0] + self.b * v[1] + self.n * v[2]
    }
}
