//! Numbers as a person reads them: four significant digits.

/// `x` with four significant digits, for a person to read: `0.7698`, `12.35`, `1235` for
/// 1234.56 (numbers of 1,000 or more rounded to four significant digits and written without
/// decimals), and in scientific notation below 10^-12 and from 10^15 on.
pub fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    if x.abs() >= 1e15 || x.abs() < 1e-12 {
        return format!("{x:.3e}");
    }
    // The magnitude after rounding to four significant digits (999.95 is 1000).
    let rounded: f64 = format!("{x:.3e}").parse().unwrap_or(x);
    let magnitude = rounded.abs().log10().floor() as i32;
    if magnitude >= 3 {
        let unit = 10f64.powi(magnitude - 3);
        return format!("{:.0}", (rounded / unit).round() * unit);
    }
    let digits = (3 - magnitude) as usize;
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn four_significant_digits_at_every_size() {
        for (x, shown) in [
            (0.76983, "0.7698"),
            (-0.66224, "-0.6622"),
            (12.345, "12.35"),
            (999.94, "999.9"),
            (999.95, "1000"),
            (99.996, "100.0"),
            (9.99996, "10.00"),
            (1234.56, "1235"),
            (-1234.56, "-1235"),
            (123_456.0, "123500"),
            (1e6, "1000000"),
            (2e15, "2.000e15"),
            (3e-13, "3.000e-13"),
            (0.0001234, "0.0001234"),
            (0.0, "0"),
        ] {
            assert_eq!(significant(x), shown, "{x}");
        }
    }
}
