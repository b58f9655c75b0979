//! Cylinder drives: the stroke change of a cylinder over time, as the STEP functions of
//! multibody codes (Table 4 of papers/001_5a646bfc4ae0bd19.txt) or a piecewise-linear table.

/// `STEP(t, t0, h0, t1, h1)`: h0 before t0, h1 after t1, and the cubic
/// h0 + (h1 − h0)·x²(3 − 2x), x = (t − t0)/(t1 − t0), between: continuous in value and rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub t0: f64,
    pub h0: f64,
    pub t1: f64,
    pub h1: f64,
}

/// A stroke change history: value, rate and acceleration at any time.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// The sum of steps (a manoeuvre of several phases).
    Steps(Vec<Step>),
    /// Linear between `(t, value)` points sorted by time, constant outside them.
    Table(Vec<(f64, f64)>),
}

/// Why a drive cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveError {
    #[error("step: t1 ({t1}) must be after t0 ({t0}), both finite, with finite heights")]
    BadStep { t0: f64, t1: f64 },
    #[error("table: {0}")]
    BadTable(String),
}

impl Step {
    pub fn new(t0: f64, h0: f64, t1: f64, h1: f64) -> Result<Step, DriveError> {
        if !(t0.is_finite() && t1.is_finite() && h0.is_finite() && h1.is_finite() && t1 > t0) {
            return Err(DriveError::BadStep { t0, t1 });
        }
        Ok(Step { t0, h0, t1, h1 })
    }

    /// (value, rate, acceleration) at `t`.
    fn eval(&self, t: f64) -> [f64; 3] {
        let span = self.t1 - self.t0;
        let dh = self.h1 - self.h0;
        if t <= self.t0 {
            return [self.h0, 0.0, 0.0];
        }
        if t >= self.t1 {
            return [self.h1, 0.0, 0.0];
        }
        let x = (t - self.t0) / span;
        [
            self.h0 + dh * x * x * (3.0 - 2.0 * x),
            dh * 6.0 * x * (1.0 - x) / span,
            dh * 6.0 * (1.0 - 2.0 * x) / (span * span),
        ]
    }
}

impl Drive {
    /// A table drive, checked: at least one point, finite, times strictly increasing.
    pub fn table(points: Vec<(f64, f64)>) -> Result<Drive, DriveError> {
        if points.is_empty() {
            return Err(DriveError::BadTable("no points".into()));
        }
        if let Some(i) = points
            .iter()
            .position(|(t, v)| !(t.is_finite() && v.is_finite()))
        {
            return Err(DriveError::BadTable(format!(
                "point {} is not finite",
                i + 1
            )));
        }
        if let Some(i) = points.windows(2).position(|w| w[1].0 <= w[0].0) {
            return Err(DriveError::BadTable(format!(
                "times must increase: point {} ({}) is not after point {} ({})",
                i + 2,
                points[i + 1].0,
                i + 1,
                points[i].0
            )));
        }
        Ok(Drive::Table(points))
    }

    /// The sum of two drives of steps; None if either is a table.
    pub fn plus(&self, other: &Drive) -> Option<Drive> {
        match (self, other) {
            (Drive::Steps(a), Drive::Steps(b)) => {
                Some(Drive::Steps(a.iter().chain(b).copied().collect()))
            }
            _ => None,
        }
    }

    /// (value, rate, acceleration) at `t`. A table's rate is that of its segment (the right
    /// one at a breakpoint) and its acceleration zero.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        match self {
            Drive::Steps(steps) => steps.iter().fold([0.0; 3], |acc, s| {
                let v = s.eval(t);
                [acc[0] + v[0], acc[1] + v[1], acc[2] + v[2]]
            }),
            Drive::Table(p) => {
                let k = p.partition_point(|(ti, _)| *ti <= t);
                if k == 0 {
                    return [p[0].1, 0.0, 0.0];
                }
                if k == p.len() {
                    return [p[k - 1].1, 0.0, 0.0];
                }
                let ((ta, va), (tb, vb)) = (p[k - 1], p[k]);
                let rate = (vb - va) / (tb - ta);
                [va + rate * (t - ta), rate, 0.0]
            }
        }
    }

    /// The time after which the drive no longer changes.
    pub fn end(&self) -> f64 {
        match self {
            Drive::Steps(s) => s.iter().map(|s| s.t1).fold(f64::NEG_INFINITY, f64::max),
            Drive::Table(p) => p.last().map_or(f64::NEG_INFINITY, |p| p.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_is_smooth_and_its_derivatives_match_differences() {
        let s = Drive::Steps(vec![Step::new(1.0, 0.0, 3.0, 0.28).unwrap()]);
        assert_eq!(s.eval(0.5), [0.0, 0.0, 0.0]);
        assert_eq!(s.eval(3.5)[0], 0.28);
        assert!((s.eval(2.0)[0] - 0.14).abs() < 1e-15);
        let h = 1e-5;
        for t in [1.2, 1.9, 2.0, 2.7] {
            let [v, r, a] = s.eval(t);
            let rd = (s.eval(t + h)[0] - s.eval(t - h)[0]) / (2.0 * h);
            let ad = (s.eval(t + h)[0] - 2.0 * v + s.eval(t - h)[0]) / (h * h);
            assert!((r - rd).abs() < 1e-9, "rate at {t}");
            assert!((a - ad).abs() < 1e-4, "acceleration at {t}: {a} vs {ad}");
        }
        // Peak rate 1.5·Δh/Δt at the middle.
        assert!((s.eval(2.0)[1] - 1.5 * 0.28 / 2.0).abs() < 1e-15);
    }

    #[test]
    fn sums_of_steps_and_tables() {
        let a = Drive::Steps(vec![Step::new(0.0, 0.0, 10.0, 0.28).unwrap()]);
        let b = Drive::Steps(vec![Step::new(10.0, 0.0, 20.0, -0.14).unwrap()]);
        let ab = a.plus(&b).unwrap();
        assert!((ab.eval(25.0)[0] - 0.14).abs() < 1e-15);
        assert_eq!(ab.end(), 20.0);
        let t = Drive::table(vec![(0.0, 0.0), (2.0, 1.0), (4.0, 1.0)]).unwrap();
        assert_eq!(t.eval(1.0), [0.5, 0.5, 0.0]);
        assert_eq!(t.eval(-1.0)[0], 0.0);
        assert_eq!(t.eval(9.0)[0], 1.0);
        assert!(t.plus(&a).is_none());
        assert!(Drive::table(vec![(0.0, 0.0), (0.0, 1.0)]).is_err());
        assert!(Step::new(2.0, 0.0, 1.0, 1.0).is_err());
    }
}
