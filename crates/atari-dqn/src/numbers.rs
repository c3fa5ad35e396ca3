//! Command-line parsers for whole numbers that say their range, whatever was typed: clap's
//! own for `u64` reads `-1` as "invalid digit", which does not tell a user what to give.

/// A parser of whole numbers from `lo` to `hi`, refusing anything else (a negative number,
/// one too large, text) with "`x` is not in lo..=hi".
pub fn within(lo: u64, hi: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync {
    move |text| {
        let out_of_range = || format!("{text} is not in {lo}..={hi}");
        match text.trim().parse::<i128>() {
            Ok(n) if (i128::from(lo)..=i128::from(hi)).contains(&n) => Ok(n as u64),
            Ok(_) => Err(out_of_range()),
            Err(_) => Err(format!("{text} is not a whole number in {lo}..={hi}")),
        }
    }
}

/// Any `u64` (a seed).
pub fn any_u64(text: &str) -> Result<u64, String> {
    within(0, u64::MAX)(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_outside_their_range_name_it() {
        assert_eq!(any_u64("18446744073709551615"), Ok(u64::MAX));
        assert_eq!(any_u64("-1").unwrap_err(), "-1 is not in 0..=18446744073709551615");
        assert_eq!(within(1, 10)("0").unwrap_err(), "0 is not in 1..=10");
        assert_eq!(within(1, 10)("10"), Ok(10));
        assert!(within(1, 10)("1e3").unwrap_err().contains("not a whole number"));
        assert!(any_u64("99999999999999999999999999999999999999999").is_err());
    }
}
