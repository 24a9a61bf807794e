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

impl SceneGraph {
    /// The graph of `scene`; `lines[i]` is where object i is defined (may be empty).
    pub fn build(scene: &Scene, lines: &[String]) -> SceneGraph {
        let mut g: DiGraph<Node, ()> = DiGraph::new();
        let n = scene.objects.len();
        let line = |i: usize| lines.get(i).cloned().unwrap_or_default();
        let mut transform = Vec::with_capacity(n);
        let mut own_timed = Vec::with_capacity(n);
        for (i, o) in scene.objects.iter().enumerate() {
            let geometric = [
                Prop::Position,
                Prop::Rotation,
                Prop::Scale,
                Prop::Opacity,
                Prop::Depth,
            ];
            let timed = geometric.iter().any(|p| o.track(*p).varies());
            own_timed.push(timed);
            transform.push(g.add_node(Node {
                kind: NodeKind::Transform,
                object: Some(i),
                label: o.name.clone(),
                line: line(i),
                timed,
            }));
        }
        let mut output = vec![NodeIndex::end(); n];
        // Children before parents, so a group's inputs exist when it is made.
        for i in (0..n).rev() {
            let o = &scene.objects[i];
            if let Some(p) = o.parent {
                g.add_edge(transform[p], transform[i], ());
            }
            for prop in PROPS {
                for (_, exprs) in o.track(prop).drives() {
                    let mut refs = Vec::new();
                    exprs.iter().for_each(|e| e.refs(&mut refs));
                    for (rid, _, _) in refs {
                        g.add_edge(transform[rid], transform[i], ());
                    }
                }
            }
            let node = |kind, label: String, timed| Node {
                kind,
                object: Some(i),
                label,
                line: line(i),
                timed,
            };
            match &o.kind {
                Kind::Group => {
                    let grp = g.add_node(node(NodeKind::Group, o.name.clone(), false));
                    g.add_edge(transform[i], grp, ());
                    for &c in &o.children {
                        g.add_edge(output[c], grp, ());
                    }
                    output[i] = grp;
                }
                kind => {
                    let what = match kind {
                        Kind::Shapes(s) => format!(
                            "{} ({} outline(s))",
                            o.name,
                            s.iter().map(|s| s.subpaths.len()).sum::<usize>()
                        ),
                        Kind::Image { file, pixels, .. } => {
                            format!("{file} ({}x{})", pixels.width(), pixels.height())
                        }
                        Kind::Group => unreachable!(),
                    };
                    let mut last = g.add_node(node(NodeKind::Source, what, false));
                    let step = |g: &mut DiGraph<Node, ()>, from: NodeIndex, n: Node| {
                        let v = g.add_node(n);
                        g.add_edge(from, v, ());
                        v
                    };
                    if let Some(k) = &o.keys {
                        let tween = g.add_node(node(
                            NodeKind::Tween,
                            format!("{} ({} key(s))", o.name, k.files.len()),
                            k.varies(),
                        ));
                        g.add_edge(last, tween, ());
                        for (f, file) in k.frames.iter().zip(&k.files) {
                            let src = g.add_node(node(
                                NodeKind::Source,
                                format!("{file} (key at frame {})", warpmorph_core::fmt::Num(*f)),
                                false,
                            ));
                            g.add_edge(src, tween, ());
                        }
                        last = tween;
                    }
                    for m in &o.morphs {
                        let src = g.add_node(Node {
                            line: m.line.clone(),
                            ..node(NodeKind::Source, m.file.clone(), false)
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
                            ..node(NodeKind::Morph, label, true)
                        };
                        let v = step(&mut g, last, n);
                        g.add_edge(src, v, ());
                        last = v;
                    }
                    for &d in &o.deformers {
                        let def = &scene.deformers[d];
                        let n = Node {
                            kind: NodeKind::Deformer,
                            object: Some(i),
                            label: format!(
                                "{} {} ({} key set(s))",
                                def.kind.name(),
                                def.name,
                                def.basis.len()
                            ),
                            line: def.line.clone(),
                            timed: def.varies(),
                        };
                        last = step(&mut g, last, n);
                    }
                    let draw = g.add_node(node(NodeKind::Draw, o.name.clone(), false));
                    g.add_edge(last, draw, ());
                    g.add_edge(transform[i], draw, ());
                    if matches!(kind, Kind::Shapes(_))
                        && [Prop::Fill, Prop::Stroke, Prop::Width].iter().any(|p| {
                            !o.track(*p).keys().is_empty() || !o.track(*p).drives().is_empty()
                        })
                    {
                        let timed = [Prop::Fill, Prop::Stroke, Prop::Width]
                            .iter()
                            .any(|p| o.track(*p).varies());
                        let paint = g.add_node(node(NodeKind::Paint, o.name.clone(), timed));
                        g.add_edge(paint, draw, ());
                    }
                    output[i] = draw;
                }
            }
        }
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
        // Time flows along the edges (the graph is acyclic: drive cycles were refused).
        let order = petgraph::algo::toposort(&g, None).expect("the scene graph is acyclic");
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
