//! The time shape of the pumping loads: within each period the loads blend from the reversing
//! stage to the pumping stage and back, F(t) = F_rev + w(t)(F_pump − F_rev), with the periodic,
//! piecewise-linear weight w (0 = reversing, 1 = pumping):
//!
//! ```text
//!  w
//!  1 ┤        ┌──────────────────┐
//!    │       /                    \
//!  0 ┼──────┘                      └   (then the next period)
//!    0     t_r  t_r+τ          T−τ  T        τ = ramp time, T = 1/f
//! ```
//!
//! Its Fourier coefficients are exact (closed form for a continuous piecewise-linear function);
//! the series can replace the waveform, truncated to its first N harmonics.

use super::ExcitationError;
use nalgebra::Complex;
use std::f64::consts::PI;

/// The weight w(t) of one pumping condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waveform {
    period: f64,
    reversing: f64,
    ramp: f64,
    harmonics: Option<usize>,
}

impl Waveform {
    /// `period` T = 1/f, `reversing` t_r and `ramp` τ in seconds, with t_r ≥ 0, τ > 0 and
    /// t_r + 2τ < T (a pumping plateau remains). `harmonics`: `Some(N)` replaces the waveform by
    /// its Fourier series truncated after harmonic N ≥ 1; `None` keeps it exact.
    pub fn new(
        period: f64,
        reversing: f64,
        ramp: f64,
        harmonics: Option<usize>,
    ) -> Result<Self, ExcitationError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ExcitationError::BadParameter {
                name: "period",
                value: period,
                expected: "a positive number of seconds (frequency > 0)",
            });
        }
        if !(reversing.is_finite() && reversing >= 0.0) {
            return Err(ExcitationError::BadParameter {
                name: "reversing_time",
                value: reversing,
                expected: "a number of seconds ≥ 0",
            });
        }
        if !(ramp.is_finite() && ramp > 0.0) {
            return Err(ExcitationError::BadParameter {
                name: "ramp_time",
                value: ramp,
                expected: "a positive number of seconds",
            });
        }
        if reversing + 2.0 * ramp >= period {
            return Err(ExcitationError::Timing {
                reversing,
                ramp,
                period,
            });
        }
        if harmonics == Some(0) {
            return Err(ExcitationError::BadParameter {
                name: "harmonics",
                value: 0.0,
                expected: "at least 1 (leave it out for the exact waveform)",
            });
        }
        Ok(Waveform {
            period,
            reversing,
            ramp,
            harmonics,
        })
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn reversing_time(&self) -> f64 {
        self.reversing
    }

    pub fn ramp_time(&self) -> f64 {
        self.ramp
    }

    /// The truncation, if any.
    pub fn harmonics(&self) -> Option<usize> {
        self.harmonics
    }

    /// The equivalent pumping duration T − t_r − τ = ∫₀ᵀ w dt: the plateau plus half of each ramp.
    /// The flow velocity follows w like the loads do, so one stroke volume V passes per period
    /// when Q = V / (T − t_r − τ).
    pub fn pumping_duration(&self) -> f64 {
        self.period - self.reversing - self.ramp
    }

    /// The mean of w over a period, (T − t_r − τ)/T (also of the truncated series).
    pub fn mean(&self) -> f64 {
        self.pumping_duration() / self.period
    }

    /// The exact piecewise-linear weight at time t (any t; periodic).
    pub fn exact(&self, t: f64) -> f64 {
        let s = t.rem_euclid(self.period);
        let (t_r, tau, period) = (self.reversing, self.ramp, self.period);
        if s < t_r {
            0.0
        } else if s < t_r + tau {
            (s - t_r) / tau
        } else if s < period - tau {
            1.0
        } else {
            (period - s) / tau
        }
    }

    /// w(t): exact, or the truncated Fourier series when harmonics are set.
    pub fn weight(&self, t: f64) -> f64 {
        match self.harmonics {
            None => self.exact(t),
            Some(n) => {
                let omega = 2.0 * PI / self.period;
                (1..=n).fold(self.mean(), |w, h| {
                    let c = self.exact_coefficient(h);
                    let phase = omega * h as f64 * t;
                    w + c.re * phase.cos() - c.im * phase.sin()
                })
            }
        }
    }

    /// The single-sided complex coefficient C_h of harmonic h ≥ 1, such that
    /// w(t) = mean + Σₕ Re(C_h e^{i h ω t}), ω = 2π/T; zero above the truncation.
    pub fn coefficient(&self, h: usize) -> Complex<f64> {
        match self.harmonics {
            Some(n) if h > n => Complex::new(0.0, 0.0),
            _ => self.exact_coefficient(h),
        }
    }

    /// C_h of the exact waveform. Integrating (1/T)∫ w e^{−iΩt} dt by parts twice (w continuous
    /// and periodic, w'' a train of slope jumps Δs_j at the corners t_j) gives the two-sided
    /// W_h = −(1/(T Ω²)) Σ_j Δs_j e^{−iΩ t_j}, Ω = hω; C_h = 2 W_h.
    fn exact_coefficient(&self, h: usize) -> Complex<f64> {
        let omega = 2.0 * PI / self.period * h as f64;
        let slope = 1.0 / self.ramp;
        let corners = [
            (self.reversing, slope),
            (self.reversing + self.ramp, -slope),
            (self.period - self.ramp, -slope),
            (self.period, slope),
        ];
        let sum = corners
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, &(t, ds)| {
                acc + Complex::from_polar(ds, -omega * t)
            });
        sum * (-2.0 / (self.period * omega * omega))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_trapezoid_matches_the_textbook_series() {
        // A trapezoid symmetric about the middle of its plateau has real cosine coefficients
        // about that centre: for a plateau of half-width a (to the ramp midpoints) and ramp τ,
        // C_h = (2/T)·2·sin(Ωa)/Ω·sinc(Ωτ/2), Ω = 2πh/T.
        let (period, t_r, tau) = (4.0, 1.0, 0.5);
        let w = Waveform::new(period, t_r, tau, None).unwrap();
        let centre = (t_r + tau + period - tau) / 2.0;
        let a = (period - t_r - tau) / 2.0;
        for h in 1..6 {
            let om = 2.0 * PI * h as f64 / period;
            let x = om * tau / 2.0;
            let expected = 4.0 / period * (om * a).sin() / om * x.sin() / x;
            // Shift the time origin to the centre: C_h e^{iΩ·centre}.
            let c = w.coefficient(h) * Complex::from_polar(1.0, om * centre);
            assert!((c.re - expected).abs() < 1e-13, "h={h}: {c} vs {expected}");
            assert!(c.im.abs() < 1e-13);
        }
    }
}
