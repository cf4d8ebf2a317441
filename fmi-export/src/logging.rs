//! Log categories and the filter behind fmi2SetDebugLogging (FMI 2.0 §2.1.5).
//!
//! The layer's own categories are `logStatusWarning`, `logStatusError` and `logAll`;
//! a model adds its own ([`crate::ModelInfo::log_categories`]). Messages are filtered
//! inside the FMU, so a disabled category costs the master nothing.

/// Status of a message or a call, one to one onto fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK.
    Ok,
    /// fmi2Warning.
    Warning,
    /// fmi2Discard.
    Discard,
    /// fmi2Error.
    Error,
    /// fmi2Fatal.
    Fatal,
}

/// Category of messages with status fmi2Warning.
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
/// Category of messages with status fmi2Error or fmi2Fatal.
pub const LOG_STATUS_ERROR: &str = "logStatusError";
/// Pseudo-category that switches every category.
pub const LOG_ALL: &str = "logAll";

/// Category of messages with status fmi2Discard.
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";

/// The layer's categories and their descriptions.
pub const LAYER_CATEGORIES: [(&str, &str); 3] = [
    (LOG_STATUS_WARNING, "Messages with status fmi2Warning"),
    (LOG_STATUS_DISCARD, "Messages with status fmi2Discard"),
    (
        LOG_STATUS_ERROR,
        "Messages with status fmi2Error or fmi2Fatal",
    ),
];

/// Where messages go: (status, category, message). The FFI wraps the master's
/// logger callback in one of these.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// Which categories are enabled, by name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogFilter {
    names: Vec<&'static str>,
    enabled: Vec<bool>,
}

impl LogFilter {
    /// All categories of a model; loggingOn enables all of them, off leaves only
    /// errors and discards (a failed call is always worth a line).
    pub fn new(model_categories: &[(&'static str, &'static str)], logging_on: bool) -> Self {
        let names: Vec<&'static str> = model_categories
            .iter()
            .chain(LAYER_CATEGORIES.iter())
            .map(|(n, _)| *n)
            .collect();
        let enabled = names
            .iter()
            .map(|n| logging_on || *n == LOG_STATUS_ERROR || *n == LOG_STATUS_DISCARD)
            .collect();
        Self { names, enabled }
    }

    /// Whether a category is enabled (unknown categories are not).
    pub fn enabled(&self, category: &str) -> bool {
        self.names
            .iter()
            .position(|n| *n == category)
            .is_some_and(|i| self.enabled[i])
    }

    /// fmi2SetDebugLogging: with no categories, switch them all; otherwise switch the
    /// named ones (`logAll` for all). An unknown name changes nothing and is the error.
    pub fn set(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled.iter_mut().for_each(|e| *e = on);
            return Ok(());
        }
        let mut next = self.enabled.clone();
        for c in categories {
            if c == LOG_ALL {
                next.iter_mut().for_each(|e| *e = on);
            } else if let Some(i) = self.names.iter().position(|n| n == c) {
                next[i] = on;
            } else {
                return Err(format!(
                    "unknown log category `{c}` (known: {}, {LOG_ALL})",
                    self.names.join(", ")
                ));
            }
        }
        self.enabled = next;
        Ok(())
    }
}

/// The model's handle on the log: filtered by category, never a raw callback.
pub struct Logger<'a> {
    sink: &'a dyn Fn(Status, &str, &str),
    filter: &'a LogFilter,
}

impl<'a> Logger<'a> {
    /// A logger over a sink and a filter.
    pub fn new(sink: &'a dyn Fn(Status, &str, &str), filter: &'a LogFilter) -> Self {
        Self { sink, filter }
    }

    /// Whether messages of `category` would be passed on (check before formatting
    /// an expensive message).
    pub fn enabled(&self, category: &str) -> bool {
        self.filter.enabled(category)
    }

    /// Pass a message on if its category is enabled.
    pub fn log(&self, category: &str, status: Status, message: &str) {
        if self.filter.enabled(category) {
            (self.sink)(status, category, message);
        }
    }

    /// A message with status fmi2Warning in `logStatusWarning`.
    pub fn warning(&self, message: &str) {
        self.log(LOG_STATUS_WARNING, Status::Warning, message);
    }

    /// A message with status fmi2Error in `logStatusError`.
    pub fn error(&self, message: &str) {
        self.log(LOG_STATUS_ERROR, Status::Error, message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_follows_set_debug_logging() {
        let mut f = LogFilter::new(&[("logEvents", "events")], false);
        assert!(!f.enabled("logEvents"));
        assert!(f.enabled(LOG_STATUS_ERROR));
        f.set(true, &["logEvents".into()]).unwrap();
        assert!(f.enabled("logEvents") && !f.enabled(LOG_STATUS_WARNING));
        let before = f.clone();
        assert!(f.set(true, &["logEvents".into(), "nope".into()]).is_err());
        assert_eq!(f, before, "a bad call changes nothing");
        f.set(false, &[LOG_ALL.into()]).unwrap();
        assert!(!f.enabled(LOG_STATUS_ERROR));
        f.set(true, &[]).unwrap();
        assert!(f.enabled("logEvents") && f.enabled(LOG_STATUS_WARNING));
        assert!(!f.enabled("unknown"));
    }
}
