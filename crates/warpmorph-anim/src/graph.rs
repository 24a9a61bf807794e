//! The compiled scene as a dataflow graph of operator nodes (petgraph): sources (primitives,
//! SVG files, images), transforms (an object's tracks after its parent's), paints (a shape's
//! colour and width tracks), draws (an object in canvas coordinates: vectors moved, images
//! resampled), groups (containers) and the compositor. Which nodes depend on time is inferred:
//! a node is timed when its own tracks vary or any input is timed; the others are evaluated
//! once per render and cached.

use super::expr::RefProp;
use super::scene::{Kind, Prop, Scene, PROPS};
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;

/// What a node does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// A primitive, an SVG file or an image file.
    Source,
    /// An object's position, rotation, scale, opacity and depth, after its parent's.
    Transform,
    /// A shape's fill, stroke and width tracks.
    Paint,
    /// Key shapes in-betweened (the tween machinery).
    Tween,
    /// An image morphed into another (the morph machinery).
    Morph,
    /// A lattice, FFD, bend or pull bound to an object, with its keys.
    Deformer,
    /// An object drawn in canvas coordinates.
    Draw,
    /// A container: its children drawn as one.
    Group,
    /// The frame: every top-level object over the background.
    Compositor,
}

impl NodeKind {
    /// Its name in the DOT output.
    pub fn name(self) -> &'static str {
        match self {
            NodeKind::Source => "source",
            NodeKind::Transform => "transform",
            NodeKind::Paint => "paint",
            NodeKind::Tween => "tween",
            NodeKind::Morph => "morph",
            NodeKind::Deformer => "deformer",
            NodeKind::Draw => "draw",
            NodeKind::Group => "group",
            NodeKind::Compositor => "compositor",
        }
    }
}

/// A node of the graph.
#[derive(Clone, Debug)]
pub struct Node {
    /// What it does.
    pub kind: NodeKind,
    /// Its object, if any.
    pub object: Option<usize>,
    /// A short description ("circle", "image photo.png").
    pub label: String,
    /// Where it is defined (`file:line`).
    pub line: String,
    /// Whether its output depends on the frame.
    pub timed: bool,
}

/// The graph of a scene.
///
/// ```
/// let script = "canvas 64 32\nframes 11\nshape box rect 0 8 16 16 fill #ff0000\n\
///               change position box to 56 16 from frame 0 to frame 10\n";
/// let c = warpmorph_anim::compile_str("box.wm", script, std::path::Path::new(".")).unwrap();
/// let g = warpmorph_anim::SceneGraph::build(&c.scene, &c.lines);
/// let dot = g.dot();
/// assert!(dot.starts_with("digraph") && dot.contains("compositor"));
/// ```
#[derive(Clone, Debug)]
pub struct SceneGraph {
    /// The nodes and their data edges (from input to consumer).
    pub graph: DiGraph<Node, ()>,
    /// Per object: its draw node (a group's group node).
    pub output: Vec<NodeIndex>,
    /// Per object: its transform node.
    pub transform: Vec<NodeIndex>,
    /// The compositor.
    pub root: NodeIndex,
}

/// The track property a reference reads.
pub fn prop_of(r: RefProp) -> Prop {
    match r {
        RefProp::X | RefProp::Y => Prop::Position,
        RefProp::Rotation => Prop::Rotation,
        RefProp::Scale => Prop::Scale,
        RefProp::Opacity => Prop::Opacity,
    }
}

/// The graph as it is being built, with where each object is defined.
struct Builder<'a> {
    g: DiGraph<Node, ()>,
    lines: &'a [String],
}

impl Builder<'_> {
    /// A node of object `i`.
    fn node(&self, i: usize, kind: NodeKind, label: String, timed: bool) -> Node {
        Node {
            kind,
            object: Some(i),
            label,
            line: self.lines.get(i).cloned().unwrap_or_default(),
            timed,
        }
    }

    /// The transform node of object `i`, with whether its own tracks vary.
    fn transform(&mut self, i: usize, o: &crate::scene::Object) -> (NodeIndex, bool) {
        let geometric = [
            Prop::Position,
            Prop::Rotation,
            Prop::Scale,
            Prop::Opacity,
            Prop::Depth,
        ];
        let timed = geometric.iter().any(|p| o.track(*p).varies());
        let v = self
            .g
            .add_node(self.node(i, NodeKind::Transform, o.name.clone(), timed));
        (v, timed)
    }

    /// A node after `from`.
    fn step(&mut self, from: NodeIndex, n: Node) -> NodeIndex {
        let v = self.g.add_node(n);
        self.g.add_edge(from, v, ());
        v
    }

    /// The chain of a content object `i` (shapes or an image): its source, key shapes, morphs,
    /// deformers and the draw (with its paint when the paint is keyed); the draw is returned.
    fn content(&mut self, scene: &Scene, i: usize, transform: NodeIndex) -> NodeIndex {
        let o = &scene.objects[i];
        let what = match &o.kind {
            Kind::Shapes(s) => format!(
                "{} ({} outline(s))",
                o.name,
                s.iter().map(|s| s.subpaths.len()).sum::<usize>()
            ),
            Kind::Image { file, pixels, .. } => {
                format!("{file} ({}x{})", pixels.width(), pixels.height())
            }
            Kind::Group => String::new(),
        };
        let mut last = self.g.add_node(self.node(i, NodeKind::Source, what, false));
        if let Some(k) = &o.keys {
            let label = format!("{} ({} key(s))", o.name, k.files.len());
            let tween = self.step(last, self.node(i, NodeKind::Tween, label, k.varies()));
            for (f, file) in k.frames.iter().zip(&k.files) {
                let label = format!("{file} (key at frame {})", warpmorph_core::fmt::Num(*f));
                let src = self
                    .g
                    .add_node(self.node(i, NodeKind::Source, label, false));
                self.g.add_edge(src, tween, ());
            }
            last = tween;
        }
        for m in &o.morphs {
            let src = self.g.add_node(Node {
                line: m.line.clone(),
                ..self.node(i, NodeKind::Source, m.file.clone(), false)
            });
            let label = format!(
                "{} to {} (frames {}..{})",
                o.name,
                m.file,
                warpmorph_core::fmt::Num(m.a),
                warpmorph_core::fmt::Num(m.b)
            );
            let n = Node {
                line: m.line.clone(),
                ..self.node(i, NodeKind::Morph, label, true)
            };
            last = self.step(last, n);
            self.g.add_edge(src, last, ());
        }
        for &d in &o.deformers {
            let def = &scene.deformers[d];
            let label = format!(
                "{} {} ({} key set(s))",
                def.kind.name(),
                def.name,
                def.basis.len()
            );
            let n = Node {
                line: def.line.clone(),
                ..self.node(i, NodeKind::Deformer, label, def.varies())
            };
            last = self.step(last, n);
        }
        let draw = self.step(last, self.node(i, NodeKind::Draw, o.name.clone(), false));
        self.g.add_edge(transform, draw, ());
        let paints = [Prop::Fill, Prop::Stroke, Prop::Width];
        let keyed = paints
            .iter()
            .any(|p| !o.track(*p).keys().is_empty() || !o.track(*p).drives().is_empty());
        if matches!(o.kind, Kind::Shapes(_)) && keyed {
            let timed = paints.iter().any(|p| o.track(*p).varies());
            let paint = self
                .g
                .add_node(self.node(i, NodeKind::Paint, o.name.clone(), timed));
            self.g.add_edge(paint, draw, ());
        }
        draw
    }
}

/// Marks every node timed whose own tracks or keys vary or an input of which is timed: time
/// flows along the edges (the graph is acyclic: drive cycles were refused).
fn infer_time(g: &mut DiGraph<Node, ()>, own_timed: &[bool]) {
    let order = petgraph::algo::toposort(&*g, None).expect("the scene graph is acyclic");
    for v in order {
        let from_inputs = g
            .edges_directed(v, petgraph::Direction::Incoming)
            .any(|e| g[e.source()].timed);
        let own = match (g[v].kind, g[v].object) {
            (NodeKind::Transform, Some(i)) => own_timed[i],
            (NodeKind::Paint | NodeKind::Tween | NodeKind::Morph | NodeKind::Deformer, _) => {
                g[v].timed
            }
            _ => false,
        };
        g[v].timed = own || from_inputs;
    }
}

impl SceneGraph {
    /// The graph of `scene`; `lines[i]` is where object i is defined (may be empty).
    pub fn build(scene: &Scene, lines: &[String]) -> SceneGraph {
        let mut b = Builder {
            g: DiGraph::new(),
            lines,
        };
        let n = scene.objects.len();
        let (transform, own_timed): (Vec<NodeIndex>, Vec<bool>) = scene
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| b.transform(i, o))
            .unzip();
        let mut output = vec![NodeIndex::end(); n];
        // Children before parents, so a group's inputs exist when it is made.
        for i in (0..n).rev() {
            let o = &scene.objects[i];
            if let Some(p) = o.parent {
                b.g.add_edge(transform[p], transform[i], ());
            }
            for prop in PROPS {
                for (_, exprs) in o.track(prop).drives() {
                    let mut refs = Vec::new();
                    exprs.iter().for_each(|e| e.refs(&mut refs));
                    for (rid, _, _) in refs {
                        b.g.add_edge(transform[rid], transform[i], ());
                    }
                }
            }
            output[i] = match &o.kind {
                Kind::Group => {
                    let grp =
                        b.g.add_node(b.node(i, NodeKind::Group, o.name.clone(), false));
                    b.g.add_edge(transform[i], grp, ());
                    for &c in &o.children {
                        b.g.add_edge(output[c], grp, ());
                    }
                    grp
                }
                _ => b.content(scene, i, transform[i]),
            };
        }
        let mut g = b.g;
        let root = g.add_node(Node {
            kind: NodeKind::Compositor,
            object: None,
            label: format!("{}x{}, {} frames", scene.width, scene.height, scene.frames),
            line: String::new(),
            timed: false,
        });
        for r in scene.roots() {
            g.add_edge(output[r], root, ());
        }
        infer_time(&mut g, &own_timed);
        SceneGraph {
            graph: g,
            output,
            transform,
            root,
        }
    }

    /// The graph in Graphviz DOT: each node's kind, name, source line and time dependence
    /// (timed nodes drawn filled).
    pub fn dot(&self) -> String {
        let mut s = String::from(
            "digraph scene {\n  rankdir=LR;\n  node [shape=box, fontname=\"DejaVu Sans\"];\n",
        );
        for v in self.graph.node_indices() {
            let n = &self.graph[v];
            let time = if n.timed { "timed" } else { "static" };
            let mut label = format!("{}: {}", n.kind.name(), n.label);
            if !n.line.is_empty() {
                label.push_str(&format!("\\n{}", n.line));
            }
            label.push_str(&format!("\\n{time}"));
            let style = if n.timed {
                ", style=filled, fillcolor=\"#ffe6b3\""
            } else {
                ""
            };
            s.push_str(&format!(
                "  n{} [label=\"{}\", kind=\"{}\", time=\"{time}\"{style}];\n",
                v.index(),
                label.replace('"', "\\\""),
                n.kind.name()
            ));
        }
        for e in self.graph.edge_references() {
            s.push_str(&format!(
                "  n{} -> n{};\n",
                e.source().index(),
                e.target().index()
            ));
        }
        s.push_str("}\n");
        s
    }
}
