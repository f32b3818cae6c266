//! Triangle meshes with smooth shading normals, intersected through a small bounding-volume
//! hierarchy (binned surface-area heuristic, at most four triangles a leaf).

use crate::geometry::{Hit, Ray, Vec3};

/// Triangles per leaf at most.
const LEAF_SIZE: usize = 4;
/// Candidate split planes per axis when building.
const BINS: usize = 12;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Aabb {
    min: Vec3,
    max: Vec3,
}

impl Aabb {
    const EMPTY: Self = Self {
        min: Vec3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
        max: Vec3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    fn grow(&mut self, p: Vec3) {
        self.min = Vec3::new(
            self.min.x.min(p.x),
            self.min.y.min(p.y),
            self.min.z.min(p.z),
        );
        self.max = Vec3::new(
            self.max.x.max(p.x),
            self.max.y.max(p.y),
            self.max.z.max(p.z),
        );
    }

    fn join(mut self, o: &Self) -> Self {
        self.grow(o.min);
        self.grow(o.max);
        self
    }

    fn area(&self) -> f64 {
        let d = self.max - self.min;
        if d.x < 0.0 {
            return 0.0;
        }
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }

    /// The entry distance of the ray (with precomputed 1/dir) if it meets the box in (0, t_max).
    #[inline]
    fn enter(&self, origin: Vec3, inv: Vec3, t_max: f64) -> Option<f64> {
        let (x0, x1) = (
            (self.min.x - origin.x) * inv.x,
            (self.max.x - origin.x) * inv.x,
        );
        let (y0, y1) = (
            (self.min.y - origin.y) * inv.y,
            (self.max.y - origin.y) * inv.y,
        );
        let (z0, z1) = (
            (self.min.z - origin.z) * inv.z,
            (self.max.z - origin.z) * inv.z,
        );
        // f64::max/min ignore a NaN (0 × ∞ on a face): that slab then does not bound.
        let t0 = x0.min(x1).max(y0.min(y1)).max(z0.min(z1)).max(0.0);
        let t1 = x0.max(x1).min(y0.max(y1)).min(z0.max(z1)).min(t_max);
        (t0 <= t1).then_some(t0)
    }
}

fn axis(v: Vec3, a: usize) -> f64 {
    match a {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

/// A node of the flattened hierarchy: a leaf holds `count` > 0 triangles from `first`; an
/// interior node's children are the next node and node `first`.
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
}

/// A triangle mesh with per-vertex shading normals and its hierarchy.
#[derive(Debug, Clone)]
pub struct Mesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// Per triangle (in the hierarchy's order): a vertex and the two edges from it.
    edges: Vec<[Vec3; 3]>,
    nodes: Vec<Node>,
}

impl Mesh {
    /// A mesh from vertices (positions with unit shading normals) and triangles; degenerate
    /// (zero-area) triangles are dropped. Each triangle's winding is turned to agree with its
    /// shading normals, so its geometric normal points the way they do.
    pub fn new(positions: Vec<Vec3>, normals: Vec<Vec3>, triangles: &[[u32; 3]]) -> Self {
        let mut kept = Vec::with_capacity(triangles.len());
        for &[a, b, c] in triangles {
            let (pa, pb, pc) = (
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            );
            let g = (pb - pa).cross(pc - pa);
            if g.length() <= 1e-14 {
                continue;
            }
            let n = normals[a as usize] + normals[b as usize] + normals[c as usize];
            kept.push(if g.dot(n) >= 0.0 {
                [a, b, c]
            } else {
                [a, c, b]
            });
        }
        let mut mesh = Self {
            positions,
            normals,
            triangles: kept,
            edges: Vec::new(),
            nodes: Vec::new(),
        };
        mesh.build();
        mesh.edges = mesh
            .triangles
            .iter()
            .map(|t| {
                let p = t.map(|i| mesh.positions[i as usize]);
                [p[0], p[1] - p[0], p[2] - p[0]]
            })
            .collect();
        mesh
    }

    /// The number of triangles kept.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// The nearest hit's distance by testing every triangle (checks the hierarchy).
    #[cfg(test)]
    pub fn intersect_every_triangle(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        (0..self.triangles.len())
            .filter_map(|k| self.triangle_hit(k, ray, t_min, t_max))
            .map(|(t, _, _)| t)
            .min_by(f64::total_cmp)
    }

    fn bounds_of(&self, t: &[u32; 3]) -> Aabb {
        let mut b = Aabb::EMPTY;
        for &i in t {
            b.grow(self.positions[i as usize]);
        }
        b
    }

    fn centroid(&self, t: &[u32; 3]) -> Vec3 {
        (self.positions[t[0] as usize]
            + self.positions[t[1] as usize]
            + self.positions[t[2] as usize])
            * (1.0 / 3.0)
    }

    fn build(&mut self) {
        let n = self.triangles.len();
        self.nodes.clear();
        self.nodes.reserve(2 * n / LEAF_SIZE + 1);
        if n > 0 {
            self.build_range(0, n);
        }
    }

    /// Builds the subtree of triangles[start..end] and returns its node index.
    fn build_range(&mut self, start: usize, end: usize) -> usize {
        let mut bounds = Aabb::EMPTY;
        let mut cb = Aabb::EMPTY;
        for t in &self.triangles[start..end] {
            bounds = bounds.join(&self.bounds_of(t));
            cb.grow(self.centroid(t));
        }
        let index = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            first: start as u32,
            count: (end - start) as u32,
        });
        if end - start <= LEAF_SIZE {
            return index;
        }
        // Binned SAH over the centroid bounds' longest axis.
        let extent = cb.max - cb.min;
        let a = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let (lo, span) = (axis(cb.min, a), axis(extent, a));
        let mid = if span > 0.0 {
            let bin_of = |c: f64| (((c - lo) / span * BINS as f64) as usize).min(BINS - 1);
            let mut boxes = [Aabb::EMPTY; BINS];
            let mut counts = [0usize; BINS];
            for t in &self.triangles[start..end] {
                let k = bin_of(axis(self.centroid(t), a));
                boxes[k] = boxes[k].join(&self.bounds_of(t));
                counts[k] += 1;
            }
            let mut best = (f64::INFINITY, 0);
            for split in 1..BINS {
                let (mut l, mut r) = (Aabb::EMPTY, Aabb::EMPTY);
                let (mut nl, mut nr) = (0, 0);
                for k in 0..split {
                    l = l.join(&boxes[k]);
                    nl += counts[k];
                }
                for k in split..BINS {
                    r = r.join(&boxes[k]);
                    nr += counts[k];
                }
                let cost = l.area() * nl as f64 + r.area() * nr as f64;
                if nl > 0 && nr > 0 && cost < best.0 {
                    best = (cost, split);
                }
            }
            let split = best.1;
            let mut i = start;
            for j in start..end {
                if split > 0 && bin_of(axis(self.centroid(&self.triangles[j]), a)) < split {
                    self.triangles.swap(i, j);
                    i += 1;
                }
            }
            i
        } else {
            start
        };
        // All centroids in one bin (or coincident): split the range in half.
        let mid = if mid == start || mid == end {
            (start + end) / 2
        } else {
            mid
        };
        self.build_range(start, mid);
        let right = self.build_range(mid, end);
        let node = &mut self.nodes[index];
        node.first = right as u32;
        node.count = 0;
        index
    }

    /// The nearest hit in (t_min, t_max): the geometric normal (unit, the side the shading
    /// normals face) and the interpolated shading normal.
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        let mut best: Option<(f64, usize, f64, f64)> = None;
        self.traverse(ray, t_max, |k, limit| {
            let hit = self.triangle_hit(k, ray, t_min, limit)?;
            best = Some((hit.0, k, hit.1, hit.2));
            Some(hit.0)
        });
        let (t, k, u, v) = best?;
        let [a, b, c] = self.triangles[k];
        let [_, e1, e2] = self.edges[k];
        let normal = e1.cross(e2).normalized();
        let shading = (self.normals[a as usize] * (1.0 - u - v)
            + self.normals[b as usize] * u
            + self.normals[c as usize] * v)
            .normalized();
        Some(Hit { t, normal, shading })
    }

    /// Whether any triangle meets the ray in (t_min, t_max) (shadow rays: the first hit found
    /// ends the search).
    pub fn occludes(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        let mut found = false;
        self.traverse(ray, t_max, |k, _| {
            if self.triangle_hit(k, ray, t_min, t_max).is_some() {
                found = true;
                Some(t_min) // shrinks the search to nothing
            } else {
                None
            }
        });
        found
    }

    /// Visits the leaves' triangles whose boxes the ray meets before the current limit, near
    /// boxes first; `visit(k, limit)` returns a new, smaller limit when it found a hit.
    fn traverse(&self, ray: &Ray, t_max: f64, mut visit: impl FnMut(usize, f64) -> Option<f64>) {
        if self.nodes.is_empty() {
            return;
        }
        let d = ray.dir;
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let o = ray.origin;
        let mut limit = t_max;
        if self.nodes[0].bounds.enter(o, inv, limit).is_none() {
            return;
        }
        let mut stack = [(0u32, 0f64); 64];
        stack[0] = (0, 0.0);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, entry) = stack[top];
            if entry > limit {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                let first = node.first as usize;
                for k in first..first + node.count as usize {
                    if let Some(t) = visit(k, limit) {
                        limit = t;
                    }
                }
                continue;
            }
            let (a, b) = (index + 1, node.first);
            let ta = self.nodes[a as usize].bounds.enter(o, inv, limit);
            let tb = self.nodes[b as usize].bounds.enter(o, inv, limit);
            // Push the far child below the near one.
            let mut push = |n: u32, t: f64| {
                if top < stack.len() {
                    stack[top] = (n, t);
                    top += 1;
                }
            };
            match (ta, tb) {
                (Some(x), Some(y)) if x <= y => {
                    push(b, y);
                    push(a, x);
                }
                (Some(x), Some(y)) => {
                    push(a, x);
                    push(b, y);
                }
                (Some(x), None) => push(a, x),
                (None, Some(y)) => push(b, y),
                (None, None) => {}
            }
        }
    }

    /// Möller–Trumbore: (t, u, v) of the ray against triangle `k` in (t_min, t_max).
    fn triangle_hit(&self, k: usize, ray: &Ray, t_min: f64, t_max: f64) -> Option<(f64, f64, f64)> {
        let [pa, e1, e2] = self.edges[k];
        let p = ray.dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-18 {
            return None;
        }
        let inv = 1.0 / det;
        let s = ray.origin - pa;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = ray.dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) * inv;
        (t > t_min && t < t_max).then_some((t, u, v))
    }
}
