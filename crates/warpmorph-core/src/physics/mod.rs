//! Physically based deformation: bodies meshed by a quality constrained Delaunay refinement
//! ([`body`]), rubber sheets posed by energy minimisation ([`rubber`]), and mass-spring
//! dynamics by XPBD ([`sim`]).

mod bending;
pub mod body;
pub mod carry;
mod cholesky;
mod contact;
mod laplace;
pub mod plate;
pub mod rubber;
pub mod sim;

pub use body::{BodyError, BodyMesh, MAX_TRIANGLES};
pub use carry::Carry;
pub use plate::{plate_pose, PlateSettings};
pub use rubber::{Pose, Rubber, RubberError, RubberSettings};
pub use sim::{CheckpointStore, Link, Sim, SimError, SimRun, SimSettings, CHECKPOINT_EVERY};
