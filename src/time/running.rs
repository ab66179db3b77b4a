//! A sample's statistics accumulated as it is stepped, so that a run holds nothing per step
//! beyond its profile: the mean squares, the steps without contact, Welch's estimate segment
//! by segment (a ring of one segment), and the first sample's record at most
//! [`MAX_RECORD_ROWS`](super::MAX_RECORD_ROWS) rows.
//!
//! Welch's estimate is [`crate::profile::welch`]'s arithmetic in its order: the same window,
//! the same FFT, each segment's periodogram added in turn and scaled at the end, so the result
//! is bit-identical to calling it on the whole record.

use crate::error::{Error, Result};
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Welch's estimate of `q` series at once, fed one step at a time.
pub(super) struct RunningWelch {
    segment: usize,
    window: Vec<f64>,
    /// Σ w², as [`crate::profile::welch`] sums it.
    w2: f64,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    /// Number of series `q`.
    q: usize,
    /// The last `segment` steps, step `i` at row `i % segment` (`q` values a row).
    ring: Vec<f64>,
    seen: usize,
    /// Per frequency, the `q` sums of the periodograms.
    acc: Vec<f64>,
    count: usize,
    buf: Vec<Complex64>,
}

impl RunningWelch {
    /// Hann segments of `segment` points, 50 % overlap, over a record of `len` points, of `q`
    /// series.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `segment` when it is below 8 or longer than the record
    /// (as [`crate::profile::welch`]).
    pub(super) fn new(segment: usize, len: usize, q: usize) -> Result<Self> {
        if segment < 8 || segment > len {
            return Err(Error::InvalidInput {
                name: "segment",
                reason: format!(
                    "{segment} points for a record of {len}: must be in 8..=record length"
                ),
            });
        }
        let window: Vec<f64> = (0..segment)
            .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
            .collect();
        let w2: f64 = window.iter().map(|v| v * v).sum();
        Ok(Self {
            segment,
            window,
            w2,
            fft: rustfft::FftPlanner::<f64>::new().plan_fft_forward(segment),
            q,
            ring: vec![0.0; segment * q],
            seen: 0,
            acc: vec![0.0; segment.div_ceil(2) * q],
            count: 0,
            buf: vec![Complex64::new(0.0, 0.0); segment],
        })
    }

    /// Takes the next step's `q` values; a segment is transformed when it is complete
    /// (every `segment / 2` steps after the first `segment`).
    pub(super) fn push(&mut self, y: &[f64]) {
        let (n, q) = (self.segment, self.q);
        let row = self.seen % n;
        self.ring[row * q..(row + 1) * q].copy_from_slice(&y[..q]);
        self.seen += 1;
        if self.seen < n || !(self.seen - n).is_multiple_of(n / 2) {
            return;
        }
        let start = self.seen - n;
        for k in 0..q {
            for (i, (b, w)) in self.buf.iter_mut().zip(&self.window).enumerate() {
                *b = Complex64::new(self.ring[((start + i) % n) * q + k] * w, 0.0);
            }
            self.fft.process(&mut self.buf);
            for (a, b) in self.acc.chunks_exact_mut(q).zip(&self.buf) {
                a[k] += b.norm_sqr();
            }
        }
        self.count += 1;
    }

    /// The one-sided PSD per rad/s (step `dt` s) at `Ω_j = 2π j / (segment dt)`, `0 < j <
    /// segment/2`: [`crate::profile::welch`]'s values.
    pub(super) fn finish(self, dt: f64) -> Vec<Vec<f64>> {
        let scale = 2.0 * dt / (2.0 * PI * self.w2 * self.count as f64);
        self.acc
            .chunks_exact(self.q)
            .skip(1)
            .map(|a| a.iter().map(|x| x * scale).collect())
            .collect()
    }
}
