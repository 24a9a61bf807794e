//! Animation scenes: a script language in the style of ANIMA II and AL (`set position ball 10 20
//! at frame 5`, `change rotation arm by 90 from frame 0 to frame 30 ease smooth`) compiled to a
//! dataflow graph of operator nodes (sources, transforms, draws, groups, the compositor) and
//! rendered frame by frame, each frame a pure function of its number.
//!
//! Building and rendering a scene in Rust, without a script:
//!
//! ```
//! use warpmorph_anim::scene::{Kind, Prop};
//! use warpmorph_anim::track::{Event, Target};
//! use warpmorph_anim::{Renderer, Scene, SceneGraph};
//! use warpmorph_core::geom::Point;
//! use warpmorph_vector::{Shape, Style, Subpath};
//! use warpmorph_core::Ease;
//!
//! let mut scene = Scene::new(64, 32, 11);
//! let square = Subpath::polyline(
//!     &[Point::new(0.0, 8.0), Point::new(16.0, 8.0), Point::new(16.0, 24.0), Point::new(0.0, 24.0)],
//!     true,
//! );
//! let shape = Shape { subpaths: vec![square], style: Style::filled([1.0, 0.0, 0.0, 1.0]), ..Shape::default() };
//! let id = scene.add("box", Kind::Shapes(vec![shape]), None, None, (0, 0..0)).unwrap();
//! // Its pivot is its centroid (8, 16); slide it to (56, 16) over frames 0..10.
//! let change = Event::Change {
//!     a: 0.0,
//!     b: 10.0,
//!     target: Target::To([56.0, 16.0, 0.0, 0.0]),
//!     ease: Ease::Linear,
//! };
//! scene.push(id, Prop::Position, change, (0, 0..0));
//! scene.finish().unwrap();
//! let graph = SceneGraph::build(&scene, &[]);
//! let r = Renderer::new(&scene, &graph, 1.0, true);
//! let last = r.frame(10).unwrap();
//! assert_eq!(last.get_pixel(60, 16).0, [255, 0, 0, 255]);
//! assert_eq!(last.get_pixel(4, 16).0[3], 0);
//! ```

mod compile;
pub mod content;
pub mod error;
pub mod eval;
pub mod expr;
pub mod graph;
mod lex;
pub mod render;
pub mod scene;
pub mod track;

pub use compile::{compile_file, compile_str, compile_str_limited, Compiled, ScriptError};
pub use graph::SceneGraph;
pub use render::Renderer;
pub use scene::Scene;

/// README's code blocks, compiled and run as doctests of this crate (the topmost library, which
/// sees every other).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
