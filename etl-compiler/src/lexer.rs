//! Tokens of the spec language.

use crate::diagnostic::{Diagnostic, Span};

/// A token's kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// A name or keyword.
    Ident(String),
    /// A number, possibly with a duration unit attached (`2s`, `500ms`).
    #[allow(missing_docs)]
    Number { value: f64, unit: Unit },
    /// A double-quoted string.
    Str(String),
    /// `(`
    LParen,
    /// `)`
    RParen,
    /// `[`
    LBracket,
    /// `]`
    RBracket,
    /// `,`
    Comma,
    /// `:`
    Colon,
    /// `;`
    Semi,
    /// `=`
    Eq,
    /// `!`
    Bang,
    /// `&&`
    AndAnd,
    /// `||`
    OrOr,
    /// `->`
    Arrow,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// End of input.
    Eof,
}

/// The unit written after a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// No unit: frames (in bounds) or a plain value.
    None,
    /// `s`
    Seconds,
    /// `ms`
    Millis,
}

/// A token and where it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    /// What it is.
    pub tok: Tok,
    /// Where it is.
    pub span: Span,
}

impl Tok {
    /// How the token is shown in "expected ..., found ..." messages.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Number { .. } => "a number".into(),
            Tok::Str(_) => "a string".into(),
            Tok::Eof => "the end of the file".into(),
            other => format!("`{}`", other.text()),
        }
    }
    fn text(&self) -> &'static str {
        match self {
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBracket => "[",
            Tok::RBracket => "]",
            Tok::Comma => ",",
            Tok::Colon => ":",
            Tok::Semi => ";",
            Tok::Eq => "=",
            Tok::Bang => "!",
            Tok::AndAnd => "&&",
            Tok::OrOr => "||",
            Tok::Arrow => "->",
            Tok::Lt => "<",
            Tok::Le => "<=",
            Tok::Gt => ">",
            Tok::Ge => ">=",
            _ => "",
        }
    }
}

/// Splits `src` into tokens (ending with [`Tok::Eof`]); bad characters are
/// reported and skipped, so lexing always finishes.
pub fn lex(src: &str, diagnostics: &mut Vec<Diagnostic>) -> Vec<Token> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < src.len() {
        match lexeme(src, i, diagnostics) {
            Lexeme::Token(tok, len) => {
                out.push(Token { tok, span: Span::new(i, i + len) });
                i += len;
            }
            Lexeme::Skip(len) => i += len,
        }
    }
    out.push(Token { tok: Tok::Eof, span: Span::new(src.len(), src.len()) });
    out
}

/// What starts at a position: a token of so many bytes, or bytes to skip
/// (space, a comment, something reported). Either length is at least 1.
enum Lexeme {
    Token(Tok, usize),
    Skip(usize),
}

/// The lexeme at byte `i` of `src` (a character boundary).
fn lexeme(src: &str, i: usize, diagnostics: &mut Vec<Diagnostic>) -> Lexeme {
    let bytes = src.as_bytes();
    let c = bytes[i];
    let one = |tok| Lexeme::Token(tok, 1);
    let two = |tok| Lexeme::Token(tok, 2);
    let next = bytes.get(i + 1).copied();
    match c {
        b' ' | b'\t' | b'\r' | b'\n' => Lexeme::Skip(1),
        b'#' => Lexeme::Skip(line_end(bytes, i) - i),
        b'/' if next == Some(b'/') => Lexeme::Skip(line_end(bytes, i) - i),
        b'(' => one(Tok::LParen),
        b')' => one(Tok::RParen),
        b'[' => one(Tok::LBracket),
        b']' => one(Tok::RBracket),
        b',' => one(Tok::Comma),
        b':' => one(Tok::Colon),
        b';' => one(Tok::Semi),
        b'=' => one(Tok::Eq),
        b'!' => one(Tok::Bang),
        b'&' if next == Some(b'&') => two(Tok::AndAnd),
        b'|' if next == Some(b'|') => two(Tok::OrOr),
        b'-' if next == Some(b'>') => two(Tok::Arrow),
        b'<' if next == Some(b'=') => two(Tok::Le),
        b'<' => one(Tok::Lt),
        b'>' if next == Some(b'=') => two(Tok::Ge),
        b'>' => one(Tok::Gt),
        b'"' => string(src, i, diagnostics),
        b'0'..=b'9' | b'.' | b'-' | b'+' => match number(src, i) {
            Some((tok, len)) => Lexeme::Token(tok, len),
            None if c.is_ascii_digit() || c == b'.' => {
                // `1.2.3`, `1..5`: say what it looks like, and skip all of it.
                let len =
                    bytes[i..].iter().take_while(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_')).count();
                diagnostics.push(
                    Diagnostic::error(
                        format!("malformed number `{}`", &src[i..i + len]),
                        Span::new(i, i + len),
                        "not a number",
                    )
                    .with_note("hint: numbers look like `3`, `0.25`, `-1.5e-3`, or `2s` and `500ms` in intervals"),
                );
                // A number stands in, so that the parser reports nothing more
                // about it (the file fails on the error above).
                Lexeme::Token(Tok::Number { value: 0.0, unit: Unit::None }, len)
            }
            None => {
                diagnostics.push(Diagnostic::error(
                    format!("unexpected character `{}`", c as char),
                    Span::new(i, i + 1),
                    "not part of any token",
                ));
                Lexeme::Skip(1)
            }
        },
        c if c.is_ascii_alphabetic() || c == b'_' => {
            let len = bytes[i..].iter().take_while(|b| b.is_ascii_alphanumeric() || **b == b'_').count();
            Lexeme::Token(Tok::Ident(src[i..i + len].to_string()), len)
        }
        _ => {
            // A run of such characters is one problem, reported once.
            let len: usize = src[i..].chars().take_while(|&ch| is_stray(ch)).map(char::len_utf8).sum();
            let len = len.max(1);
            let run = &src[i..i + len];
            let shown: String = run.chars().take(16).collect();
            let (what, more) = if run.chars().count() == 1 {
                ("character", "")
            } else {
                ("characters", if shown.len() < run.len() { "…" } else { "" })
            };
            diagnostics.push(Diagnostic::error(
                format!("unexpected {what} `{shown}{more}`"),
                Span::new(i, i + len),
                "not part of any token",
            ));
            Lexeme::Skip(len)
        }
    }
}

/// Whether `ch` starts no token at all (the `_` arm of [`lexeme`]).
fn is_stray(ch: char) -> bool {
    !(ch.is_ascii_alphanumeric() || ch.is_ascii_whitespace() || "_()[],:;=!&|-<>\"./+#".contains(ch))
}

/// Where the line that byte `i` is on ends (its newline, or the end of the text).
fn line_end(bytes: &[u8], i: usize) -> usize {
    bytes[i..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |k| i + k)
}

/// A string at `i` (its opening `"`), which must close on the same line.
fn string(src: &str, i: usize, diagnostics: &mut Vec<Diagnostic>) -> Lexeme {
    let bytes = src.as_bytes();
    let j = i + 1 + bytes[i + 1..].iter().take_while(|&&b| b != b'"' && b != b'\n').count();
    if bytes.get(j) != Some(&b'"') {
        diagnostics.push(
            Diagnostic::error("unterminated string", Span::new(i, j), "this string has no closing `\"`")
                .with_note("hint: strings end on the same line"),
        );
        return Lexeme::Skip(j - i);
    }
    Lexeme::Token(Tok::Str(src[i + 1..j].to_string()), j + 1 - i)
}

/// A number at `i`: `[+-]digits[.digits][e[+-]digits]` with an optional `s` or
/// `ms` suffix directly after it.
fn number(src: &str, i: usize) -> Option<(Tok, usize)> {
    let b = src.as_bytes();
    let mut j = i;
    if matches!(b[j], b'-' | b'+') {
        j += 1;
    }
    let digits_start = j;
    while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
        j += 1;
    }
    if j == digits_start || !b[digits_start..j].iter().any(u8::is_ascii_digit) {
        return None;
    }
    if j < b.len() && matches!(b[j], b'e' | b'E') {
        let mut k = j + 1;
        if k < b.len() && matches!(b[k], b'-' | b'+') {
            k += 1;
        }
        if k < b.len() && b[k].is_ascii_digit() {
            while k < b.len() && b[k].is_ascii_digit() {
                k += 1;
            }
            j = k;
        }
    }
    let value: f64 = src[i..j].parse().ok()?;
    let rest = &src[j..];
    let is_word_end = |k: usize| !rest.as_bytes().get(k).is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_');
    let (unit, extra) = if rest.starts_with("ms") && is_word_end(2) {
        (Unit::Millis, 2)
    } else if rest.starts_with('s') && is_word_end(1) {
        (Unit::Seconds, 1)
    } else {
        (Unit::None, 0)
    };
    Some((Tok::Number { value, unit }, j + extra - i))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok> {
        let mut d = vec![];
        let t = lex(s, &mut d);
        assert!(d.is_empty(), "{d:?}");
        t.into_iter().map(|t| t.tok).collect()
    }

    #[test]
    fn numbers_units_and_arrows() {
        assert_eq!(
            toks("a -> -0.5 2s 500ms 1e-3 // c"),
            vec![
                Tok::Ident("a".into()),
                Tok::Arrow,
                Tok::Number { value: -0.5, unit: Unit::None },
                Tok::Number { value: 2.0, unit: Unit::Seconds },
                Tok::Number { value: 500.0, unit: Unit::Millis },
                Tok::Number { value: 1e-3, unit: Unit::None },
                Tok::Eof
            ]
        );
    }

    #[test]
    fn bad_characters_are_reported_and_skipped() {
        let mut d = vec![];
        let t = lex("a $ b", &mut d);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].labels[0].span, Span::new(2, 3));
        assert_eq!(t.len(), 3);
    }
}
