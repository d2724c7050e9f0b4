//! PDDL3 state-trajectory constraints `(:constraints φ)` and the sections epicycle does not
//! support.
//!
//! φ is a conjunction, possibly under `forall`, of `(always ψ)` and `(preference name φ)`.
//! `(forall (?x) (always ψ))` is read as `(always (forall (?x) ψ))`, which means the same. A
//! preference is soft (it ranks plans, it does not restrict them), so it is ignored with a
//! warning. Every other modal operator is an error: ignoring it would return plans that break it.

use super::sexpr::Sexpr;
use super::Parser;
use crate::ast::{Formula, Typed};
use crate::diagnostic::Code;
use crate::source::Span;

/// PDDL3's modal operators other than `always`.
const UNSUPPORTED_MODALS: &[&str] = &[
    "sometime",
    "at-most-once",
    "sometime-before",
    "sometime-after",
    "within",
    "always-within",
    "hold-during",
    "hold-after",
    "at",
    "at-end",
];

impl Parser<'_> {
    /// Reads the items of a `(:constraints …)` section into the ψ of each `(always ψ)`.
    pub(crate) fn constraints(&mut self, items: &[Sexpr], out: &mut Vec<Formula>) {
        for item in items {
            self.constraint(item, &[], out);
        }
    }

    fn constraint(&mut self, s: &Sexpr, vars: &[Typed], out: &mut Vec<Formula>) {
        let Sexpr::List(items, span) = s else {
            self.error(
                Code::UnexpectedToken,
                s.span(),
                "expected a constraint `(always …)`",
            );
            return;
        };
        let span = *span;
        let rest = items.get(1..).unwrap_or(&[]);
        match items.first().and_then(Sexpr::word) {
            None if items.is_empty() => {}
            Some("and") => {
                for c in rest {
                    self.constraint(c, vars, out);
                }
            }
            Some("forall") => {
                let (Some(list), Some(body), 2) =
                    (rest.first().and_then(Sexpr::list), rest.get(1), rest.len())
                else {
                    self.error(Code::MissingElement, span, "malformed `forall`")
                        .help("write `(forall (?x - type) (always φ))`");
                    return;
                };
                let mut inner = vars.to_vec();
                inner.extend(self.typed_list(list, true));
                self.constraint(body, &inner, out);
            }
            Some("always") => {
                let [psi] = rest else {
                    self.error(Code::MissingElement, span, "malformed `always`")
                        .help("write `(always φ)` with one formula");
                    return;
                };
                let Some(psi) = self.formula(psi) else { return };
                out.push(if vars.is_empty() {
                    psi
                } else {
                    Formula::Forall(vars.to_vec(), Box::new(psi), span)
                });
            }
            Some("preference") => {
                self.diagnostics.push(
                    crate::diagnostic::Diagnostic::new(
                        Code::IgnoredConstruct,
                        span,
                        "a preference is ignored",
                    )
                    .label("soft: it ranks plans, it does not restrict them"),
                );
            }
            Some(w) if UNSUPPORTED_MODALS.contains(&w) => {
                self.unsupported(
                    items[0].span(),
                    &format!("the constraint `{w}`"),
                    "epicycle supports `(always φ)` constraints only (docs/language.md)",
                );
            }
            _ => {
                self.error(
                    Code::UnexpectedToken,
                    span,
                    "expected `(always …)`, `(and …)`, `(forall …)` or `(preference …)`",
                );
            }
        }
    }

    /// Reports a construct that would change what a plan must satisfy or what an action does,
    /// and that epicycle cannot honour (an error, never a silent ignore).
    pub(crate) fn unsupported(&mut self, span: Span, what: &str, help: &str) {
        self.error(
            Code::UnsupportedConstruct,
            span,
            format!("{what} is not supported"),
        )
        .label("not supported")
        .help(help.to_string());
    }

    /// Reports a section other than the ones the parser reads: a warning for the few that
    /// cannot change which plans are right (costs, metrics, hints), an error for the others.
    pub(crate) fn other_section(&mut self, name: &str, span: Span) {
        match name {
            ":functions" | ":metric" | ":length" => {
                self.ignored(span, &format!("`{name}`"));
            }
            ":derived" => self.unsupported(
                span,
                "`:derived`",
                "derived predicates are not supported; a causal rule `(:rule …)` states a ramification",
            ),
            ":durative-action" => self.unsupported(
                span,
                "`:durative-action`",
                "epicycle plans with instantaneous actions only",
            ),
            _ => self.unsupported(
                span,
                &format!("the section `{name}`"),
                "an unknown section may change what a plan must satisfy; see docs/language.md for the sections epicycle reads",
            ),
        }
    }
}
