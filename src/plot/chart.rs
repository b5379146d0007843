//! A line chart with a logarithmic or a linear y axis (plotters' cartesian chart on a
//! [`Canvas`]): title and subtitle, axis labels, solid, dashed and marker series (data
//! points as rings), a legend right of the plot. Tick labels of a log axis read as powers
//! of ten (10⁻³, 2·10⁻³, …) in the embedded font.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::backend::text_size;
use super::{draw_text, plot_err, Canvas, FONT_FAMILY};

/// One curve.
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    /// Drawn dashed (and so in the legend).
    pub dashed: bool,
    /// Each point drawn as a ring, without a line (measured data beside computed curves).
    pub markers: bool,
    pub stroke: u32,
    /// (x, y) points; those with y outside the chart's y range are left out.
    pub points: Vec<(f64, f64)>,
}

pub struct Chart<'a> {
    pub size: (u32, u32),
    pub title: &'a str,
    /// A smaller second line under the title (parameters, definitions).
    pub subtitle: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_range: (f64, f64),
    /// Increasing; both ends > 0 on a log axis.
    pub y_range: (f64, f64),
    /// A logarithmic y axis (else linear).
    pub log_y: bool,
    pub series: &'a [Series],
    /// The legend's first line (it sits right of the plot, one row per series).
    pub legend_title: &'a str,
}

const INK: RGBColor = RGBColor(20, 20, 20);

/// Draws `chart` into a new canvas of `chart.size`.
pub fn draw_chart(chart: &Chart) -> anyhow::Result<Canvas> {
    let (w, h) = chart.size;
    let (y0, y1) = chart.y_range;
    if chart.log_y {
        anyhow::ensure!(0.0 < y0 && y0 < y1, "log axis range must be positive and increasing, got {y0} … {y1}");
    } else {
        anyhow::ensure!(y0 < y1, "the y range must be increasing, got {y0} … {y1}");
    }
    let mut canvas = Canvas::new(w, h, WHITE);
    let f = (h as f64 / 36.0).clamp(11.0, 22.0);
    {
        let area = canvas.area()?;
        let title_h = (3.4 * f) as u32;
        let (top, body) = area.split_vertically(title_h);
        let label_px = 0.85 * f;
        let seg = (2.8 * f) as i32;
        let widest = chart
            .series
            .iter()
            .map(|s| text_size(&s.label, label_px).0)
            .chain([text_size(chart.legend_title, label_px).0])
            .max()
            .unwrap_or(0);
        let legend_w = widest as f64 + seg as f64 + 2.2 * f;
        let (plot, legend) = body.split_horizontally((w as f64 - legend_w) as i32);
        draw_text(&top, chart.title, (w as i32 / 2, (1.1 * f) as i32), 1.25 * f, &INK, (HPos::Center, VPos::Center))?;
        draw_text(&top, chart.subtitle, (w as i32 / 2, (2.6 * f) as i32), 0.9 * f, &INK, (HPos::Center, VPos::Center))?;
        let mut builder = ChartBuilder::on(&plot);
        builder
            .margin_left(f as u32)
            .margin_right((0.8 * f) as u32)
            .margin_bottom((0.5 * f) as u32)
            .x_label_area_size((3.2 * f) as u32)
            .y_label_area_size((5.2 * f) as u32);
        let x = chart.x_range.0..chart.x_range.1;
        if chart.log_y {
            let c = builder.build_cartesian_2d(x, (y0..y1).log_scale()).map_err(plot_err)?;
            plot_into(c, chart, f, &|v| pow10_label(*v))?;
        } else {
            let c = builder.build_cartesian_2d(x, y0..y1).map_err(plot_err)?;
            plot_into(c, chart, f, &|v| decimal_label(*v))?;
        }
        draw_legend(&legend, chart, f, seg)?;
        area.present().map_err(plot_err)?;
    }
    Ok(canvas)
}

/// The mesh and the series of `chart` in its plot area `c` (either y axis).
fn plot_into<DB, Y>(
    mut c: ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    chart: &Chart,
    f: f64,
    y_label: &dyn Fn(&f64) -> String,
) -> anyhow::Result<()>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let (y0, y1) = chart.y_range;
    let (dash, gap) = ((2.2 * f) as u32, (1.1 * f) as u32);
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .label_style((FONT_FAMILY, 0.9 * f).into_font().color(&INK))
        .axis_desc_style((FONT_FAMILY, f).into_font().color(&INK))
        .y_label_formatter(y_label)
        .x_labels(11)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(plot_err)?;
    for s in chart.series {
        let style = s.color.stroke_width(s.stroke);
        let pts: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|&(x, y)| y.is_finite() && y >= y0 && y <= y1 && x.is_finite()).collect();
        if s.markers {
            let r = (0.3 * f) as i32;
            c.draw_series(pts.into_iter().map(|p| Circle::new(p, r, style))).map_err(plot_err)?;
        } else if s.dashed {
            c.draw_series(DashedLineSeries::new(pts, dash, gap, style)).map_err(plot_err)?;
        } else {
            c.draw_series(LineSeries::new(pts, style)).map_err(plot_err)?;
        }
    }
    Ok(())
}

/// The legend, in its own column right of the plot, rows centred on the plot.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
    f: f64,
    seg: i32,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let label_px = 0.85 * f;
    let (legend_dash, legend_gap) = ((0.9 * f) as u32, (0.5 * f) as u32);
    let (lw, lh) = legend.dim_in_pixel();
    let row = (1.6 * label_px) as i32;
    let rows = chart.series.len() as i32 + 1;
    let x0 = (0.4 * f) as i32;
    let y_top = ((lh as i32 - rows * row) / 2).max(0);
    legend
        .draw(&Rectangle::new(
            [(x0 - (0.3 * f) as i32, y_top - row / 2), (lw as i32 - (0.4 * f) as i32, y_top + rows * row)],
            RGBColor(150, 150, 150).stroke_width(1),
        ))
        .map_err(plot_err)?;
    draw_text(legend, chart.legend_title, (x0, y_top + row / 4), label_px, &INK, (HPos::Left, VPos::Center))?;
    for (i, s) in chart.series.iter().enumerate() {
        let y = y_top + (i as i32 + 1) * row + row / 4;
        let style = s.color.stroke_width(s.stroke);
        let path = vec![(x0, y), (x0 + seg, y)];
        if s.markers {
            legend.draw(&Circle::new((x0 + seg / 2, y), (0.3 * f) as i32, style)).map_err(plot_err)?;
        } else if s.dashed {
            legend.draw(&DashedPathElement::new(path, legend_dash, legend_gap, style)).map_err(plot_err)?;
        } else {
            legend.draw(&PathElement::new(path, style)).map_err(plot_err)?;
        }
        draw_text(legend, &s.label, (x0 + seg + (0.6 * f) as i32, y), label_px, &INK, (HPos::Left, VPos::Center))?;
    }
    Ok(())
}

/// A linear-axis tick label: at most four decimals, without trailing zeros ("0.3", "−1").
pub fn decimal_label(v: f64) -> String {
    let text = format!("{v:.4}");
    let text = if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.') } else { &text };
    match text {
        "-0" => "0".into(),
        t => t.replace('-', "−"),
    }
}

/// A log-axis tick label: "10⁻³" for powers of ten, "2·10⁻³" otherwise, "1" for 10⁰.
pub fn pow10_label(v: f64) -> String {
    if !(v > 0.0 && v.is_finite()) {
        return format!("{v}");
    }
    let mut e = v.log10().floor() as i32;
    let mut m = v / 10f64.powi(e);
    if m >= 9.9995 {
        m /= 10.0;
        e += 1;
    }
    let mantissa = format!("{m:.1}");
    let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
    let power = match e {
        0 => String::new(),
        1 => "10".into(),
        _ => format!("10{}", superscript(e)),
    };
    match (mantissa, power.is_empty()) {
        ("1", true) => "1".into(),
        ("1", false) => power,
        (m, true) => m.into(),
        (m, false) => format!("{m}·{power}"),
    }
}

/// An integer in superscript digits ("⁻¹²").
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for d in n.unsigned_abs().to_string().bytes() {
        s.push(DIGITS[(d - b'0') as usize]);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_labels() {
        assert_eq!(pow10_label(1e-3), "10⁻³");
        assert_eq!(pow10_label(2e-3), "2·10⁻³");
        assert_eq!(pow10_label(1.0), "1");
        assert_eq!(pow10_label(0.5), "5·10⁻¹");
        assert_eq!(pow10_label(10.0), "10");
        assert_eq!(pow10_label(0.09999999), "10⁻¹");
        assert_eq!(pow10_label(1e-12), "10⁻¹²");
    }

    #[test]
    fn decimal_labels() {
        assert_eq!(decimal_label(0.30000000000000004), "0.3");
        assert_eq!(decimal_label(-1.0), "−1");
        assert_eq!(decimal_label(-0.00001), "0");
        assert_eq!(decimal_label(2.5), "2.5");
    }

    #[test]
    fn chart_draws_axes_and_curves() {
        let series = [
            Series {
                label: "a".into(),
                color: RED,
                dashed: false,
                markers: false,
                stroke: 2,
                points: vec![(0.0, 1e-3), (1.0, 1e-1)],
            },
            Series {
                label: "b".into(),
                color: BLUE,
                dashed: true,
                markers: false,
                stroke: 2,
                points: vec![(0.0, 1e-2), (1.0, 1e-2)],
            },
        ];
        let chart = Chart {
            size: (400, 300),
            title: "title",
            subtitle: "sub",
            x_label: "t",
            y_label: "y",
            x_range: (0.0, 1.0),
            y_range: (1e-4, 1.0),
            log_y: true,
            series: &series,
            legend_title: "legend",
        };
        let canvas = draw_chart(&chart).unwrap();
        assert_eq!((canvas.width, canvas.height), (400, 300));
        let px = canvas.rgb().chunks_exact(3);
        let red = px.clone().filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60).count();
        let blue = px.filter(|p| p[2] > 200 && p[0] < 60 && p[1] < 60).count();
        assert!(red > 100 && blue > 50, "red {red}, blue {blue}");
    }

    #[test]
    fn linear_chart_draws_markers() {
        let series = [Series {
            label: "data".into(),
            color: RED,
            dashed: false,
            markers: true,
            stroke: 2,
            points: (0..10).map(|i| (i as f64, -1.0 + 0.2 * i as f64)).collect(),
        }];
        let chart = Chart {
            size: (400, 300),
            title: "title",
            subtitle: "sub",
            x_label: "x",
            y_label: "y",
            x_range: (0.0, 10.0),
            y_range: (-1.0, 1.0),
            log_y: false,
            series: &series,
            legend_title: "legend",
        };
        let canvas = draw_chart(&chart).unwrap();
        let red = canvas.rgb().chunks_exact(3).filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60).count();
        assert!(red > 100, "red {red}");
        assert!(draw_chart(&Chart { y_range: (1.0, -1.0), ..chart }).is_err());
    }
}
