//! Problem files (and files of `:hidden` states).

use super::sexpr::Sexpr;
use super::Parser;
use crate::ast::{Name, Problem};
use crate::diagnostic::Code;
use crate::source::Span;

impl Parser<'_> {
    pub(crate) fn problem(&mut self, name: Option<Name>, items: &[Sexpr], span: Span) -> Problem {
        let mut p = Problem {
            name,
            span,
            ..Problem::default()
        };
        for item in items {
            let Some(list) = item.list() else {
                self.error(
                    Code::UnexpectedToken,
                    item.span(),
                    "expected a `(:section …)`",
                );
                continue;
            };
            let rest = list.get(1..).unwrap_or(&[]);
            match item.head() {
                Some(":domain") => p.domain = rest.first().and_then(|n| self.name(n)),
                Some(":requirements") => {
                    p.requirements.extend(rest.iter().filter_map(|r| match r {
                        Sexpr::Word(w, s) => Some(Name {
                            text: w.clone(),
                            span: *s,
                        }),
                        Sexpr::List(..) => None,
                    }));
                }
                // The K-replanner grammar lets a problem declare `:constants`: they are objects
                // (once read and ignored, which emptied the types they populate).
                Some(":objects" | ":constants") => p.objects.extend(self.typed_list(rest, false)),
                Some(":init") => {
                    let mut init = std::mem::take(&mut p.init);
                    self.init_items(rest, &mut init);
                    p.init = init;
                }
                Some(":goal") => {
                    if rest.len() > 1 {
                        self.error(
                            Code::UnexpectedToken,
                            rest[1].span(),
                            "`:goal` takes one formula",
                        )
                        .help("combine goals with `(and …)`");
                    }
                    match rest.first() {
                        Some(g) => p.goal = self.formula(g),
                        None => {
                            self.error(Code::MissingElement, item.span(), "empty `:goal`");
                        }
                    }
                }
                Some(":hidden") => {
                    let mut h = Vec::new();
                    self.init_items(rest, &mut h);
                    p.hidden.push(h);
                }
                Some(":constraints") => self.constraints(rest, &mut p.constraints),
                Some(w) if w.starts_with(':') => self.other_section(w, item.span()),
                _ => {
                    self.error(
                        Code::UnexpectedToken,
                        item.span(),
                        "expected a `(:section …)`",
                    )
                    .help(
                        "problem sections are `:domain`, `:objects`, `:init`, `:goal`, `:hidden`",
                    );
                }
            }
        }
        p
    }
}
