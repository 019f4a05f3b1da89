//! Line plots drawn with `plotters`: round ticks (decades on a logarithmic x axis), the legend
//! inside the plot area, error bars, and notes (why a curve is absent) in the plot. Each plot is
//! written as an SVG and, drawn the same way into a raster ([`super::raster`]), a PNG beside it.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::raster::Image;
use super::write_atomic;

/// The size of a plot in pixels.
const SIZE: (u32, u32) = (900, 520);

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    Line,
    Markers,
    /// Crosses (values of a formula at chosen points, beside measured markers).
    Crosses,
    /// Markers with a vertical bar of ± the third value of each point.
    ErrorBars,
}

/// One curve: label, points `(x, y, error)`, style, colour (an index into the palette).
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64, f64)>,
    pub style: Style,
    pub color: usize,
}

/// A 2D plot.
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub series: Vec<Series>,
    /// Lines of text drawn inside the plot area, bottom left.
    pub notes: Vec<String>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x17, 0xbe, 0xcf),
];

impl Plot {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Plot {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            series: Vec::new(),
            notes: Vec::new(),
        }
    }

    fn push(mut self, label: &str, points: Vec<(f64, f64, f64)>, style: Style) -> Plot {
        let color = self.series.iter().map(|s| s.color + 1).max().unwrap_or(0);
        self.series.push(Series {
            label: label.into(),
            points,
            style,
            color,
        });
        self
    }

    /// Draws the last series in the colour of series `index` (a curve with its data).
    pub fn colored_as(mut self, index: usize) -> Plot {
        if let Some(c) = self.series.get(index).map(|s| s.color) {
            if let Some(last) = self.series.last_mut() {
                last.color = c;
            }
        }
        self
    }

    /// Where the legend covers the fewest data points: a corner of the plotting area (not the
    /// lower left when there are notes there), and how many it covers there.
    fn legend_position(
        &self,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        log: bool,
    ) -> (SeriesLabelPosition, usize) {
        let fx = |x: f64| {
            if log {
                (x / x0).ln() / (x1 / x0).ln()
            } else {
                (x - x0) / (x1 - x0)
            }
        };
        let fy = |y: f64| (y - y0) / (y1 - y0);
        let points: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log || p.0 > 0.0))
            .map(|p| (fx(p.0), fy(p.1)))
            .collect();
        let corners = [
            (SeriesLabelPosition::UpperRight, true, true),
            (SeriesLabelPosition::UpperLeft, false, true),
            (SeriesLabelPosition::LowerRight, true, false),
            (SeriesLabelPosition::LowerLeft, false, false),
        ];
        let (w, h) = (0.45, self.legend_height());
        let count = |right: bool, upper: bool| {
            points
                .iter()
                .filter(|&&(x, y)| {
                    (if right { x > 1.0 - w } else { x < w })
                        && (if upper { y > 1.0 - h } else { y < h })
                })
                .count()
        };
        corners
            .into_iter()
            .filter(|c| self.notes.is_empty() || c.1 || c.2)
            .map(|c| (c.0, count(c.1, c.2)))
            .min_by_key(|c| c.1)
            .unwrap_or((SeriesLabelPosition::UpperRight, 0))
    }

    /// The legend's height as a fraction of the plotting area's.
    fn legend_height(&self) -> f64 {
        0.06 + 0.045 * self.series.len() as f64
    }

    pub fn line(self, label: &str, points: Vec<(f64, f64)>) -> Plot {
        let p = points.into_iter().map(|(x, y)| (x, y, 0.0)).collect();
        self.push(label, p, Style::Line)
    }

    pub fn markers(self, label: &str, points: Vec<(f64, f64)>) -> Plot {
        let p = points.into_iter().map(|(x, y)| (x, y, 0.0)).collect();
        self.push(label, p, Style::Markers)
    }

    /// Crosses at `points` (a formula's values where it applies, not a curve).
    pub fn crosses(self, label: &str, points: Vec<(f64, f64)>) -> Plot {
        let p = points.into_iter().map(|(x, y)| (x, y, 0.0)).collect();
        self.push(label, p, Style::Crosses)
    }

    /// Markers with error bars `y ± error` (a non-finite error draws no bar).
    pub fn error_bars(self, label: &str, points: Vec<(f64, f64, f64)>) -> Plot {
        self.push(label, points, Style::ErrorBars)
    }

    pub fn log_x(mut self) -> Plot {
        self.log_x = true;
        self
    }

    /// A line of text inside the plot.
    pub fn note(mut self, text: &str) -> Plot {
        self.notes.push(text.into());
        self
    }

    /// The axis ranges: the data (with the error bars), y padded by 5 %, x by a twentieth of a
    /// decade on a log axis.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let usable = |x: f64| x.is_finite() && (!self.log_x || x > 0.0);
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &self.series {
            for &(x, y, e) in &s.points {
                if !(usable(x) && y.is_finite()) {
                    continue;
                }
                let e = if e.is_finite() { e.abs() } else { 0.0 };
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y - e);
                y1 = y1.max(y + e);
            }
        }
        if !x0.is_finite() {
            return if self.log_x {
                ((0.1, 10.0), (0.0, 1.0))
            } else {
                ((0.0, 1.0), (0.0, 1.0))
            };
        }
        let (x0, x1) = if self.log_x {
            let (a, b) = if x1 / x0 < 1.0 + 1e-9 {
                (x0 / 2.0, x1 * 2.0)
            } else {
                (x0, x1)
            };
            let pad = (b / a).powf(0.05);
            (a / pad, b * pad)
        } else if x1 - x0 < 1e-300 {
            (x0 - 0.5, x1 + 0.5)
        } else {
            let pad = 0.03 * (x1 - x0);
            (x0 - pad, x1 + pad)
        };
        let (y0, y1) = if y1 - y0 < 1e-300 * y0.abs().max(1.0) {
            let d = 0.1 * y0.abs().max(1e-3);
            (y0 - d, y1 + d)
        } else {
            let pad = 0.05 * (y1 - y0);
            (y0 - pad, y1 + pad)
        };
        ((x0, x1), (y0, y1))
    }

    /// Whether the x axis is drawn logarithmic: decade ticks need a decade, so over a shorter
    /// range the axis is linear.
    fn drawn_log(&self) -> bool {
        let ((x0, x1), _) = self.ranges();
        self.log_x && x1 / x0 >= 10.0
    }

    /// Renders the plot as an SVG document.
    pub fn to_svg(&self) -> String {
        let mut out = String::new();
        let drawn = self.draw(SVGBackend::with_string(&mut out, SIZE), self.drawn_log());
        if let Err(e) = drawn {
            // Drawing into a string cannot fail but for a degenerate range; say so in the SVG.
            out = format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"900\" height=\"80\"><text x=\"10\" y=\"40\">{}: {}</text></svg>",
                esc(&self.title),
                esc(&e)
            );
        }
        out
    }

    /// Renders the plot as a PNG image (8-bit RGB, the SVG's size), the same drawing as
    /// [`Plot::to_svg`] with the text in a bitmap font.
    pub fn to_png(&self) -> Vec<u8> {
        let mut image = Image::new(SIZE.0, SIZE.1);
        if let Err(e) = self.draw(image.backend(), self.drawn_log()) {
            image = Image::new(SIZE.0, 80);
            let root = image.backend().into_drawing_area();
            let _ = root.draw(&Text::new(
                format!("{}: {e}", self.title),
                (10, 30),
                ("sans-serif", 14).into_font().color(&BLACK),
            ));
        }
        image.to_png()
    }

    /// Writes the plot to `svg` (an `.svg` path) and as a PNG beside it (the same name ending in
    /// `.png`), both atomically; returns the PNG's path.
    pub fn write(&self, svg: &Path) -> std::io::Result<PathBuf> {
        write_atomic(svg, self.to_svg().as_bytes())?;
        let png = svg.with_extension("png");
        write_atomic(&png, &self.to_png())?;
        Ok(png)
    }

    fn draw<DB: DrawingBackend>(&self, backend: DB, log: bool) -> Result<(), String> {
        let text = |e: &dyn std::fmt::Display| e.to_string();
        let ((x0, x1), (mut y0, mut y1)) = self.ranges();
        // Room for the notes below the data.
        if !self.notes.is_empty() {
            let f = (0.03 + 0.04 * self.notes.len() as f64).min(0.5);
            y0 -= (y1 - y0) * f / (1.0 - f);
        }
        // A legend that would cover data goes above it: the y range grows by its height.
        let (mut position, covered) = self.legend_position((x0, x1), (y0, y1), log);
        if covered > 0 {
            let h = self.legend_height().min(0.6);
            y1 += (y1 - y0) * h / (1.0 - h);
            position = SeriesLabelPosition::UpperRight;
        }
        let root = backend.into_drawing_area();
        root.fill(&WHITE).map_err(|e| text(&e))?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&self.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(70);
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(&self.x_label)
                    .y_desc(&self.y_label)
                    .x_labels(10)
                    .y_labels(8)
                    .light_line_style(WHITE.mix(0.0))
                    .draw()
                    .map_err(|e| text(&e))?;
                for s in &self.series {
                    let color = COLORS[s.color % COLORS.len()];
                    let pts: Vec<(f64, f64, f64)> = s
                        .points
                        .iter()
                        .copied()
                        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log || p.0 > 0.0))
                        .collect();
                    let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
                    let series = match s.style {
                        Style::Line => chart
                            .draw_series(LineSeries::new(xy, color.stroke_width(2)))
                            .map_err(|e| text(&e))?,
                        Style::Crosses => chart
                            .draw_series(
                                xy.iter().map(|&p| Cross::new(p, 6, color.stroke_width(2))),
                            )
                            .map_err(|e| text(&e))?,
                        Style::Markers | Style::ErrorBars => {
                            if s.style == Style::ErrorBars {
                                chart
                                    .draw_series(
                                        pts.iter().filter(|p| p.2.is_finite() && p.2 > 0.0).map(
                                            |&(x, y, e)| {
                                                ErrorBar::new_vertical(
                                                    x,
                                                    y - e.abs(),
                                                    y,
                                                    y + e.abs(),
                                                    color.filled(),
                                                    8,
                                                )
                                            },
                                        ),
                                    )
                                    .map_err(|e| text(&e))?;
                            }
                            chart
                                .draw_series(xy.iter().map(|&p| Circle::new(p, 4, color.filled())))
                                .map_err(|e| text(&e))?
                        }
                    };
                    let style = s.style;
                    series
                        .label(s.label.as_str())
                        .legend(move |(x, y)| match style {
                            Style::Line => {
                                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                                    .into_dyn()
                            }
                            Style::Crosses => {
                                Cross::new((x + 10, y), 6, color.stroke_width(2)).into_dyn()
                            }
                            _ => Circle::new((x + 10, y), 4, color.filled()).into_dyn(),
                        });
                }
                chart
                    .configure_series_labels()
                    .position(position.clone())
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK.mix(0.4))
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(|e| text(&e))?;
                // Bottom left inside the plotting area (margin 12, y labels 70, x labels 46).
                let height = SIZE.1 as i32;
                for (i, note) in self.notes.iter().rev().enumerate() {
                    root.draw(&Text::new(
                        note.clone(),
                        (12 + 70 + 8, height - 12 - 46 - 22 - 17 * i as i32),
                        ("sans-serif", 13).into_font().color(&BLACK.mix(0.75)),
                    ))
                    .map_err(|e| text(&e))?;
                }
            }};
        }
        if log {
            let chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|e| text(&e))?;
            body!(chart);
        } else {
            let chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| text(&e))?;
            body!(chart);
        }
        root.present().map_err(|e| text(&e))?;
        Ok(())
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_has_the_series_the_legend_and_the_notes() {
        let svg = Plot::new("mu(t)", "t", "mu")
            .line("a line", vec![(0.0, 1.0), (1.0, 2.0)])
            .markers("some markers", vec![(0.5, 1.5)])
            .error_bars("with errors", vec![(0.25, 1.2, 0.1)])
            .note("a note on the plot")
            .to_svg();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{svg}"
        );
        for t in [
            "a line",
            "some markers",
            "with errors",
            "a note on the plot",
            "mu(t)",
        ] {
            assert!(svg.contains(t), "{t} missing");
        }
        assert!(svg.contains("<circle"));
    }

    #[test]
    fn error_bars_are_drawn_where_the_error_is_finite() {
        let count = |svg: &str| svg.matches("<line").count() + svg.matches("<polyline").count();
        let pts = vec![(1.0, 0.5, 0.1), (2.0, 0.6, f64::NAN)];
        let plain = Plot::new("t", "x", "y")
            .markers("m", pts.iter().map(|p| (p.0, p.1)).collect())
            .to_svg();
        let bars = Plot::new("t", "x", "y").error_bars("m", pts).to_svg();
        // One bar (three strokes at most: the bar and its two caps) for the finite error.
        let extra = count(&bars) - count(&plain);
        assert!((1..=3).contains(&extra), "{extra} more strokes");
    }

    #[test]
    fn a_log_axis_has_round_decade_ticks() {
        let svg = Plot::new("mu(v)", "v", "mu")
            .log_x()
            .markers("m", vec![(0.016, 0.1), (1.6, 0.2)])
            .to_svg();
        // Tick labels of a log axis over 0.016–1.6 include the decades 0.1 and 1.
        let labels: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| t.split('>').nth(1)?.split('<').next())
            .map(str::trim)
            .collect();
        assert!(
            labels.contains(&"0.1") || labels.contains(&"1e-1"),
            "{labels:?}"
        );
        assert!(
            labels.contains(&"1") || labels.contains(&"1.0"),
            "{labels:?}"
        );
    }

    /// The PNG is the SVG's drawing: its size, white background, and the series' colours where
    /// the SVG draws them (a line in the first colour, markers in the second).
    #[test]
    fn the_png_draws_the_series_in_their_colours() {
        let plot = Plot::new("mu(t)", "t", "mu")
            .line("a line", vec![(0.0, 1.0), (1.0, 2.0)])
            .markers("some markers", vec![(0.5, 1.2)])
            .note("a note");
        let png = plot.to_png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let decoder = png::Decoder::new(&png[..]);
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), SIZE);
        let count = |c: RGBColor| {
            buf.chunks(3)
                .filter(|p| p[0] == c.0 && p[1] == c.1 && p[2] == c.2)
                .count()
        };
        assert!(count(WHITE) > buf.len() / 3 / 2, "mostly white");
        assert!(
            count(COLORS[0]) > 200,
            "the line: {} pixels",
            count(COLORS[0])
        );
        assert!(
            count(COLORS[1]) > 20,
            "the marker: {} pixels",
            count(COLORS[1])
        );
        // Text (title, ticks, labels, legend, note) in black or grey.
        let dark = buf.chunks(3).filter(|p| p.iter().all(|&v| v < 100)).count();
        assert!(dark > 500, "{dark} dark pixels");
    }

    #[test]
    fn write_puts_a_png_beside_the_svg() {
        let dir = std::env::temp_dir().join(format!("rubberfric-plot-{}", std::process::id()));
        let svg = dir.join("mu.svg");
        let png = Plot::new("t", "x", "y")
            .line("l", vec![(0.0, 0.0), (1.0, 1.0)])
            .write(&svg)
            .unwrap();
        assert_eq!(png, dir.join("mu.png"));
        assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn empty_and_degenerate_plots_still_render() {
        assert!(Plot::new("empty", "x", "y").to_svg().contains("</svg>"));
        let one = Plot::new("one point", "x", "y")
            .log_x()
            .markers("p", vec![(1.0, 0.5)]);
        assert!(one.to_svg().contains("<circle"));
        assert_eq!(&one.to_png()[..4], b"\x89PNG");
        assert_eq!(&Plot::new("empty", "x", "y").to_png()[..4], b"\x89PNG");
    }
}
