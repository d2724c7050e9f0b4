//! Diagnostics: stable codes, labelled spans, rustc-style rendering and JSON.

use crate::source::{SourceMap, Span};
use serde::Serialize;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Input is accepted; something looks wrong or is approximated.
    Warning,
    /// The input is rejected.
    Error,
}

macro_rules! codes {
    ($($(#[$doc:meta])* $variant:ident = $id:literal, $name:literal;)*) => {
        /// A stable diagnostic code. The id (`E0203`) and name (`unknown-predicate`) never change
        /// meaning; new codes get new numbers. `E` codes are errors, `W` codes warnings.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Code {
            $($(#[$doc])* $variant,)*
        }

        impl Code {
            /// Every code, in numeric order.
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            /// Returns the code's id, e.g. `E0203`.
            pub fn id(self) -> &'static str {
                match self { $(Code::$variant => $id,)* }
            }

            /// Returns the code's name, e.g. `unknown-predicate`.
            pub fn name(self) -> &'static str {
                match self { $(Code::$variant => $name,)* }
            }
        }
    };
}

codes! {
    /// A `(` without its `)`, or a `)` without its `(`.
    UnbalancedParenthesis = "E0001", "unbalanced-parenthesis";
    /// Parentheses nested deeper than the parser's limit.
    NestingTooDeep = "E0002", "nesting-too-deep";
    /// A character that cannot start a PDDL token.
    InvalidCharacter = "E0003", "invalid-character";
    /// Bytes that are not UTF-8.
    InvalidUtf8 = "E0004", "invalid-utf8";
    /// A file with no PDDL in it.
    EmptyFile = "E0005", "empty-file";
    /// A file that looks binary (NUL bytes).
    BinaryFile = "E0006", "binary-file";
    /// A file that cannot be read.
    UnreadableFile = "E0007", "unreadable-file";
    /// The parser expected something else here.
    UnexpectedToken = "E0101", "unexpected-token";
    /// A required part (a name, a list, a formula) is missing.
    MissingElement = "E0102", "missing-element";
    /// Not `(define (domain …))` or `(define (problem …))`.
    NotADefinition = "E0103", "not-a-definition";
    /// A construct not allowed where it appears.
    MisplacedConstruct = "E0104", "misplaced-construct";
    /// Content after the definition.
    TrailingContent = "E0105", "trailing-content";
    /// A type used but not declared in `:types`.
    UndefinedType = "E0201", "undefined-type";
    /// An object or constant used but not declared.
    UnknownObject = "E0202", "unknown-object";
    /// A predicate used but not declared in `:predicates`.
    UnknownPredicate = "E0203", "unknown-predicate";
    /// A predicate used with the wrong number of arguments.
    WrongArity = "E0204", "wrong-arity";
    /// A variable used outside the parameters or quantifiers that bind it.
    UnboundVariable = "E0205", "unbound-variable";
    /// Two actions (or events, rules) with one name.
    DuplicateAction = "E0206", "duplicate-action";
    /// A predicate, type or object declared twice.
    DuplicateDeclaration = "E0207", "duplicate-declaration";
    /// An argument whose type does not fit the predicate's parameter.
    TypeMismatch = "E0208", "type-mismatch";
    /// `oneof` in a precondition, goal or condition: only effects are nondeterministic.
    OneofInCondition = "E0209", "oneof-in-condition";
    /// A rule effect that is not a conjunction of literals.
    InvalidRuleEffect = "E0210", "invalid-rule-effect";
    /// A problem given where a domain is expected, or the reverse.
    WrongFileKind = "E0211", "wrong-file-kind";
    /// A sensing section (`:observe ()`) that names no fluent.
    EmptyObservation = "E0212", "empty-observation";
    /// A construct that would change what a plan must satisfy or what an action does and that
    /// epicycle cannot honour (`sometime`, `:derived`, `:durative-action`, numeric conditions).
    UnsupportedConstruct = "E0213", "unsupported-construct";
    /// The ground task is too large (too many outcomes or disjuncts).
    GroundingTooLarge = "E0301", "grounding-too-large";
    /// The initial state contradicts the `:init` constraints or the rules.
    InconsistentInitialState = "E0302", "inconsistent-initial-state";
    /// A `:requirements` flag this front end does not know.
    UnknownRequirement = "W0001", "unknown-requirement";
    /// A section or keyword that is read and ignored (`:functions`, `:metric`, costs, …).
    IgnoredConstruct = "W0002", "ignored-construct";
    /// The problem names a different domain than the domain file defines.
    DomainNameMismatch = "W0003", "domain-name-mismatch";
    /// A construct whose meaning is approximated (probabilistic effects, sensing models).
    Approximated = "W0004", "approximated";
    /// An object declared with a type the domain does not declare (it is added).
    ImplicitType = "W0005", "implicit-type";
    /// A goal that no reachable state can satisfy.
    UnreachableGoal = "W0006", "unreachable-goal";
    /// A construct whose meaning differs between input dialects: says which reading was taken.
    DialectReading = "W0007", "dialect-reading";
    /// A fact of `:init` that names an object the problem does not declare: dropped, since no
    /// action or formula can mention it (what Fast Downward-based planners do).
    UndeclaredInitObject = "W0008", "undeclared-init-object";
}

impl Code {
    /// Returns the severity this code is reported with.
    pub fn severity(self) -> Severity {
        if self.id().starts_with('W') {
            Severity::Warning
        } else {
            Severity::Error
        }
    }
}

/// A labelled span inside a diagnostic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What to say under the caret (may be empty).
    pub message: String,
}

/// A problem with the user's input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The stable code.
    pub code: Code,
    /// Error or warning.
    pub severity: Severity,
    /// One line saying what is wrong.
    pub message: String,
    /// The main location, if any (an unreadable file has none).
    pub primary: Option<Label>,
    /// A file name when there is no span (unreadable or empty file).
    pub file: Option<String>,
    /// A hint on how to fix it.
    pub help: Option<String>,
    /// Other locations that explain it (where something was first defined).
    pub notes: Vec<Label>,
}

impl Diagnostic {
    /// Returns a diagnostic with `code`'s default severity, at `span`.
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: code.severity(),
            message: message.into(),
            primary: Some(Label {
                span,
                message: String::new(),
            }),
            file: None,
            help: None,
            notes: Vec::new(),
        }
    }

    /// Returns a diagnostic about a whole file (no span).
    pub fn file(code: Code, file: impl Into<String>, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: code.severity(),
            message: message.into(),
            primary: None,
            file: Some(file.into()),
            help: None,
            notes: Vec::new(),
        }
    }

    /// Sets the label under the caret.
    #[must_use]
    pub fn label(mut self, message: impl Into<String>) -> Self {
        if let Some(l) = &mut self.primary {
            l.message = message.into();
        }
        self
    }

    /// Sets the help line.
    #[must_use]
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Returns whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Returns whether any diagnostic in `diagnostics` is an error.
pub fn has_errors(diagnostics: &[Diagnostic]) -> bool {
    diagnostics.iter().any(Diagnostic::is_error)
}

/// Renders a diagnostic the way rustc and ruff do:
///
/// ```text
/// error[E0203]: unknown predicate `holding`
///   --> domain.pddl:42:12
///    |
/// 42 |   :effect (not (holding ?r ?b))
///    |                 ^^^^^^^ not declared in :predicates
///    = help: did you mean `has-ball`?
/// ```
pub fn render(diagnostic: &Diagnostic, sources: &SourceMap) -> String {
    let kind = match diagnostic.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    let mut out = format!("{kind}[{}]: {}\n", diagnostic.code.id(), diagnostic.message);
    let located = diagnostic
        .primary
        .as_ref()
        .and_then(|l| sources.get(l.span.file_id()).map(|f| (l, f)));
    match located {
        Some((label, file)) => {
            let (line, col) = file.line_col(label.span.start as usize);
            let (end_line, end_col) = file.line_col(label.span.end as usize);
            let gutter = line.to_string().len();
            let pad = " ".repeat(gutter);
            out.push_str(&format!("{pad}--> {}:{line}:{col}\n", file.name));
            out.push_str(&format!("{pad} |\n"));
            let chars: Vec<char> = file
                .line_text(line)
                .chars()
                .map(|c| if c == '\t' { ' ' } else { c })
                .collect();
            let mut width = if end_line == line {
                end_col.saturating_sub(col).max(1)
            } else {
                chars.len().saturating_sub(col - 1).max(1)
            };
            // Long lines (generated problems) are shown as a window around the span.
            let (text, col) = if chars.len() > 160 {
                let start = (col - 1).saturating_sub(60);
                let end = (start + 120).min(chars.len());
                width = width.min(end.saturating_sub(col - 1).max(1));
                let lead = if start > 0 { "…" } else { "" };
                let tail = if end < chars.len() { "…" } else { "" };
                let window: String = chars[start..end].iter().collect();
                (
                    format!("{lead}{window}{tail}"),
                    col - start + usize::from(start > 0),
                )
            } else {
                (chars.iter().collect(), col)
            };
            out.push_str(&format!("{line} | {text}\n"));
            let mut caret = format!("{pad} | {}{}", " ".repeat(col - 1), "^".repeat(width));
            if !label.message.is_empty() {
                caret.push(' ');
                caret.push_str(&label.message);
            }
            out.push_str(caret.trim_end());
            out.push('\n');
            for note in &diagnostic.notes {
                if let Some(f) = sources.get(note.span.file_id()) {
                    let (l, c) = f.line_col(note.span.start as usize);
                    out.push_str(&format!(
                        "{pad} = note: {} at {}:{l}:{c}\n",
                        note.message, f.name
                    ));
                }
            }
            if let Some(help) = &diagnostic.help {
                out.push_str(&format!("{pad} = help: {help}\n"));
            }
        }
        None => {
            if let Some(name) = &diagnostic.file {
                out.push_str(&format!(" --> {name}\n"));
            }
            if let Some(help) = &diagnostic.help {
                out.push_str(&format!("  = help: {help}\n"));
            }
        }
    }
    out
}

/// A diagnostic resolved to file, line and column, for `--format json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonDiagnostic {
    /// The code's id, e.g. `E0203`.
    pub code: &'static str,
    /// The code's name, e.g. `unknown-predicate`.
    pub name: &'static str,
    /// `error` or `warning`.
    pub severity: Severity,
    /// The message.
    pub message: String,
    /// The file name, if known.
    pub file: Option<String>,
    /// 1-based line of the start.
    pub line: Option<usize>,
    /// 1-based column of the start.
    pub column: Option<usize>,
    /// 1-based line of the end.
    pub end_line: Option<usize>,
    /// 1-based column of the end.
    pub end_column: Option<usize>,
    /// Byte offsets `[start, end)`.
    pub span: Option<(u32, u32)>,
    /// The label under the caret.
    pub label: Option<String>,
    /// The help line.
    pub help: Option<String>,
    /// Other locations: `{message, file, line, column}` each.
    pub notes: Vec<JsonNote>,
}

/// A secondary location of a diagnostic, resolved for `--format json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonNote {
    /// What is there.
    pub message: String,
    /// The file name.
    pub file: Option<String>,
    /// 1-based line.
    pub line: Option<usize>,
    /// 1-based column.
    pub column: Option<usize>,
}

/// Resolves a diagnostic for JSON output.
pub fn to_json(diagnostic: &Diagnostic, sources: &SourceMap) -> JsonDiagnostic {
    let mut j = JsonDiagnostic {
        code: diagnostic.code.id(),
        name: diagnostic.code.name(),
        severity: diagnostic.severity,
        message: diagnostic.message.clone(),
        file: diagnostic.file.clone(),
        line: None,
        column: None,
        end_line: None,
        end_column: None,
        span: None,
        label: None,
        help: diagnostic.help.clone(),
        notes: diagnostic
            .notes
            .iter()
            .map(|n| {
                let f = sources.get(n.span.file_id());
                let at = f.map(|f| f.line_col(n.span.start as usize));
                JsonNote {
                    message: n.message.clone(),
                    file: f.map(|f| f.name.clone()),
                    line: at.map(|(l, _)| l),
                    column: at.map(|(_, c)| c),
                }
            })
            .collect(),
    };
    if let Some(l) = &diagnostic.primary {
        if let Some(f) = sources.get(l.span.file_id()) {
            let (line, col) = f.line_col(l.span.start as usize);
            let (el, ec) = f.line_col(l.span.end as usize);
            j.file = Some(f.name.clone());
            j.line = Some(line);
            j.column = Some(col);
            j.end_line = Some(el);
            j.end_column = Some(ec);
        }
        j.span = Some((l.span.start, l.span.end));
        if !l.message.is_empty() {
            j.label = Some(l.message.clone());
        }
    }
    j
}

/// Renders diagnostics as a JSON array (one object per diagnostic).
pub fn render_json(diagnostics: &[Diagnostic], sources: &SourceMap) -> String {
    let all: Vec<JsonDiagnostic> = diagnostics.iter().map(|d| to_json(d, sources)).collect();
    serde_json::to_string_pretty(&all).unwrap_or_else(|_| "[]".into())
}

/// A diagnostic just recorded, to add a label or a help line to in place.
pub struct Recorded<'a>(pub &'a mut Diagnostic);

impl Recorded<'_> {
    /// Sets the label under the caret.
    pub fn label(self, message: impl Into<String>) -> Self {
        if let Some(l) = &mut self.0.primary {
            l.message = message.into();
        }
        self
    }

    /// Adds a secondary location.
    pub fn note(self, span: Span, message: impl Into<String>) -> Self {
        self.0.notes.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    /// Sets the help line.
    pub fn help(self, help: impl Into<String>) -> Self {
        self.0.help = Some(help.into());
        self
    }
}
