//! The text formats of correspondences: point files, control-grid files and line files, parsed
//! from text (the files themselves are read by `warpmorph-io`) with errors that name the file and
//! line, and written back keeping the user's comments.

pub mod grid;
pub mod lines;
pub mod points;
