//! Integration tests: one binary, a module per area.

mod cli;
mod common;
mod coverage;
mod deform;
mod dense;
mod golden;
mod morph;
mod shapes;
mod tween;
mod warp;
