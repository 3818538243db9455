//! Geometry of an arena in parry2d: walls and obstacles in one Compound (its BVH is the
//! acceleration structure) for contacts, and the obstacles alone in another for ray
//! casts and floor spots: the walls are low (they stop the robot, not light or infrared).

use nalgebra::{Isometry2, Point2, Vector2};
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Compound, ConvexPolygon, Cuboid, SharedShape};

/// Wall thickness outside the arena rectangle; only its inner face matters.
const WALL_M: f64 = 1.0;

pub struct World {
    pub width: f64,
    pub height: f64,
    solid: Compound,
    obstacles: Option<Compound>,
}

fn p32(x: f64, y: f64) -> Point2<f32> {
    Point2::new(x as f32, y as f32)
}

/// A convex polygon (vertices in either orientation) as a parry shape.
pub fn convex_shape(vertices: &[[f64; 2]]) -> Option<SharedShape> {
    let mut pts: Vec<Point2<f32>> = vertices.iter().map(|v| p32(v[0], v[1])).collect();
    if signed_area(vertices) < 0.0 {
        pts.reverse();
    }
    ConvexPolygon::from_convex_polyline(pts).map(SharedShape::new)
}

/// The signed area (positive for counter-clockwise vertices).
pub fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n).map(|i| v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1]).sum::<f64>() / 2.0
}

/// Whether a polygon is strictly convex (every turn the same way, no zero-length edge).
pub fn is_convex(v: &[[f64; 2]]) -> bool {
    let n = v.len();
    if n < 3 {
        return false;
    }
    let mut sign = 0.0f64;
    // Every turn the same way is not enough: a star (a pentagram) turns one way at
    // every vertex and winds twice. A simple convex polygon turns by 2 pi in all.
    let mut turning = 0.0f64;
    for i in 0..n {
        let (a, b, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
        let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = u[0] * w[1] - u[1] * w[0];
        if cross.is_nan() || cross.abs() < 1e-12 {
            return false; // collinear, a repeated vertex, or not a number
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
        turning += cross.atan2(u[0] * w[0] + u[1] * w[1]);
    }
    (turning.abs() - std::f64::consts::TAU).abs() < 1e-6
}

impl World {
    /// `obstacles` are convex polygons, already validated.
    pub fn new(width: f64, height: f64, obstacles: &[Vec<[f64; 2]>]) -> World {
        let (w, h, t) = (width, height, WALL_M);
        let wall = |cx: f64, cy: f64, hx: f64, hy: f64| {
            (
                Isometry2::translation(cx as f32, cy as f32),
                SharedShape::new(Cuboid::new(Vector2::new(hx as f32, hy as f32))),
            )
        };
        let mut solid = vec![
            wall(-t / 2.0, h / 2.0, t / 2.0, h / 2.0 + t),
            wall(w + t / 2.0, h / 2.0, t / 2.0, h / 2.0 + t),
            wall(w / 2.0, -t / 2.0, w / 2.0 + t, t / 2.0),
            wall(w / 2.0, h + t / 2.0, w / 2.0 + t, t / 2.0),
        ];
        let obs: Vec<(Isometry2<f32>, SharedShape)> =
            obstacles.iter().filter_map(|v| convex_shape(v).map(|s| (Isometry2::identity(), s))).collect();
        solid.extend(obs.iter().cloned());
        World {
            width,
            height,
            solid: Compound::new(solid),
            obstacles: if obs.is_empty() { None } else { Some(Compound::new(obs)) },
        }
    }

    pub fn inside_walls(&self, x: f64, y: f64) -> bool {
        x > 0.0 && x < self.width && y > 0.0 && y < self.height
    }

    pub fn in_obstacle(&self, x: f64, y: f64) -> bool {
        self.obstacles.as_ref().is_some_and(|o| o.contains_local_point(&p32(x, y)))
    }

    /// Whether an obstacle (not a wall) stands between two points.
    pub fn occluded(&self, from: [f64; 2], to: [f64; 2]) -> bool {
        let Some(o) = &self.obstacles else {
            return false;
        };
        let d = Vector2::new((to[0] - from[0]) as f32, (to[1] - from[1]) as f32);
        let len = d.norm();
        if len <= 0.0 {
            return false;
        }
        let ray = Ray::new(p32(from[0], from[1]), d / len);
        o.intersects_local_ray(&ray, len)
    }

    /// The distance from `from` along the unit direction `dir` to the nearest wall
    /// or obstacle, or `max` where none is nearer.
    pub fn ray_distance(&self, from: [f64; 2], dir: (f64, f64), max: f64) -> f64 {
        let ray = Ray::new(p32(from[0], from[1]), Vector2::new(dir.0 as f32, dir.1 as f32));
        self.solid.cast_local_ray(&ray, max as f32, true).map_or(max, |t| (t as f64).min(max))
    }

    /// Whether a shape at `pos` overlaps a wall or an obstacle.
    pub fn collides(&self, pos: &Isometry2<f32>, shape: &Cuboid) -> bool {
        parry2d::query::intersection_test(pos, shape, &Isometry2::identity(), &self.solid).unwrap_or(true)
    }

    /// Whether a shape at `pos` is within `reach` of a wall or an obstacle.
    pub fn within(&self, pos: &Isometry2<f32>, shape: &dyn parry2d::shape::Shape, reach: f64) -> bool {
        parry2d::query::distance(pos, shape, &Isometry2::identity(), &self.solid).is_ok_and(|d| d <= reach as f32)
    }

    /// The point of the shape closest to a wall or obstacle within `reach`, if any.
    pub fn contact_point(&self, pos: &Isometry2<f32>, shape: &Cuboid, reach: f64) -> Option<[f64; 2]> {
        let c = parry2d::query::contact(pos, shape, &Isometry2::identity(), &self.solid, reach as f32).ok()??;
        Some([c.point1.x as f64, c.point1.y as f64])
    }
}
