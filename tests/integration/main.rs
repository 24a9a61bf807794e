//! Integration tests: one binary, a module per area.

mod api;
mod cli;
mod common;
mod deform;
mod dense;
mod edit;
mod fidelity;
mod flow;
mod fuzz;
mod golden;
mod identity;
mod lines;
mod morph;
mod outputs;
mod physics;
mod robust;
mod rubber;
mod scene;
mod scene_nodes;
mod sequence;
mod shapes;
mod tween;
mod warp;
