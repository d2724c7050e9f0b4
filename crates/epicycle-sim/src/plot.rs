//! The sweep's figure, as a standalone SVG written by hand (no plotting dependency): three
//! panels against message loss (completed runs, violations per run, median exchange time), one
//! colour per scenario, one dash pattern per noise level.

use crate::sweep::Cell;
use std::fmt::Write as _;

const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
];
const DASHES: [&str; 4] = ["", "6,3", "2,3", "10,3,2,3"];
const PANEL_W: f64 = 300.0;
const PANEL_H: f64 = 220.0;
const LEFT: f64 = 55.0;
const TOP: f64 = 75.0;
const GAP: f64 = 70.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Returns a "nice" upper bound for an axis holding values up to `max`.
fn nice_max(max: f64) -> f64 {
    if max <= 0.0 {
        return 1.0;
    }
    let p = 10f64.powf(max.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if max <= m * p {
            return m * p;
        }
    }
    10.0 * p
}

/// Returns the SVG document.
pub fn svg(cells: &[Cell], title: &str) -> String {
    let mut scenarios: Vec<&str> = Vec::new();
    let mut losses: Vec<f64> = Vec::new();
    let mut noises: Vec<f64> = Vec::new();
    for c in cells {
        if !scenarios.contains(&c.scenario.as_str()) {
            scenarios.push(&c.scenario);
        }
        if !losses.contains(&c.loss) {
            losses.push(c.loss);
        }
        if !noises.contains(&c.noise) {
            noises.push(c.noise);
        }
    }
    losses.sort_by(f64::total_cmp);
    noises.sort_by(f64::total_cmp);
    let panels: [(&str, Metric); 3] = [
        ("completed runs (%)", |c| Some(c.completed * 100.0)),
        ("two-defender violations per run", |c| {
            Some(c.violations as f64 / c.runs.max(1) as f64)
        }),
        ("exchange time, median (s)", |c| c.exchange_time),
    ];
    let width = LEFT + 3.0 * PANEL_W + 2.0 * GAP + 30.0;
    let legend_rows = scenarios.len().max(noises.len()) as f64;
    let height = TOP + PANEL_H + 60.0 + 18.0 * legend_rows + 20.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" \
         viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(
        s,
        "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{LEFT}\" y=\"22\" \
         font-size=\"15\" font-weight=\"bold\">The goalkeeper exchange under message loss and \
         noise</text>\n<text x=\"{LEFT}\" y=\"38\" fill=\"#555\">{}</text>",
        esc(title)
    );
    let axes = Axes {
        cells,
        scenarios,
        losses,
        noises,
    };
    for (k, (label, metric)) in panels.iter().enumerate() {
        panel(&mut s, &axes, k, label, *metric);
    }
    legend(&mut s, &axes.scenarios, &axes.noises);
    s.push_str("</svg>\n");
    s
}

/// A cell's value on a panel's y axis (`None`: no value, e.g. no exchange).
type Metric = fn(&Cell) -> Option<f64>;

/// What every panel shares: the cells and the values on the axes and in the legend.
struct Axes<'a> {
    cells: &'a [Cell],
    scenarios: Vec<&'a str>,
    losses: Vec<f64>,
    noises: Vec<f64>,
}

/// Draws panel `k`: its frame, grid, axis labels and one line per scenario and noise level.
fn panel(s: &mut String, axes: &Axes<'_>, k: usize, label: &str, metric: Metric) {
    let (cells, losses) = (axes.cells, &axes.losses);
    let x_max = losses.last().copied().unwrap_or(1.0).max(1e-9);
    let x0 = LEFT + k as f64 * (PANEL_W + GAP);
    let y_max = if k == 0 {
        100.0
    } else {
        nice_max(cells.iter().filter_map(metric).fold(0.0, f64::max))
    };
    let px = |loss: f64| x0 + loss / x_max * PANEL_W;
    let py = |v: f64| TOP + PANEL_H - v / y_max * PANEL_H;
    let _ = writeln!(
        s,
        "<rect x=\"{x0}\" y=\"{TOP}\" width=\"{PANEL_W}\" height=\"{PANEL_H}\" fill=\"none\" \
         stroke=\"#333\"/>\n<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" \
         font-weight=\"bold\">{}</text>",
        x0 + PANEL_W / 2.0,
        TOP - 6.0,
        esc(label)
    );
    for i in 0..=4 {
        let v = y_max * f64::from(i) / 4.0;
        let y = py(v);
        let _ = writeln!(
            s,
            "<line x1=\"{x0}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            x0 + PANEL_W,
            x0 - 4.0,
            y + 4.0,
            trim(v)
        );
    }
    for &l in losses {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            px(l),
            TOP + PANEL_H + 15.0,
            trim(l)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">message loss</text>",
        x0 + PANEL_W / 2.0,
        TOP + PANEL_H + 32.0
    );
    for (si, scenario) in axes.scenarios.iter().enumerate() {
        for (ni, &noise) in axes.noises.iter().enumerate() {
            let points: Vec<(f64, f64)> = losses
                .iter()
                .filter_map(|&l| {
                    let c = cells
                        .iter()
                        .find(|c| c.scenario == *scenario && c.loss == l && c.noise == noise)?;
                    metric(c).map(|v| (px(l), py(v)))
                })
                .collect();
            if points.is_empty() {
                continue;
            }
            let colour = COLOURS[si % COLOURS.len()];
            let dash = DASHES[ni % DASHES.len()];
            let path: Vec<String> = points
                .iter()
                .map(|(x, y)| format!("{x:.1},{y:.1}"))
                .collect();
            let _ = writeln!(
                s,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" \
                 stroke-dasharray=\"{dash}\"/>",
                path.join(" ")
            );
            for (x, y) in points {
                let _ = writeln!(
                    s,
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2.5\" fill=\"{colour}\"/>"
                );
            }
        }
    }
}

/// Draws the legend: one colour per scenario, one dash pattern per noise level.
fn legend(s: &mut String, scenarios: &[&str], noises: &[f64]) {
    let ly = TOP + PANEL_H + 55.0;
    for (si, scenario) in scenarios.iter().enumerate() {
        let y = ly + 18.0 * si as f64;
        let colour = COLOURS[si % COLOURS.len()];
        let _ = writeln!(
            s,
            "<line x1=\"{LEFT}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{colour}\" \
             stroke-width=\"3\"/><text x=\"{}\" y=\"{}\">{}</text>",
            LEFT + 28.0,
            LEFT + 34.0,
            y + 4.0,
            esc(scenario)
        );
    }
    let nx = LEFT + PANEL_W + GAP;
    for (ni, noise) in noises.iter().enumerate() {
        let y = ly + 18.0 * ni as f64;
        let _ = writeln!(
            s,
            "<line x1=\"{nx}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#333\" stroke-width=\"2\" \
             stroke-dasharray=\"{}\"/><text x=\"{}\" y=\"{}\">noise {}</text>",
            nx + 28.0,
            DASHES[ni % DASHES.len()],
            nx + 34.0,
            y + 4.0,
            trim(*noise)
        );
    }
}

fn trim(v: f64) -> String {
    let t = format!("{v:.2}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.is_empty() || t == "-" {
        "0".into()
    } else {
        t.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_one_line_per_scenario_and_noise_in_every_panel() {
        let cell = |scenario: &str, loss, noise| Cell {
            scenario: scenario.into(),
            loss,
            noise,
            runs: 10,
            distinct: 10,
            completed: 0.9,
            violations: 2,
            runs_violating: 2,
            violations_with_sensing: 0,
            exchange_time: Some(5.0),
            sensing_loops: 3.0,
            role_changes: 4.0,
            latency: None,
            goalkeeper_coverage: 0.9,
            lost_fraction: loss,
        };
        let cells = vec![
            cell("exchange", 0.0, 0.0),
            cell("exchange", 0.3, 0.0),
            cell("exchange", 0.0, 0.05),
            cell("exchange", 0.3, 0.05),
            cell("a<b", 0.0, 0.0),
        ];
        let svg = svg(&cells, "t");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 3 * 3);
        assert!(svg.contains("a&lt;b"));
        assert_eq!(nice_max(0.7), 1.0);
        assert_eq!(nice_max(13.0), 20.0);
        assert_eq!(trim(0.05), "0.05");
        assert_eq!(trim(0.0), "0");
    }
}
