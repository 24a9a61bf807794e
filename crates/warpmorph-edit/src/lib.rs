//! `warpmorph edit`: a point editor in the browser. A local server ([`server`]) serves a page
//! (embedded in the binary) that shows both images, their points, the mesh and its fold-overs,
//! lets the user add, drag and delete pairs, previews the morph at any t through the same
//! engine as `morph --at`, and saves the point files ([`session`]) keeping their comments.

mod server;
mod session;

pub use server::{EditServer, MAX_BODY};
pub use session::{Files, Kind, MeshView, Pair, Session};
