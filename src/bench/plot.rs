//! Line charts as SVG text, for the report's curves: log or linear axes, one polyline and
//! marker set per series, a legend. Small on purpose: enough to see a trend.

use std::fmt::Write as _;

/// One named curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its legend entry.
    pub name: String,
    /// Its points, `(x, y)`; points a log axis cannot show (zero or negative) are left out.
    pub points: Vec<(f64, f64)>,
}

/// A chart of some series.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The title.
    pub title: String,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
    /// Log scale on x.
    pub log_x: bool,
    /// Log scale on y.
    pub log_y: bool,
    /// The curves.
    pub series: Vec<Series>,
}

const COLOURS: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];
/// The canvas, and the margins around the plot area (the right one holds the legend).
const W: f64 = 640.0;
const H: f64 = 400.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 170.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 50.0;

impl Chart {
    /// The chart as an SVG document.
    pub fn svg(&self) -> String {
        let scale = |v: f64, log: bool| if log { v.log10() } else { v };
        let shown = |&(x, y): &(f64, f64)| {
            (!self.log_x || x > 0.0) && (!self.log_y || y > 0.0) && x.is_finite() && y.is_finite()
        };
        let all: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| shown(p)))
            .map(|&(x, y)| (scale(x, self.log_x), scale(y, self.log_y)))
            .collect();
        let range = |values: Vec<f64>| {
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            match (lo.is_finite(), hi > lo) {
                (true, true) => (lo, hi),
                (true, false) => (lo - 0.5, lo + 0.5),
                _ => (0.0, 1.0),
            }
        };
        // A log axis spans whole decades and ticks at each; a linear one starts at zero (a
        // cost curve is read against nothing, not against its own minimum) with five ticks.
        let axis = |(lo, hi): (f64, f64), log: bool| -> (f64, f64, Vec<f64>) {
            if log {
                let (lo, hi) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
                (lo, hi, (lo as i32..=hi as i32).map(f64::from).collect())
            } else {
                let lo = lo.min(0.0);
                (
                    lo,
                    hi,
                    (0..=4)
                        .map(|k| lo + (hi - lo) * f64::from(k) / 4.0)
                        .collect(),
                )
            }
        };
        let (x0, x1, x_ticks) = axis(range(all.iter().map(|p| p.0).collect()), self.log_x);
        let (y0, y1, y_ticks) = axis(range(all.iter().map(|p| p.1).collect()), self.log_y);
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * (W - LEFT - RIGHT);
        let py = |y: f64| H - BOTTOM - (y - y0) / (y1 - y0) * (H - TOP - BOTTOM);
        let label = |v: f64, log: bool| {
            if log {
                return format!("1e{v:.0}");
            }
            if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-2) {
                format!("{v:.1e}")
            } else {
                format!("{v:.0}")
            }
        };
        let mut svg = String::new();
        let _ = writeln!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(svg, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
            (W - RIGHT + LEFT) / 2.0,
            escape(&self.title)
        );
        for &fx in &x_ticks {
            let _ = writeln!(
                svg,
                r##"<line x1="{0:.1}" y1="{1}" x2="{0:.1}" y2="{2}" stroke="#ddd"/><text x="{0:.1}" y="{3}" text-anchor="middle">{4}</text>"##,
                px(fx),
                TOP,
                H - BOTTOM,
                H - BOTTOM + 16.0,
                label(fx, self.log_x)
            );
        }
        for &fy in &y_ticks {
            let _ = writeln!(
                svg,
                r##"<line x1="{0}" y1="{1:.1}" x2="{2}" y2="{1:.1}" stroke="#ddd"/><text x="{3}" y="{4:.1}" text-anchor="end">{5}</text>"##,
                LEFT,
                py(fy),
                W - RIGHT,
                LEFT - 6.0,
                py(fy) + 4.0,
                label(fy, self.log_y)
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            (W - RIGHT + LEFT) / 2.0,
            H - 12.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            svg,
            r#"<text x="16" y="{0}" text-anchor="middle" transform="rotate(-90 16 {0})">{1}</text>"#,
            (H - BOTTOM + TOP) / 2.0,
            escape(&self.y_label)
        );
        for (i, series) in self.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let points: Vec<(f64, f64)> = series
                .points
                .iter()
                .filter(|p| shown(p))
                .map(|&(x, y)| (px(scale(x, self.log_x)), py(scale(y, self.log_y))))
                .collect();
            let line: Vec<String> = points
                .iter()
                .map(|(x, y)| format!("{x:.1},{y:.1}"))
                .collect();
            let _ = writeln!(
                svg,
                r#"<polyline fill="none" stroke="{colour}" stroke-width="2" points="{}"/>"#,
                line.join(" ")
            );
            for (x, y) in &points {
                let _ = writeln!(
                    svg,
                    r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{colour}"/>"#
                );
            }
            let ly = TOP + 14.0 + 18.0 * i as f64;
            let _ = writeln!(
                svg,
                r#"<line x1="{0}" y1="{ly}" x2="{1}" y2="{ly}" stroke="{colour}" stroke-width="2"/><text x="{2}" y="{3}">{4}</text>"#,
                W - RIGHT + 10.0,
                W - RIGHT + 30.0,
                W - RIGHT + 36.0,
                ly + 4.0,
                escape(&series.name)
            );
        }
        svg.push_str("</svg>\n");
        svg
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_draws_each_series_and_skips_what_a_log_axis_cannot_show() {
        let chart = Chart {
            title: "a < b".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: true,
            log_y: true,
            series: vec![
                Series {
                    name: "one".into(),
                    points: vec![(1.0, 10.0), (10.0, 100.0), (0.0, 5.0)],
                },
                Series {
                    name: "two".into(),
                    points: vec![(1.0, 20.0), (10.0, 30.0)],
                },
            ],
        };
        let svg = chart.svg();
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert_eq!(
            svg.matches("<circle").count(),
            4,
            "the point at x = 0 is left out"
        );
        assert!(svg.contains("a &lt; b"));
    }
}
