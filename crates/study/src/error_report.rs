//! How the command-line programs print an error: the error, then each cause that adds
//! something, once.

/// `error` and its chain of causes, one per line, leaving out every cause whose text an earlier
/// line already contains (a library error that names its cause in its own message would
/// otherwise print it twice).
pub fn error_report(error: &(dyn std::error::Error + 'static)) -> String {
    let mut lines: Vec<String> = vec![error.to_string()];
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !lines.iter().any(|line| line.contains(&text)) {
            lines.push(text);
        }
        source = cause.source();
    }
    lines.join("\n  caused by: ")
}
