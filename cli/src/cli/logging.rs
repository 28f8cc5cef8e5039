//! The executive's transition log and warnings on standard error, through `tracing`: as lines
//! (`[  18.218 s] Verify → Done: object 2 is gone from the table`, `warning: …`) or, with
//! `--log json`, one JSON object per event with its fields (`at_s`, `from`, `to`, `object`)
//! and the pick's span. `CLUTCH_LOG` sets the level (error, warn, info — the default —,
//! debug, trace, off).

use std::fmt;

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::filter::LevelFilter;
use tracing_subscriber::fmt::format::Writer;
use tracing_subscriber::fmt::{FmtContext, FormatEvent, FormatFields};
use tracing_subscriber::registry::LookupSpan;

use super::common::CliError;

/// How log events are written.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// Lines for people.
    #[default]
    Text,
    /// One JSON object per line, for scripts.
    Json,
}

/// Installs the log for this process.
pub fn init(format: LogFormat) -> Result<(), CliError> {
    let level = match std::env::var("CLUTCH_LOG") {
        Ok(v) => v
            .parse::<LevelFilter>()
            .map_err(|_| format!("CLUTCH_LOG={v}: one of error, warn, info, debug, trace, off"))?,
        Err(_) => LevelFilter::INFO,
    };
    let builder = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_max_level(level);
    let installed = match format {
        LogFormat::Text => builder.event_format(Lines).try_init(),
        LogFormat::Json => builder
            .json()
            .flatten_event(true)
            .with_current_span(true)
            .with_span_list(false)
            .try_init(),
    };
    installed.map_err(|e| format!("the log: {e}").into())
}

/// The text format: a transition (an event with `at_s`) as `[   t s] message`, a warning as
/// `warning: message`, anything else as its message.
struct Lines;

impl<S, N> FormatEvent<S, N> for Lines
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    N: for<'a> FormatFields<'a> + 'static,
{
    fn format_event(
        &self,
        _: &FmtContext<'_, S, N>,
        mut out: Writer<'_>,
        event: &Event<'_>,
    ) -> fmt::Result {
        let mut fields = Fields::default();
        event.record(&mut fields);
        let level = *event.metadata().level();
        match fields.at_s {
            Some(at) => write!(out, "[{at:8.3} s] ")?,
            None if level == Level::ERROR => write!(out, "error: ")?,
            None if level == Level::WARN => write!(out, "warning: ")?,
            None => {}
        }
        writeln!(out, "{}", fields.message)
    }
}

/// The two fields the text format shows.
#[derive(Default)]
struct Fields {
    message: String,
    at_s: Option<f64>,
}

impl Visit for Fields {
    fn record_f64(&mut self, field: &Field, value: f64) {
        if field.name() == "at_s" {
            self.at_s = Some(value);
        }
    }

    fn record_debug(&mut self, field: &Field, value: &dyn fmt::Debug) {
        if field.name() == "message" {
            self.message = format!("{value:?}");
        }
    }
}
