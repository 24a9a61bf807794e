//! Tokens of the scene language, each with its byte span in the file and whether white space
//! stands before and after it (the argument rule: a `+` or `-` with a space before and none
//! after starts a new argument).
//!
//! Lexing rules: `#` starts a comment, except mid-line where `#` and 3, 4, 6 or 8 hex digits
//! standing alone are a colour; words are letters, digits, `_`, `.` (for `ball.x`) and `-`
//! between letters (`bounce-out`, `by-factor`), with `{…}` glued to a word a part of its name
//! (`dot{i}`); numbers are decimal (`12`, `.5`, `1e-3`); strings are in double quotes with `\"`
//! and `\\` escapes.

use super::error::SceneError;
use std::ops::Range;

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// A word: a keyword, a name (maybe with `{…}` parts) or a reference `name.prop`.
    Word(String),
    /// A number.
    Num(f64),
    /// A string, unescaped.
    Str(String),
    /// A colour `#rgb`, `#rgba`, `#rrggbb` or `#rrggbbaa` (the text with its `#`).
    Colour(String),
    /// One of `+ - * / ^ ( ) , =`.
    Op(char),
    /// `{`, opening a block.
    Open,
    /// `}`, closing a block.
    Close,
}

/// A token with where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    /// The token.
    pub tok: Tok,
    /// Its bytes in the file.
    pub span: Range<usize>,
    /// White space (or the line's start) just before it.
    pub space_before: bool,
    /// White space (or the line's end) just after it.
    pub space_after: bool,
}

/// The tokens of one line (comments dropped).
#[derive(Clone, Debug)]
pub struct Line {
    /// The line's tokens.
    pub tokens: Vec<Token>,
}

fn is_word_start(c: char) -> bool {
    c.is_alphabetic() || c == '_'
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Splits `text` (the whole file) into lines of tokens. `file` names the file in errors.
pub fn lex(file: usize, text: &str) -> Result<Vec<Line>, SceneError> {
    let mut lines = Vec::new();
    let mut start = 0;
    for raw in text.split_inclusive('\n') {
        let tokens = lex_line(file, start, raw.trim_end_matches(['\n', '\r']))?;
        if !tokens.is_empty() {
            lines.push(Line { tokens });
        }
        start += raw.len();
    }
    Ok(lines)
}

/// The tokens of one line whose first byte is byte `base` of file `file`.
pub(crate) fn lex_line(file: usize, base: usize, line: &str) -> Result<Vec<Token>, SceneError> {
    let scan = Scan {
        line,
        chars: line.char_indices().collect(),
        file,
        base,
    };
    let chars = &scan.chars;
    let mut out: Vec<Token> = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let (pos, c) = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let space_before = pos == 0 || line[..pos].ends_with(char::is_whitespace);
        let (tok, next) = if c == '#' {
            // A colour mid-line: '#' and 3, 4, 6 or 8 hex digits, standing alone.
            let mut j = i + 1;
            while j < chars.len() && chars[j].1.is_ascii_hexdigit() {
                j += 1;
            }
            let digits = j - i - 1;
            let alone = j == chars.len() || chars[j].1.is_whitespace();
            if !out.is_empty() && alone && matches!(digits, 3 | 4 | 6 | 8) {
                (Tok::Colour(line[pos..scan.end(j)].to_string()), j)
            } else {
                break;
            }
        } else if c == '"' {
            scan.string(i)?
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.1.is_ascii_digit()))
        {
            scan.number(i)?
        } else if is_word_start(c) {
            scan.word(i)?
        } else {
            let tok = match c {
                '+' | '-' | '*' | '/' | '^' | '(' | ')' | ',' | '=' => Tok::Op(c),
                '{' => Tok::Open,
                '}' => Tok::Close,
                _ => {
                    return Err(scan.err(pos, c.len_utf8(), format!("unexpected character '{c}'")));
                }
            };
            (tok, i + 1)
        };
        i = next;
        let end = scan.end(i);
        let space_after = end == line.len() || line[end..].starts_with(char::is_whitespace);
        out.push(Token {
            tok,
            span: base + pos..base + end,
            space_before,
            space_after,
        });
    }
    Ok(out)
}

/// A line being cut into tokens: its characters with their byte offsets. Each reader takes the
/// index of a token's first character and gives the token and the index after it.
struct Scan<'a> {
    line: &'a str,
    chars: Vec<(usize, char)>,
    file: usize,
    base: usize,
}

impl Scan<'_> {
    /// An error over `len` bytes from byte `at` of the line.
    fn err(&self, at: usize, len: usize, msg: String) -> SceneError {
        SceneError::at(self.file, self.base + at..self.base + at + len.max(1), msg)
    }

    /// The byte offset of character `j` (the line's end past the last).
    fn end(&self, j: usize) -> usize {
        self.chars.get(j).map_or(self.line.len(), |c| c.0)
    }

    /// A string from the quote at `i`, with its escapes (`\"`, `\\`, `\n`).
    fn string(&self, i: usize) -> Result<(Tok, usize), SceneError> {
        let (pos, chars) = (self.chars[i].0, &self.chars);
        let mut s = String::new();
        let mut j = i + 1;
        loop {
            let Some(&(_, d)) = chars.get(j) else {
                return Err(self.err(pos, 1, "this string has no closing quote".into()));
            };
            match d {
                '"' => break,
                '\\' => {
                    match chars.get(j + 1).map(|c| c.1) {
                        Some(e @ ('"' | '\\')) => s.push(e),
                        Some('n') => s.push('\n'),
                        _ => {
                            return Err(self.err(
                                chars[j].0,
                                2,
                                "unknown escape in a string (use \\\" or \\\\)".into(),
                            ))
                        }
                    }
                    j += 2;
                }
                d => {
                    s.push(d);
                    j += 1;
                }
            }
        }
        Ok((Tok::Str(s), j + 1))
    }

    /// A number from its first digit (or point) at `i`, an exponent included.
    fn number(&self, i: usize) -> Result<(Tok, usize), SceneError> {
        let (pos, chars, line) = (self.chars[i].0, &self.chars, self.line);
        let mut j = i;
        while j < chars.len() && (chars[j].1.is_ascii_digit() || chars[j].1 == '.') {
            j += 1;
        }
        if j < chars.len() && matches!(chars[j].1, 'e' | 'E') {
            let mut k = j + 1;
            if k < chars.len() && matches!(chars[k].1, '+' | '-') {
                k += 1;
            }
            if k < chars.len() && chars[k].1.is_ascii_digit() {
                while k < chars.len() && chars[k].1.is_ascii_digit() {
                    k += 1;
                }
                j = k;
            }
        }
        let end = self.end(j);
        let s = &line[pos..end];
        if j < chars.len() && is_word_start(chars[j].1) {
            return Err(self.err(
                pos,
                end - pos + 1,
                format!("'{}' is not a number", &line[pos..=end]),
            ));
        }
        let v: f64 = s
            .parse()
            .map_err(|_| self.err(pos, end - pos, format!("'{s}' is not a number")))?;
        Ok((Tok::Num(v), j))
    }

    /// A word from its first letter at `i`: letters, digits, `_`, inner `-` and `.` before a
    /// letter, and `{…}` parts (a name built from values).
    fn word(&self, i: usize) -> Result<(Tok, usize), SceneError> {
        let (pos, chars, line) = (self.chars[i].0, &self.chars, self.line);
        let mut j = i;
        let mut depth = 0usize;
        while j < chars.len() {
            let d = chars[j].1;
            if depth > 0 {
                match d {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                j += 1;
                continue;
            }
            let next_letter = chars.get(j + 1).is_some_and(|n| n.1.is_alphabetic());
            if is_word_char(d)
                || (d == '-' && next_letter)
                || (d == '.' && chars.get(j + 1).is_some_and(|n| is_word_start(n.1)))
            {
                j += 1;
            } else if d == '{' {
                depth = 1;
                j += 1;
            } else {
                break;
            }
        }
        if depth > 0 {
            return Err(self.err(
                pos,
                line.len() - pos,
                "a '{' in this name is never closed".into(),
            ));
        }
        Ok((Tok::Word(line[pos..self.end(j)].to_string()), j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok> {
        lex(0, s)
            .unwrap()
            .into_iter()
            .flat_map(|l| l.tokens)
            .map(|t| t.tok)
            .collect()
    }

    #[test]
    fn words_numbers_colours_and_comments() {
        assert_eq!(
            toks("shape dot{i} circle 40 + i*60 .5 r 8 fill #2040d0 # a comment\n# whole line"),
            vec![
                Tok::Word("shape".into()),
                Tok::Word("dot{i}".into()),
                Tok::Word("circle".into()),
                Tok::Num(40.0),
                Tok::Op('+'),
                Tok::Word("i".into()),
                Tok::Op('*'),
                Tok::Num(60.0),
                Tok::Num(0.5),
                Tok::Word("r".into()),
                Tok::Num(8.0),
                Tok::Word("fill".into()),
                Tok::Colour("#2040d0".into()),
            ]
        );
        assert_eq!(
            toks("ease bounce-out by-factor ball.x n-1 1e-3"),
            vec![
                Tok::Word("ease".into()),
                Tok::Word("bounce-out".into()),
                Tok::Word("by-factor".into()),
                Tok::Word("ball.x".into()),
                Tok::Word("n".into()),
                Tok::Op('-'),
                Tok::Num(1.0),
                Tok::Num(1e-3),
            ]
        );
    }

    #[test]
    fn spacing_is_recorded_for_the_argument_rule() {
        let l = lex(0, "by 0 -40").unwrap();
        let minus = &l[0].tokens[2];
        assert_eq!(minus.tok, Tok::Op('-'));
        assert!(minus.space_before && !minus.space_after);
    }

    #[test]
    fn bad_tokens_are_errors_with_spans() {
        let e = lex(0, "shape a \"open").unwrap_err();
        assert_eq!(e.span(), 8..9);
        assert!(lex(0, "x 12abc").is_err());
        assert!(lex(0, "x ~").is_err());
    }
}
