//! How the docs' drift tests compare a figure with its quote: the value written as the quote
//! is written, so that a page's number must equal the code's at the precision it is printed
//! with. Shared by the tests that read the README and docs/ (included by path).

/// `x` written as `quoted` is written: as many decimals, or in the same exponent form (`1.6e7`,
/// or C's `1.6e+07`, its sign and digits kept).
pub(crate) fn as_quoted(x: f64, quoted: &str) -> String {
    let digits = |t: &str| t.split_once('.').map_or(0, |(_, d)| d.len());
    match quoted.split_once('e') {
        Some((mantissa, exponent)) => {
            let rust = format!("{x:.*e}", digits(mantissa));
            let Some((m, e)) = rust.split_once('e') else {
                return rust;
            };
            let e: i32 = e.parse().unwrap_or(0);
            let width = exponent.trim_start_matches(['+', '-']).len();
            let sign = if e < 0 {
                "-"
            } else if exponent.starts_with('+') {
                "+"
            } else {
                ""
            };
            format!("{m}e{sign}{:0width$}", e.abs())
        }
        None => format!("{x:.*}", digits(quoted)),
    }
}
