//! What is checked once the whole script is read: every frame named lies within `frames`, and
//! drives read no property that reads them back.

use super::*;

impl Cx {
    pub(super) fn check_frames(&self) -> Result<(), SceneError> {
        let n = self.scene.frames;
        for (f, place) in &self.frame_checks {
            if !(*f >= 0.0 && *f <= (n - 1) as f64) {
                return Err(SceneError::at(
                    place.0,
                    place.1.clone(),
                    format!(
                        "frame {} is outside the scene's frames 0..{}",
                        warpmorph_core::fmt::Num(*f),
                        n - 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Drives that read each other in a circle are refused.
    pub(super) fn check_cycles(&self) -> Result<(), SceneError> {
        use petgraph::graph::DiGraph;
        let mut g: DiGraph<(usize, Prop), usize> = DiGraph::new();
        let mut nodes = HashMap::new();
        let mut node = |g: &mut DiGraph<(usize, Prop), usize>, k: (usize, Prop)| {
            *nodes.entry(k).or_insert_with(|| g.add_node(k))
        };
        for (d, (id, prop, _)) in self.drives.iter().enumerate() {
            let to = node(&mut g, (*id, *prop));
            let track = self.scene.objects[*id].track(*prop);
            let mut refs = Vec::new();
            for e in track.pending_drives().flatten() {
                e.refs(&mut refs);
            }
            for (rid, rprop, _) in refs {
                let from = node(&mut g, (rid, crate::graph::prop_of(rprop)));
                g.add_edge(from, to, d);
            }
        }
        if let Err(c) = petgraph::algo::toposort(&g, None) {
            let (id, prop) = g[c.node_id()];
            let (_, _, place) = self
                .drives
                .iter()
                .find(|(i, p, _)| *i == id && *p == prop)
                .expect("a node of the cycle is driven");
            let other = g
                .edges_directed(c.node_id(), petgraph::Direction::Incoming)
                .map(|e| &self.drives[*e.weight()].2)
                .find(|pl| *pl != place);
            let mut e = SceneError::at(
                place.0,
                place.1.clone(),
                format!(
                    "the drives of '{}' {} read each other in a circle",
                    self.scene.objects[id].name,
                    prop.name()
                ),
            );
            if let Some(o) = other {
                e = e.also(o.0, o.1.clone(), "part of the circle");
            }
            return Err(e);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::error;

    #[test]
    fn frames_beyond_the_sequence_and_drive_cycles_are_refused() {
        let e =
            error("frames 10\nshape a rect 0 0 1 1 fill #000000\nset position a 1 1 at frame 12\n");
        assert!(e.contains("t.wm:3"), "{e}");
        let e = error(
            "shape a rect 0 0 1 1 fill #000000\nshape b rect 0 0 1 1 fill #000000\n\
             drive position a b.x 0\ndrive position b a.x 0\n",
        );
        assert!(e.contains("t.wm:"), "{e}");
    }
}
