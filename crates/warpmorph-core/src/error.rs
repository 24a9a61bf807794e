//! The core's error type, everything a user can get wrong told in one line, and the warnings
//! an operation can leave for its user.

use std::fmt;

/// Any failure of a core operation: bad input (the command's exit code 2). Each variant's
/// message is a whole line naming the file (and line) and what is wrong.
///
/// ```
/// use warpmorph_core::records::points::PointFile;
/// let e: warpmorph_core::Error = PointFile::parse("1 2\nthree 4\n", "a.txt").unwrap_err().into();
/// assert_eq!(e.to_string(), "a.txt:2: expected a point 'x y', found 'three 4'");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A point file.
    #[error(transparent)]
    Points(#[from] crate::records::points::PointsError),
    /// A line file.
    #[error(transparent)]
    Lines(#[from] crate::records::lines::LinesError),
    /// Feature lines that do not make a warp.
    #[error(transparent)]
    LinesWarp(#[from] crate::warp::lines::LinesWarpError),
    /// A control-grid file.
    #[error(transparent)]
    Grid(#[from] crate::records::grid::GridError),
    /// Two point sets that do not make a mesh.
    #[error(transparent)]
    Correspondence(#[from] crate::mesh::CorrespondenceError),
    /// A scattered-point warp that cannot be fitted.
    #[error(transparent)]
    Fit(#[from] crate::warp::ScatteredError),
    /// Two control grids of different sizes.
    #[error(transparent)]
    GridSizes(#[from] crate::warp::spline::GridSizes),
    /// Points that do not make a grid.
    #[error(transparent)]
    InvalidGrid(#[from] crate::geom::InvalidGrid),
    /// A mesh that cannot be made.
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    /// A map that cannot move a point or be drawn.
    #[error(transparent)]
    Map(#[from] crate::map::MapError),
    /// An FFD lattice.
    #[error(transparent)]
    Ffd(#[from] crate::deform::FfdError),
    /// An FFD frame.
    #[error(transparent)]
    Frame(#[from] crate::deform::ffd::DegenerateFrame),
    /// A polyline.
    #[error(transparent)]
    Polyline(#[from] crate::deform::PolylineError),
    /// A pull.
    #[error(transparent)]
    Pull(#[from] crate::deform::PullError),
    /// A morph that cannot be made.
    #[error(transparent)]
    Morph(#[from] crate::morph::MorphError),
    /// A setting out of its range, or settings that do not go together.
    #[error("{0}")]
    Invalid(#[from] Invalid),
    /// An error of a crate built on the core (an image or SVG file, a frame sequence, a scene
    /// script), told as that crate tells it.
    #[error(transparent)]
    Other(Box<dyn std::error::Error + Send + Sync + 'static>),
    /// An error of one part of a job, named.
    #[error("{what}: {source}")]
    In {
        /// The part ("the FFD of g.txt").
        what: String,
        /// What went wrong there.
        source: Box<Error>,
    },
}

impl Error {
    /// An error of a crate built on the core.
    pub fn other(e: impl std::error::Error + Send + Sync + 'static) -> Error {
        Error::Other(Box::new(e))
    }

    /// This error as an error of `what`.
    pub fn within(self, what: impl Into<String>) -> Error {
        Error::In {
            what: what.into(),
            source: Box::new(self),
        }
    }
}

/// A setting out of its range, or settings that do not go together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Invalid {
    /// Two images of different sizes where one size is needed.
    #[error("{a} is {}x{} but {b} is {}x{}: give images of one size, or have B resized to A", .a_size.0, .a_size.1, .b_size.0, .b_size.1)]
    ImageSizes {
        /// First image.
        a: String,
        /// Its size.
        a_size: (u32, u32),
        /// Second image.
        b: String,
        /// Its size.
        b_size: (u32, u32),
    },
    /// A number out of its range.
    #[error("{what} {value}: {expected}")]
    Number {
        /// What the number is.
        what: &'static str,
        /// The value as given.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// A method and the inputs it needs disagree.
    #[error("{0}")]
    Method(&'static str),
    /// Settings that do not go together, or a list of the wrong length.
    #[error("{0}")]
    Combination(String),
}

impl Invalid {
    /// A number `value` of `what` out of range: it must be `expected`.
    pub fn number(what: &'static str, value: f64, expected: &'static str) -> Invalid {
        Invalid::Number {
            what,
            value: crate::fmt::Num(value).to_string(),
            expected,
        }
    }
}

/// Something an operation did that its user should know, though it went on.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A triangle of a morph or warp turns over between the two point sets.
    FoldOver {
        /// Its points, described.
        points: String,
        /// The first set's name ("A", "source").
        first: &'static str,
        /// The second's.
        second: &'static str,
    },
    /// A control-grid cell turns over between two grids.
    FoldedCell {
        /// Its column.
        col: usize,
        /// Its row.
        row: usize,
        /// The first grid.
        a: String,
        /// The second grid.
        b: String,
    },
    /// Triangles of a deformed image mesh turn over.
    FoldedTriangles {
        /// How many.
        count: usize,
        /// Of how many.
        total: usize,
        /// What softens it, for the operation that folded.
        remedy: &'static str,
    },
    /// The frames folder holds frames numbered beyond the sequence.
    StaleFrames {
        /// The folder.
        dir: String,
        /// How many.
        count: usize,
        /// The first of them.
        first: String,
        /// Frames in this sequence.
        frames: usize,
    },
    /// Anything else, in words.
    Note(String),
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::FoldOver { points, first, second } => write!(
                f,
                "the triangle of {points} turns over between {first} and {second} (a fold-over: the warp overlaps itself there)"
            ),
            Warning::FoldedCell { col, row, a, b } => write!(
                f,
                "grid cell (column {col}, row {row}) between points ({col},{row}) and ({},{}) turns over between {a} and {b}",
                col + 1,
                row + 1
            ),
            Warning::FoldedTriangles {
                count,
                total,
                remedy,
            } => write!(
                f,
                "{count} of {total} mesh triangles turn over: the deformation folds the image onto itself there ({remedy})"
            ),
            Warning::StaleFrames { dir, count, first, frames } => write!(
                f,
                "{dir} also holds {count} frame file(s) numbered {frames} or above (from a longer earlier run, first {first}); they are not part of this sequence"
            ),
            Warning::Note(s) => f.write_str(s),
        }
    }
}
