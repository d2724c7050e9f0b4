//! The lexer: parentheses and words, `;` comments skipped, symbols lower-cased.

use crate::diagnostic::{Code, Diagnostic};
use crate::source::{FileId, Span};

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// `(`
    Open,
    /// `)`
    Close,
    /// A symbol, variable (`?x`), keyword (`:effect`) or number, lower-cased.
    Word,
}

/// One token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Where it is.
    pub span: Span,
    /// The lower-cased text of a word; empty for parentheses.
    pub text: String,
}

/// At most this many invalid-character diagnostics per file.
const MAX_CHAR_ERRORS: usize = 20;

/// Splits `text` into tokens. Invalid characters are reported and skipped.
pub fn lex(file: FileId, text: &str, diagnostics: &mut Vec<Diagnostic>) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut errors = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        match b {
            b'(' => {
                tokens.push(Token {
                    kind: TokenKind::Open,
                    span: Span::new(file, i, i + 1),
                    text: String::new(),
                });
                i += 1;
            }
            b')' => {
                tokens.push(Token {
                    kind: TokenKind::Close,
                    span: Span::new(file, i, i + 1),
                    text: String::new(),
                });
                i += 1;
            }
            b';' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            _ if b.is_ascii_whitespace() => i += 1,
            _ => {
                let start = i;
                while i < bytes.len() {
                    let c = bytes[i];
                    if c.is_ascii_whitespace() || c == b'(' || c == b')' || c == b';' {
                        break;
                    }
                    i += 1;
                }
                let word = &text[start..i];
                if let Some((off, ch)) = word.char_indices().find(|&(_, c)| !(c.is_ascii_graphic()))
                {
                    if errors < MAX_CHAR_ERRORS {
                        let at = start + off;
                        let msg = if ch == '\u{FFFD}' {
                            "bytes that are not UTF-8 in a name".to_string()
                        } else {
                            format!("invalid character {ch:?} in a name")
                        };
                        diagnostics.push(
                            Diagnostic::new(
                                Code::InvalidCharacter,
                                Span::new(file, at, at + ch.len_utf8()),
                                msg,
                            )
                            .label("not allowed here")
                            .help("PDDL names use ASCII letters, digits, `-` and `_`"),
                        );
                    }
                    errors += 1;
                    continue;
                }
                tokens.push(Token {
                    kind: TokenKind::Word,
                    span: Span::new(file, start, i),
                    text: word.to_ascii_lowercase(),
                });
            }
        }
    }
    tokens
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_lower_cased_and_comments_skipped() {
        let mut d = Vec::new();
        let t = lex(FileId(0), "(Define ; comment (\n ?X :Effect)", &mut d);
        let words: Vec<&str> = t.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(words, ["", "define", "?x", ":effect", ""]);
        assert!(d.is_empty());
    }

    #[test]
    fn invalid_characters_are_reported() {
        let mut d = Vec::new();
        let t = lex(FileId(0), "(a\u{1}b c)", &mut d);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].code, Code::InvalidCharacter);
        assert_eq!(t.len(), 3);
    }
}
