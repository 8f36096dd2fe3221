//! How the docs' drift tests compare a figure with its quote: the value written as the quote
//! is written, so that a page's number must equal the code's at the precision it is printed
//! with. Shared by the tests that read the README and docs/ (included by path).

/// `x` written as `quoted` is written: as many decimals, or in the same exponent form (`1.6e7`).
pub(crate) fn as_quoted(x: f64, quoted: &str) -> String {
    let digits = |t: &str| t.split_once('.').map_or(0, |(_, d)| d.len());
    match quoted.split_once('e') {
        Some((mantissa, _)) => format!("{x:.*e}", digits(mantissa)),
        None => format!("{x:.*}", digits(quoted)),
    }
}
