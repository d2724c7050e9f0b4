//! Tokens → s-expression trees, with an explicit stack (no recursion) and a depth limit, so
//! any input, however deeply nested, gives a diagnostic rather than a stack overflow.

use crate::diagnostic::{Code, Diagnostic};
use crate::lexer::{Token, TokenKind};
use crate::source::Span;

/// Lists nested deeper than this are reported (E0002) and skipped.
pub const MAX_DEPTH: usize = 200;

/// A word or a parenthesised list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Sexpr {
    /// A symbol, variable, keyword or number (lower-cased).
    Word(String, Span),
    /// A list; `span` covers both parentheses.
    List(Vec<Sexpr>, Span),
}

impl Sexpr {
    /// Returns the span.
    pub fn span(&self) -> Span {
        match self {
            Sexpr::Word(_, s) | Sexpr::List(_, s) => *s,
        }
    }

    /// Returns the word, if this is one.
    pub fn word(&self) -> Option<&str> {
        match self {
            Sexpr::Word(w, _) => Some(w),
            Sexpr::List(..) => None,
        }
    }

    /// Returns the items, if this is a list.
    pub fn list(&self) -> Option<&[Sexpr]> {
        match self {
            Sexpr::List(items, _) => Some(items),
            Sexpr::Word(..) => None,
        }
    }

    /// Returns the head word of a list, e.g. `and` for `(and …)`.
    pub fn head(&self) -> Option<&str> {
        self.list().and_then(|l| l.first()).and_then(Sexpr::word)
    }
}

/// Reads tokens into top-level s-expressions, reporting unbalanced parentheses (E0001) and
/// excessive nesting (E0002). Unclosed lists are closed at the end of the input.
pub fn read(tokens: &[Token], end: Span, diagnostics: &mut Vec<Diagnostic>) -> Vec<Sexpr> {
    let mut top = Vec::new();
    // Open lists: (items, span of the opening parenthesis).
    let mut stack: Vec<(Vec<Sexpr>, Span)> = Vec::new();
    // Depth beyond MAX_DEPTH that is being skipped.
    let mut skipped = 0usize;
    for t in tokens {
        if skipped > 0 {
            match t.kind {
                TokenKind::Open => skipped += 1,
                TokenKind::Close => skipped -= 1,
                TokenKind::Word => {}
            }
            continue;
        }
        match t.kind {
            TokenKind::Open => {
                if stack.len() >= MAX_DEPTH {
                    diagnostics.push(
                        Diagnostic::new(
                            Code::NestingTooDeep,
                            t.span,
                            format!("parentheses nested more than {MAX_DEPTH} deep"),
                        )
                        .label("this list is too deep")
                        .help("the nested part is skipped; PDDL formulas are rarely deeper than a few dozen levels"),
                    );
                    skipped = 1;
                } else {
                    stack.push((Vec::new(), t.span));
                }
            }
            TokenKind::Close => match stack.pop() {
                Some((items, open)) => {
                    let node = Sexpr::List(items, open.to(t.span));
                    match stack.last_mut() {
                        Some((parent, _)) => parent.push(node),
                        None => top.push(node),
                    }
                }
                None => diagnostics.push(
                    Diagnostic::new(Code::UnbalancedParenthesis, t.span, "unmatched `)`")
                        .label("no `(` opens this")
                        .help("remove it, or add the missing `(` before it"),
                ),
            },
            TokenKind::Word => {
                let node = Sexpr::Word(t.text.clone(), t.span);
                match stack.last_mut() {
                    Some((parent, _)) => parent.push(node),
                    None => top.push(node),
                }
            }
        }
    }
    if skipped > 0 {
        // The skipped part never closed either; the enclosing lists are reported below.
    }
    if let Some((_, innermost)) = stack.last() {
        diagnostics.push(
            Diagnostic::new(
                Code::UnbalancedParenthesis,
                *innermost,
                format!(
                    "{} unclosed `(` at end of file",
                    stack.len() + usize::from(skipped > 0)
                ),
            )
            .label("the innermost unclosed `(` is here")
            .help("add the missing `)`"),
        );
    }
    while let Some((items, open)) = stack.pop() {
        let node = Sexpr::List(items, open.to(end));
        match stack.last_mut() {
            Some((parent, _)) => parent.push(node),
            None => top.push(node),
        }
    }
    top
}
