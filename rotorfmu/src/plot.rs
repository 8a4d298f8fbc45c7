//! Figures: the project's one plotting path. plotters draws SVG; a `.png` path rasterises that
//! SVG with resvg (pure Rust) using the system's fonts, so both formats show the same figure.

use plotters::prelude::*;
use std::path::Path;

/// One curve of a chart.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub dashed: bool,
}

/// One panel: a titled x-y chart of several curves.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

pub const COLORS: [RGBColor; 4] = [RGBColor(0, 90, 181), RGBColor(220, 50, 32), RGBColor(0, 140, 70), RGBColor(120, 120, 120)];

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let all = panel.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let pad = 0.05 * (y1 - y0).max(1e-300);
    ((x0, x1), (y0 - pad, y1 + pad))
}

/// Axis scales of one panel.
#[derive(Clone, Copy, Default)]
pub struct Axes {
    pub log_x: bool,
    pub log_y: bool,
}

/// Writes panels side by side into one figure: SVG, or PNG when the path ends in `.png`.
pub fn write_figure(path: &Path, panels: &[Panel]) -> Result<(), String> {
    write_figure_with_axes(path, panels, &vec![Axes::default(); panels.len()])
}

/// [`write_figure`] with logarithmic axes where `axes` asks for them (one entry per panel). A
/// logarithmic axis is drawn as the base-10 logarithm of the data, labelled with the values, so
/// non-positive data there are an error.
pub fn write_figure_with_axes(path: &Path, panels: &[Panel], axes: &[Axes]) -> Result<(), String> {
    let extension = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let mut logged = Vec::new();
    for (panel, a) in panels.iter().zip(axes.iter().copied().chain(std::iter::repeat(Axes::default()))) {
        let log = |v: f64, on: bool, what: &str| -> Result<f64, String> {
            match on {
                false => Ok(v),
                true if v > 0.0 => Ok(v.log10()),
                true => Err(format!("{}: panel \"{}\": {what} value {v} on a logarithmic axis", path.display(), panel.title)),
            }
        };
        let series = panel
            .series
            .iter()
            .map(|s| -> Result<Series, String> {
                let points = s.points.iter().map(|&(x, y)| Ok((log(x, a.log_x, "x")?, log(y, a.log_y, "y")?))).collect::<Result<_, String>>()?;
                Ok(Series { label: s.label.clone(), points, color: s.color, dashed: s.dashed })
            })
            .collect::<Result<_, _>>()?;
        logged.push(Panel { title: panel.title.clone(), x_label: panel.x_label.clone(), y_label: panel.y_label.clone(), series });
    }
    let mut all_axes = axes.to_vec();
    all_axes.resize(panels.len(), Axes::default());
    let svg = render_svg(&logged, &all_axes).map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let bytes = match extension.as_deref() {
        Some("svg") => svg.into_bytes(),
        Some("png") => rasterise(&svg).map_err(|e| format!("{}: {e}", path.display()))?,
        _ => return Err(format!("{}: the plot file must end in .svg or .png", path.display())),
    };
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// PNG of an SVG at twice its size (sharp on high-density screens).
fn rasterise(svg: &str) -> Result<Vec<u8>, String> {
    let mut options = resvg::usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    // The SVG asks for "sans-serif"; fontdb maps that to Arial, which Linux rarely has. Use the
    // first of some common sans-serif families that is installed, else any installed family.
    let installed: Vec<String> = options.fontdb.faces().flat_map(|f| f.families.iter().map(|(name, _)| name.clone())).collect();
    let preferred = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "Arial", "Helvetica"];
    let family = preferred
        .iter()
        .map(|p| p.to_string())
        .find(|p| installed.contains(p))
        .or_else(|| installed.first().cloned())
        .ok_or("no system fonts found for the PNG's text (install fonts-dejavu-core, or write .svg)")?;
    options.fontdb_mut().set_sans_serif_family(family.clone());
    options.font_family = family;
    let tree = resvg::usvg::Tree::from_str(svg, &options).map_err(|e| format!("rendering the SVG: {e}"))?;
    let size = tree.size().to_int_size().scale_by(2.0).ok_or("figure too large")?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("figure too large")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(2.0, 2.0), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| format!("encoding the PNG: {e}"))
}

fn render_svg(panels: &[Panel], axes: &[Axes]) -> Result<String, String> {
    let width = 520 * panels.len() as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 420)).into_drawing_area();
        draw(&root, panels, axes)?;
    }
    Ok(svg)
}

/// Tick label of a logarithmic axis: the value whose base-10 logarithm `v` is.
fn log_tick(v: f64) -> String {
    let value = 10f64.powf(v);
    let rounded = format!("{value:.1e}").parse::<f64>().unwrap_or(value);
    if (1e-2..1e5).contains(&rounded) { format!("{rounded}") } else { format!("{rounded:.0e}") }
}

fn draw(root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, panels: &[Panel], axes: &[Axes]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let areas = root.split_evenly((1, panels.len()));
    for ((area, panel), a) in areas.iter().zip(panels).zip(axes) {
        let ((x0, x1), (y0, y1)) = bounds(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let x_ticks = |v: &f64| log_tick(*v);
        let y_ticks = |v: &f64| log_tick(*v);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(panel.x_label.as_str()).y_desc(panel.y_label.as_str()).light_line_style(RGBColor(235, 235, 235));
        // About one label per decade, so that the "nice" steps plotters picks are whole decades.
        let per_decade = |span: f64| (span.ceil() as usize + 1).clamp(3, 12);
        if a.log_x {
            mesh.x_label_formatter(&x_ticks).x_labels(per_decade(x1 - x0));
        }
        if a.log_y {
            mesh.y_label_formatter(&y_ticks).y_labels(per_decade(y1 - y0));
        }
        mesh.draw().map_err(|e| err(&e))?;
        for s in &panel.series {
            let style = s.color.stroke_width(2);
            let color = s.color;
            let anno = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style))
                    .map_err(|e| err(&e))?
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), style)).map_err(|e| err(&e))?
            };
            if !s.label.is_empty() {
                anno.label(s.label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel(points: Vec<(f64, f64)>) -> Panel {
        Panel { title: "t".into(), x_label: "x".into(), y_label: "y".into(), series: vec![Series { label: "s".into(), points, color: COLORS[0], dashed: false }] }
    }

    #[test]
    fn logarithmic_axes_refuse_non_positive_data_and_unknown_formats() {
        let dir = std::env::temp_dir().join(format!("rotorfmu-plot-{}", std::process::id()));
        let log_log = [Axes { log_x: true, log_y: true }];
        let good = panel(vec![(1.0, 1e-6), (1e3, 1e-9)]);
        write_figure_with_axes(&dir.join("ok.svg"), std::slice::from_ref(&good), &log_log).unwrap();
        let svg = std::fs::read_to_string(dir.join("ok.svg")).unwrap();
        let labels: Vec<&str> = svg.split("<text").skip(1).filter_map(|t| t.split_once('>')).map(|(_, rest)| rest.split('<').next().unwrap_or("").trim()).collect();
        // Labelled with the values, one per decade.
        assert!(labels.contains(&"1e-7") && labels.contains(&"100"), "decade labels missing: {labels:?}");
        let bad = panel(vec![(1.0, 0.0), (2.0, 1.0)]);
        let e = write_figure_with_axes(&dir.join("bad.svg"), &[bad], &log_log).unwrap_err();
        assert!(e.contains("y value 0 on a logarithmic axis"), "{e}");
        let e = write_figure(&dir.join("plot.txt"), &[good]).unwrap_err();
        assert!(e.contains("must end in .svg or .png"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
