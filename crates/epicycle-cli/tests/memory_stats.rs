//! `solve --stats` and `--json-summary` report the search graph's nodes and bytes per node, and
//! the parts of `graph_memory` add up to `graph_bytes` (issue #16 item 3).

use std::process::Command;

const DOMAIN: &str = "(define (domain d) (:requirements :non-deterministic)
  (:predicates (at ?l) (road ?a ?b))
  (:action move :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (oneof (at ?b) (at ?a)))))";
const PROBLEM: &str = "(define (problem p) (:domain d) (:objects l1 l2 l3 l4 l5)
  (:init (at l1) (road l1 l2) (road l2 l3) (road l3 l4) (road l4 l5) (road l1 l3))
  (:goal (at l5)))";

#[test]
fn stats_report_nodes_and_bytes_per_node() {
    let dir = std::env::temp_dir().join(format!("epicycle-memory-stats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (d, p) = (dir.join("d.pddl"), dir.join("p.pddl"));
    std::fs::write(&d, DOMAIN).unwrap();
    std::fs::write(&p, PROBLEM).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .arg("solve")
        .arg(&d)
        .arg(&p)
        .args(["--stats", "--json-summary", "--out"])
        .arg(dir.join("plan.txt"))
        .output()
        .expect("runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let stat = |name: &str| -> String {
        err.lines()
            .find_map(|l| l.strip_prefix(&format!("{name}: ")))
            .unwrap_or_else(|| panic!("no {name} line in {err}"))
            .to_string()
    };
    let nodes: usize = stat("graph_nodes").parse().unwrap();
    let bytes: usize = stat("graph_bytes").parse().unwrap();
    let per_node: f64 = stat("bytes_per_node").parse().unwrap();
    // One engine answered: the graph at its peak is the graph at the end, every state in it.
    assert_eq!(nodes, stat("states").parse::<usize>().unwrap());
    assert!(nodes >= 5, "{err}");
    assert!(
        (per_node - bytes as f64 / nodes as f64).abs() < 0.1,
        "{err}"
    );
    let parts: usize = stat("graph_memory")
        .split(", ")
        .map(|part| {
            let n = part.rsplit(' ').nth(1).expect("NAME N B");
            n.parse::<usize>().expect("bytes")
        })
        .sum();
    assert_eq!(parts, bytes, "{err}");
    let json: serde_json::Value = serde_json::from_str(
        err.lines()
            .find(|l| l.starts_with('{'))
            .expect("a JSON summary line"),
    )
    .unwrap();
    assert_eq!(json["graph_nodes"].as_u64(), Some(nodes as u64));
    assert_eq!(json["graph_bytes"].as_u64(), Some(bytes as u64));
    assert!((json["bytes_per_node"].as_f64().unwrap() - per_node).abs() < 0.1);
}
