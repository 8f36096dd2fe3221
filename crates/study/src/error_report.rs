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

/// The exit of a command-line program that ran `result`: success, or the error printed by
/// [`error_report`] on stderr (each cause once, no backtrace: these are input errors, not bugs)
/// and failure. `E` is any boxed error, `anyhow::Error` included.
pub fn exit_code<E>(result: Result<(), E>) -> std::process::ExitCode
where
    E: std::ops::Deref<Target = dyn std::error::Error + Send + Sync + 'static>,
{
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {}", error_report(&*e));
            std::process::ExitCode::FAILURE
        }
    }
}
