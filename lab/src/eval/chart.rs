//! A small PNG line chart of success–coverage curves, drawn pixel by pixel.

use super::metrics::CurvePoint;
use executive::picture::Canvas;

const W: usize = 800;
const H: usize = 600;
const PLOT: (usize, usize, usize, usize) = (90, 60, 770, 520);

/// Distinct line colours, one per method.
pub const COLOURS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

/// Pixel of (coverage, success) in the plot area.
fn to_px(coverage: f64, success: f64) -> (i64, i64) {
    let (x0, y0, x1, y1) = PLOT;
    let x = x0 as f64 + coverage.clamp(0.0, 1.0) * (x1 - x0) as f64;
    let y = y1 as f64 - success.clamp(0.0, 1.0) * (y1 - y0) as f64;
    (x.round() as i64, y.round() as i64)
}

/// The chart as RGB pixels (800×600): one curve per `(name, auc, points)`.
pub fn draw(title: &str, curves: &[(String, f64, Vec<CurvePoint>)]) -> (u32, u32, Vec<[u8; 3]>) {
    let mut c = Canvas::new(W, H, [255, 255, 255]);
    let grey = [215, 215, 215];
    let black = [30, 30, 30];
    for k in 0..=5 {
        let v = k as f64 / 5.0;
        c.line(to_px(v, 0.0), to_px(v, 1.0), grey, 1);
        c.line(to_px(0.0, v), to_px(1.0, v), grey, 1);
        let (x, y) = to_px(v, 0.0);
        c.text(x - 9, y + 10, &format!("{v:.1}"), 1, black);
        let (x, y) = to_px(0.0, v);
        c.text(x - 30, y - 3, &format!("{v:.1}"), 1, black);
    }
    c.line(to_px(0.0, 0.0), to_px(1.0, 0.0), black, 2);
    c.line(to_px(0.0, 0.0), to_px(0.0, 1.0), black, 2);
    c.text(PLOT.0 as i64, 20, title, 2, black);
    c.text(
        ((PLOT.0 + PLOT.2) / 2) as i64 - 48,
        (PLOT.3 + 35) as i64,
        "COVERAGE",
        2,
        black,
    );
    c.text(10, ((PLOT.1 + PLOT.3) / 2) as i64, "SUCCESS", 1, black);
    for (i, (name, area, points)) in curves.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let pts = super::metrics::traced(points);
        for w in pts.windows(2) {
            c.line(to_px(w[0].0, w[0].1), to_px(w[1].0, w[1].1), colour, 3);
        }
        for p in &pts {
            let (x, y) = to_px(p.0, p.1);
            for dx in -3..=3 {
                for dy in -3..=3 {
                    c.set(x + dx, y + dy, colour);
                }
            }
        }
        let ly = 80 + 22 * i as i64;
        c.line(
            (PLOT.2 as i64 - 360, ly + 6),
            (PLOT.2 as i64 - 330, ly + 6),
            colour,
            4,
        );
        c.text(
            PLOT.2 as i64 - 320,
            ly,
            &format!("{name} AUC {area:.3}"),
            2,
            black,
        );
    }
    (W as u32, H as u32, c.px)
}
