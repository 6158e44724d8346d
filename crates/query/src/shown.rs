//! Numbers as a person reads them: four significant digits.

/// `x` with four significant digits, for a person to read: `0.7698`, `12.35`, `1235` (numbers
/// of 1,000 or more rounded to four significant digits and written without decimals), and in
/// scientific notation below 10^-12 and from 10^15 on.
pub fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if x.abs() >= 1e15 || x.abs() < 1e-12 {
        return format!("{x:.3e}");
    }
    if magnitude >= 3 {
        let unit = 10f64.powi(magnitude - 3);
        return format!("{:.0}", (x / unit).round() * unit);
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
            (1234.5, "1235"),
            (-1234.5, "-1235"),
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
