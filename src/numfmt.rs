//! Numbers in messages, written plainly: integers and simple decimals as they are (0, -1,
//! 2.5, 0.001), the exponent form only for very large or very small magnitudes (1e-6,
//! 4.5e8). Every error, warning and status line of the library and the host formats its
//! numbers through [`plain`] or [`plain_sig`].
#![forbid(unsafe_code)]

/// Magnitudes in [`SMALL`, `LARGE`) are written as decimals, others in exponent form.
const SMALL: f64 = 1e-3;
/// See [`SMALL`].
const LARGE: f64 = 1e6;

/// `x` in the shortest form that reads back to the same value: `0`, `-1`, `2.5`, `0.001`,
/// `123456`, `1e-6`, `4.5e8`, `NaN`, `inf`.
///
/// Cold and never inlined: it runs only when a message is built, and inlined into the
/// update's input checks it would grow the hot path.
#[cold]
#[inline(never)]
pub fn plain(x: f64) -> String {
    if x == 0.0 {
        // −0 too: a message has no use for the sign of zero
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (SMALL..LARGE).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` rounded to `digits` significant digits (at least 1), then written as [`plain`]
/// writes it, so trailing zeros are dropped: `plain_sig(5.2042191e8, 4)` is `5.204e8`,
/// `plain_sig(0.0265661, 3)` is `0.0266`.
#[cold]
#[inline(never)]
pub fn plain_sig(x: f64, digits: usize) -> String {
    if !x.is_finite() || x == 0.0 {
        return plain(x);
    }
    let rounded: f64 = format!("{:.*e}", digits.max(1) - 1, x).parse().unwrap_or(x);
    plain(rounded)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_numbers_plainly() {
        for (x, s) in [
            (0.0, "0"),
            (-0.0, "0"),
            (-1.0, "-1"),
            (1.0, "1"),
            (2.5, "2.5"),
            (0.001, "0.001"),
            (123456.0, "123456"),
            (1e6, "1e6"),
            (1e-6, "1e-6"),
            (4.5e8, "4.5e8"),
            (-3e17, "-3e17"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(plain(x), s, "{x:?}");
        }
        assert_eq!(plain(f64::NAN), "NaN");
        assert_eq!(plain_sig(5.2042191e8, 4), "5.204e8");
        assert_eq!(plain_sig(0.0265661, 3), "0.0266");
        assert_eq!(plain_sig(2.0, 6), "2");
        assert_eq!(plain_sig(0.0, 6), "0");
        assert_eq!(plain_sig(999.96, 4), "1000");
    }
}
