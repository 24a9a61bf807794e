//! The bodies deformers move as a whole: an object's pixels (alpha above 0) or filled outlines
//! meshed, as a rubber sheet held by handles or a simulated elastic body.

use super::*;
use crate::content::DeformKind;
use warpmorph_core::geom::Vec2;

impl Cx {
    /// The body of an object in its own coordinates (an image's pixels with alpha above 0, a
    /// shape's filled outlines), meshed at `size` (default: about `vertices` vertices) with
    /// `chosen` points as vertices; with the size used and the body's extent.
    pub(super) fn body_mesh(
        &self,
        object: usize,
        vertices: f64,
        size: Option<f64>,
        chosen: &[Point],
    ) -> Result<(warpmorph_core::physics::BodyMesh, f64, (f64, f64)), String> {
        use warpmorph_core::physics::BodyMesh;
        let (mesh, size, extent) = match &self.scene.objects[object].kind {
            Kind::Image { pixels, .. } => {
                let (w, h) = pixels.dimensions();
                let alpha: Option<Vec<u8>> = pixels
                    .pixels()
                    .any(|q| q[3] < 255)
                    .then(|| pixels.pixels().map(|q| q[3]).collect());
                let size = size.unwrap_or(((w as f64 * h as f64) / vertices).sqrt().max(1.0));
                let m = BodyMesh::from_image(w, h, alpha.as_deref(), size, chosen);
                (m, size, (w as f64, h as f64))
            }
            Kind::Shapes(shapes) => {
                let polys = warpmorph_vector::filled_polygons(shapes);
                let pts: Vec<Point> = polys.iter().flatten().copied().collect();
                let (x0, x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
                    (a.0.min(q.x), a.1.max(q.x))
                });
                let (y0, y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
                    (a.0.min(q.y), a.1.max(q.y))
                });
                let (w, h) = ((x1 - x0).max(1.0), (y1 - y0).max(1.0));
                let size = size.unwrap_or((w * h / vertices).sqrt().max(0.5));
                (BodyMesh::from_polygons(&polys, size, chosen), size, (w, h))
            }
            Kind::Group => unreachable!("deformers are checked to act on content"),
        };
        Ok((mesh.map_err(|e| e.to_string())?, size, extent))
    }

    /// A rubber sheet over an object's body (an image's pixels with alpha above 0, a shape's
    /// filled outlines), held by `handles`.
    pub(super) fn rubber_sheet(
        &self,
        object: usize,
        handles: &[Point],
        size: Option<f64>,
    ) -> Result<DeformKind, String> {
        use warpmorph_core::physics::{Rubber, RubberSettings};
        let (mesh, _, _) = self.body_mesh(object, 10_000.0, size, handles)?;
        let sheet = Rubber::new(&mesh, &mesh.chosen, RubberSettings::default())
            .map_err(|e| e.to_string())?;
        Ok(DeformKind::Rubber {
            mesh: Arc::new(mesh),
            sheet: Arc::new(sheet),
        })
    }

    /// `simulate S on NAME [material M] [young E] [poisson NU] [density RHO] [thickness T]
    /// [px-per-metre S] [gravity GX GY] [pin X Y | pin X0 Y0 X1 Y1]… [ground Y] [walls XL XR]
    /// [friction F] [damping A] [damping-stiffness B] [plastic Y] [substeps N] [mesh-size PX]
    /// [from frame A]`: the object's body as an elastic sheet (as `warpmorph simulate` moves
    /// it) at the scene's fps, at rest until frame A (default 0).
    pub(super) fn simulation(
        &mut self,
        object: usize,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, Vec<Point>), SceneError> {
        use warpmorph_core::physics::{BodyMesh, Sim, SimError, SimRun};
        let start = p.here();
        let w = self.simulation_words(p, file)?;
        let whole = start.start..p.here().start.max(start.end);
        w.settings
            .check()
            .map_err(|e| SceneError::at(file, whole.clone(), e.to_string()))?;
        let (mesh, _, extent) = self
            .body_mesh(object, 3_000.0, w.size, &[])
            .map_err(|e| SceneError::at(file, start.clone(), e))?;
        let (wd, ht) = extent;
        let c = mesh.points.iter().fold(Point::new(0.0, 0.0), |a, q| {
            Point::new(
                a.x + q.x / mesh.points.len() as f64,
                a.y + q.y / mesh.points.len() as f64,
            )
        });
        let bounds = (
            Point::new(c.x - 50.0 * wd, c.y - 50.0 * ht),
            Point::new(c.x + 50.0 * wd, c.y + 50.0 * ht),
        );
        let body = vec![0; mesh.points.len()];
        let pins: Vec<_> = w.pins.iter().map(|(pin, _)| *pin).collect();
        let sim = Sim::from_mesh(&mesh, body, &pins, w.settings, bounds).map_err(|e| {
            // A pin's error points at that pin.
            let at = match &e {
                SimError::Pin { x, y, .. } => w.pins.iter().find(|(pin, _)| {
                    matches!(pin, warpmorph_core::physics::Pin::Point(q) if q.x == *x && q.y == *y)
                }),
                SimError::PinRect { x0, y0, .. } => w.pins.iter().find(|(pin, _)| {
                    matches!(pin, warpmorph_core::physics::Pin::Rect { min, .. } if min.x == *x0 && min.y == *y0)
                }),
                _ => None,
            };
            match (at, &e) {
                (Some((_, span)), SimError::Pin { within, .. }) => SceneError::at(
                    file,
                    span.clone(),
                    format!(
                        "this pin has no vertex of the body within {} (two mesh sizes)",
                        warpmorph_core::fmt::Num(*within)
                    ),
                ),
                (Some((_, span)), _) => SceneError::at(
                    file,
                    span.clone(),
                    "this pin's rectangle holds no node of the body",
                ),
                (None, _) => SceneError::at(file, whole.clone(), e.to_string()),
            }
        })?;
        let rest = sim.rest().to_vec();
        let drawn = BodyMesh {
            points: rest.clone(),
            triangles: sim.triangles().to_vec(),
            chosen: Vec::new(),
        };
        Ok((
            DeformKind::Simulate {
                mesh: Arc::new(drawn),
                run: Arc::new(SimRun::new(sim)),
                from: w.from,
            },
            rest,
        ))
    }

    /// The words of a `simulate` line, up to the first that is not one of them.
    fn simulation_words(&mut self, p: &mut Parser, file: usize) -> Result<SimWords, SceneError> {
        use warpmorph_core::physics::{Material, Pin};
        let mut w = SimWords {
            settings: warpmorph_core::physics::SimSettings {
                fps: self.scene.fps,
                ..Default::default()
            },
            pins: Vec::new(),
            size: None,
            from: 0.0,
        };
        let mut gravity = None;
        let s = &mut w.settings;
        while let Some(Token {
            tok: Tok::Word(word),
            ..
        }) = p.peek().cloned()
        {
            let at = p.here();
            let positive = |v: f64, what: &str| -> Result<f64, SceneError> {
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(SceneError::at(
                        file,
                        at.clone(),
                        format!("{what} is positive"),
                    ))
                }
            };
            if !SIM_WORDS.contains(&word.as_str()) {
                break;
            }
            p.pos += 1;
            match word.as_str() {
                "material" => {
                    let name = self.name(p)?;
                    s.material = Material::preset(&name)
                        .map_err(|e| SceneError::at(file, at.start..p.here().start, e.to_string()))?;
                }
                "young" => s.material.young = positive(self.num(p)?, "young (Pa)")?,
                "poisson" => s.material.poisson = self.num(p)?,
                "density" => s.material.density = positive(self.num(p)?, "a density (kg/m³)")?,
                "thickness" => s.material.thickness = positive(self.num(p)?, "a thickness (m)")?,
                "px-per-metre" => s.px_per_metre = positive(self.num(p)?, "px-per-metre")?,
                "gravity" => {
                    let g = self.point(p)?;
                    gravity = Some(Vec2::new(g.x, g.y));
                }
                "pin" => {
                    let a = self.point(p)?;
                    let more = matches!(
                        p.peek().map(|t| &t.tok),
                        Some(Tok::Num(_)) | Some(Tok::Op('-')) | Some(Tok::Op('('))
                    );
                    let pin = if more {
                        let b = self.point(p)?;
                        Pin::Rect {
                            min: Point::new(a.x.min(b.x), a.y.min(b.y)),
                            max: Point::new(a.x.max(b.x), a.y.max(b.y)),
                        }
                    } else {
                        Pin::Point(a)
                    };
                    w.pins.push((pin, at.start..p.here().start.max(at.end)));
                }
                "damping" => s.damping = self.num(p)?.max(0.0),
                "damping-stiffness" => s.damping_stiffness = self.num(p)?.max(0.0),
                "friction" => s.friction = self.num(p)?.max(0.0),
                "plastic" => s.plastic = Some(positive(self.num(p)?, "a yield")?),
                "ground" => s.ground = Some(self.num(p)?),
                "walls" => {
                    let q = self.point(p)?;
                    s.walls = Some((q.x, q.y));
                }
                "substeps" => {
                    let n = self.num(p)?;
                    if !((1.0..=2000.0).contains(&n) && n.fract() == 0.0) {
                        return Err(SceneError::at(
                            file,
                            at,
                            "substeps is a whole number from 1 to 2000",
                        ));
                    }
                    s.substeps = Some(n as usize);
                }
                "mesh-size" => w.size = Some(positive(self.num(p)?, "a mesh size")?),
                "stiffness" | "bend-stiffness" => {
                    return Err(SceneError::at(
                        file,
                        at,
                        "stiffness and bend-stiffness are gone: give the material (young E in Pa, poisson, or material rubber|gel|leather|cardboard|steel-sheet|cloth)",
                    ))
                }
                _ => w.from = self.frame(p)?,
            }
        }
        let s = &mut w.settings;
        s.gravity = gravity.unwrap_or(Vec2::new(0.0, 9.81 * s.px_per_metre));
        Ok(w)
    }
}

/// The words a `simulate` line may hold, each followed by its values.
const SIM_WORDS: [&str; 19] = [
    "material",
    "young",
    "poisson",
    "density",
    "thickness",
    "px-per-metre",
    "gravity",
    "pin",
    "ground",
    "walls",
    "friction",
    "damping",
    "damping-stiffness",
    "plastic",
    "substeps",
    "mesh-size",
    "from",
    "stiffness",
    "bend-stiffness",
];

/// What a `simulate` line says: the settings, the pins (with their places), the mesh size and
/// the frame it starts at.
struct SimWords {
    settings: warpmorph_core::physics::SimSettings,
    pins: Vec<(warpmorph_core::physics::Pin, Range<usize>)>,
    size: Option<f64>,
    from: f64,
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error};
    use crate::content::DeformKind;

    #[test]
    fn simulations_and_rubber_sheets_mesh_their_bodies() {
        let c = compiled(
            "canvas 512 512\nframes 4\nimage p \"../astronaut.png\"\n\
             simulate s on p pin 0 0 pin 0 0 512 1 material cloth young 1e6 mesh-size 32 substeps 4 from frame 1\n",
        );
        let DeformKind::Simulate { mesh, from, .. } = &c.scene.deformers[0].kind else {
            panic!("a simulation");
        };
        assert_eq!(*from, 1.0);
        assert!(mesh.points.len() > 100);
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p substeps 0\n");
        assert!(e.contains("substeps is a whole number"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p pin -900 -900\n");
        assert!(e.contains("this pin has no vertex"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p pin 600 600 620 620\n");
        assert!(e.contains("this pin's rectangle holds no node"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p stiffness 4e4\n");
        assert!(e.contains("stiffness and bend-stiffness are gone"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p poisson 0.5\n");
        assert!(e.contains("--poisson 0.5"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nsimulate s on p material jelly\n");
        assert!(e.contains("no material named 'jelly'"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nrubber r on p handles \"../astronaut-arm-rest.txt\" mesh-size 0\n");
        assert!(e.contains("a mesh size is positive"), "{e}");
    }
}
