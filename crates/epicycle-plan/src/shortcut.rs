//! Needless steps taken out of a finished plan.
//!
//! A node whose step leads, by one of its outcomes, to a node that requires nothing the first
//! did not already know does nothing a later node needs: a monkey moved out of a way no one
//! takes, a sensing whose answer is not read. Wherever the first node is entered, the second
//! can be entered instead. The policy searches do not see this: each node's step is chosen
//! before the nodes after it are regressed to what they need.
//!
//! Why the plan stays valid (for knowledge-level plans, `Reasoning::Knowledge`): a node's own
//! check reads only its state, its step and its edges' targets, and each redirected edge now
//! ends at a node whose state is entailed by the old target's, so every check that passed still
//! passes. A node is replaced only by a target in a *later* strongly connected component of the
//! plan's graph (one that cannot lead back to it), so every redirected edge goes forward in the
//! order of the components: no cycle appears (a strong plan stays acyclic), and from every node
//! the goal is still reachable (a node's way out of its component either avoids the replaced
//! nodes or jumps, through one, to a later component, which reaches the goal by induction).
//! Weak plans are left alone: there a replacement need not reach the goal.

use crate::plan::{Guarantee, NodeId, Plan, Reasoning};

impl Plan {
    /// Takes out the needless steps (see the module's documentation) and the nodes no longer
    /// reachable; returns how many nodes the plan lost. Only strong and strong cyclic plans over
    /// knowledge states are changed.
    pub fn skip_needless_steps(&mut self) -> usize {
        if self.reasoning != Reasoning::Knowledge || self.guarantee == Guarantee::Weak {
            return 0;
        }
        let before = self.nodes.len();
        let component = self.components();
        let mut to: Vec<usize> = (0..before).collect();
        for (i, node) in self.nodes.iter().enumerate() {
            if node.goal {
                continue;
            }
            let later = node.edges.iter().map(|e| e.to.index()).find(|&j| {
                component[j] != component[i] && self.nodes[j].state.is_entailed_by(&node.state)
            });
            if let Some(j) = later {
                to[i] = j;
            }
        }
        // Chains of replacements end: each goes to a later component.
        let resolve = |mut i: usize| {
            while to[i] != i {
                i = to[i];
            }
            i
        };
        let targets: Vec<usize> = (0..before).map(resolve).collect();
        if targets.iter().enumerate().all(|(i, &j)| i == j) {
            return 0;
        }
        for node in &mut self.nodes {
            for edge in &mut node.edges {
                edge.to = NodeId(targets[edge.to.index()] as u32);
            }
        }
        self.initial = NodeId(targets[self.initial.index()] as u32);
        self.keep_reachable();
        before - self.nodes.len()
    }

    /// The strongly connected component of each node (Tarjan's algorithm, iterative; the
    /// numbers are otherwise arbitrary).
    fn components(&self) -> Vec<u32> {
        const NONE: u32 = u32::MAX;
        let n = self.nodes.len();
        let (mut index, mut low, mut component) = (vec![NONE; n], vec![0u32; n], vec![NONE; n]);
        let (mut stack, mut on_stack) = (Vec::new(), vec![false; n]);
        let (mut next_index, mut next_component) = (0u32, 0u32);
        for root in 0..n {
            if index[root] != NONE {
                continue;
            }
            // (node, next edge to look at)
            let mut calls = vec![(root, 0usize)];
            index[root] = next_index;
            low[root] = next_index;
            next_index += 1;
            stack.push(root);
            on_stack[root] = true;
            while let Some(&mut (v, ref mut k)) = calls.last_mut() {
                if let Some(edge) = self.nodes[v].edges.get(*k) {
                    *k += 1;
                    let w = edge.to.index();
                    if index[w] == NONE {
                        index[w] = next_index;
                        low[w] = next_index;
                        next_index += 1;
                        stack.push(w);
                        on_stack[w] = true;
                        calls.push((w, 0));
                    } else if on_stack[w] {
                        low[v] = low[v].min(index[w]);
                    }
                    continue;
                }
                calls.pop();
                if let Some(&(parent, _)) = calls.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        component[w] = next_component;
                        if w == v {
                            break;
                        }
                    }
                    next_component += 1;
                }
            }
        }
        component
    }

    /// Drops the nodes not reachable from the initial node and renumbers the rest in the order
    /// they are reached (depth first, edges in order).
    fn keep_reachable(&mut self) {
        const NONE: u32 = u32::MAX;
        let mut id = vec![NONE; self.nodes.len()];
        let mut order = Vec::new();
        let mut stack = vec![self.initial.index()];
        while let Some(i) = stack.pop() {
            if id[i] != NONE {
                continue;
            }
            id[i] = order.len() as u32;
            order.push(i);
            stack.extend(self.nodes[i].edges.iter().rev().map(|e| e.to.index()));
        }
        let mut old: Vec<Option<crate::plan::PlanNode>> = std::mem::take(&mut self.nodes)
            .into_iter()
            .map(Some)
            .collect();
        self.nodes = order
            .iter()
            .map(|&i| {
                let mut node = old[i].take().expect("each node once");
                for edge in &mut node.edges {
                    edge.to = NodeId(id[edge.to.index()]);
                }
                node
            })
            .collect();
        self.initial = NodeId(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{PlanEdge, PlanNode};
    use epicycle_task::{ActionId, FluentId, KnowledgeState, Literal, StepOutcome};

    fn state(known: &[(u32, bool)]) -> KnowledgeState {
        let mut s = KnowledgeState::unknown(4);
        for &(f, positive) in known {
            s.set(Literal {
                fluent: FluentId(f),
                positive,
            });
        }
        s
    }

    fn node(known: &[(u32, bool)], to: &[u32]) -> PlanNode {
        PlanNode {
            state: state(known),
            step: if to.is_empty() {
                Vec::new()
            } else {
                vec![ActionId(0)]
            },
            goal: to.is_empty(),
            edges: to
                .iter()
                .map(|&t| PlanEdge {
                    to: NodeId(t),
                    outcome: StepOutcome::default(),
                })
                .collect(),
        }
    }

    fn plan(guarantee: Guarantee, nodes: Vec<PlanNode>) -> Plan {
        Plan {
            guarantee,
            reasoning: Reasoning::Knowledge,
            initial: NodeId(0),
            nodes,
        }
    }

    /// 0 knows {a, b} and steps to 1, which needs only {a}: 0 is needless.
    #[test]
    fn a_step_to_a_node_that_needs_nothing_new_is_skipped() {
        let mut p = plan(
            Guarantee::Strong,
            vec![
                node(&[(0, true), (1, true)], &[1]),
                node(&[(0, true)], &[2]),
                node(&[(2, true)], &[]),
            ],
        );
        assert_eq!(p.skip_needless_steps(), 1);
        assert_eq!(p.nodes.len(), 2);
        assert_eq!(p.nodes[0].state, state(&[(0, true)]));
        assert_eq!(p.nodes[0].edges[0].to, NodeId(1));
        assert!(p.nodes[1].goal);
    }

    /// 1 senses: one branch goes back to 0 (which needs less than 1 knows), the other to the
    /// goal. Replacing 1 by 0 would leave 0 → 0 with no way out: 0 is in 1's component, so 1
    /// stays.
    #[test]
    fn a_node_is_never_replaced_by_one_that_leads_back_to_it() {
        let mut p = plan(
            Guarantee::StrongCyclic,
            vec![
                node(&[(0, true)], &[1]),
                node(&[(0, true), (1, true)], &[0, 2]),
                node(&[(2, true)], &[]),
            ],
        );
        let before = p.clone();
        assert_eq!(p.skip_needless_steps(), 0);
        assert_eq!(p, before);
    }

    #[test]
    fn weak_plans_are_left_alone() {
        let mut p = plan(
            Guarantee::Weak,
            vec![
                node(&[(0, true), (1, true)], &[1]),
                node(&[(0, true)], &[2]),
                node(&[(2, true)], &[]),
            ],
        );
        assert_eq!(p.skip_needless_steps(), 0);
    }
}
