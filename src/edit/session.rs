//! What the editor edits: two images of one size and their point files, with the mesh, the
//! fold-overs and the morph preview of any set of pairs, and saving that keeps the files'
//! comments.

use crate::error::{Error, Invalid};
use crate::geom::Point;
use crate::io::image::{encode, Encoding, Loaded};
use crate::io::points::{edited_text, Edited, PointFile};
use crate::mesh::Correspondence;
use crate::morph::{Morph, MorphMap, MorphSettings};
use std::path::{Path, PathBuf};

/// One pair as the page holds it: where it came from in the files (`None`: added) and its two
/// positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Index of the pair in the files as loaded (or last saved).
    pub from: Option<usize>,
    /// In image A.
    pub a: Point,
    /// In image B.
    pub b: Point,
}

/// The triangulation of a set of pairs, border points included.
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
}

/// The editor's files and images.
pub struct Session {
    a: Loaded,
    b: Loaded,
    files: [PathBuf; 2],
    /// The files' text as loaded or last saved (empty when started with `--new` on a missing
    /// file).
    texts: [String; 2],
    pairs: Vec<Pair>,
}

fn read_or_new(path: &Path, new: bool) -> Result<(String, PointFile), Error> {
    let name = crate::io::display_name(path);
    match crate::io::read_text(path) {
        Ok(text) => Ok((
            text.clone(),
            if new {
                PointFile::parse_from(&text, &name, 0)?
            } else {
                PointFile::parse(&text, &name)?
            },
        )),
        Err(_) if new && !path.exists() => {
            Ok((String::new(), PointFile::parse_from("", &name, 0)?))
        }
        Err(cause) => Err(crate::io::points::PointsError::Io { file: name, cause }.into()),
    }
}

impl Session {
    /// Opens the images and point files (with `new`, missing or empty point files start with
    /// no points); the same checks as `morph` (sizes, counts, every line).
    pub fn open(
        images: [&Path; 2],
        files: [&Path; 2],
        new: bool,
        max_pixels: u64,
    ) -> Result<Session, Error> {
        let a = crate::io::image::load_limited(images[0], max_pixels)?;
        let b = crate::io::image::load_limited(images[1], max_pixels)?;
        if a.image.dimensions() != b.image.dimensions() {
            return Err(Invalid::ImageSizes {
                a: crate::io::display_name(images[0]),
                a_size: a.image.dimensions(),
                b: crate::io::display_name(images[1]),
                b_size: b.image.dimensions(),
            }
            .into());
        }
        let (ta, fa) = read_or_new(files[0], new)?;
        let (tb, fb) = read_or_new(files[1], new)?;
        let c = Correspondence::new(fa, fb)?;
        let pairs =
            c.a.iter()
                .zip(&c.b)
                .enumerate()
                .map(|(i, (a, b))| Pair {
                    from: Some(i),
                    a: *a,
                    b: *b,
                })
                .collect();
        Ok(Session {
            a,
            b,
            files: [files[0].to_path_buf(), files[1].to_path_buf()],
            texts: [ta, tb],
            pairs,
        })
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
            name: crate::io::display_name(&self.files[k]),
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

    /// The mesh `morph` would use for these pairs (Delaunay of the mean, border points added),
    /// with its fold-overs.
    pub fn mesh(&self, pairs: &[Pair]) -> Result<MeshView, Error> {
        let c = self.correspondence(pairs)?;
        let mesh = c.morph_mesh()?;
        let folds = mesh.fold_overs();
        Ok(MeshView {
            a: mesh.points_a.clone(),
            b: mesh.points_b.clone(),
            triangles: mesh.triangles.clone(),
            folds,
        })
    }

    /// The morph frame at `t` as PNG, the bytes `morph --at t -o F.png` writes for the same
    /// points (triangles, border points, default sampling and eases).
    pub fn preview(&self, pairs: &[Pair], t: f64) -> Result<Vec<u8>, Error> {
        if !(0.0..=1.0).contains(&t) {
            return Err(Invalid::number("the time", t, "must lie in [0, 1]").into());
        }
        let c = self.correspondence(pairs)?;
        let mesh = c.morph_mesh()?;
        let alpha = self.a.has_alpha || self.b.has_alpha;
        let morph = Morph::new(
            self.a.image.clone(),
            self.b.image.clone(),
            MorphMap::Mesh(mesh),
            MorphSettings::default(),
        )
        .map_err(|e| Invalid::Combination(e.to_string()))?;
        let frame = crate::map::Timed::at(&morph, t);
        encode(&frame, Encoding::png(alpha))
            .map_err(|e| Invalid::Combination(format!("the frame cannot be encoded: {e}")).into())
    }

    /// Writes both point files (atomically), comments kept where their lines are kept; the
    /// pairs become the loaded ones (numbered in file order). A set `morph` cannot triangulate
    /// is refused.
    pub fn save(&mut self, pairs: &[Pair]) -> Result<(), Error> {
        // What `morph` could not use is not saved (two points at one place, all on a line).
        self.correspondence(pairs)?.morph_mesh()?;
        let mut texts = Vec::with_capacity(2);
        for k in 0..2 {
            let edits: Vec<Edited> = pairs
                .iter()
                .map(|p| Edited {
                    from: p.from,
                    at: if k == 0 { p.a } else { p.b },
                })
                .collect();
            let name = crate::io::display_name(&self.files[k]);
            texts.push(edited_text(&self.texts[k], &name, &edits)?);
        }
        for (k, text) in texts.iter().enumerate() {
            if *text != self.texts[k] || !self.files[k].exists() {
                crate::io::atomic::write_atomic(&self.files[k], text.as_bytes()).map_err(|e| {
                    crate::io::image::ImageIoError::Write {
                        file: crate::io::display_name(&self.files[k]),
                        reason: crate::io::io_reason(&e),
                    }
                })?;
            }
        }
        let [ta, tb]: [String; 2] = texts.try_into().expect("two texts");
        self.texts = [ta, tb];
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
