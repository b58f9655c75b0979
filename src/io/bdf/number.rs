//! Nastran number syntax: integers, and reals with the compact exponent forms
//! `1.-3`, `.5+2`, `7.E6`, `-2.5-4`, `1.0D3`.

/// Parses an integer field (an optional sign and digits).
pub fn parse_int(s: &str) -> Option<i64> {
    let b = s.as_bytes();
    let digits = match b.first()? {
        b'+' | b'-' => &b[1..],
        _ => b,
    };
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    s.parse().ok()
}

/// True if `s` is a well-formed integer too large for 64 bits.
pub fn int_overflows(s: &str) -> bool {
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    !digits.is_empty() && digits.bytes().all(|c| c.is_ascii_digit()) && parse_int(s).is_none()
}

/// Parses a real field. Integers are accepted as reals (Nastran would require a decimal point;
/// accepting them here can never change the value the user meant).
pub fn parse_real(s: &str) -> Option<f64> {
    parse_real_unbounded(s).filter(|v| v.is_finite())
}

/// True if `s` is a well-formed real whose exponent is beyond the range of a double ("1.+999").
pub fn real_overflows(s: &str) -> bool {
    parse_real_unbounded(s).is_some_and(f64::is_infinite)
}

/// [`parse_real`] without the range check: an overflowing exponent gives ±infinity.
fn parse_real_unbounded(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    if b.is_empty() || b.len() > 64 {
        return None;
    }
    let mut buf = [0u8; 72];
    let mut n = 0;
    let mut seen_digit = false;
    let mut seen_exp = false;
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'0'..=b'9' => seen_digit = true,
            b'.' if !seen_exp => {}
            b'+' | b'-' if i == 0 => {}
            b'+' | b'-' => {
                let prev = b[i - 1];
                if prev != b'E' && prev != b'e' && prev != b'D' && prev != b'd' {
                    // Compact exponent: "1.5-3" means 1.5E-3.
                    if seen_exp || !seen_digit {
                        return None;
                    }
                    seen_exp = true;
                    buf[n] = b'e';
                    n += 1;
                }
            }
            b'E' | b'e' | b'D' | b'd' => {
                if seen_exp || !seen_digit {
                    return None;
                }
                seen_exp = true;
                buf[n] = b'e';
                n += 1;
                continue;
            }
            _ => return None,
        }
        buf[n] = c;
        n += 1;
    }
    if !seen_digit {
        return None;
    }
    // A trailing "e" with no exponent digits ("1.E") is not a number.
    let text = std::str::from_utf8(&buf[..n]).ok()?;
    text.parse().ok()
}

/// Formats a real in Nastran syntax in at most `width` characters, exactly (shortest
/// round-trip digits) when it fits, otherwise rounded to the most digits that fit.
pub fn format_real(v: f64, width: usize) -> String {
    let exact = shortest_real(v);
    if exact.len() <= width {
        return exact;
    }
    for digits in (0..16).rev() {
        let s = compact_exponent(&format!("{v:.digits$e}"));
        if s.len() <= width {
            return s;
        }
    }
    exact
}

/// The shortest Nastran spelling of `v` that reads back to exactly `v`.
pub fn shortest_real(v: f64) -> String {
    if v == 0.0 {
        return "0.".to_string();
    }
    let exp_form = compact_exponent(&format!("{v:e}"));
    let mut plain = format!("{v}");
    if !plain.contains('.') {
        plain.push('.');
    }
    let plain = plain
        .strip_prefix("0.")
        .map(|rest| format!(".{rest}"))
        .or_else(|| plain.strip_prefix("-0.").map(|rest| format!("-.{rest}")))
        .unwrap_or(plain);
    if plain.len() <= exp_form.len() {
        plain
    } else {
        exp_form
    }
}

/// "1.5e-3" → "1.5-3", "2e11" → "2.+11".
fn compact_exponent(s: &str) -> String {
    let (mantissa, exp) = s.split_once('e').unwrap_or((s, "0"));
    let mut m = mantissa.to_string();
    if !m.contains('.') {
        m.push('.');
    }
    let e: i32 = exp.parse().unwrap_or(0);
    if e == 0 {
        return m;
    }
    if e < 0 {
        format!("{m}{e}")
    } else {
        format!("{m}+{e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nastran_real_forms() {
        let cases = [
            ("1.-3", 1e-3),
            (".5+2", 50.0),
            ("7.E6", 7e6),
            ("-2.5-4", -2.5e-4),
            ("1.0D3", 1e3),
            ("+3.", 3.0),
            ("-.25", -0.25),
            ("12", 12.0),
            ("1.5E+02", 150.0),
        ];
        for (s, v) in cases {
            assert_eq!(parse_real(s), Some(v), "{s}");
        }
        for bad in [
            "", "abc", "1.2.3", "1..", "E5", "1.E", "1.5-", "--1.", "1.e5e5", "1,5", "inf", "NaN",
        ] {
            assert_eq!(parse_real(bad), None, "{bad}");
        }
    }

    #[test]
    fn out_of_range_numbers_are_told_apart_from_bad_syntax() {
        assert!(real_overflows("1.+999"));
        assert!(real_overflows("-1.E400"));
        assert!(!real_overflows("1.-999"));
        assert!(!real_overflows("1.x"));
        assert!(int_overflows("99999999999999999999"));
        assert!(int_overflows("-99999999999999999999"));
        assert!(!int_overflows("12"));
        assert!(!int_overflows("1.5"));
        assert!(!int_overflows("-"));
    }

    #[test]
    fn integers() {
        assert_eq!(parse_int("42"), Some(42));
        assert_eq!(parse_int("-7"), Some(-7));
        assert_eq!(parse_int("+7"), Some(7));
        assert_eq!(parse_int("7."), None);
        assert_eq!(parse_int("1e3"), None);
        assert_eq!(parse_int(""), None);
    }

    #[test]
    fn formatting_reads_back_exactly() {
        for v in [
            0.0,
            1.0,
            -1.0,
            0.1,
            1e-30,
            2.1e11,
            7850.0,
            0.3,
            -123.456e-7,
            1.0 / 3.0,
            6.02214076e23,
        ] {
            let s = shortest_real(v);
            assert_eq!(parse_real(&s), Some(v), "{v} -> {s}");
            let s16 = format_real(v, 16);
            assert!(s16.len() <= 16);
            if s.len() <= 16 {
                assert_eq!(parse_real(&s16), Some(v), "{v} -> {s16}");
            } else {
                assert!(
                    (parse_real(&s16).unwrap() - v).abs() <= 1e-12 * v.abs(),
                    "{v} -> {s16}"
                );
            }
            let s8 = format_real(v, 8);
            assert!(s8.len() <= 8, "{s8}");
            let back = parse_real(&s8).unwrap();
            assert!((back - v).abs() <= 1e-3 * v.abs(), "{v} -> {s8}");
        }
        assert_eq!(shortest_real(0.001), ".001");
        assert_eq!(shortest_real(2.1e11), "2.1+11");
        // A value that needs 17 digits is rounded to fit a 16-character field.
        let third = format_real(-1.0 / 3.0e-7, 16);
        assert!(
            third.len() <= 16 && (parse_real(&third).unwrap() + 1.0 / 3.0e-7).abs() < 1e-8 / 3.0e-7
        );
    }
}
