//! `morph` through three or more key images: K images with K point files (the same features in
//! the same order) at key frames, one Delaunay triangulation of the mean of all K point sets
//! shared by every segment, one warp ease and one dissolve ease per segment.

use super::{Done, Method, MethodOptions, Output, Report, Resize};
use image::RgbaImage;
use std::path::PathBuf;
use warpmorph_core::ease::Ease;
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::keys::{key_frames, key_times, segment_eases};
use warpmorph_core::mesh::{border_points, Correspondence, Mesh};
use warpmorph_core::morph::{KeyMorph, Morph, MorphGeometry, MorphSettings};
use warpmorph_core::raster::{BlendSpace, EdgeMode, Sampling};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::warp::ScatteredMorph;
use warpmorph_io::inputs::load_onto;
use warpmorph_io::ReadRecord;

/// A morph through key images.
#[derive(Clone, Debug)]
pub struct KeyMorphJob {
    /// The key images, in order (the first sets the size).
    pub images: Vec<PathBuf>,
    /// One point file per image, the same features in the same order.
    pub points: Vec<PathBuf>,
    /// Frames in the sequence (default: the last key frame + 1, else 30).
    pub frames: Option<usize>,
    /// The frame of each key (default: evenly spread).
    pub key_frames: Option<Vec<usize>>,
    /// Triangles (default), TPS or MLS.
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to every set.
    pub border: bool,
    /// What is done with keys of another size than the first.
    pub resize: Resize,
    /// Warp ease of each segment (one for all, or one per segment).
    pub warp_eases: Vec<Ease>,
    /// Dissolve ease of each segment.
    pub dissolve_eases: Vec<Ease>,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// Where colours are mixed.
    pub blend: BlendSpace,
    /// One frame at a time t, or the sequence (its count is set from the keys).
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// The key images (at the first's size) and their points (in its frame).
fn load_keys(
    job: &KeyMorphJob,
    report: &dyn Report,
) -> Result<(Vec<RgbaImage>, Vec<PointFile>, bool), Error> {
    let first = warpmorph_io::inputs::load_image(&job.images[0], job.max_pixels)?;
    let mut alpha = first.has_alpha;
    let mut files = vec![PointFile::read(&job.points[0])?];
    let mut images = Vec::with_capacity(job.images.len());
    for (img, pts) in job.images.iter().zip(&job.points).skip(1) {
        let (onto, placement) = load_onto(
            &first,
            &job.images[0],
            img,
            job.resize,
            job.max_pixels,
            report,
        )?;
        let mut f = PointFile::read(pts)?;
        if let Some(m) = placement {
            for p in &mut f.points {
                *p = m.apply(*p);
            }
        }
        alpha |= onto.image.has_alpha;
        images.push(onto.image.image);
        files.push(f);
    }
    images.insert(0, first.image);
    if let Some(f) = files
        .iter()
        .find(|f| f.points.len() != files[0].points.len())
    {
        return Err(Invalid::Combination(format!(
            "{} holds {} points but {} holds {}: every key's point file lists the same features in the same order",
            f.name,
            f.points.len(),
            files[0].name,
            files[0].points.len()
        ))
        .into());
    }
    Ok((images, files, alpha))
}

/// Runs a multi-key morph job.
pub fn key_morph(job: &KeyMorphJob, report: &dyn Report) -> Result<Done, Error> {
    let k = job.images.len();
    if k < 2 || job.points.len() != k {
        return Err(Invalid::Combination(format!(
            "{k} images and {} point files: a key morph needs one point file per image, two images at least",
            job.points.len()
        ))
        .into());
    }
    let method = Method::resolve(job.method, super::Inputs::Points)?;
    let scattered = method.scattered(&job.options)?;
    let (n, frames) = key_frames(k, job.frames, job.key_frames.as_deref(), "a morph")?;
    let times = key_times(n, &frames);
    let warp = segment_eases(&job.warp_eases, k, "--warp-ease")?;
    let dissolve = segment_eases(&job.dissolve_eases, k, "--dissolve-ease")?;
    let mut output = job.output.clone();
    if let Output::Frames { sequence, .. } = &mut output {
        sequence.count = n;
    }
    if let Output::Image { t, .. } = &output {
        if !(0.0..=1.0).contains(t) {
            return Err(Invalid::number("the time", *t, "must lie in [0, 1]").into());
        }
    }
    super::check_output(&output, false)?;
    let (images, files, in_alpha) = load_keys(job, report)?;
    let (w, h) = images[0].dimensions();
    // The border points no key's own points occupy, added to every set.
    let border = border_points(w, h);
    let keep =
        |p: warpmorph_core::geom::Point| job.border && files.iter().all(|f| !f.points.contains(&p));
    let pairs: Vec<Correspondence> = files
        .windows(2)
        .map(|f| {
            Correspondence::new(f[0].clone(), f[1].clone())
                .map(|c| c.with_border_where(border, keep))
        })
        .collect::<Result<_, _>>()?;
    let maps: Vec<Box<dyn MorphGeometry>> = match scattered {
        Some(method) => pairs
            .iter()
            .map(|c| {
                let m = ScatteredMorph::new(c.a.clone(), c.b.clone(), method, job.options.step)?;
                Ok(Box::new(m) as Box<dyn MorphGeometry>)
            })
            .collect::<Result<_, Error>>()?,
        None => {
            for c in &pairs {
                c.morph_mesh()?;
            }
            let mut sets: Vec<Vec<warpmorph_core::geom::Point>> = vec![pairs[0].a.clone()];
            sets.extend(pairs.iter().map(|c| c.b.clone()));
            let triangles = Mesh::key_triangles(&sets).map_err(|(_, e)| {
                Invalid::Combination(format!(
                    "the mean of the {k} point sets cannot be triangulated: {e}"
                ))
            })?;
            pairs
                .iter()
                .zip(files.windows(2))
                .map(|(c, f)| {
                    let mesh = Mesh::new(c.a.clone(), c.b.clone(), triangles.clone())?;
                    for points in c.fold_overs(&mesh) {
                        report.warn(&Warning::Note(format!(
                            "the triangle of {points} turns over between {} and {} (a fold-over: the warp overlaps itself there)",
                            f[0].name, f[1].name
                        )));
                    }
                    Ok(Box::new(mesh) as Box<dyn MorphGeometry>)
                })
                .collect::<Result<_, Error>>()?
        }
    };
    let covers = scattered.is_some() || job.border;
    let alpha = in_alpha || !covers || job.sampling.edge == EdgeMode::Transparent;
    let segments = maps
        .into_iter()
        .enumerate()
        .map(|(i, map)| {
            let settings = MorphSettings {
                warp_ease: warp[i],
                dissolve_ease: dissolve[i],
                sampling: job.sampling,
                blend: job.blend,
            };
            Morph::new(images[i].clone(), images[i + 1].clone(), map, settings)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Invalid::Combination(e.to_string()))?;
    let morph = KeyMorph::new(segments, times).map_err(|e| Invalid::Combination(e.to_string()))?;
    let encoding = output.encoding(alpha)?;
    super::emit(&output, encoding, report, |t| Ok(morph.at(t)?.into()))
}
