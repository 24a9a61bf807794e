//! Errors of scene scripts: where (file, byte span, shown as `file:line:col` with the line and a
//! caret under the token), what is wrong, and for conflicts the other line too.

use codespan_reporting::diagnostic::{Diagnostic, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use std::ops::Range;

/// The files of a scene (the script and what it includes), for showing errors.
#[derive(Clone, Debug, Default)]
pub struct Sources {
    names: Vec<String>,
    texts: Vec<String>,
}

impl Sources {
    /// Adds a file; returns its index.
    pub fn add(&mut self, name: String, text: String) -> usize {
        self.names.push(name);
        self.texts.push(text);
        self.names.len() - 1
    }

    /// The text of file `i`.
    pub fn text(&self, i: usize) -> &str {
        &self.texts[i]
    }

    /// A fingerprint of every file's text (FNV-1a): what the scene is, for naming caches.
    pub fn fingerprint(&self) -> u64 {
        use std::hash::Hasher;
        let mut h = fnv::FnvHasher::default();
        for t in &self.texts {
            h.write(t.as_bytes());
            h.write(&[0]);
        }
        h.finish()
    }

    /// The name of file `i`.
    pub fn name(&self, i: usize) -> &str {
        &self.names[i]
    }

    /// 1-based line and column of byte `at` in file `i`.
    pub fn line_col(&self, i: usize, at: usize) -> (usize, usize) {
        let text = &self.texts[i];
        let at = at.min(text.len());
        let before = &text[..floor_char(text, at)];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    }
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// An error in a scene script.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    file: usize,
    span: Range<usize>,
    message: String,
    /// What the caret says (an expectation, a suggestion), if more than the message.
    label: Option<String>,
    /// The other place, for conflicts: (file, span, what it is).
    other: Option<(usize, Range<usize>, String)>,
}

impl SceneError {
    /// An error at `span` of file `file`.
    pub fn at(file: usize, span: Range<usize>, message: impl Into<String>) -> SceneError {
        SceneError {
            file,
            span,
            message: message.into(),
            label: None,
            other: None,
        }
    }

    /// With words under the caret.
    pub fn label(mut self, text: impl Into<String>) -> SceneError {
        self.label = Some(text.into());
        self
    }

    /// With a second place (the other line of a conflict).
    pub fn also(mut self, file: usize, span: Range<usize>, text: impl Into<String>) -> SceneError {
        self.other = Some((file, span, text.into()));
        self
    }

    /// The byte span of the offending token.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// What is wrong (without the place).
    pub fn message(&self) -> &str {
        &self.message
    }

    /// `file:line:col` of the error.
    pub fn place(&self, sources: &Sources) -> String {
        let (l, c) = sources.line_col(self.file, self.span.start);
        format!("{}:{l}:{c}", sources.name(self.file))
    }

    /// `line:col` of the other place, if any.
    pub fn other_place(&self, sources: &Sources) -> Option<String> {
        self.other.as_ref().map(|(f, s, _)| {
            let (l, c) = sources.line_col(*f, s.start);
            format!("{}:{l}:{c}", sources.name(*f))
        })
    }

    /// The error as shown: a first line `file:line:col: message`, then the line with a caret
    /// (and the other line of a conflict).
    pub fn render(&self, sources: &Sources) -> String {
        if sources.texts[self.file].is_empty() {
            // A file that could not be read: nothing to point into.
            return format!("{}: {}", sources.name(self.file), self.message);
        }
        let mut files = SimpleFiles::new();
        for i in 0..sources.names.len() {
            files.add(sources.names[i].clone(), sources.texts[i].clone());
        }
        let clamp = |f: usize, s: &Range<usize>| {
            let len = sources.texts[f].len();
            let a = s.start.min(len);
            a..s.end.clamp(a, len)
        };
        let mut labels = vec![Label::primary(self.file, clamp(self.file, &self.span))
            .with_message(self.label.clone().unwrap_or_default())];
        if let Some((f, s, text)) = &self.other {
            labels.push(Label::secondary(*f, clamp(*f, s)).with_message(text.clone()));
        }
        let mut d = Diagnostic::error()
            .with_message(format!("{}: {}", self.place(sources), self.message))
            .with_labels(labels);
        if let (Some(place), Some((_, _, text))) = (self.other_place(sources), &self.other) {
            d = d.with_notes(vec![format!("{text}: {place}")]);
        }
        let mut out = term::termcolor::NoColor::new(Vec::new());
        let config = term::Config::default();
        if term::emit(&mut out, &config, &files, &d).is_err() {
            return format!("{}: {}", self.place(sources), self.message);
        }
        let text = String::from_utf8_lossy(&out.into_inner()).into_owned();
        text.strip_prefix("error: ")
            .unwrap_or(&text)
            .trim_end()
            .to_string()
    }
}

/// The closest of `names` to `name`, if close enough to suggest.
pub fn closest<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    names
        .map(|n| (strsim::damerau_levenshtein(name, n), n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 3) && *d < n.len().max(name.len()))
        .min_by_key(|(d, n)| (*d, n.to_string()))
        .map(|(_, n)| n)
}
