//! The one interval of the workspace's summaries: a mean and its 95% half-width.

/// A mean and its 95% interval half-width, 1.96 sd / sqrt(count) (sample sd; 0 for one value;
/// both 0 for none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanCi {
    /// The mean.
    pub mean: f64,
    /// The half-width of its 95% interval.
    pub ci95: f64,
}

impl MeanCi {
    /// The normal quantile of a two-sided 95% interval.
    pub const Z95: f64 = 1.96;

    /// The sample standard deviation the interval came from, for `count` values.
    pub fn sd(&self, count: usize) -> f64 {
        self.ci95 * (count.max(1) as f64).sqrt() / Self::Z95
    }

    /// The mean of `xs` and its interval.
    pub fn of(xs: &[f64]) -> Self {
        if xs.is_empty() {
            return Self { mean: 0.0, ci95: 0.0 };
        }
        let (mean, sd) = mean_sd(xs);
        Self { mean, ci95: Self::Z95 * sd / (xs.len() as f64).sqrt() }
    }
}

/// The mean of `xs` and their sample standard deviation (0 for fewer than two values; both 0 for
/// none): the one place the workspace's intervals compute them.
pub(crate) fn mean_sd(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = if xs.len() > 1 { xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var.sqrt())
}
