//! Terrain queries: flat, incline, boxes (faces, edges, corners, inside, floor junction), the
//! grid acceleration against brute force, rough-field generation, heightfields and errors.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rcf_sim::terrain::{Aabb, BoxField, Heightfield, RoughConfig, SurfaceQuery, Terrain, TerrainError};

const TOL: f64 = 1e-12;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn assert_vec(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64, what: &str) {
    assert!((a - b).norm() <= tol, "{what}: {a:?} != {b:?} (|diff| = {:e})", (a - b).norm());
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} != {b} (diff {:e})", (a - b).abs());
}

/// Invariants every answer satisfies.
fn check_consistent(p: &Vector3<f64>, q: &SurfaceQuery) {
    assert!(q.distance.is_finite(), "distance {q:?} for {p:?}");
    assert!(q.normal.iter().all(|c| c.is_finite()) && q.point.iter().all(|c| c.is_finite()), "{q:?} for {p:?}");
    assert_close(q.normal.norm(), 1.0, 1e-12, "unit normal");
    assert_vec(&q.point, &(p - q.distance * q.normal), 1e-9 * (1.0 + p.norm()), "point = p - d n");
}

/// One box [0, 1] × [0, 1] × [0, 0.1] on the floor z = 0.
fn one_box() -> Terrain {
    Terrain::boxes(0.0, vec![Aabb::on_floor(0.0, 1.0, 0.0, 1.0, 0.0, 0.1)]).unwrap()
}

fn field(t: &Terrain) -> &BoxField {
    match t {
        Terrain::Boxes(f) => f,
        _ => panic!("not a box field"),
    }
}

// --- Flat and incline ---------------------------------------------------------------------

#[test]
fn flat_default_and_height() {
    let t = Terrain::default();
    assert_eq!(t, Terrain::Flat { height: 0.0 });
    let q = t.query(&v(1.0, -2.0, 0.3));
    assert_eq!(q.distance, 0.3);
    assert_eq!(q.normal, Vector3::z());
    assert_eq!(q.point, v(1.0, -2.0, 0.0));
    let t = Terrain::Flat { height: -0.25 };
    assert_close(t.query(&v(0.0, 0.0, -0.3)).distance, -0.05, TOL, "below a lowered plane");
    assert_eq!(t.height_at(5.0, 5.0), -0.25);
}

#[test]
fn incline_pitch_distance_and_normal() {
    let a = 0.2_f64;
    let t = Terrain::incline(0.0, a, 0.1).unwrap();
    let n = v(a.sin(), 0.0, a.cos());
    // Positive pitch descends along +x.
    assert_close(t.height_at(1.0, 0.0), 0.1 - a.tan(), TOL, "height_at");
    for p in [v(1.0, 0.3, 0.5), v(-2.0, 1.0, -0.4), v(0.0, 0.0, 0.1)] {
        let q = t.query(&p);
        check_consistent(&p, &q);
        assert_vec(&q.normal, &n, TOL, "normal");
        assert_close(q.distance, n.dot(&(p - v(0.0, 0.0, 0.1))), TOL, "distance");
        assert_close(t.height_at(q.point.x, q.point.y), q.point.z, 1e-12, "point on plane");
    }
    // Point straight above the surface: distance = vertical gap · cos(a).
    let p = v(0.7, 0.0, t.height_at(0.7, 0.0) + 0.05);
    assert_close(t.query(&p).distance, 0.05 * a.cos(), TOL, "vertical gap");
}

#[test]
fn incline_roll_and_combined() {
    let t = Terrain::incline(0.3, 0.0, 0.0).unwrap();
    // Positive roll rises along +y.
    assert_close(t.height_at(0.0, 1.0), 0.3_f64.tan(), TOL, "roll rises along y");
    let t = Terrain::incline(-0.15, 0.25, 0.2).unwrap();
    let Terrain::Incline(inc) = &t else { panic!() };
    let n = inc.normal();
    assert_close(n.norm(), 1.0, TOL, "unit");
    let (x, y, e) = (0.4, -0.3, 1e-6);
    let gx = (t.height_at(x + e, y) - t.height_at(x - e, y)) / (2.0 * e);
    let gy = (t.height_at(x, y + e) - t.height_at(x, y - e)) / (2.0 * e);
    assert_vec(&n, &v(-gx, -gy, 1.0).normalize(), 1e-8, "normal from slope");
    let p = v(x, y, t.height_at(x, y));
    assert_close(t.query(&p).distance, 0.0, 1e-12, "on surface");
    let from_n = rcf_sim::terrain::Incline::from_normal(3.0 * n, 0.2).unwrap();
    assert_vec(&from_n.normal(), &n, TOL, "from_normal normalises");
}

// --- One box: faces, edges, corners -------------------------------------------------------

#[test]
fn box_side_face_gives_horizontal_normal() {
    let t = one_box();
    for (p, n) in [
        (v(1.03, 0.5, 0.05), v(1.0, 0.0, 0.0)),
        (v(-0.02, 0.4, 0.07), v(-1.0, 0.0, 0.0)),
        (v(0.3, 1.04, 0.06), v(0.0, 1.0, 0.0)),
        (v(0.6, -0.01, 0.03), v(0.0, -1.0, 0.0)),
    ] {
        let q = t.query(&p);
        check_consistent(&p, &q);
        assert_vec(&q.normal, &n, TOL, "side normal");
        let gap = (p - q.point).norm();
        assert_close(q.distance, gap, TOL, "side distance");
    }
    let q = t.query(&v(1.03, 0.5, 0.05));
    assert_close(q.distance, 0.03, TOL, "side distance");
    assert_vec(&q.point, &v(1.0, 0.5, 0.05), TOL, "side point");
}

#[test]
fn box_top_gives_vertical_normal() {
    let t = one_box();
    let q = t.query(&v(0.5, 0.5, 0.13));
    assert_close(q.distance, 0.03, TOL, "top distance");
    assert_vec(&q.normal, &Vector3::z(), TOL, "top normal");
    assert_vec(&q.point, &v(0.5, 0.5, 0.1), TOL, "top point");
    assert_eq!(t.height_at(0.5, 0.5), 0.1);
    assert_eq!(t.height_at(1.5, 0.5), 0.0);
    assert_eq!(t.height_at(1.0, 1.0), 0.1, "closed footprint");
}

#[test]
fn box_top_edge_blends_normal_with_exact_distance() {
    let t = one_box();
    let a = 0.02;
    // On the edge diagonal: 45°.
    let q = t.query(&v(1.0 + a, 0.5, 0.1 + a));
    assert_close(q.distance, a * 2f64.sqrt(), TOL, "edge distance");
    assert_vec(&q.normal, &v(1.0, 0.0, 1.0).normalize(), TOL, "edge normal 45°");
    assert_vec(&q.point, &v(1.0, 0.5, 0.1), TOL, "edge point");
    // Off the diagonal: still the exact Euclidean distance to the edge.
    let p = v(0.5, -0.03, 0.14);
    let q = t.query(&p);
    let d = (0.03f64.powi(2) + 0.04f64.powi(2)).sqrt();
    assert_close(q.distance, d, TOL, "edge distance (3-4-5)");
    assert_vec(&q.normal, &v(0.0, -0.03, 0.04).normalize(), TOL, "edge normal");
    // Continuity across the edge region boundary: just above the face the normal is vertical.
    let q = t.query(&v(0.999999, 0.5, 0.15));
    assert_vec(&q.normal, &Vector3::z(), TOL, "top near edge");
}

#[test]
fn box_corners() {
    let t = one_box();
    let a = 0.01;
    for (p, c) in [
        (v(1.0 + a, 1.0 + a, 0.1 + a), v(1.0, 1.0, 0.1)),
        (v(-a, -a, 0.1 + a), v(0.0, 0.0, 0.1)),
        (v(-a, 1.0 + a, 0.1 + a), v(0.0, 1.0, 0.1)),
    ] {
        let q = t.query(&p);
        check_consistent(&p, &q);
        assert_close(q.distance, a * 3f64.sqrt(), TOL, "corner distance");
        assert_vec(&q.point, &c, TOL, "corner point");
        assert_vec(&q.normal, &(p - c).normalize(), TOL, "corner normal");
    }
    // A vertical edge at mid height.
    let q = t.query(&v(1.03, 1.04, 0.08));
    assert_close(q.distance, 0.05, TOL, "vertical edge");
    assert_vec(&q.normal, &v(0.6, 0.8, 0.0), TOL, "vertical edge normal");
}

#[test]
fn inside_box_nearest_face() {
    let t = one_box();
    for (p, d, n) in [
        (v(0.98, 0.5, 0.05), 0.02, v(1.0, 0.0, 0.0)),
        (v(0.5, 0.5, 0.09), 0.01, Vector3::z()),
        (v(0.3, 0.015, 0.04), 0.015, v(0.0, -1.0, 0.0)),
        (v(0.004, 0.6, 0.05), 0.004, v(-1.0, 0.0, 0.0)),
    ] {
        let q = t.query(&p);
        check_consistent(&p, &q);
        assert_close(q.distance, -d, TOL, "inside depth");
        assert_vec(&q.normal, &n, TOL, "inside normal");
    }
    // On the surface: distance 0, face normal.
    let q = t.query(&v(0.5, 0.5, 0.1));
    assert_eq!(q.distance, 0.0);
    assert_vec(&q.normal, &Vector3::z(), 0.0, "on top");
    let q = t.query(&v(1.0, 0.5, 0.05));
    assert_eq!(q.distance, 0.0);
    assert_vec(&q.normal, &v(1.0, 0.0, 0.0), 0.0, "on side");
}

#[test]
fn junction_of_box_and_floor() {
    let t = one_box();
    // Inside the box just above the floor, near the side face: the buried bottom face is never
    // the answer; the side face is.
    let q = t.query(&v(0.99, 0.5, 0.003));
    assert_close(q.distance, -0.01, TOL, "inside near foot");
    assert_vec(&q.normal, &v(1.0, 0.0, 0.0), TOL, "inside near foot: side normal");
    // Outside, at the foot of the side face: the nearer of floor and face.
    let q = t.query(&v(1.01, 0.5, 0.02));
    assert_close(q.distance, 0.01, TOL, "foot, face nearer");
    assert_vec(&q.normal, &v(1.0, 0.0, 0.0), TOL, "foot, face nearer");
    let q = t.query(&v(1.05, 0.5, 0.02));
    assert_close(q.distance, 0.02, TOL, "foot, floor nearer");
    assert_vec(&q.normal, &Vector3::z(), TOL, "foot, floor nearer");
    // Below the floor next to the box: the floor.
    let q = t.query(&v(1.05, 0.5, -0.01));
    assert_close(q.distance, -0.01, TOL, "below floor");
    assert_vec(&q.normal, &Vector3::z(), TOL, "below floor");
    // Below the floor under the box's foot: the nearest free point is the concave edge.
    let p = v(0.995, 0.5, -0.003);
    let q = t.query(&p);
    let d = (0.005f64.powi(2) + 0.003f64.powi(2)).sqrt();
    assert_close(q.distance, -d, TOL, "under the foot");
    assert_vec(&q.point, &v(1.0, 0.5, 0.0), TOL, "under the foot: edge point");
    assert_vec(&q.normal, &v(0.005, 0.0, 0.003).normalize(), TOL, "under the foot: normal");
    // Exactly on the floor next to the box.
    let q = t.query(&v(1.2, 0.5, 0.0));
    assert_eq!(q.distance, 0.0);
    assert_eq!(q.normal, Vector3::z());
}

#[test]
fn floor_next_to_box() {
    let t = one_box();
    let q = t.query(&v(1.5, 0.5, 0.04));
    assert_close(q.distance, 0.04, TOL, "floor");
    assert_vec(&q.normal, &Vector3::z(), 0.0, "floor normal");
    assert_vec(&q.point, &v(1.5, 0.5, 0.0), 0.0, "floor point");
    // Far above: the box top beats the floor.
    let q = t.query(&v(0.5, 0.5, 0.5));
    assert_close(q.distance, 0.4, TOL, "far above the box");
}

#[test]
fn touching_and_overlapping_boxes_have_no_internal_faces() {
    // Two boxes sharing the face x = 0.3 (one corner computed with rounding error).
    let a = Aabb::on_floor(0.0, 0.3, 0.0, 1.0, 0.0, 0.1);
    let b = Aabb::on_floor(0.1 + 0.2, 0.7, 0.0, 1.0, 0.0, 0.1);
    let t = Terrain::boxes(0.0, vec![a, b]).unwrap();
    for p in [v(0.295, 0.5, 0.08), v(0.305, 0.5, 0.08), v(0.3, 0.5, 0.08)] {
        let q = t.query(&p);
        assert_close(q.distance, -0.02, TOL, "seam: top, not the shared face");
        assert_vec(&q.normal, &Vector3::z(), TOL, "seam normal");
    }
    // A step inside a step: low box [0, 1]² × [0, 0.05], high box [0.5, 1] × [0, 1] × [0, 0.1].
    let low = Aabb::on_floor(0.0, 1.0, 0.0, 1.0, 0.0, 0.05);
    let high = Aabb::on_floor(0.5, 1.0, 0.0, 1.0, 0.0, 0.1);
    let t = Terrain::boxes(0.0, vec![low, high]).unwrap();
    // Inside the high box, beside its hidden lower part: the concave edge (0.5, y, 0.05).
    let p = v(0.505, 0.5, 0.04);
    let q = t.query(&p);
    let d = (0.005f64.powi(2) + 0.01f64.powi(2)).sqrt();
    assert_close(q.distance, -d, TOL, "step in step");
    assert_vec(&q.point, &v(0.5, 0.5, 0.05), TOL, "step in step point");
    // Above the low top next to the high face.
    let q = t.query(&v(0.485, 0.5, 0.07));
    assert_close(q.distance, 0.015, TOL, "low top vs high face");
    assert_vec(&q.normal, &v(-1.0, 0.0, 0.0), TOL, "high face normal");
    assert_eq!(t.height_at(0.75, 0.5), 0.1);
    assert_eq!(t.height_at(0.25, 0.5), 0.05);
}

#[test]
fn floating_box_is_solid_from_below() {
    let t = Terrain::boxes(0.0, vec![Aabb::new(v(0.0, 0.0, 0.3), v(1.0, 1.0, 0.4))]).unwrap();
    let q = t.query(&v(0.5, 0.5, 0.27));
    assert_close(q.distance, 0.03, TOL, "under a floating box");
    assert_vec(&q.normal, &(-Vector3::z()), TOL, "downward normal");
    let q = t.query(&v(0.5, 0.5, 0.1));
    assert_close(q.distance, 0.1, TOL, "floor below a floating box");
}

// --- Grid acceleration vs brute force -----------------------------------------------------

/// Independent membership test of the union.
fn in_solid(f: &BoxField, p: &Vector3<f64>) -> bool {
    p.z <= f.base() || f.boxes().iter().any(|b| (0..3).all(|k| p[k] >= b.min[k] && p[k] <= b.max[k]))
}

/// Independent outside distance: min over floor and boxes of the clamp distance.
fn outside_distance(f: &BoxField, p: &Vector3<f64>) -> f64 {
    f.boxes().iter().map(|b| (p - b.closest_point(p)).norm()).fold(p.z - f.base(), f64::min)
}

fn dense_field(seed: u64) -> (Terrain, RoughConfig) {
    let cfg = RoughConfig { coverage: 0.9, ..RoughConfig::default() };
    (Terrain::rough(seed, &cfg).unwrap(), cfg)
}

/// Random points within ~0.1 m of the surface of a rough field, biased to edges and corners.
fn near_surface_points(f: &BoxField, cfg: &RoughConfig, n: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pts = Vec::with_capacity(n);
    while pts.len() < n {
        let p = match rng.gen_range(0..3) {
            // Anywhere over the field, around obstacle heights.
            0 => v(
                rng.gen_range(cfg.x_min - 0.2..cfg.x_max + 0.2),
                rng.gen_range(cfg.y_min - 0.2..cfg.y_max + 0.2),
                rng.gen_range(-0.08..0.2),
            ),
            // Near a corner or edge of a random box.
            _ => {
                let b = f.boxes()[rng.gen_range(0..f.boxes().len())];
                let mut c = Vector3::zeros();
                for k in 0..3 {
                    c[k] = match rng.gen_range(0..3) {
                        0 => b.min[k],
                        1 => b.max[k],
                        _ => rng.gen_range(b.min[k]..b.max[k]),
                    };
                }
                c + v(rng.gen_range(-0.06..0.06), rng.gen_range(-0.06..0.06), rng.gen_range(-0.06..0.06))
            }
        };
        pts.push(p);
    }
    pts
}

#[test]
fn grid_query_equals_brute_force_near_surfaces() {
    let (t, cfg) = dense_field(7);
    let f = field(&t);
    assert!(f.boxes().len() >= 250, "{} boxes", f.boxes().len());
    let pts = near_surface_points(f, &cfg, 4000, 99);
    let (mut inside, mut outside) = (0, 0);
    for p in &pts {
        let brute = f.query_exhaustive(p);
        if brute.distance.abs() >= 0.1 - 1e-9 {
            continue;
        }
        let fast = t.query(p);
        check_consistent(p, &fast);
        assert_close(fast.distance, brute.distance, 1e-12, &format!("distance at {p:?}"));
        assert_vec(&fast.normal, &brute.normal, 1e-9, &format!("normal at {p:?}"));
        assert_vec(&fast.point, &brute.point, 1e-9, &format!("point at {p:?}"));
        if brute.distance < 0.0 {
            inside += 1;
        } else {
            outside += 1;
        }
    }
    assert!(inside > 1000 && outside > 1000, "inside {inside}, outside {outside}");
}

#[test]
fn box_field_distance_is_exact() {
    // Outside: equals an independent min over boxes. Inside: no free point closer than the
    // reported depth (sampled), and the reported point borders free space.
    let (t, cfg) = dense_field(3);
    let f = field(&t);
    let pts = near_surface_points(f, &cfg, 1500, 5);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for p in &pts {
        let q = t.query(p);
        check_consistent(p, &q);
        if q.distance.abs() >= 0.1 {
            continue;
        }
        if !in_solid(f, p) {
            assert_close(q.distance, outside_distance(f, p), 1e-12, "outside distance");
            continue;
        }
        let depth = -q.distance;
        assert!(depth >= 0.0);
        // The closest surface point has free space just outside it.
        assert!(!in_solid(f, &(q.point + 1e-6 * q.normal)), "free space beyond {q:?} from {p:?}");
        // Lower bound: random points strictly within the depth are all solid.
        for _ in 0..20 {
            let dir = v(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
            if dir.norm() < 1e-3 {
                continue;
            }
            let s = depth * (1.0 - 1e-6) * rng.gen_range(0.5f64..1.0).cbrt();
            let x = p + s * dir.normalize();
            assert!(in_solid(f, &x), "free point {x:?} at {s} < depth {depth} from {p:?}");
        }
    }
}

#[test]
fn far_queries_are_sane() {
    let (t, _) = dense_field(1);
    let f = field(&t);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..500 {
        let p = v(rng.gen_range(-3.0..10.0), rng.gen_range(-4.0..4.0), rng.gen_range(-1.0..1.5));
        let q = t.query(&p);
        check_consistent(&p, &q);
        let brute = f.query_exhaustive(&p);
        if brute.distance.abs() < 0.1 - 1e-9 {
            assert_close(q.distance, brute.distance, 1e-12, "exact in range");
        } else {
            assert!(q.distance.abs() >= 0.1 - 1e-9, "{q:?} vs {brute:?}");
            assert_eq!(q.distance.signum(), brute.distance.signum());
        }
    }
}

#[test]
fn query_never_nan_for_finite_input() {
    let (rough, _) = dense_field(4);
    let terrains = [
        Terrain::default(),
        Terrain::incline(0.4, -0.3, 0.1).unwrap(),
        one_box(),
        rough,
        Terrain::boxes(0.0, vec![]).unwrap(),
        Terrain::heightfield(0.0, 0.0, 0.1, 3, 2, vec![0.0, 0.1, 0.0, 0.2, 0.0, -0.1]).unwrap(),
    ];
    let specials = [0.0, -0.0, 1e-300, -1e-300, 1e12, -1e12, 0.1, 1.0, 0.05];
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for t in &terrains {
        for &a in &specials {
            for &b in &specials {
                for &c in &specials {
                    let p = v(a, b, c);
                    check_consistent(&p, &t.query(&p));
                    assert!(!t.height_at(a, b).is_nan());
                }
            }
        }
        for _ in 0..300 {
            let p = v(rng.gen_range(-10.0..10.0), rng.gen_range(-10.0..10.0), rng.gen_range(-1.0..1.0));
            check_consistent(&p, &t.query(&p));
        }
        // Non-finite input must not panic.
        let _ = t.query(&v(f64::NAN, 0.0, 0.0));
        let _ = t.query(&v(f64::INFINITY, f64::NEG_INFINITY, f64::NAN));
        let _ = t.height_at(f64::NAN, f64::INFINITY);
    }
}

// --- Rough terrain ------------------------------------------------------------------------

#[test]
fn rough_is_deterministic_and_respects_bounds() {
    let cfg = RoughConfig::default();
    let a = Terrain::rough(42, &cfg).unwrap();
    let b = Terrain::rough(42, &cfg).unwrap();
    let c = Terrain::rough(43, &cfg).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    let f = field(&a);
    assert_eq!(f.boxes().len(), cfg.obstacle_count().unwrap());
    assert!(f.boxes().len() > 50);
    assert_eq!(f.base(), cfg.base);
    let (mut hmin, mut hmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for bx in f.boxes() {
        let h = bx.max.z - bx.min.z;
        assert!(h >= cfg.height_min - 1e-12 && h <= cfg.height_max + 1e-12, "height {h}");
        assert_eq!(bx.min.z, cfg.base, "stands on the floor");
        for (w, lo, hi) in [(bx.max.x - bx.min.x, bx.min.x, bx.max.x), (bx.max.y - bx.min.y, bx.min.y, bx.max.y)] {
            assert!(w >= cfg.width_min - 1e-12 && w <= cfg.width_max + 1e-12, "width {w}");
            let _ = (lo, hi);
        }
        assert!(bx.min.x >= cfg.x_min && bx.max.x <= cfg.x_max + 1e-12);
        assert!(bx.min.y >= cfg.y_min && bx.max.y <= cfg.y_max + 1e-12);
        hmin = hmin.min(h);
        hmax = hmax.max(h);
    }
    assert!(hmax - hmin > 0.05, "heights spread over the range: {hmin}..{hmax}");
    // Shifted floor and a fixed height.
    let cfg = RoughConfig { base: -0.2, height_min: 0.05, height_max: 0.05, ..RoughConfig::default() };
    let t = Terrain::rough(1, &cfg).unwrap();
    for bx in field(&t).boxes() {
        assert_eq!(bx.min.z, -0.2);
        assert_close(bx.max.z, -0.15, 1e-12, "fixed height");
    }
    assert_eq!(t.height_at(100.0, 0.0), -0.2);
    // No obstacles at all.
    let t = Terrain::rough(1, &RoughConfig { coverage: 0.0, ..RoughConfig::default() }).unwrap();
    assert!(field(&t).boxes().is_empty());
    assert_close(t.query(&v(1.0, 0.0, 0.3)).distance, 0.3, TOL, "empty rough field");
}

#[test]
fn rough_config_errors() {
    let d = RoughConfig::default();
    let cases: Vec<(RoughConfig, &str)> = vec![
        (RoughConfig { width_min: -0.1, ..d.clone() }, "width_min"),
        (RoughConfig { width_max: 0.01, ..d.clone() }, "width_max"),
        (RoughConfig { height_min: 0.2, ..d.clone() }, "height_max"),
        (RoughConfig { height_max: f64::NAN, ..d.clone() }, "height_max"),
        (RoughConfig { height_min: 0.0, ..d.clone() }, "height_min"),
        (RoughConfig { coverage: -1.0, ..d.clone() }, "coverage"),
        (RoughConfig { coverage: f64::INFINITY, ..d.clone() }, "coverage"),
        (RoughConfig { coverage: 1e6, ..d.clone() }, "coverage"),
        (RoughConfig { x_max: 0.6, ..d.clone() }, "x_max"),
        (RoughConfig { y_min: f64::NEG_INFINITY, ..d.clone() }, "y_min"),
        (RoughConfig { base: f64::NAN, ..d.clone() }, "base"),
    ];
    for (cfg, field) in cases {
        let err = Terrain::rough(0, &cfg).unwrap_err();
        assert_eq!(err.field(), field, "{err}");
        let msg = err.to_string();
        assert!(msg.contains("expected") && msg.contains("found"), "{msg}");
    }
}

// --- Heightfield --------------------------------------------------------------------------

fn plane(x: f64, y: f64) -> f64 {
    0.1 + 0.2 * x - 0.3 * y
}

#[test]
fn planar_heightfield_is_exact() {
    let (x0, y0, cell, nx, ny) = (-1.0, -0.5, 0.25, 11, 8);
    let mut heights = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            heights.push(plane(x0 + i as f64 * cell, y0 + j as f64 * cell));
        }
    }
    let t = Terrain::heightfield(x0, y0, cell, nx, ny, heights).unwrap();
    let n = v(-0.2, 0.3, 1.0).normalize();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..500 {
        let (x, y) = (rng.gen_range(-1.0..1.5), rng.gen_range(-0.5..1.25));
        let p = v(x, y, plane(x, y) + rng.gen_range(-0.2..0.2));
        let q = t.query(&p);
        check_consistent(&p, &q);
        assert_close(t.height_at(x, y), plane(x, y), 1e-12, "height");
        assert_close(q.distance, (p.z - plane(x, y)) * n.z, 1e-12, "distance");
        assert_close(q.distance, n.dot(&(p - v(0.0, 0.0, 0.1))), 1e-12, "plane distance");
        assert_vec(&q.normal, &n, 1e-12, "normal");
    }
    // Outside the grid: the edge height, flat in the clamped direction.
    assert_close(t.height_at(5.0, 0.0), plane(1.5, 0.0), 1e-12, "clamped x");
    assert_close(t.height_at(-7.0, -9.0), plane(-1.0, -0.5), 1e-12, "clamped corner");
    let q = t.query(&v(5.0, 0.0, 1.0));
    assert_vec(&q.normal, &v(0.0, 0.3, 1.0).normalize(), 1e-12, "clamped normal");
}

#[test]
fn bilinear_heightfield_interpolates() {
    // 2 × 2 samples: h = x·y on the unit square.
    let t = Terrain::heightfield(0.0, 0.0, 1.0, 2, 2, vec![0.0, 0.0, 0.0, 1.0]).unwrap();
    assert_close(t.height_at(0.5, 0.5), 0.25, TOL, "bilinear centre");
    assert_close(t.height_at(1.0, 1.0), 1.0, TOL, "corner");
    let q = t.query(&v(0.5, 0.5, 0.25));
    assert_close(q.distance, 0.0, TOL, "on surface");
    assert_vec(&q.normal, &v(-0.5, -0.5, 1.0).normalize(), TOL, "gradient");
    let Terrain::Heightfield(hf) = &t else { panic!() };
    assert_eq!((hf.nx(), hf.ny(), hf.cell()), (2, 2, 1.0));
}

#[test]
fn heightfield_errors() {
    let err = Heightfield::new(0.0, 0.0, 0.1, 3, 3, vec![0.0; 8]).unwrap_err();
    assert_eq!(err.field(), "heights.len()");
    assert!(err.to_string().contains("9") && err.to_string().contains("found 8"), "{err}");
    let cases = [
        (Heightfield::new(0.0, 0.0, 0.1, 1, 3, vec![0.0; 3]), "nx"),
        (Heightfield::new(0.0, 0.0, 0.1, 3, 1, vec![0.0; 3]), "ny"),
        (Heightfield::new(0.0, 0.0, 0.0, 2, 2, vec![0.0; 4]), "cell"),
        (Heightfield::new(0.0, 0.0, -1.0, 2, 2, vec![0.0; 4]), "cell"),
        (Heightfield::new(f64::NAN, 0.0, 0.1, 2, 2, vec![0.0; 4]), "x0"),
        (Heightfield::new(0.0, 0.0, 0.1, 2, 2, vec![0.0, 0.0, f64::INFINITY, 0.0]), "heights[2]"),
        (Heightfield::new(0.0, 0.0, 0.1, usize::MAX, 2, vec![]), "nx·ny"),
    ];
    for (r, field) in cases {
        assert_eq!(r.unwrap_err().field(), field);
    }
}

// --- Other errors -------------------------------------------------------------------------

#[test]
fn bad_parameters_give_errors() {
    let check = |r: Result<Terrain, TerrainError>, field: &str| {
        let err = r.unwrap_err();
        assert_eq!(err.field(), field, "{err}");
        assert!(err.to_string().contains("expected"), "{err}");
    };
    check(Terrain::incline(std::f64::consts::FRAC_PI_2, 0.0, 0.0), "roll");
    check(Terrain::incline(0.0, f64::NAN, 0.0), "pitch");
    check(Terrain::incline(0.0, 0.1, f64::INFINITY), "height");
    assert_eq!(rcf_sim::terrain::Incline::from_normal(v(1.0, 0.0, -0.1), 0.0).unwrap_err().field(), "normal");
    assert_eq!(rcf_sim::terrain::Incline::from_normal(Vector3::zeros(), 0.0).unwrap_err().field(), "normal");
    let ok = Aabb::on_floor(0.0, 1.0, 0.0, 1.0, 0.0, 0.1);
    check(Terrain::boxes(f64::NAN, vec![ok]), "base");
    check(Terrain::boxes(0.0, vec![ok, Aabb::on_floor(1.0, 0.5, 0.0, 1.0, 0.0, 0.1)]), "boxes[1].max.x");
    check(Terrain::boxes(0.0, vec![Aabb::on_floor(0.0, 1.0, 0.0, 1.0, 0.0, 0.0)]), "boxes[0].max.z");
    check(Terrain::boxes(0.0, vec![Aabb::new(v(0.0, f64::NAN, 0.0), v(1.0, 1.0, 1.0))]), "boxes[0].min.y");
    assert_eq!(BoxField::with_exact_range(0.0, vec![ok], 0.0).unwrap_err().field(), "exact_range");
    let msg = Terrain::boxes(0.0, vec![Aabb::on_floor(1.0, 0.5, 0.0, 1.0, 0.0, 0.1)]).unwrap_err().to_string();
    assert!(msg.contains("> min.x = 1") && msg.contains("found 0.5"), "{msg}");
}

// --- Timing (not run by default) ------------------------------------------------------------

/// `cargo test --release -p rcf-sim --test terrain -- --ignored --nocapture query_timing`
#[test]
#[ignore = "timing report, run by hand"]
fn query_timing() {
    let cfg = RoughConfig { coverage: 0.92, ..RoughConfig::default() };
    let t = Terrain::rough(1, &cfg).unwrap();
    let f = field(&t);
    let pts = near_surface_points(f, &cfg, 200_000, 1);
    for (name, sel) in [("all", 0usize), ("outside", 1), ("inside", 2)] {
        let subset: Vec<_> = pts
            .iter()
            .copied()
            .filter(|p| match sel {
                1 => !in_solid(f, p),
                2 => in_solid(f, p),
                _ => true,
            })
            .collect();
        let start = std::time::Instant::now();
        let mut acc = 0.0;
        for _ in 0..5 {
            for p in &subset {
                acc += std::hint::black_box(t.query(std::hint::black_box(p))).distance;
            }
        }
        let per = start.elapsed().as_secs_f64() / (5 * subset.len()) as f64;
        println!(
            "{} boxes, {name} ({} points): {:.0} ns/query (checksum {acc:.3})",
            f.boxes().len(),
            subset.len(),
            per * 1e9
        );
    }
    // Per-query latency distribution of the inside queries.
    let mut lat: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| in_solid(f, p))
        .map(|p| {
            let s = std::time::Instant::now();
            let q = std::hint::black_box(t.query(std::hint::black_box(p)));
            (s.elapsed().as_secs_f64() * 1e9, q.distance)
        })
        .collect();
    lat.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pct = |x: f64| lat[((lat.len() - 1) as f64 * x) as usize].0;
    let deep = lat.iter().filter(|l| l.1 <= -0.1).count();
    let slow_deep = lat[lat.len() * 99 / 100..].iter().filter(|l| l.1 <= -0.1).count();
    println!(
        "inside latency ns: p50 {:.0}, p90 {:.0}, p99 {:.0}, max {:.0}; {deep} of {} deeper than 0.1 m ({slow_deep} of the slowest 1 %)",
        pct(0.5),
        pct(0.9),
        pct(0.99),
        pct(1.0),
        lat.len()
    );
    let start = std::time::Instant::now();
    for p in pts.iter().take(5000) {
        std::hint::black_box(f.query_exhaustive(p));
    }
    println!("brute force: {:.0} ns/query", start.elapsed().as_secs_f64() / 5000.0 * 1e9);
}
