//! Log categories and the instance's logger.
//!
//! Every message is a full sentence with the values in it and goes to the importer's
//! `fmi2CallbackLogger` with a literal `"%s"` format (so a `%` in a message can never be read as
//! a format directive), the instance name, and the category it belongs to. A message is sent only
//! when its category is enabled.
//!
//! Default at `fmi2Instantiate`: the status categories (warning, discard, error, fatal) are
//! enabled, so an importer always learns why a call failed; `logEvents` (notices from the model,
//! e.g. a projection activating) is enabled when `loggingOn` is true. `fmi2SetDebugLogging`
//! changes any of them; with zero categories it applies to all of them.

/// Status of an FMI call (values of `fmi2Status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }
}

/// The log categories declared in `<LogCategories>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Category {
    Events = 1 << 0,
    StatusWarning = 1 << 1,
    StatusDiscard = 1 << 2,
    StatusError = 1 << 3,
    StatusFatal = 1 << 4,
}

impl Category {
    pub const ALL: [Category; 5] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
        }
    }
    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Notices from the model (limits and projections activating, initialization details).",
            Category::StatusWarning => "Messages of calls that return fmi2Warning.",
            Category::StatusDiscard => "Messages of calls that return fmi2Discard.",
            Category::StatusError => "Messages of calls that return fmi2Error (always with the values involved).",
            Category::StatusFatal => "Messages of calls that return fmi2Fatal.",
        }
    }
    /// The category of a message that accompanies a return status.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Ok | Status::Pending => Category::Events,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        }
    }
}

/// The pseudo-category that names all categories at once.
pub const LOG_ALL: &str = "logAll";

/// All categories' bits.
pub const ALL_BITS: u32 = 0b1_1111;
/// The status categories' bits (enabled by default).
pub const STATUS_BITS: u32 = ALL_BITS & !(Category::Events as u32);

/// Where messages go: the importer's callback (wrapped by the FFI module) or a test collector.
pub trait LogSink: Send {
    fn emit(&self, instance_name: &str, status: Status, category: &str, message: &str);
}

/// An instance's logger: its name, sink and enabled categories.
pub struct Logger {
    pub instance_name: String,
    sink: Box<dyn LogSink>,
    enabled: u32,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("instance_name", &self.instance_name)
            .field("enabled", &self.enabled)
            .finish()
    }
}

impl Logger {
    pub fn new(instance_name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Self {
        Logger {
            instance_name,
            sink,
            enabled: if logging_on { ALL_BITS } else { STATUS_BITS },
        }
    }

    pub fn is_enabled(&self, c: Category) -> bool {
        self.enabled & c as u32 != 0
    }

    /// Sends `message` if `category` is enabled.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if self.is_enabled(category) {
            self.sink
                .emit(&self.instance_name, status, category.name(), message);
        }
    }

    /// Sends the message that explains a returned status.
    pub fn status(&self, status: Status, message: &str) {
        self.log(status, Category::for_status(status), message);
    }

    /// `fmi2SetDebugLogging`: applies `on` to the named categories (all when none are named).
    /// Unknown names are refused before anything changes.
    pub fn set_debug_logging(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        let mut bits = 0;
        if names.is_empty() {
            bits = ALL_BITS;
        }
        for name in names {
            if *name == LOG_ALL {
                bits = ALL_BITS;
                continue;
            }
            match Category::ALL.iter().find(|c| c.name() == *name) {
                Some(c) => bits |= *c as u32,
                None => {
                    return Err(format!(
                        "fmi2SetDebugLogging: the log category \"{name}\" is not declared by this FMU (declared: {}, {LOG_ALL}).",
                        Category::ALL.map(|c| c.name()).join(", ")
                    ))
                }
            }
        }
        if on {
            self.enabled |= bits;
        } else {
            self.enabled &= !bits;
        }
        Ok(())
    }
}

#[cfg(test)]
pub mod testing {
    //! A sink that collects messages, for tests.
    use super::*;
    use std::sync::{Arc, Mutex};

    #[derive(Clone, Default)]
    pub struct Collector(pub Arc<Mutex<Vec<(Status, String, String)>>>);

    impl LogSink for Collector {
        fn emit(&self, _instance_name: &str, status: Status, category: &str, message: &str) {
            self.0
                .lock()
                .unwrap()
                .push((status, category.to_string(), message.to_string()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::Collector;
    use super::*;

    #[test]
    fn categories_filter_messages() {
        let c = Collector::default();
        let mut l = Logger::new("a".into(), Box::new(c.clone()), false);
        l.log(Status::Ok, Category::Events, "hidden");
        l.status(Status::Error, "shown");
        l.set_debug_logging(true, &["logEvents"]).unwrap();
        l.log(Status::Ok, Category::Events, "now shown");
        l.set_debug_logging(false, &[]).unwrap();
        l.status(Status::Error, "hidden too");
        let got: Vec<String> = c.0.lock().unwrap().iter().map(|m| m.2.clone()).collect();
        assert_eq!(got, ["shown", "now shown"]);
        assert!(l.set_debug_logging(true, &["logNonsense"]).is_err());
    }
}
