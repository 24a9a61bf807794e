//! What the editor edits: two images of one size and their point files, with the mesh, the
//! fold-overs and the morph preview of any set of pairs, and saving that keeps the files'
//! comments.

use std::path::{Path, PathBuf};
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::geom::Grid;
use warpmorph_core::geom::Point;
use warpmorph_core::mesh::{Correspondence, Mesh};
use warpmorph_core::morph::{Morph, MorphGeometry, MorphSettings};
use warpmorph_core::records::grid::{edited_grid_text, GridFile};
use warpmorph_core::records::lines::{edited_lines_text, LineFile, Segment};
use warpmorph_core::records::points::{edited_text, Edited, PointFile};
use warpmorph_core::warp::lines::{LineParams, LinesMorph};
use warpmorph_core::warp::spline::{sampled_mesh, subdivisions, GRID_MESH_TOLERANCE};
use warpmorph_io::image::{encode, Encoding, Loaded};

/// One pair as the page holds it: where it came from in the files (`None`: added) and its two
/// positions.
///
/// ```
/// use warpmorph_edit::{Files, Pair, Session};
/// use warpmorph_core::Point;
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// let mut pairs = session.pairs().to_vec();
/// pairs.push(Pair { from: None, a: Point::new(5.0, 28.0), b: Point::new(6.0, 27.0) });
/// assert_eq!(session.mesh(&pairs).unwrap().a.len(), 4 + 8);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Index of the pair in the files as loaded (or last saved).
    pub from: Option<usize>,
    /// In image A.
    pub a: Point,
    /// In image B.
    pub b: Point,
}

/// What the files hold.
///
/// ```
/// use warpmorph_edit::{Files, Kind, Session};
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// assert_eq!(session.kind(), Kind::Points);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Point files: pairs are points; added and removed freely.
    Points,
    /// Control grids of `cols` x `rows` nodes (row by row): nodes move, none come or go.
    Grid {
        /// Nodes per row.
        cols: usize,
        /// Rows.
        rows: usize,
    },
    /// Line files (Beier–Neely): pairs 2i and 2i + 1 are the ends of line i.
    Lines,
}

/// The kind of files asked for.
///
/// ```
/// use warpmorph_edit::{Files, Session};
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// assert_eq!(session.files()[0], pa.as_path());
/// assert!(Session::open([&a, &b], [&pa, &pb], Files::Grids, true, 1 << 20).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Files {
    /// Point files.
    Points,
    /// Grid files.
    Grids,
    /// Line files.
    Lines,
}

/// The triangulation of a set of pairs, border points included.
///
/// ```
/// use warpmorph_edit::{Files, Session};
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// let view = session.mesh(session.pairs()).unwrap();
/// assert_eq!(view.a.len(), view.b.len());
/// assert!(view.folds.is_empty());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct MeshView {
    /// Points in A: the pairs' then the border points.
    pub a: Vec<Point>,
    /// The same in B.
    pub b: Vec<Point>,
    /// Triangles (indices into `a` / `b`).
    pub triangles: Vec<[u32; 3]>,
    /// The triangles that turn over between A and B.
    pub folds: Vec<[u32; 3]>,
    /// Edges to draw instead of the triangles' (grid lines, feature lines), if any.
    pub edges: Vec<[u32; 2]>,
}

/// The editor's files and images.
///
/// ```
/// use warpmorph_edit::{Files, Session};
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// assert_eq!(session.pairs().len(), 3);
/// let png = session.preview(session.pairs(), 0.5).unwrap();
/// assert_eq!(&png[1..4], b"PNG");
/// ```
pub struct Session {
    kind: Kind,
    a: Loaded,
    b: Loaded,
    files: [PathBuf; 2],
    /// The files' text as loaded or last saved (empty when started with `--new` on a missing
    /// file).
    texts: [String; 2],
    pairs: Vec<Pair>,
}

fn read_or_new(path: &Path, new: bool) -> Result<(String, PointFile), Error> {
    let name = warpmorph_core::fmt::display_name(path);
    match warpmorph_io::read_text(path) {
        Ok(text) => Ok((
            text.clone(),
            if new {
                PointFile::parse_any(&text, &name)?
            } else {
                PointFile::parse(&text, &name)?
            },
        )),
        Err(_) if new && !path.exists() => Ok((String::new(), PointFile::parse_any("", &name)?)),
        Err(cause) => {
            Err(warpmorph_core::records::points::PointsError::Io { file: name, cause }.into())
        }
    }
}

/// The pairs of two loaded lists, numbered in file order.
fn loaded_pairs(a: &[Point], b: &[Point]) -> Vec<Pair> {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (a, b))| Pair {
            from: Some(i),
            a: *a,
            b: *b,
        })
        .collect()
}

/// What a session's files hold, with their texts and pairs.
type Opened = (Kind, [String; 2], Vec<Pair>);

/// Two point files (empty ones made with `new`).
fn points_files(files: [&Path; 2], new: bool) -> Result<Opened, Error> {
    let (ta, fa) = read_or_new(files[0], new)?;
    let (tb, fb) = read_or_new(files[1], new)?;
    let c = Correspondence::new(fa, fb)?;
    Ok((Kind::Points, [ta, tb], loaded_pairs(&c.a, &c.b)))
}

/// Two grid files of one size.
fn grid_files(files: [&Path; 2]) -> Result<Opened, Error> {
    let read = |p: &Path| -> Result<(String, GridFile), Error> {
        let name = warpmorph_core::fmt::display_name(p);
        let text = warpmorph_io::read_text(p).map_err(|cause| {
            warpmorph_core::records::points::PointsError::Io {
                file: name.clone(),
                cause,
            }
        })?;
        let g = GridFile::parse(&text, &name)?;
        Ok((text, g))
    };
    let (ta, ga) = read(files[0])?;
    let (tb, gb) = read(files[1])?;
    ga.check_same_size(&gb)?;
    let pairs = loaded_pairs(ga.grid.points(), gb.grid.points());
    let kind = Kind::Grid {
        cols: ga.grid.cols(),
        rows: ga.grid.rows(),
    };
    Ok((kind, [ta, tb], pairs))
}

/// Two line files of one count (empty ones made with `new`): the lines' ends as pairs.
fn line_files(files: [&Path; 2], new: bool) -> Result<Opened, Error> {
    let read = |p: &Path| -> Result<(String, LineFile), Error> {
        let name = warpmorph_core::fmt::display_name(p);
        match warpmorph_io::read_text(p) {
            Ok(text) => {
                let f = if new {
                    LineFile::parse_any(&text, &name)?
                } else {
                    LineFile::parse(&text, &name)?
                };
                Ok((text, f))
            }
            Err(_) if new && !p.exists() => Ok((String::new(), LineFile::parse_any("", &name)?)),
            Err(cause) => {
                Err(warpmorph_core::records::lines::LinesError::Io { file: name, cause }.into())
            }
        }
    };
    let (ta, la) = read(files[0])?;
    let (tb, lb) = read(files[1])?;
    if la.segments.len() != lb.segments.len() {
        return Err(warpmorph_core::records::lines::LinesError::CountMismatch {
            a: la.name,
            na: la.segments.len(),
            b: lb.name,
            nb: lb.segments.len(),
        }
        .into());
    }
    let mut pairs = Vec::new();
    for (i, (sa, sb)) in la.segments.iter().zip(&lb.segments).enumerate() {
        pairs.push(Pair {
            from: Some(2 * i),
            a: sa.p,
            b: sb.p,
        });
        pairs.push(Pair {
            from: Some(2 * i + 1),
            a: sa.q,
            b: sb.q,
        });
    }
    Ok((Kind::Lines, [ta, tb], pairs))
}

impl Session {
    /// Opens the images and point files (with `new`, missing or empty point files start with
    /// no points); the same checks as `morph` (sizes, counts, every line).
    pub fn open(
        images: [&Path; 2],
        files: [&Path; 2],
        what: Files,
        new: bool,
        max_pixels: u64,
    ) -> Result<Session, Error> {
        if new && what == Files::Grids {
            return Err(Invalid::Combination(
                "--new makes empty point or line files; a grid file has to exist (warpmorph grid IMAGE -o FILE makes a regular one)".into(),
            )
            .into());
        }
        let a = warpmorph_io::image::load_limited(images[0], max_pixels)?;
        let b = warpmorph_io::image::load_limited(images[1], max_pixels)?;
        if a.image.dimensions() != b.image.dimensions() {
            return Err(Invalid::ImageSizes {
                a: warpmorph_core::fmt::display_name(images[0]),
                a_size: a.image.dimensions(),
                b: warpmorph_core::fmt::display_name(images[1]),
                b_size: b.image.dimensions(),
            }
            .into());
        }
        let (kind, texts, pairs) = match what {
            Files::Points => points_files(files, new)?,
            Files::Grids => grid_files(files)?,
            Files::Lines => line_files(files, new)?,
        };
        Ok(Session {
            kind,
            a,
            b,
            files: [files[0].to_path_buf(), files[1].to_path_buf()],
            texts,
            pairs,
        })
    }

    /// What the files hold.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Width and height of the images.
    pub fn size(&self) -> (u32, u32) {
        self.a.image.dimensions()
    }

    /// The pairs as loaded or last saved.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The point files.
    pub fn files(&self) -> [&Path; 2] {
        [&self.files[0], &self.files[1]]
    }

    /// The images as PNG (as loaded).
    pub fn image_png(&self, which: usize) -> Result<Vec<u8>, Error> {
        let img = if which == 0 { &self.a } else { &self.b };
        encode(&img.image, Encoding::png(img.has_alpha))
            .map_err(|e| Invalid::Combination(format!("the image cannot be encoded: {e}")).into())
    }

    fn correspondence(&self, pairs: &[Pair]) -> Result<Correspondence, Error> {
        let (w, h) = self.size();
        let file = |k: usize, pts: Vec<Point>| PointFile {
            name: warpmorph_core::fmt::display_name(&self.files[k]),
            lines: (1..=pts.len()).collect(),
            points: pts,
        };
        for p in pairs {
            if ![p.a.x, p.a.y, p.b.x, p.b.y].iter().all(|v| v.is_finite()) {
                return Err(Invalid::Combination("a point is not finite".into()).into());
            }
        }
        let c = Correspondence::new(
            file(0, pairs.iter().map(|p| p.a).collect()),
            file(1, pairs.iter().map(|p| p.b).collect()),
        )?;
        Ok(c.with_border(w, h))
    }

    /// The grids of these pairs (as many as the files' nodes).
    fn grids(&self, pairs: &[Pair]) -> Result<(Grid, Grid), Error> {
        let Kind::Grid { cols, rows } = self.kind else {
            unreachable!("grids of a grid session")
        };
        if pairs.len() != cols * rows || pairs.iter().enumerate().any(|(i, p)| p.from != Some(i)) {
            return Err(Invalid::Combination(format!(
                "a {cols}x{rows} grid has {} nodes, in order; nodes move but none come or go",
                cols * rows
            ))
            .into());
        }
        let grid = |f: fn(&Pair) -> Point| Grid::new(cols, rows, pairs.iter().map(f).collect());
        Ok((grid(|p| p.a)?, grid(|p| p.b)?))
    }

    /// The segments of these pairs (two ends a line), checked as `morph --method lines` checks
    /// them.
    fn segments(&self, pairs: &[Pair]) -> Result<(Vec<Segment>, Vec<Segment>), Error> {
        if pairs.len() % 2 != 0 {
            return Err(Invalid::Combination("a line needs both its ends".into()).into());
        }
        let seg = |f: fn(&Pair) -> Point| -> Vec<Segment> {
            pairs
                .chunks(2)
                .map(|c| Segment::new(f(&c[0]), f(&c[1])))
                .collect()
        };
        let (a, b) = (seg(|p| p.a), seg(|p| p.b));
        for (k, (sa, sb)) in a.iter().zip(&b).enumerate() {
            if sa.length() == 0.0 || sb.length() == 0.0 {
                return Err(Invalid::Combination(format!("line {} has no length", k + 1)).into());
            }
        }
        Ok((a, b))
    }

    /// What `morph` would draw these pairs with: the mesh (Delaunay of the mean with border
    /// points, or the grid's cells split in two) and its fold-overs; for lines, the lines.
    pub fn mesh(&self, pairs: &[Pair]) -> Result<MeshView, Error> {
        match self.kind {
            Kind::Points => {
                let c = self.correspondence(pairs)?;
                let mesh = c.morph_mesh()?;
                let folds = mesh.fold_overs();
                Ok(MeshView {
                    a: mesh.points_a().to_vec(),
                    b: mesh.points_b().to_vec(),
                    triangles: mesh.triangles().to_vec(),
                    folds,
                    edges: Vec::new(),
                })
            }
            Kind::Grid { cols, rows } => {
                let (ga, gb) = self.grids(pairs)?;
                let id = |i: usize, j: usize| (j * cols + i) as u32;
                let (mut triangles, mut edges) = (Vec::new(), Vec::new());
                for j in 0..rows {
                    for i in 0..cols {
                        if i + 1 < cols {
                            edges.push([id(i, j), id(i + 1, j)]);
                        }
                        if j + 1 < rows {
                            edges.push([id(i, j), id(i, j + 1)]);
                        }
                        if i + 1 < cols && j + 1 < rows {
                            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                        }
                    }
                }
                let mesh = Mesh::new(ga.points().to_vec(), gb.points().to_vec(), triangles)?;
                let folds = mesh.fold_overs();
                let (a, b, triangles) = mesh.into_parts();
                Ok(MeshView {
                    a,
                    b,
                    triangles,
                    folds,
                    edges,
                })
            }
            Kind::Lines => {
                self.segments(pairs)?;
                Ok(MeshView {
                    a: pairs.iter().map(|p| p.a).collect(),
                    b: pairs.iter().map(|p| p.b).collect(),
                    triangles: Vec::new(),
                    folds: Vec::new(),
                    edges: (0..pairs.len() as u32 / 2)
                        .map(|k| [2 * k, 2 * k + 1])
                        .collect(),
                })
            }
        }
    }

    /// The morph frame at `t` as PNG, the bytes `morph --at t -o F.png` writes for the same
    /// files (triangles with border points, the spline mesh of grids, or Beier–Neely lines;
    /// default sampling, eases and line weights).
    pub fn preview(&self, pairs: &[Pair], t: f64) -> Result<Vec<u8>, Error> {
        if !(0.0..=1.0).contains(&t) {
            return Err(Invalid::number("the time", t, "must lie in [0, 1]").into());
        }
        let in_alpha = self.a.has_alpha || self.b.has_alpha;
        let (w, h) = self.size();
        let (map, alpha): (Box<dyn MorphGeometry>, bool) = match self.kind {
            Kind::Points => {
                let mesh = self.correspondence(pairs)?.morph_mesh()?;
                (Box::new(mesh), in_alpha)
            }
            Kind::Grid { .. } => {
                let (ga, gb) = self.grids(pairs)?;
                let covers = ga.on_border(w, h) && gb.on_border(w, h);
                let sub = subdivisions(&ga, &gb, GRID_MESH_TOLERANCE);
                (Box::new(sampled_mesh(&ga, &gb, sub)?), in_alpha || !covers)
            }
            Kind::Lines => {
                let (a, b) = self.segments(pairs)?;
                let lines = LinesMorph::new(a, b, LineParams::default())
                    .map_err(|e| Invalid::Combination(e.to_string()))?;
                (Box::new(lines), in_alpha)
            }
        };
        let morph = Morph::new(
            self.a.image.clone(),
            self.b.image.clone(),
            map,
            MorphSettings::default(),
        )
        .map_err(|e| Invalid::Combination(e.to_string()))?;
        let frame = morph.at(t)?;
        encode(&frame, Encoding::png(alpha))
            .map_err(|e| Invalid::Combination(format!("the frame cannot be encoded: {e}")).into())
    }

    /// The files' texts after an edit to `pairs`.
    fn edited(&self, pairs: &[Pair]) -> Result<[String; 2], Error> {
        // What `morph` could not use is not saved (two points at one place, all on a line).
        match self.kind {
            Kind::Points => drop(self.correspondence(pairs)?.morph_mesh()?),
            Kind::Grid { .. } => drop(self.grids(pairs)?),
            Kind::Lines => drop(self.segments(pairs)?),
        }
        // A line's ends come from one loaded line (2i, 2i + 1), or are both new.
        let line_from = pairs.chunks(2).map(|c| match (c[0].from, c[1].from) {
            (Some(f), Some(g)) if f % 2 == 0 && g == f + 1 => Ok(Some(f / 2)),
            (None, None) => Ok(None),
            _ => Err(Error::from(Invalid::Combination(
                "a line's two ends come from different lines".into(),
            ))),
        });
        let line_from: Vec<Option<usize>> = match self.kind {
            Kind::Lines => line_from.collect::<Result<_, _>>()?,
            _ => Vec::new(),
        };
        let name = |k: usize| warpmorph_core::fmt::display_name(&self.files[k]);
        let side = |k: usize, p: &Pair| if k == 0 { p.a } else { p.b };
        let mut out: [String; 2] = Default::default();
        for (k, text) in out.iter_mut().enumerate() {
            *text = match self.kind {
                Kind::Points => {
                    let edits: Vec<Edited> = pairs
                        .iter()
                        .map(|p| Edited {
                            from: p.from,
                            at: side(k, p),
                        })
                        .collect();
                    edited_text(&self.texts[k], &name(k), &edits)?
                }
                Kind::Grid { .. } => {
                    let pts: Vec<Point> = pairs.iter().map(|p| side(k, p)).collect();
                    edited_grid_text(&self.texts[k], &name(k), &pts)?
                }
                Kind::Lines => {
                    let segs: Vec<(Option<usize>, Segment)> = pairs
                        .chunks(2)
                        .zip(&line_from)
                        .map(|(c, f)| (*f, Segment::new(side(k, &c[0]), side(k, &c[1]))))
                        .collect();
                    edited_lines_text(&self.texts[k], &name(k), &segs)?
                }
            };
        }
        Ok(out)
    }

    /// Writes both point files (atomically), comments kept where their lines are kept; the
    /// pairs become the loaded ones (numbered in file order). A set `morph` cannot triangulate
    /// is refused.
    pub fn save(&mut self, pairs: &[Pair]) -> Result<(), Error> {
        let texts = self.edited(pairs)?;
        for (k, text) in texts.iter().enumerate() {
            if *text != self.texts[k] || !self.files[k].exists() {
                warpmorph_io::atomic::write_atomic(&self.files[k], text.as_bytes()).map_err(
                    |e| warpmorph_io::image::ImageIoError::Write {
                        file: warpmorph_core::fmt::display_name(&self.files[k]),
                        reason: warpmorph_core::fmt::io_reason(&e),
                    },
                )?;
            }
        }
        self.texts = texts;
        self.pairs = pairs
            .iter()
            .enumerate()
            .map(|(i, p)| Pair {
                from: Some(i),
                ..*p
            })
            .collect();
        Ok(())
    }
}
