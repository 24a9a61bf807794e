//! Control-grid files: `grid COLS ROWS` on the first line, then COLS x ROWS points row by row
//! (top row first, left to right) in the point-file syntax.

use super::points::{PointFile, PointsError};
use crate::geom::Point;
use std::path::Path;

/// A control grid of `cols` x `rows` points, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Points per row (at least 2).
    pub cols: usize,
    /// Rows (at least 2).
    pub rows: usize,
    /// The points, row by row.
    pub points: Vec<Point>,
}

/// A grid file or pair of grids that cannot be used.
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

impl Grid {
    /// The regular grid over a `width` x `height` image: corners at the corner pixel centres.
    pub fn regular(width: u32, height: u32, cols: usize, rows: usize) -> Grid {
        assert!(cols >= 2 && rows >= 2);
        let (w, h) = ((width - 1) as f64, (height - 1) as f64);
        let points = (0..rows)
            .flat_map(|j| {
                (0..cols).map(move |i| {
                    Point::new(
                        w * i as f64 / (cols - 1) as f64,
                        h * j as f64 / (rows - 1) as f64,
                    )
                })
            })
            .collect();
        Grid { cols, rows, points }
    }

    /// The point in column `i`, row `j`.
    pub fn at(&self, i: usize, j: usize) -> Point {
        self.points[j * self.cols + i]
    }

    /// Reads a grid file.
    pub fn read(path: &Path) -> Result<Grid, GridError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PointsError::Io {
            file: name.clone(),
            source,
        })?;
        Grid::parse(&text, &name)
    }

    /// Parses grid-file text; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<Grid, GridError> {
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
            text: header.clone(),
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
        let rest: String = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if i < line {
                    "\n".to_string()
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        let pts = PointFile::parse(&rest, name)?;
        if pts.points.len() != cols * rows {
            return Err(GridError::Count {
                file: name.into(),
                cols,
                rows,
                want: cols * rows,
                got: pts.points.len(),
            });
        }
        Ok(Grid {
            cols,
            rows,
            points: pts.points,
        })
    }

    /// The grid as file text.
    pub fn to_text(&self) -> String {
        let mut s = format!("grid {} {}\n", self.cols, self.rows);
        for j in 0..self.rows {
            s.push_str(&format!("# row {j}\n"));
            for i in 0..self.cols {
                let p = self.at(i, j);
                s.push_str(&format!("{} {}\n", p.x, p.y));
            }
        }
        s
    }

    /// Checks that `other` has this grid's size.
    pub fn check_same_size(&self, a: &str, other: &Grid, b: &str) -> Result<(), GridError> {
        if (self.cols, self.rows) != (other.cols, other.rows) {
            return Err(GridError::SizeMismatch {
                a: a.into(),
                ac: self.cols,
                ar: self.rows,
                b: b.into(),
                bc: other.cols,
                br: other.rows,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let g = Grid::regular(101, 51, 3, 2);
        assert_eq!(g.at(2, 1), Point::new(100.0, 50.0));
        assert_eq!(g.at(1, 0), Point::new(50.0, 0.0));
        assert_eq!(Grid::parse(&g.to_text(), "g").unwrap(), g);
        let e = Grid::parse("# c\ngrid 2 x\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g.txt:2: expected the header"), "{e}");
        let e = Grid::parse("grid 2 2\n0 0\n1 0\n0 1\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "g.txt: the header says 2x2 = 4 points but the file has 3"
        );
        let e = Grid::parse("grid 2 2\n0 0\n1 0\n0 1\nz 1\n", "g.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g.txt:5:"), "{e}");
    }
}
