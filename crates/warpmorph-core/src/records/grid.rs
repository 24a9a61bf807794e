//! Control-grid files: `grid COLS ROWS` on the first line, then COLS x ROWS points row by row
//! (top row first, left to right) in the point-file syntax.

use super::points::{PointFile, PointsError};
use crate::geom::Grid;

/// A grid file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// The points themselves.
    #[error(transparent)]
    Points(#[from] PointsError),
    /// The first line is not `grid COLS ROWS`.
    #[error(
        "{file}:{line}: expected the header 'grid COLS ROWS' (each at least 2), found '{text}'"
    )]
    Header {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What was there.
        text: String,
    },
    /// The number of points does not match the header.
    #[error("{file}: the header says {cols}x{rows} = {want} points but the file has {got}")]
    Count {
        /// The file.
        file: String,
        /// Header columns.
        cols: usize,
        /// Header rows.
        rows: usize,
        /// cols x rows.
        want: usize,
        /// Points found.
        got: usize,
    },
    /// Two grids that should match do not.
    #[error("{a} is a {ac}x{ar} grid but {b} is {bc}x{br}: both grids need the same size")]
    SizeMismatch {
        /// First file.
        a: String,
        /// Its columns.
        ac: usize,
        /// Its rows.
        ar: usize,
        /// Second file.
        b: String,
        /// Its columns.
        bc: usize,
        /// Its rows.
        br: usize,
    },
}

/// A grid read from a file, with the file's name for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct GridFile {
    /// The name used in messages (the path as given).
    pub name: String,
    /// The grid.
    pub grid: Grid,
}

impl GridFile {
    /// Parses grid-file text; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<GridFile, GridError> {
        let (cols, rows, pts) = GridFile::parts(text, name)?;
        Ok(GridFile {
            name: name.to_string(),
            grid: Grid {
                cols,
                rows,
                points: pts.points,
            },
        })
    }

    /// The header's size and the points (with their lines in the whole text).
    fn parts(text: &str, name: &str) -> Result<(usize, usize, PointFile), GridError> {
        let mut lines = text.lines().enumerate();
        let (line, header) = loop {
            match lines.next() {
                Some((i, l)) => {
                    let body = l.split('#').next().unwrap_or("").trim();
                    if !body.is_empty() {
                        break (i + 1, body.to_string());
                    }
                }
                None => {
                    return Err(GridError::Header {
                        file: name.into(),
                        line: 1,
                        text: String::new(),
                    })
                }
            }
        };
        let bad = || GridError::Header {
            file: name.into(),
            line,
            text: crate::fmt::shorten(&header),
        };
        let words: Vec<&str> = header.split_whitespace().collect();
        let (cols, rows) = match words[..] {
            ["grid", c, r] => (
                c.parse::<usize>().map_err(|_| bad())?,
                r.parse::<usize>().map_err(|_| bad())?,
            ),
            _ => return Err(bad()),
        };
        if cols < 2 || rows < 2 {
            return Err(bad());
        }
        // The rest is a point file whose line numbers continue after the header.
        let body_start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        let pts = PointFile::parse_from(&text[body_start.min(text.len())..], name, line)?;
        if pts.points.len() != cols.saturating_mul(rows) {
            return Err(GridError::Count {
                file: name.into(),
                cols,
                rows,
                want: cols.saturating_mul(rows),
                got: pts.points.len(),
            });
        }
        Ok((cols, rows, pts))
    }

    /// Checks that `other` has this grid's size.
    pub fn check_same_size(&self, other: &GridFile) -> Result<(), GridError> {
        if !self.grid.same_size(&other.grid) {
            return Err(GridError::SizeMismatch {
                a: self.name.clone(),
                ac: self.grid.cols(),
                ar: self.grid.rows(),
                b: other.name.clone(),
                bc: other.grid.cols(),
                br: other.grid.rows(),
            });
        }
        Ok(())
    }
}

/// The text of a grid file after its nodes moved to `points` (row by row, as many as before):
/// unmoved nodes' lines, the header and comments are kept as they were, moved nodes keep their
/// comments (see [`super::points::edited_text`]).
pub fn edited_grid_text(
    original: &str,
    name: &str,
    points: &[crate::geom::Point],
) -> Result<String, GridError> {
    let (cols, rows, pts) = GridFile::parts(original, name)?;
    if points.len() != pts.points.len() {
        return Err(GridError::Count {
            file: name.into(),
            cols,
            rows,
            want: cols * rows,
            got: points.len(),
        });
    }
    let old: Vec<Vec<f64>> = pts.points.iter().map(|p| vec![p.x, p.y]).collect();
    let new: Vec<(Option<usize>, Vec<f64>)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (Some(i), vec![p.x, p.y]))
        .collect();
    Ok(super::points::edit_records(
        original, &pts.lines, &old, &new,
    ))
}

/// The grid as file text.
pub fn grid_text(g: &Grid) -> String {
    let mut s = format!("grid {} {}\n", g.cols(), g.rows());
    for j in 0..g.rows() {
        s.push_str(&format!("# row {j}\n"));
        for i in 0..g.cols() {
            let p = g.at(i, j);
            s.push_str(&format!("{} {}\n", p.x, p.y));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

    #[test]
    fn round_trip_and_errors() {
        let g = Grid::regular(101, 51, 3, 2).unwrap();
        assert_eq!(g.at(2, 1), Point::new(100.0, 50.0));
        assert_eq!(GridFile::parse(&grid_text(&g), "g").unwrap().grid, g);
        let e = GridFile::parse("# c\ngrid 2 x\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g.txt:2: expected the header"), "{e}");
        let e = GridFile::parse("grid 2 2\n0 0\n1 0\n0 1\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "g.txt: the header says 2x2 = 4 points but the file has 3"
        );
        let e = GridFile::parse("grid 2 2\n0 0\n1 0\n0 1\nz 1\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g.txt:5:"), "{e}");
    }
}
