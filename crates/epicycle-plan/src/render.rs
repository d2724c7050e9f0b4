//! Plans as text (a readable program) and as Graphviz DOT.

use crate::plan::{NodeId, Plan, Reasoning};
use epicycle_task::Task;
use std::fmt::Write;

impl Plan {
    /// Returns the plan as a program: one numbered line per node, `if … goto …` at branches.
    ///
    /// ```text
    /// 0: (go-near-area r2)
    /// 1: (sense-free-area r2)
    ///    if (area-free) goto 2
    ///    if (not (area-free)) goto 1
    /// 2: (enter-area r2)
    /// 3: goal
    /// ```
    pub fn to_text(&self, task: &Task) -> String {
        let order = self.display_order();
        let label: Vec<usize> = {
            let mut l = vec![0; self.nodes.len()];
            for (pos, id) in order.iter().enumerate() {
                l[id.index()] = pos;
            }
            l
        };
        let mut out = String::new();
        let _ = writeln!(
            out,
            "; {} plan{}, {} steps, {} nodes",
            self.guarantee,
            self.reasoning_note(),
            self.step_count(),
            self.nodes.len()
        );
        for (pos, &id) in order.iter().enumerate() {
            let n = self.node(id);
            if n.goal {
                let _ = writeln!(out, "{pos}: goal");
                continue;
            }
            let names: Vec<&str> = n
                .step
                .iter()
                .map(|&a| task.action(a).name.as_str())
                .collect();
            let _ = writeln!(out, "{pos}: {}", names.join(" || "));
            let next_in_order = order.get(pos + 1).copied();
            if n.edges.len() == 1 && Some(n.edges[0].to) == next_in_order {
                continue;
            }
            for (k, e) in n.edges.iter().enumerate() {
                let cond = Plan::outcome_label(task, &e.outcome);
                let target = label[e.to.index()];
                if n.edges.len() == 1 {
                    let _ = writeln!(out, "   goto {target}");
                } else if k + 1 == n.edges.len() && n.edges.len() == 2 {
                    let _ = writeln!(out, "   else goto {target}");
                } else {
                    let _ = writeln!(out, "   if {cond} goto {target}");
                }
            }
        }
        out
    }

    /// Returns ` by cases` for a plan by cases (its nodes stand for sets of worlds), else "".
    fn reasoning_note(&self) -> &'static str {
        match self.reasoning {
            Reasoning::Knowledge => "",
            Reasoning::Cases => " by cases",
        }
    }

    /// Returns the plan as a Graphviz digraph. Sensing branches are dashed and labelled with
    /// the observed literal; edges back to an earlier node (loops) are red and bold.
    pub fn to_dot(&self, task: &Task) -> String {
        let order = self.display_order();
        let mut rank = vec![usize::MAX; self.nodes.len()];
        for (pos, id) in order.iter().enumerate() {
            rank[id.index()] = pos;
        }
        let mut out = String::new();
        let _ = writeln!(out, "digraph plan {{");
        let _ = writeln!(out, "  rankdir=TB; node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=10]; edge [fontname=\"Helvetica\", fontsize=9];");
        let _ = writeln!(
            out,
            "  label=\"{} plan{} for {}\"; labelloc=t;",
            self.guarantee,
            self.reasoning_note(),
            escape(&task.name)
        );
        for &id in &order {
            let n = self.node(id);
            let known = task.describe(&n.state);
            let known = if known.len() > 8 {
                format!("{}\\n… {} more", known[..8].join("\\n"), known.len() - 8)
            } else {
                known.join("\\n")
            };
            let head = if n.goal {
                "GOAL".to_string()
            } else {
                n.step
                    .iter()
                    .map(|&a| escape(&task.action(a).name))
                    .collect::<Vec<_>>()
                    .join(" || ")
            };
            let style = if n.goal {
                ", style=\"rounded,filled\", fillcolor=\"#d4edda\""
            } else if id == self.initial {
                ", style=\"rounded,bold\""
            } else {
                ""
            };
            let _ = writeln!(
                out,
                "  n{} [label=\"{}: {}\\n—\\n{}\"{}];",
                id.0,
                rank[id.index()],
                head,
                escape_keep_newlines(&known),
                style
            );
        }
        for &id in &order {
            let n = self.node(id);
            let branching = n.edges.len() > 1;
            for e in &n.edges {
                let back = rank[e.to.index()] <= rank[id.index()];
                let mut attrs = Vec::new();
                let label = Plan::outcome_label(task, &e.outcome);
                if !label.is_empty() {
                    attrs.push(format!("label=\"{}\"", escape(&label)));
                }
                if branching {
                    attrs.push("style=dashed".into());
                }
                if back {
                    attrs.push("color=\"#c0392b\", penwidth=2, constraint=false".into());
                }
                let _ = writeln!(out, "  n{} -> n{} [{}];", id.0, e.to.0, attrs.join(", "));
            }
        }
        out.push_str("}\n");
        out
    }

    /// Returns the nodes reachable from the initial node in depth-first preorder, the others
    /// after them.
    pub fn display_order(&self) -> Vec<NodeId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut order = Vec::with_capacity(self.nodes.len());
        let mut stack = vec![self.initial];
        while let Some(id) = stack.pop() {
            if seen[id.index()] {
                continue;
            }
            seen[id.index()] = true;
            order.push(id);
            for e in self.node(id).edges.iter().rev() {
                if !seen[e.to.index()] {
                    stack.push(e.to);
                }
            }
        }
        for (i, s) in seen.iter().enumerate() {
            if !s {
                order.push(NodeId(i as u32));
            }
        }
        order
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn escape_keep_newlines(s: &str) -> String {
    s.replace('"', "\\\"")
}
