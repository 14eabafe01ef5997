//! PNG plots of cost and error (plotters, with the font compiled in).

use std::path::Path;

use crate::error::{Error, Result};

/// The font every plot uses (DejaVu Sans, Bitstream Vera licence: assets/fonts).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the plot font once.
pub fn register_plot_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registering it can only fail on a corrupt build.
        let _ = plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

/// A series of (x, y) points with a legend; each point may carry a short label of its
/// own (drawn beside it where it does not overlap another).
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub point_labels: Vec<String>,
}

/// What a plot shows, which decides its y range and where its legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotKind {
    /// Times rising with the x value: the y axis starts at 0, the legend sits top left,
    /// above the cheap end of the curves.
    Cost,
    /// Error against time: the y axis spans the data (the differences matter), the legend
    /// sits top right, where a configuration that is both slow and bad would be.
    ErrorAgainstTime,
}

/// Draws line series into a PNG at `path` (written atomically), `marked` points ringed.
pub fn plot_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    marked: &[(f64, f64)],
    kind: PlotKind,
) -> Result<()> {
    use plotters::prelude::*;
    register_plot_font();
    let (w_img, h_img) = (960u32, 600u32);
    let mut buffer = vec![255u8; (w_img * h_img * 3) as usize];
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied()).collect();
    if all.is_empty() {
        return Err(Error::Settings("nothing to plot".into()));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in &all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    // Margins so that single points and flat series still get a drawable range.
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(a.abs() * 0.1).max(1e-9);
        (a - d * 0.05, b + d * 0.05)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(if kind == PlotKind::Cost { y0.min(0.0) } else { y0 }, y1);
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w_img, h_img)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| Error::Settings(format!("plot {}: {e}", path.display()));
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| draw(&e))?;
        // Boxes of the point labels drawn so far, in pixels: a label that would overlap
        // one is left out (configurations that coincide would only print on each other).
        let mut taken: Vec<(i32, i32, i32, i32)> = Vec::new();
        let mut labels: Vec<((f64, f64), String)> = Vec::new();
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            match kind {
                // Costs along a swept count: the line shows the trend.
                PlotKind::Cost => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
                    .map_err(|e| draw(&e))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))),
                // Configurations differing in several settings: points only, no line
                // suggesting an order between them.
                PlotKind::ErrorAgainstTime => chart
                    .draw_series(s.points.iter().map(|p| Circle::new(*p, 5, color.filled())))
                    .map_err(|e| draw(&e))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 5, color.filled())),
            };
            chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 4, color.filled()))).map_err(|e| draw(&e))?;
            labels.extend(s.points.iter().zip(&s.point_labels).map(|(p, t)| (*p, t.clone())));
        }
        // Labels of the marked points first: those are the ones a reader looks up.
        labels.sort_by_key(|(p, _)| !marked.contains(p));
        for (p, text) in labels {
            let (px, py) = chart.backend_coord(&p);
            let (w, h) = (text.chars().count() as i32 * 6 + 4, 13);
            // Right of the point, or left of it where the image would cut it off.
            let x = if px + 7 + w < w_img as i32 - 4 { px + 7 } else { px - 7 - w };
            let y = py - 14;
            if taken.iter().any(|&(tx, ty, tw, th)| x < tx + tw && tx < x + w && y < ty + th && ty < y + h) {
                continue;
            }
            taken.push((x, y, w, h));
            root.draw(&Text::new(text, (x, y), ("sans-serif", 11).into_font().color(&BLACK))).map_err(|e| draw(&e))?;
        }
        if !marked.is_empty() {
            chart
                .draw_series(marked.iter().map(|p| Circle::new(*p, 8, BLACK.stroke_width(2))))
                .map_err(|e| draw(&e))?
                .label("Pareto front")
                .legend(|(x, y)| Circle::new((x + 9, y), 6, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(match kind {
                PlotKind::Cost => SeriesLabelPosition::UpperLeft,
                PlotKind::ErrorAgainstTime => SeriesLabelPosition::UpperRight,
            })
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    let img = image::RgbImage::from_raw(w_img, h_img, buffer).ok_or_else(|| Error::Settings("plot buffer".into()))?;
    crate::write_atomically(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::input(path, None, format!("cannot write PNG: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_is_written() {
        let dir = std::env::temp_dir().join(format!("ssdo-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("p.png");
        let s = [Series { label: "a".into(), points: vec![(1.0, 2.0), (2.0, 3.0)], point_labels: Vec::new() }];
        plot_png(&p, "t", "x", "y", &s, &[(2.0, 3.0)], PlotKind::Cost).unwrap();
        let img = image::open(&p).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (960, 600));
        assert!(img.pixels().any(|px| px.0 != [255, 255, 255]), "something is drawn");
    }
}
