//! Why the host could not do what was asked, and the checks of replies
//! that say so.

use crate::reply::{Reply, ReplyError, StatusReport};
use crate::request::{Baud, OperatingMode};

use super::exchange::Outcome;

/// Why the host could not do what was asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HostError {
    /// Nothing answered at any rate tried.
    #[error("no LMS 200 answered at {tried} Bd")]
    NoDevice {
        /// The rates tried, e.g. `9600, 19200`.
        tried: String,
    },
    /// A reply or a scan did not come in time.
    #[error("no {waiting_for} within {after_s:.2} s at {baud} Bd")]
    Timeout {
        /// What was awaited.
        waiting_for: String,
        /// How long.
        after_s: f64,
        /// The rate.
        baud: Baud,
    },
    /// Every try of a request was NAKed.
    #[error("command {command:#04x} NAKed {tries} times")]
    Nak {
        /// The command.
        command: u8,
        /// How often.
        tries: u32,
    },
    /// The device answered 0x92.
    #[error("command {command:#04x} is not allowed in the device's state (0x92)")]
    NotAllowed {
        /// The command.
        command: u8,
    },
    /// The device refused a setting.
    #[error("the device refused {what}")]
    Refused {
        /// What.
        what: String,
    },
    /// A reply that does not decode.
    #[error("bad reply to {command:#04x}: {source}")]
    BadReply {
        /// The command.
        command: u8,
        /// Why.
        #[source]
        source: ReplyError,
    },
    /// The device is set up in a way the host cannot decode.
    #[error("the device reports {what}")]
    Unsupported {
        /// What.
        what: String,
    },
}

/// The reply of a retried request, which always has one when it succeeds
/// (only probes end with none).
pub(super) fn reply(outcome: Outcome, command: u8) -> Result<Reply, HostError> {
    outcome?.ok_or(HostError::BadReply {
        command,
        source: ReplyError::BadData { code: 0, len: 0 },
    })
}

pub(super) fn status_of(reply: Reply) -> Result<Box<StatusReport>, HostError> {
    match reply {
        Reply::Status(report) => Ok(report),
        other => Err(unexpected(0x31, &other)),
    }
}

pub(super) fn mode_accepted(mode: OperatingMode, reply: Reply) -> Result<(), HostError> {
    match reply {
        Reply::Mode { accepted: true } => Ok(()),
        Reply::Mode { accepted: false } => Err(refused(format!("operating mode {mode}"))),
        other => Err(unexpected(0x20, &other)),
    }
}

pub(super) fn refused(what: String) -> HostError {
    HostError::Refused { what }
}

pub(super) fn unsupported(what: &str) -> HostError {
    HostError::Unsupported {
        what: what.to_string(),
    }
}

pub(super) fn unexpected(command: u8, reply: &Reply) -> HostError {
    HostError::BadReply {
        command,
        source: ReplyError::UnknownCode(reply.code()),
    }
}
