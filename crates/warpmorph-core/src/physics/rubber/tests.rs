//! Tests of [`super`].

use super::*;

#[test]
fn anderson_solves_a_linear_fixed_point_in_a_few_steps() {
    // G(x) = M x + b with M contracting slowly (plain iteration: ~200 steps to 1e-9).
    let m = [
        [0.9, 0.05, 0.0, 0.02],
        [-0.05, 0.9, 0.01, 0.0],
        [0.0, 0.03, 0.85, 0.05],
        [0.01, 0.0, -0.05, 0.88],
    ];
    let b = [1.0, -2.0, 0.5, 3.0];
    let g = |x: &[f64]| -> Vec<f64> {
        (0..4)
            .map(|i| (0..4).map(|j| m[i][j] * x[j]).sum::<f64>() + b[i])
            .collect()
    };
    let mut x = vec![0.0; 4];
    let mut aa = Anderson::new(ANDERSON_DEPTH);
    let mut steps = 0;
    while steps < 50 {
        let gx = g(&x);
        let r: f64 = gx.iter().zip(&x).map(|(p, q)| (p - q).abs()).sum();
        if r < 1e-9 {
            break;
        }
        x = aa.step(&x, &gx).unwrap_or(gx);
        steps += 1;
    }
    assert!(steps <= 8, "{steps} steps");
}

fn sheet(handles: &[Point]) -> (BodyMesh, Vec<u32>) {
    let sq = vec![
        Point::new(0.0, 0.0),
        Point::new(100.0, 0.0),
        Point::new(100.0, 60.0),
        Point::new(0.0, 60.0),
    ];
    let m = BodyMesh::from_polygons(&[sq], 6.0, handles).unwrap();
    let h = m.chosen.clone();
    (m, h)
}

#[test]
fn a_rigid_motion_of_the_handles_moves_every_vertex_rigidly() {
    let hs = [
        Point::new(10.0, 10.0),
        Point::new(90.0, 20.0),
        Point::new(50.0, 50.0),
    ];
    let (m, h) = sheet(&hs);
    let r = Rubber::new(&m, &h, RubberSettings::default()).unwrap();
    let (s, c) = 0.6f64.sin_cos();
    let motion = |p: Point| Point::new(c * p.x - s * p.y + 30.0, s * p.x + c * p.y - 12.5);
    let pose = r.solve(&hs.map(motion));
    for (p, q) in m.points.iter().zip(&pose.points) {
        assert!(motion(*p).distance(*q) < 1e-6, "{p:?} -> {q:?}");
    }
}

#[test]
fn handles_at_rest_leave_the_sheet_at_rest_and_stretching_is_resisted() {
    let hs = [Point::new(5.0, 30.0), Point::new(95.0, 30.0)];
    let (m, h) = sheet(&hs);
    let r = Rubber::new(&m, &h, RubberSettings::default()).unwrap();
    let pose = r.solve(&hs);
    for (p, q) in m.points.iter().zip(&pose.points) {
        assert!(p.distance(*q) < 1e-9);
    }
    // Pull one handle up: the vertices near it follow, those near the other stay.
    let pose = r.solve(&[hs[0], Point::new(95.0, 10.0)]);
    assert!(pose.iterations > 1 && pose.energy > 0.0);
    let near = |p: Point| m.points.iter().position(|q| q.distance(p) < 4.0).unwrap();
    let (a, b) = (near(Point::new(90.0, 30.0)), near(Point::new(10.0, 30.0)));
    assert!(pose.points[a].y < 15.0 && (pose.points[b].y - m.points[b].y).abs() < 3.0);
    // Energy never rises from iteration to iteration.
    let mut last = f64::INFINITY;
    for k in 1..8 {
        let r = Rubber::new(
            &m,
            &h,
            RubberSettings {
                iterations: k,
                tolerance: 0.0,
                ..Default::default()
            },
        )
        .unwrap();
        let e = r.solve(&[hs[0], Point::new(95.0, 10.0)]).energy;
        assert!(e <= last + 1e-9, "iteration {k}: {e} > {last}");
        last = e;
    }
}

#[test]
fn gravity_sags_a_sheet_more_when_it_is_softer() {
    let hs = [Point::new(2.0, 2.0), Point::new(2.0, 58.0)];
    let (m, h) = sheet(&hs);
    let tip = m
        .points
        .iter()
        .position(|p| p.x == 100.0 && p.y == 0.0)
        .unwrap();
    let sag = |stiffness: f64| {
        let r = Rubber::new(
            &m,
            &h,
            RubberSettings {
                gravity: Vec2::new(0.0, 1.0),
                stiffness,
                spring: 0.0,
                ..Default::default()
            },
        )
        .unwrap();
        r.solve(&hs).points[tip].y
    };
    let (soft, hard) = (sag(5.0), sag(50.0));
    assert!(soft > hard && hard > 0.0, "{soft} {hard}");
    assert!(matches!(
        Rubber::new(&m, &[], RubberSettings::default()),
        Err(RubberError::NoHandles)
    ));
}
