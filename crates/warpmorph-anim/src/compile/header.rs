//! The header commands: `canvas`, `background`, `frames`, `fps`, each at most once.

use super::*;
use crate::error::SceneError;
use crate::expr::Parser;
use crate::scene::{MAX_FRAMES, MAX_SIDE};
use crate::track::Place;

impl Cx {
    /// `canvas W H`: the frame's size.
    pub(super) fn canvas(&mut self, p: &mut Parser, place: &Place) -> Result<(), SceneError> {
        self.once("canvas", place)?;
        let w = self.side(p)?;
        let h = self.side(p)?;
        (self.scene.width, self.scene.height) = (w, h);
        Ok(())
    }

    /// `background COLOUR`.
    pub(super) fn background(&mut self, p: &mut Parser, place: &Place) -> Result<(), SceneError> {
        self.once("background", place)?;
        self.scene.background = Some(self.colour(p)?);
        Ok(())
    }

    /// `frames N`: how many frames, 1 to [`MAX_FRAMES`].
    pub(super) fn frames(&mut self, p: &mut Parser, place: &Place) -> Result<(), SceneError> {
        self.once("frames", place)?;
        let at = p.here();
        let n = self.num(p)?;
        if !(n >= 1.0 && n <= MAX_FRAMES as f64 && n.fract() == 0.0) {
            return Err(SceneError::at(
                place.0,
                at,
                format!("frames takes a whole number from 1 to {MAX_FRAMES}"),
            ));
        }
        self.scene.frames = n as usize;
        Ok(())
    }

    /// `fps F`: frames a second, above 0 and at most 1000.
    pub(super) fn fps(&mut self, p: &mut Parser, place: &Place) -> Result<(), SceneError> {
        self.once("fps", place)?;
        let at = p.here();
        let f = self.num(p)?;
        if !(f > 0.0 && f <= 1000.0) {
            return Err(SceneError::at(
                place.0,
                at,
                "fps takes a number above 0, at most 1000",
            ));
        }
        self.scene.fps = f;
        Ok(())
    }

    pub(super) fn once(&mut self, what: &'static str, place: &Place) -> Result<(), SceneError> {
        if let Some(other) = self.header.get(what) {
            return Err(SceneError::at(
                place.0,
                place.1.clone(),
                format!("'{what}' is given twice"),
            )
            .also(other.0, other.1.clone(), "first given here"));
        }
        if self.parent.is_some() || self.scopes.len() > 1 {
            return Err(SceneError::at(
                place.0,
                place.1.clone(),
                format!("'{what}' belongs at the top of the script, outside blocks"),
            ));
        }
        self.header.insert(what, place.clone());
        Ok(())
    }

    pub(super) fn side(&mut self, p: &mut Parser) -> Result<u32, SceneError> {
        let at = p.here();
        let v = self.num(p)?;
        if !(v >= 1.0 && v <= MAX_SIDE as f64 && v.fract() == 0.0) {
            return Err(SceneError::at(
                p_file(p),
                at,
                format!("a canvas side is a whole number from 1 to {MAX_SIDE}"),
            ));
        }
        Ok(v as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error};

    #[test]
    fn the_header_sets_the_canvas_frames_and_rate_once_each() {
        let c = compiled("canvas 320 200\nbackground #ff0000\nframes 12\nfps 24\n");
        let s = &c.scene;
        assert_eq!((s.width, s.height, s.frames, s.fps), (320, 200, 12, 24.0));
        assert!(s.background.is_some());
        assert!(error("canvas 10 10\ncanvas 20 20\n").contains("t.wm:2:1"));
        assert!(error("canvas 0 10\n").contains("a canvas side is a whole number"));
        assert!(error("frames 2.5\n").contains("frames takes a whole number"));
        assert!(error("fps 0\n").contains("fps takes a number above 0"));
    }
}
