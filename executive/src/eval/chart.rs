//! A small PNG line chart of success–coverage curves, drawn pixel by pixel with a built-in
//! 5×7 font (no font files needed).

use super::metrics::CurvePoint;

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

/// 5×7 glyphs, each row's five pixels in the low bits.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        'A' => [14, 17, 17, 31, 17, 17, 17],
        'B' => [30, 17, 17, 30, 17, 17, 30],
        'C' => [14, 17, 16, 16, 16, 17, 14],
        'D' => [28, 18, 17, 17, 17, 18, 28],
        'E' => [31, 16, 16, 30, 16, 16, 31],
        'F' => [31, 16, 16, 30, 16, 16, 16],
        'G' => [14, 17, 16, 23, 17, 17, 15],
        'H' => [17, 17, 17, 31, 17, 17, 17],
        'I' => [14, 4, 4, 4, 4, 4, 14],
        'J' => [7, 2, 2, 2, 2, 18, 12],
        'K' => [17, 18, 20, 24, 20, 18, 17],
        'L' => [16, 16, 16, 16, 16, 16, 31],
        'M' => [17, 27, 21, 21, 17, 17, 17],
        'N' => [17, 17, 25, 21, 19, 17, 17],
        'O' => [14, 17, 17, 17, 17, 17, 14],
        'P' => [30, 17, 17, 30, 16, 16, 16],
        'Q' => [14, 17, 17, 17, 21, 18, 13],
        'R' => [30, 17, 17, 30, 20, 18, 17],
        'S' => [15, 16, 16, 14, 1, 1, 30],
        'T' => [31, 4, 4, 4, 4, 4, 4],
        'U' => [17, 17, 17, 17, 17, 17, 14],
        'V' => [17, 17, 17, 17, 17, 10, 4],
        'W' => [17, 17, 17, 21, 21, 21, 10],
        'X' => [17, 17, 10, 4, 10, 17, 17],
        'Y' => [17, 17, 17, 10, 4, 4, 4],
        'Z' => [31, 1, 2, 4, 8, 16, 31],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        '=' => [0, 0, 31, 0, 31, 0, 0],
        '%' => [24, 25, 2, 4, 8, 19, 3],
        '/' => [0, 1, 2, 4, 8, 16, 0],
        _ => [0; 7],
    }
}

struct Canvas {
    px: Vec<[u8; 3]>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < W && (y as usize) < H {
            self.px[y as usize * W + x as usize] = c;
        }
    }

    fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: [u8; 3], thick: i64) {
        let steps = (x1 - x0).abs().max((y1 - y0).abs()).max(1);
        for s in 0..=steps {
            let x = x0 + (x1 - x0) * s / steps;
            let y = y0 + (y1 - y0) * s / steps;
            for dx in 0..thick {
                for dy in 0..thick {
                    self.set(x + dx - thick / 2, y + dy - thick / 2, c);
                }
            }
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: [u8; 3]) {
        for (i, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (1 << (4 - col)) != 0 {
                        for a in 0..scale {
                            for b in 0..scale {
                                self.set(
                                    x + (i as i64 * 6 + col) * scale + a,
                                    y + row as i64 * scale + b,
                                    c,
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Pixel of (coverage, success) in the plot area.
fn to_px(coverage: f64, success: f64) -> (i64, i64) {
    let (x0, y0, x1, y1) = PLOT;
    let x = x0 as f64 + coverage.clamp(0.0, 1.0) * (x1 - x0) as f64;
    let y = y1 as f64 - success.clamp(0.0, 1.0) * (y1 - y0) as f64;
    (x.round() as i64, y.round() as i64)
}

/// The chart as RGB pixels (800×600): one curve per `(name, auc, points)`.
pub fn draw(title: &str, curves: &[(String, f64, Vec<CurvePoint>)]) -> (u32, u32, Vec<[u8; 3]>) {
    let mut c = Canvas {
        px: vec![[255, 255, 255]; W * H],
    };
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
