//! `warp`: one image moved by a correspondence, to one image or a sequence from the identity
//! to the whole warp.

use super::{Correspond, Done, Method, MethodOptions, Output, Report};
use std::path::PathBuf;
use warpmorph_core::deform::Deformer;
use warpmorph_core::error::Error;
use warpmorph_core::mesh::border_points;
use warpmorph_core::method::warp_map;
use warpmorph_core::raster::{warp_image_into, EdgeMode, Sampling, WarpSettings};
use warpmorph_io::inputs::load_image;

/// A warp of one image.
#[derive(Clone, Debug)]
pub struct WarpJob {
    /// The image.
    pub image: PathBuf,
    /// Its points (or grid) and where they go.
    pub correspond: Correspond,
    /// The method (default: triangles for points, mesh for grids).
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to point correspondences.
    pub border: bool,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// One image, or frames from the identity (t = 0) to the whole warp (t = 1).
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// A warp map built from files, with whether it covers the whole frame.
pub(crate) struct Built {
    pub(crate) map: Box<dyn Deformer>,
    pub(crate) covers: bool,
    pub(crate) settings: WarpSettings,
}

impl WarpJob {
    pub(crate) fn build(&self, size: (u32, u32), report: &dyn Report) -> Result<Built, Error> {
        let method = Method::resolve(self.method, self.correspond.inputs())?;
        method.scattered(&self.options)?;
        let settings = WarpSettings {
            sampling: self.sampling,
            tolerance: 0.25,
            step: self.options.step,
        };
        let pairs = self.correspond.read(|p| p)?;
        let border = self.border.then(|| border_points(size.0, size.1));
        let (map, covers) = warp_map(pairs, method, &self.options, border, Some(size), report)?;
        Ok(Built {
            map,
            covers,
            settings,
        })
    }
}

/// Runs a warp job.
pub fn warp(job: &WarpJob, report: &dyn Report) -> Result<Done, Error> {
    super::check_output(&job.output, false)?;
    let img = load_image(&job.image, job.max_pixels)?;
    let size = img.image.dimensions();
    let built = job.build(size, report)?;
    let alpha = img.has_alpha || !built.covers || job.sampling.edge == EdgeMode::Transparent;
    let encoding = job.output.encoding(alpha)?;
    let source = warpmorph_io::inputs::source(&img);
    super::emit(&job.output, encoding, report, |t| {
        let mut out = image::RgbaImage::new(size.0, size.1);
        if t >= 1.0 {
            warp_image_into(&source, &built.map, &built.settings, &mut out)?
        } else {
            let at = built.map.at_boxed(t.max(0.0));
            warp_image_into(&source, &at, &built.settings, &mut out)?
        };
        Ok(out.into())
    })
}
