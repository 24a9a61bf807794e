//! Tracks: AL's articulated variables. A track is a list of keys (frame, value, the ease of
//! the segment that follows); before its first key it holds the first value, after its last
//! the last, and a track with no keys holds its defined value. Values are up to four numbers
//! (a position, a colour in linear light, an angle).
//!
//! Scripts add events (`set`, `change`, `move`, `drive`) in any line order; [`Track::resolve`]
//! turns them into keys in frame order and refuses conflicts, naming both lines.

use super::error::SceneError;
use super::expr::Expr;
use std::ops::Range;
use std::sync::Arc;
use warpmorph_core::ease::Ease;
use warpmorph_vector::tween::MotionPath;

/// A track's value: up to four numbers (unused ones 0).
pub type Value = [f64; 4];

/// Where an event is written: (file, span).
pub type Place = (usize, Range<usize>);

/// What a `change` goes to.
#[derive(Clone, Debug)]
pub enum Target {
    /// `to V`.
    To(Value),
    /// `by D`: the value at the start plus D.
    By(Value),
    /// `by-factor F`: the value at the start times F.
    Factor(Value),
}

/// A path to move along, with whether the object turns with its tangent.
#[derive(Clone, Debug)]
pub struct Via {
    /// The path, by arc length.
    pub path: Arc<MotionPath>,
    /// Turn with the tangent.
    pub orient: bool,
}

/// One line's contribution to a track.
#[derive(Clone, Debug)]
pub enum Event {
    /// `set … at frame N [ease E]`.
    Set {
        /// The frame.
        frame: f64,
        /// The value.
        value: Value,
        /// The ease of the segment that follows.
        ease: Ease,
    },
    /// `change … from frame A to frame B [ease E]`.
    Change {
        /// Start frame.
        a: f64,
        /// End frame.
        b: f64,
        /// The value at B.
        target: Target,
        /// The ease of the change.
        ease: Ease,
    },
    /// `move … along PATH from frame A to frame B` (positions only).
    Move {
        /// Start frame.
        a: f64,
        /// End frame.
        b: f64,
        /// The path.
        via: Via,
        /// The ease of the motion (of the arc length).
        ease: Ease,
    },
    /// `drive …`: expressions give the value, on every frame or from A to B.
    Drive {
        /// The frames it covers (inclusive), or all.
        range: Option<(f64, f64)>,
        /// One expression per component.
        exprs: Vec<Expr>,
    },
}

impl Event {
    /// The frames the event spans (a set: one frame).
    fn span(&self) -> (f64, f64) {
        match self {
            Event::Set { frame, .. } => (*frame, *frame),
            Event::Change { a, b, .. } | Event::Move { a, b, .. } => (*a, *b),
            Event::Drive { range, .. } => range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
        }
    }

    fn what(&self) -> &'static str {
        match self {
            Event::Set { .. } => "a key",
            Event::Change { .. } => "a change",
            Event::Move { .. } => "a move",
            Event::Drive { .. } => "a drive",
        }
    }
}

/// A key.
#[derive(Clone, Debug)]
pub struct Key {
    /// Its frame.
    pub frame: f64,
    /// Its value.
    pub value: Value,
    /// The ease of the segment that follows.
    pub ease: Ease,
    /// The path the segment that follows moves along.
    pub via: Option<Via>,
}

/// A track: its defined value, the events of the script and, once resolved, its keys.
#[derive(Clone, Debug)]
pub struct Track {
    /// The value with no keys.
    pub default: Value,
    /// Components used (1 to 4).
    pub dim: usize,
    events: Vec<(Event, Place)>,
    keys: Vec<Key>,
    drives: Vec<((f64, f64), Vec<Expr>)>,
}

impl Track {
    /// A track holding `default` (of `dim` components) until keyed.
    pub fn new(default: Value, dim: usize) -> Track {
        Track {
            default,
            dim,
            events: Vec::new(),
            keys: Vec::new(),
            drives: Vec::new(),
        }
    }

    /// Adds an event written at `place`.
    pub fn push(&mut self, event: Event, place: Place) {
        self.events.push((event, place));
    }

    /// The keys, once resolved.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    /// The expressions of drives not yet resolved.
    pub fn pending_drives(&self) -> impl Iterator<Item = &Vec<Expr>> {
        self.events.iter().filter_map(|(e, _)| match e {
            Event::Drive { exprs, .. } => Some(exprs),
            _ => None,
        })
    }

    /// The drives: (frames, expressions).
    pub fn drives(&self) -> &[((f64, f64), Vec<Expr>)] {
        &self.drives
    }

    /// Whether the value can change from frame to frame.
    pub fn varies(&self) -> bool {
        !self.drives.is_empty()
            || self
                .keys
                .windows(2)
                .any(|w| w[0].value != w[1].value || w[0].via.is_some())
    }

    /// Turns the events into keys, in frame order; refuses two keys at one frame, overlapping
    /// changes, keys under a drive, and changes that end before they start.
    pub fn resolve(&mut self) -> Result<(), SceneError> {
        let mut events = std::mem::take(&mut self.events);
        for (e, place) in &events {
            if let Event::Change { a, b, .. } | Event::Move { a, b, .. } = e {
                if b <= a {
                    return Err(SceneError::at(
                        place.0,
                        place.1.clone(),
                        format!(
                            "this {} ends (frame {b}) at or before it starts (frame {a})",
                            &e.what()[2..]
                        ),
                    ));
                }
            }
        }
        // Conflicts, pair by pair (scripts hold a few events per track).
        for i in 0..events.len() {
            for j in i + 1..events.len() {
                conflict(&events[i], &events[j])?;
            }
        }
        // Frame order; at one frame a key comes before a change that starts there.
        events.sort_by(|(x, px), (y, py)| {
            let rank = |e: &Event| if matches!(e, Event::Set { .. }) { 0 } else { 1 };
            x.span()
                .0
                .total_cmp(&y.span().0)
                .then(rank(x).cmp(&rank(y)))
                .then((px.0, px.1.start).cmp(&(py.0, py.1.start)))
        });
        let mut keys: Vec<Key> = Vec::new();
        for (e, _) in &events {
            match e {
                Event::Set { frame, value, ease } => keys.push(Key {
                    frame: *frame,
                    value: *value,
                    ease: *ease,
                    via: None,
                }),
                Event::Change { a, b, target, ease } => {
                    let start = value_of(&keys, self.default, *a);
                    let end = match target {
                        Target::To(v) => *v,
                        Target::By(d) => std::array::from_fn(|k| start[k] + d[k]),
                        Target::Factor(f) => std::array::from_fn(|k| start[k] * f[k]),
                    };
                    open_at(&mut keys, *a, start, *ease, None);
                    keys.push(Key {
                        frame: *b,
                        value: end,
                        ease: Ease::Linear,
                        via: None,
                    });
                }
                Event::Move { a, b, via, ease } => {
                    let (p0, _) = via.path.at(0.0);
                    let (p1, _) = via.path.at(1.0);
                    open_at(
                        &mut keys,
                        *a,
                        [p0.x, p0.y, 0.0, 0.0],
                        *ease,
                        Some(via.clone()),
                    );
                    keys.push(Key {
                        frame: *b,
                        value: [p1.x, p1.y, 0.0, 0.0],
                        ease: Ease::Linear,
                        via: None,
                    });
                }
                Event::Drive { range, exprs } => self.drives.push((
                    range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
                    exprs.clone(),
                )),
            }
        }
        self.keys = keys;
        Ok(())
    }

    /// The keyed value at `frame` (drives are the caller's: they need the scene).
    pub fn at(&self, frame: f64) -> Value {
        value_of(&self.keys, self.default, frame)
    }

    /// The drive covering `frame`, if any.
    pub fn drive_at(&self, frame: f64) -> Option<&[Expr]> {
        self.drives
            .iter()
            .find(|((a, b), _)| frame >= *a && frame <= *b)
            .map(|(_, e)| &e[..])
    }

    /// How far (radians) oriented moves have turned the object by `frame`: the tangent's turn
    /// since the start of the move it is in, or of the last one it finished.
    pub fn orient_turn(&self, frame: f64) -> f64 {
        let mut turn = 0.0;
        for (i, k) in self.keys.iter().enumerate() {
            let Some(via) = k.via.as_ref().filter(|v| v.orient) else {
                continue;
            };
            let Some(next) = self.keys.get(i + 1) else {
                continue;
            };
            if frame <= k.frame {
                break;
            }
            let u = ((frame - k.frame) / (next.frame - k.frame)).min(1.0);
            let (_, a0) = via.path.at(0.0);
            let (_, a) = via.path.at(k.ease.apply(u));
            turn = a - a0;
        }
        turn
    }
}

/// Makes the last key (at `frame`) open the next segment with `ease` and `via`, or adds one.
fn open_at(keys: &mut Vec<Key>, frame: f64, value: Value, ease: Ease, via: Option<Via>) {
    match keys.last_mut() {
        Some(k) if k.frame == frame => {
            k.value = value;
            k.ease = ease;
            k.via = via;
        }
        _ => keys.push(Key {
            frame,
            value,
            ease,
            via,
        }),
    }
}

fn lerp(a: &Value, b: &Value, u: f64) -> Value {
    std::array::from_fn(|k| {
        if u == 1.0 {
            b[k]
        } else {
            a[k] + (b[k] - a[k]) * u
        }
    })
}

/// The value of keys at `frame`.
fn value_of(keys: &[Key], default: Value, frame: f64) -> Value {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return default;
    };
    if frame <= first.frame {
        return first.value;
    }
    if frame >= last.frame {
        return last.value;
    }
    let i = keys.partition_point(|k| k.frame <= frame) - 1;
    let (k0, k1) = (&keys[i], &keys[i + 1]);
    let u = (frame - k0.frame) / (k1.frame - k0.frame);
    if let Some(via) = &k0.via {
        let (p, _) = via.path.at(k0.ease.apply(u));
        return [p.x, p.y, 0.0, 0.0];
    }
    if k0.ease == Ease::Spline {
        return spline(keys, i, u);
    }
    lerp(&k0.value, &k1.value, k0.ease.apply(u))
}

/// Catmull-Rom through the keys (Maya's auto tangents, for keys unevenly spaced in time): the
/// tangent at a key is the slope between its neighbours, one-sided at the ends.
fn spline(keys: &[Key], i: usize, u: f64) -> Value {
    let slope = |j: usize| -> Value {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(keys.len() - 1));
        let dt = keys[b].frame - keys[a].frame;
        std::array::from_fn(|k| (keys[b].value[k] - keys[a].value[k]) / dt)
    };
    let (k0, k1) = (&keys[i], &keys[i + 1]);
    let h = k1.frame - k0.frame;
    let (m0, m1) = (slope(i), slope(i + 1));
    let (u2, u3) = (u * u, u * u * u);
    let (h00, h10, h01, h11) = (
        2.0 * u3 - 3.0 * u2 + 1.0,
        u3 - 2.0 * u2 + u,
        -2.0 * u3 + 3.0 * u2,
        u3 - u2,
    );
    std::array::from_fn(|k| {
        h00 * k0.value[k] + h10 * h * m0[k] + h01 * k1.value[k] + h11 * h * m1[k]
    })
}

/// Whether two events of one track clash; the error names the later line and the other one.
/// Two keys clash at one frame, a drive with anything it overlaps, and a change may start where
/// another ends or a key stands, not inside it (a key at a change's end is a second key there).
fn conflict((ei, pi): &(Event, Place), (ej, pj): &(Event, Place)) -> Result<(), SceneError> {
    let ((a0, a1), (b0, b1)) = (ei.span(), ej.span());
    let drive = matches!(ei, Event::Drive { .. }) || matches!(ej, Event::Drive { .. });
    let (is_set_i, is_set_j) = (
        matches!(ei, Event::Set { .. }),
        matches!(ej, Event::Set { .. }),
    );
    let sets = is_set_i && is_set_j;
    let inside = |f: f64, s: f64, e: f64| f > s && f < e;
    let clash = if sets {
        a0 == b0
    } else if drive {
        a0 <= b1 && b0 <= a1
    } else if is_set_i {
        inside(a0, b0, b1) || a0 == b1
    } else if is_set_j {
        inside(b0, a0, a1) || b0 == a1
    } else {
        a0 < b1 && b0 < a1
    };
    if !clash {
        return Ok(());
    }
    let (first, second) = if pi.0 == pj.0 && pj.1.start < pi.1.start {
        ((ej, pj), (ei, pi))
    } else {
        ((ei, pi), (ej, pj))
    };
    Err(SceneError::at(
        second.1 .0,
        second.1 .1.clone(),
        format!(
            "{} of this track conflicts with {} on another line",
            second.0.what(),
            first.0.what()
        ),
    )
    .label(if sets {
        "a second key at the same frame"
    } else {
        "overlaps"
    })
    .also(first.1 .0, first.1 .1.clone(), "the other one"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn place(line: usize) -> Place {
        (0, line * 10..line * 10 + 3)
    }

    fn set(frame: f64, v: f64, ease: Ease) -> Event {
        Event::Set {
            frame,
            value: [v, 0.0, 0.0, 0.0],
            ease,
        }
    }

    #[test]
    fn changes_key_the_value_at_their_start() {
        let mut t = Track::new([5.0, 0.0, 0.0, 0.0], 1);
        t.push(
            Event::Change {
                a: 10.0,
                b: 20.0,
                target: Target::By([10.0, 0.0, 0.0, 0.0]),
                ease: Ease::Linear,
            },
            place(2),
        );
        t.push(set(0.0, 1.0, Ease::Hold), place(1));
        t.resolve().unwrap();
        assert_eq!(t.at(0.0)[0], 1.0);
        assert_eq!(t.at(9.0)[0], 1.0);
        assert_eq!(t.at(15.0)[0], 6.0);
        assert_eq!(t.at(25.0)[0], 11.0);
    }

    #[test]
    fn conflicts_name_both_lines() {
        let mut t = Track::new([0.0; 4], 1);
        t.push(set(4.0, 1.0, Ease::Linear), place(1));
        t.push(set(4.0, 2.0, Ease::Linear), place(3));
        let e = t.resolve().unwrap_err();
        assert_eq!(e.span(), place(3).1);
        let mut t = Track::new([0.0; 4], 1);
        let ch = |a, b| Event::Change {
            a,
            b,
            target: Target::To([1.0, 0.0, 0.0, 0.0]),
            ease: Ease::Linear,
        };
        t.push(ch(0.0, 10.0), place(1));
        t.push(ch(10.0, 20.0), place(2));
        assert!(t.resolve().is_ok(), "back-to-back changes are fine");
        let mut t = Track::new([0.0; 4], 1);
        t.push(ch(0.0, 10.0), place(1));
        t.push(ch(5.0, 20.0), place(2));
        assert!(t.resolve().is_err());
        let mut t = Track::new([0.0; 4], 1);
        t.push(ch(0.0, 10.0), place(1));
        t.push(set(10.0, 3.0, Ease::Linear), place(2));
        assert!(t.resolve().is_err(), "a key at a change's end");
    }

    #[test]
    fn spline_passes_through_its_keys_with_catmull_rom_tangents() {
        let mut t = Track::new([0.0; 4], 1);
        for (f, v) in [(0.0, 0.0), (10.0, 10.0), (20.0, 0.0), (30.0, 10.0)] {
            t.push(set(f, v, Ease::Spline), place(f as usize));
        }
        t.resolve().unwrap();
        assert_eq!(t.at(10.0)[0], 10.0);
        // Tangent at key 1 is (0 - 0) / 20 = 0: a maximum there.
        assert!(t.at(9.0)[0] < 10.0 && t.at(11.0)[0] < 10.0);
        // Segment 0: h = 10, m0 = 1 (one-sided), m1 = 0; at u = 0.5: 0.5·10 + 0.125·10 - 0.125·0.
        assert!((t.at(5.0)[0] - 6.25).abs() < 1e-12);
    }
}
