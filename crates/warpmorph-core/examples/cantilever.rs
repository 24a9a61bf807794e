//! The cantilever of README's theory table, released from its static sag with no damping:
//! writes its tip's height over 1.2 s against Euler–Bernoulli's first mode as a PNG plot and
//! prints the measured frequency and amplitude.
//!
//! cargo run --release -p warpmorph-core --example cantilever -- samples/physics/cantilever-swing.png

use image::{Rgb, RgbImage};
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::physics::{BodyMesh, Material, Pin, Sim, SimSettings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "cantilever-swing.png".into());
    // 200 x 20 px at 1000 px/m: 0.2 m x 2 cm x 1 cm, E = 20 MPa, ρ = 1100 kg/m³, ν = 0.3.
    let (e, rho, h, l) = (2e7, 1100.0, 0.02f64, 0.2f64);
    let fps = 180.0;
    let settings = SimSettings {
        material: Material {
            young: e,
            poisson: 0.3,
            density: rho,
            thickness: 0.01,
        },
        px_per_metre: 1000.0,
        gravity: Vec2::new(0.0, 9810.0),
        damping: 0.0,
        damping_stiffness: 0.0,
        // One step per sample, 1/180 s: the step the defaults take at 30 fps for this beam.
        fps,
        substeps: Some(1),
        ..SimSettings::default()
    };
    let bar = vec![vec![
        Point::new(0.0, 0.0),
        Point::new(200.0, 0.0),
        Point::new(200.0, 20.0),
        Point::new(0.0, 20.0),
    ]];
    let mesh = BodyMesh::from_polygons(&bar, 4.0, &[])?;
    let clamp = Pin::Rect {
        min: Point::new(-1.0, -1.0),
        max: Point::new(1e-9, 21.0),
    };
    let far = (Point::new(-1e6, -1e6), Point::new(1e6, 1e6));
    let mut sim = Sim::from_mesh(&mesh, vec![0; mesh.points.len()], &[clamp], settings, far)?;
    sim.settle()?;
    sim.set_gravity(Vec2::new(0.0, 0.0));
    let tip = |sim: &Sim| {
        let (mut sum, mut n) = (0.0, 0.0);
        for (p, r) in sim.positions().iter().zip(sim.rest()) {
            if r.x > 200.0 - 1e-9 {
                sum += p.y - r.y;
                n += 1.0;
            }
        }
        sum / n
    };
    let mut samples = vec![tip(&sim)];
    for _ in 0..(1.2 * fps) as usize {
        sim.step()?;
        samples.push(tip(&sim));
    }
    let dt = 1.0 / fps;
    let up: Vec<f64> = (1..samples.len())
        .filter(|&k| samples[k - 1] > 0.0 && samples[k] <= 0.0)
        .map(|k| (k as f64 - 1.0 + samples[k - 1] / (samples[k - 1] - samples[k])) * dt)
        .collect();
    let f1 =
        1.875f64.powi(2) / (2.0 * std::f64::consts::PI * l * l) * (e * h * h / (12.0 * rho)).sqrt();
    let periods = up.len().saturating_sub(1);
    let f = periods as f64 / (up[periods] - up[0]);
    let a0 = samples[0];
    let last = samples[samples.len() - (fps / f) as usize..]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    println!(
        "measured {f:.3} Hz over {periods} periods, Euler-Bernoulli {f1:.3} Hz ({:+.2} %); amplitude {a0:.4} px, after 1.2 s {last:.4} px",
        100.0 * (f / f1 - 1.0)
    );
    // The plot: the tip (blue) over Euler–Bernoulli's mode a0·cos(2π f1 t) (grey).
    let (w, ht) = (900u32, 300u32);
    let mut img = RgbImage::from_pixel(w, ht, Rgb([255, 255, 255]));
    let y_of = |v: f64| (ht as f64 / 2.0 - v / a0 * (ht as f64 * 0.42)).round() as i64;
    let x_of = |t: f64| (t / 1.2 * (w as f64 - 1.0)).round() as i64;
    for x in 0..w {
        img.put_pixel(x, ht / 2, Rgb([200, 200, 200]));
    }
    let mut line = |pts: &[(f64, f64)], c: Rgb<u8>, thick: i64| {
        for s in pts.windows(2) {
            let (x0, y0, x1, y1) = (x_of(s[0].0), y_of(s[0].1), x_of(s[1].0), y_of(s[1].1));
            let n = (x1 - x0).abs().max((y1 - y0).abs()).max(1);
            for i in 0..=n {
                let x = x0 + (x1 - x0) * i / n;
                let y = y0 + (y1 - y0) * i / n;
                for dy in -thick..=thick {
                    if x >= 0 && x < w as i64 && y + dy >= 0 && y + dy < ht as i64 {
                        img.put_pixel(x as u32, (y + dy) as u32, c);
                    }
                }
            }
        }
    };
    let theory: Vec<(f64, f64)> = (0..=2000)
        .map(|k| {
            let t = 1.2 * k as f64 / 2000.0;
            (t, a0 * (std::f64::consts::TAU * f1 * t).cos())
        })
        .collect();
    line(&theory, Rgb([150, 150, 150]), 2);
    let measured: Vec<(f64, f64)> = samples
        .iter()
        .enumerate()
        .map(|(k, v)| (k as f64 * dt, *v))
        .collect();
    line(&measured, Rgb([40, 90, 200]), 0);
    img.save(&out)?;
    println!("wrote {out}");
    Ok(())
}
