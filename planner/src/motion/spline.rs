//! A natural cubic spline through joint configurations at evenly spaced path parameters
//! s ∈ [0, 1]: the smooth (C²) joint path of a Cartesian segment.

use kinematics::{DOF, JointVector};

/// Joint path q(s) with its first three derivatives in s.
#[derive(Debug, Clone)]
pub struct JointSpline {
    knots: Vec<JointVector>,
    /// Second derivatives at the knots (natural: zero at both ends).
    second: Vec<JointVector>,
    /// The terms of each interval that do not depend on where in it the spline is read,
    /// worked out once (the same arithmetic as at every reading).
    terms: Vec<Terms>,
    h: f64,
}

/// One interval's constant terms, per joint: y0/h − m0·h/6 and y1/h − m1·h/6 (of q),
/// (y1 − y0)/h and (m1 − m0)·h/6 (of q′), and (m1 − m0)/h (q‴).
#[derive(Debug, Clone)]
struct Terms {
    start: JointVector,
    end: JointVector,
    chord: JointVector,
    bend: JointVector,
    jerk: JointVector,
}

impl Terms {
    fn of(y0: &JointVector, y1: &JointVector, m0: &JointVector, m1: &JointVector, h: f64) -> Self {
        Self {
            start: std::array::from_fn(|j| y0[j] / h - m0[j] * h / 6.0),
            end: std::array::from_fn(|j| y1[j] / h - m1[j] * h / 6.0),
            chord: std::array::from_fn(|j| (y1[j] - y0[j]) / h),
            bend: std::array::from_fn(|j| (m1[j] - m0[j]) * h / 6.0),
            jerk: std::array::from_fn(|j| (m1[j] - m0[j]) / h),
        }
    }
}

/// q and its derivatives in s at one point of a spline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplinePoint {
    /// q(s).
    pub q: JointVector,
    /// dq/ds.
    pub d1: JointVector,
    /// d²q/ds².
    pub d2: JointVector,
    /// d³q/ds³.
    pub d3: JointVector,
}

impl JointSpline {
    /// The natural cubic spline through `knots` (at least two), knot i at s = i / (n − 1).
    pub fn new(knots: Vec<JointVector>) -> Self {
        assert!(knots.len() >= 2, "a spline needs two knots");
        let n = knots.len();
        let h = 1.0 / (n - 1) as f64;
        let mut second = vec![[0.0; DOF]; n];
        if n > 2 {
            // Tridiagonal system h/6 M[i-1] + 2h/3 M[i] + h/6 M[i+1] = Δ² q / h (Thomas).
            let m = n - 2;
            for j in 0..DOF {
                let rhs: Vec<f64> = (1..n - 1)
                    .map(|i| {
                        6.0 * (knots[i + 1][j] - 2.0 * knots[i][j] + knots[i - 1][j]) / (h * h)
                    })
                    .collect();
                let (a, b, c) = (1.0, 4.0, 1.0);
                let mut cp = vec![0.0; m];
                let mut dp = vec![0.0; m];
                cp[0] = c / b;
                dp[0] = rhs[0] / b;
                for i in 1..m {
                    let den = b - a * cp[i - 1];
                    cp[i] = c / den;
                    dp[i] = (rhs[i] - a * dp[i - 1]) / den;
                }
                let mut x = vec![0.0; m];
                x[m - 1] = dp[m - 1];
                for i in (0..m - 1).rev() {
                    x[i] = dp[i] - cp[i] * x[i + 1];
                }
                for i in 0..m {
                    second[i + 1][j] = x[i];
                }
            }
        }
        let terms = (0..n - 1)
            .map(|i| Terms::of(&knots[i], &knots[i + 1], &second[i], &second[i + 1], h))
            .collect();
        Self {
            knots,
            second,
            terms,
            h,
        }
    }

    /// The knots the spline passes through.
    pub fn knots(&self) -> &[JointVector] {
        &self.knots
    }

    /// q and its s-derivatives at `s` (clamped to [0, 1]).
    pub fn eval(&self, s: f64) -> SplinePoint {
        let at = self.segment(s);
        SplinePoint {
            q: std::array::from_fn(|j| at.q(j)),
            d1: std::array::from_fn(|j| at.d1(j)),
            d2: std::array::from_fn(|j| at.d2(j)),
            d3: std::array::from_fn(|j| at.d3(j)),
        }
    }

    /// q at `s` (clamped to [0, 1]), as [`JointSpline::eval`] finds it, without the
    /// derivatives.
    pub fn position(&self, s: f64) -> JointVector {
        let at = self.segment(s);
        std::array::from_fn(|j| at.q(j))
    }

    /// Where `s` (clamped to [0, 1]) lies: its interval's index and the distances to the
    /// interval's ends.
    fn segment(&self, s: f64) -> Segment<'_> {
        let n = self.knots.len();
        let s = s.clamp(0.0, 1.0);
        let i = ((s / self.h).floor() as usize).min(n - 2);
        let h = self.h;
        let t = s - i as f64 * h;
        Segment {
            spline: self,
            i,
            t,
            u: h - t,
        }
    }

    /// Per joint, the largest |q'|, |q''| and |q'''| over the spline.
    pub fn derivative_bounds(&self) -> [JointVector; 3] {
        let mut b = [[0.0; DOF]; 3];
        let samples = (self.knots.len() - 1) * 8;
        for k in 0..=samples {
            let p = self.eval(k as f64 / samples as f64);
            for (bound, d) in b.iter_mut().zip([&p.d1, &p.d2, &p.d3]) {
                for (x, v) in bound.iter_mut().zip(d) {
                    *x = f64::max(*x, v.abs());
                }
            }
        }
        // |q'| is quadratic between samples; a margin covers its peak between them.
        for v in b.iter_mut() {
            for x in v.iter_mut() {
                *x *= 1.05;
            }
        }
        b
    }
}

/// A point inside one interval of a spline: interval `i`, `t` past its start and `u`
/// before its end.
struct Segment<'a> {
    spline: &'a JointSpline,
    i: usize,
    t: f64,
    u: f64,
}

impl Segment<'_> {
    /// The second derivatives at both ends of the interval, joint `j`, and its constant
    /// terms.
    #[inline(always)]
    fn ends(&self, j: usize) -> (f64, f64, &Terms) {
        let second = &self.spline.second;
        let i = self.i;
        (second[i][j], second[i + 1][j], &self.spline.terms[i])
    }

    #[inline(always)]
    fn q(&self, j: usize) -> f64 {
        let ((m0, m1, c), h, t, u) = (self.ends(j), self.spline.h, self.t, self.u);
        m0 * u * u * u / (6.0 * h) + m1 * t * t * t / (6.0 * h) + c.start[j] * u + c.end[j] * t
    }

    #[inline(always)]
    fn d1(&self, j: usize) -> f64 {
        let ((m0, m1, c), h, t, u) = (self.ends(j), self.spline.h, self.t, self.u);
        -m0 * u * u / (2.0 * h) + m1 * t * t / (2.0 * h) + c.chord[j] - c.bend[j]
    }

    #[inline(always)]
    fn d2(&self, j: usize) -> f64 {
        let ((m0, m1, _), h, t, u) = (self.ends(j), self.spline.h, self.t, self.u);
        m0 * u / h + m1 * t / h
    }

    #[inline(always)]
    fn d3(&self, j: usize) -> f64 {
        self.ends(j).2.jerk[j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_knots_and_is_exact_on_a_line() {
        let knots: Vec<JointVector> = (0..6).map(|i| [i as f64 * 0.2; DOF]).collect();
        let s = JointSpline::new(knots.clone());
        for (i, k) in knots.iter().enumerate() {
            let p = s.eval(i as f64 / 5.0);
            assert!((p.q[0] - k[0]).abs() < 1e-12);
        }
        let mid = s.eval(0.37);
        assert!((mid.q[3] - 0.37).abs() < 1e-12);
        assert!((mid.d1[3] - 1.0).abs() < 1e-12);
        assert!(mid.d2[3].abs() < 1e-9);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let knots: Vec<JointVector> = (0..9).map(|i| [(i as f64 * 0.7).sin(); DOF]).collect();
        let s = JointSpline::new(knots);
        let h = 1e-6;
        for x in [0.1, 0.33, 0.61, 0.9] {
            let (a, b) = (s.eval(x - h), s.eval(x + h));
            let p = s.eval(x);
            assert!(((b.q[0] - a.q[0]) / (2.0 * h) - p.d1[0]).abs() < 1e-5);
            assert!(((b.d1[0] - a.d1[0]) / (2.0 * h) - p.d2[0]).abs() < 1e-4);
        }
    }

    #[test]
    fn the_constant_terms_read_as_the_formulas_written_out() {
        let knots: Vec<JointVector> = (0..7)
            .map(|i| std::array::from_fn(|j| (i as f64 * 0.9 + j as f64).cos()))
            .collect();
        let s = JointSpline::new(knots.clone());
        let (h, m) = (s.h, &s.second);
        for k in 0..=997 {
            let x = k as f64 / 997.0;
            let i = ((x / h).floor() as usize).min(knots.len() - 2);
            let (t, p) = (x - i as f64 * h, s.eval(x));
            let u = h - t;
            for j in 0..DOF {
                let (y0, y1, m0, m1) = (knots[i][j], knots[i + 1][j], m[i][j], m[i + 1][j]);
                let q = m0 * u * u * u / (6.0 * h)
                    + m1 * t * t * t / (6.0 * h)
                    + (y0 / h - m0 * h / 6.0) * u
                    + (y1 / h - m1 * h / 6.0) * t;
                let d1 = -m0 * u * u / (2.0 * h) + m1 * t * t / (2.0 * h) + (y1 - y0) / h
                    - (m1 - m0) * h / 6.0;
                assert_eq!(p.q[j].to_bits(), q.to_bits());
                assert_eq!(p.d1[j].to_bits(), d1.to_bits());
                assert_eq!(p.d2[j].to_bits(), (m0 * u / h + m1 * t / h).to_bits());
                assert_eq!(p.d3[j].to_bits(), ((m1 - m0) / h).to_bits());
            }
        }
    }

    #[test]
    fn the_position_alone_is_the_evaluations_to_the_bit() {
        let knots: Vec<JointVector> = (0..9)
            .map(|i| std::array::from_fn(|j| (i as f64 * 0.7 + j as f64).sin()))
            .collect();
        let s = JointSpline::new(knots);
        for k in 0..=1000 {
            let x = k as f64 / 1000.0;
            assert_eq!(s.position(x), s.eval(x).q);
        }
    }
}
