//! Plots for `tsc report` as SVG (plotters' SVG backend): the options discovered over
//! primitive steps (the seed paper's curiosity curve), the model's goal probability and the
//! world's success over the refinement rounds, and the seconds of each compile stage.

use plotters::prelude::*;

const WIDTH: u32 = 520;
const HEIGHT: u32 = 300;

fn svg(
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), String>,
) -> String {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (WIDTH, HEIGHT)).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(|e| e.to_string()));
        if let Err(e) = drawn {
            drop(root);
            return format!(
                "<p>the plot could not be drawn: {}</p>",
                crate::render::esc(&e)
            );
        }
    }
    s
}

/// Options discovered over primitive steps: `first` holds, per option, the step at which it
/// was first found; `steps` the steps discovery ran.
pub fn curiosity(first: &[u64], steps: u64) -> String {
    let mut at: Vec<u64> = first.to_vec();
    at.sort_unstable();
    let n = at.len();
    svg(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "options discovered over primitive steps",
                ("sans-serif", 15),
            )
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(36)
            .build_cartesian_2d(0u64..steps.max(1), 0usize..n + 1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("primitive steps")
            .y_desc("options")
            .draw()
            .map_err(|e| e.to_string())?;
        let mut points = vec![(0u64, 0usize)];
        for (i, &s) in at.iter().enumerate() {
            points.push((s, i));
            points.push((s, i + 1));
        }
        points.push((steps.max(1), n));
        chart
            .draw_series(LineSeries::new(
                points,
                RGBColor(0x8e, 0x44, 0xad).stroke_width(2),
            ))
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// The model's goal probability and the world's success rate per refinement round.
pub fn rounds(points: &[(f64, f64)]) -> String {
    let last = points.len().saturating_sub(1).max(1);
    svg(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "refinement: model goal probability and world success",
                ("sans-serif", 15),
            )
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(36)
            .build_cartesian_2d(0usize..last, 0f64..1.05f64)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("round")
            .draw()
            .map_err(|e| e.to_string())?;
        let model = RGBColor(0x2e, 0x86, 0xc1);
        let world = RGBColor(0xc0, 0x39, 0x2b);
        chart
            .draw_series(LineSeries::new(
                points.iter().enumerate().map(|(i, p)| (i, p.0)),
                model.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("model goal probability")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], model));
        chart
            .draw_series(LineSeries::new(
                points.iter().enumerate().map(|(i, p)| (i, p.1)),
                world.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("world success")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], world));
        // the points themselves (one round draws no line)
        chart
            .draw_series(
                points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| Circle::new((i, p.0), 4, model.filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| Circle::new((i, p.1), 3, world.filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Seconds per compile stage, as bars.
pub fn stages(timings: &[(String, f64)]) -> String {
    let top = timings.iter().map(|t| t.1).fold(0.0f64, f64::max).max(1e-3) * 1.15;
    let n = timings.len();
    svg(|root| {
        let mut chart = ChartBuilder::on(root)
            .caption("seconds per compile stage", ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(44)
            .build_cartesian_2d((0..n).into_segmented(), 0f64..top)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => timings.get(*i).map_or(String::new(), |t| t.0.clone()),
                _ => String::new(),
            })
            .x_label_style(("sans-serif", 10))
            .y_desc("s")
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                Histogram::vertical(&chart)
                    .style(RGBColor(0x16, 0xa0, 0x85).filled())
                    .margin(6)
                    .data(timings.iter().enumerate().map(|(i, t)| (i, t.1))),
            )
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}
