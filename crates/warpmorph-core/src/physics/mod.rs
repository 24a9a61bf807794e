//! Physically based deformation: bodies meshed by a quality constrained Delaunay refinement
//! ([`body`]), rubber sheets posed by energy minimisation ([`rubber`], [`plate`]), and elastic
//! dynamics in physical units ([`sim`]: quadratic finite elements, energy-keeping steps solved
//! by L-BFGS to a residual tolerance).

mod bending;
pub mod body;
pub mod carry;
mod cholesky;
mod contact;
mod fem;
mod laplace;
mod lbfgs;
pub mod material;
mod modes;
mod newton;
pub mod plate;
mod precond;
pub mod rubber;
pub mod run;
pub mod sim;

pub use body::{BodyError, BodyMesh, MAX_TRIANGLES};
pub use carry::Carry;
pub use material::{Material, MaterialError};
pub use plate::{plate_pose, PlateSettings};
pub use rubber::{Pose, Rubber, RubberError, RubberSettings};
pub use run::{CheckpointStore, SimRun, CHECKPOINT_EVERY};
pub use sim::{Pin, Sim, SimError, SimSettings, SolveStats};
