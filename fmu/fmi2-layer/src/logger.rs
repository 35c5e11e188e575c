//! Logging through the importer's callback, with the log categories of the model description.
//!
//! The FMI 2.0 logger is a printf-style C variadic function: every message is passed as the
//! argument of a `"%s"` format, so a `%` in a message prints as itself. Errors, fatal errors and
//! discards are always logged (as the Reference FMUs do); everything else only with debug logging on.

use crate::types::*;
use std::ffi::CString;

/// The log categories of both FMUs (`LogCategories` in the XML).
pub const CATEGORIES: [(&str, &str); 6] = [
    (
        "logEvents",
        "Calls that change the mode or the time of the instance",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    ("logStatusDiscard", "Messages with status fmi2Discard"),
    ("logStatusError", "Messages with status fmi2Error"),
    ("logStatusFatal", "Messages with status fmi2Fatal"),
    ("logAll", "Every message"),
];

/// The importer's logger with the instance name and the enabled categories.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    logging_on: bool,
    enabled: [bool; CATEGORIES.len()],
}

// The environment pointer is the importer's; the layer only hands it back to the importer's own
// callback, on whatever thread the importer calls the instance from.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for an instance.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name,
            logging_on,
            enabled: [true; CATEGORIES.len()],
        }
    }

    /// Whether debug logging is on.
    pub fn logging_on(&self) -> bool {
        self.logging_on
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// `fmi2SetDebugLogging`: switch debug logging; with categories, enable only those.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        let mut enabled = [categories.is_empty(); CATEGORIES.len()];
        for name in categories {
            let i = CATEGORIES
                .iter()
                .position(|(c, _)| c == name)
                .ok_or_else(|| {
                    format!(
                        "fmi2SetDebugLogging: unknown log category `{name}` (known: {})",
                        CATEGORIES.map(|c| c.0).join(", ")
                    )
                })?;
            enabled[i] = true;
        }
        self.logging_on = on;
        self.enabled = enabled;
        Ok(())
    }

    fn category_for(status: fmi2Status) -> usize {
        match status {
            fmi2Warning => 1,
            fmi2Discard => 2,
            fmi2Error => 3,
            fmi2Fatal => 4,
            _ => 0,
        }
    }

    /// Log `message` with `status`. Errors, discards and fatal errors always go out.
    pub fn log(&self, status: fmi2Status, message: &str) {
        let index = Self::category_for(status);
        let always = matches!(status, fmi2Discard | fmi2Error | fmi2Fatal);
        let enabled = self.enabled[index] || self.enabled[CATEGORIES.len() - 1];
        if !(always || (self.logging_on && enabled)) {
            return;
        }
        let category = CString::new(CATEGORIES[index].0).unwrap_or_default();
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        // SAFETY: the callback was supplied by the importer for this purpose; every string is a
        // valid NUL-terminated C string that outlives the call; the format consumes one `%s`.
        unsafe {
            (self.callback)(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    /// Log an event-category message (debug logging only).
    pub fn event(&self, message: &str) {
        self.log(fmi2OK, message);
    }
}
