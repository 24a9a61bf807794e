//! Files: point files, images (decoded with limits), frame sequences written atomically, GIF.

pub mod atomic;
pub mod frames;
pub mod grid;
pub mod image;
pub mod points;
