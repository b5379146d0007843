//! Summary statistics of measured series: the mean and the median as the program reports
//! them. Invariant: the mean of nothing is +0.0 (never the −0.0 that an empty float sum
//! gives), so an empty series prints as "0.00", not "-0.00".

/// The arithmetic mean; +0.0 for an empty series.
pub fn mean(values: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, n) = values.into_iter().fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// The median (the mean of the middle two for an even count); `s` must not be empty.
pub fn median(mut s: Vec<f64>) -> f64 {
    assert!(!s.is_empty(), "the median of an empty series");
    s.sort_by(f64::total_cmp);
    let k = s.len();
    if k % 2 == 1 {
        s[k / 2]
    } else {
        0.5 * (s[k / 2 - 1] + s[k / 2])
    }
}

/// The median, or `None` for an empty series.
pub fn median_or_none(s: Vec<f64>) -> Option<f64> {
    (!s.is_empty()).then(|| median(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_means_are_positive_zero_and_medians_take_the_middle() {
        let m = mean(std::iter::empty());
        assert!(m == 0.0 && m.is_sign_positive());
        assert_eq!(format!("{:.2}", mean(Vec::new())), "0.00");
        assert_eq!(mean([1.0, 2.0, 6.0]), 3.0);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median_or_none(Vec::new()), None);
    }
}
