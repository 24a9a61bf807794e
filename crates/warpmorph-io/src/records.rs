//! Point, grid and line files read from disk (or standard input for `-`).

use std::path::Path;
use warpmorph_core::fmt::display_name;
use warpmorph_core::records::grid::{GridError, GridFile};
use warpmorph_core::records::lines::{LineFile, LinesError};
use warpmorph_core::records::points::{PointFile, PointsError};

/// A record file read from a path: the file's text parsed as its format says, with errors that
/// name the file.
///
/// ```
/// use warpmorph_core::records::points::PointFile;
/// use warpmorph_io::ReadRecord;
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("a.txt");
/// std::fs::write(&path, "# two points\n10 20\n30 40\n").unwrap();
/// let f = PointFile::read(&path).unwrap();
/// assert_eq!(f.points.len(), 2);
/// assert_eq!(f.lines, vec![2, 3]);
/// ```
pub trait ReadRecord: Sized {
    /// Why reading fails.
    type Error;
    /// Reads and parses the file at `path` (`-` reads standard input).
    fn read(path: &Path) -> Result<Self, Self::Error>;
}

impl ReadRecord for PointFile {
    type Error = PointsError;
    /// A point file; a file with no points is refused.
    fn read(path: &Path) -> Result<PointFile, PointsError> {
        let name = display_name(path);
        let text = super::read_text(path).map_err(|cause| PointsError::Io {
            file: name.clone(),
            cause,
        })?;
        PointFile::parse(&text, &name)
    }
}

impl ReadRecord for GridFile {
    type Error = GridError;
    fn read(path: &Path) -> Result<GridFile, GridError> {
        let name = path.display().to_string();
        let text = super::read_text(path).map_err(|cause| PointsError::Io {
            file: name.clone(),
            cause,
        })?;
        GridFile::parse(&text, &name)
    }
}

impl ReadRecord for LineFile {
    type Error = LinesError;
    fn read(path: &Path) -> Result<LineFile, LinesError> {
        let name = display_name(path);
        let text = super::read_text(path).map_err(|cause| LinesError::Io {
            file: name.clone(),
            cause,
        })?;
        LineFile::parse(&text, &name)
    }
}

/// Reads two line files that list the same features (same count).
pub fn read_line_pair(a: &Path, b: &Path) -> Result<(LineFile, LineFile), LinesError> {
    let (la, lb) = (LineFile::read(a)?, LineFile::read(b)?);
    if la.segments.len() != lb.segments.len() {
        return Err(LinesError::CountMismatch {
            a: la.name,
            na: la.segments.len(),
            b: lb.name,
            nb: lb.segments.len(),
        });
    }
    Ok((la, lb))
}
