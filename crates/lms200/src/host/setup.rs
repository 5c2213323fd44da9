//! Probing the rates, setting the device up, and the steps of commands.

use std::time::Duration;

use scan::Variant;

use crate::reply::{Config, Reply, StatusReport};
use crate::request::{Baud, OperatingMode, Request};
use crate::values::Reassembler;

use super::errors::{mode_accepted, refused, reply, status_of, unexpected, unsupported};
use super::exchange::{Outcome, Wait};
use super::stream::{Numbering, ScanClock};
use super::{Answer, BaudChoice, Command, Heard, Host, HostError, HostEvent, secs};

/// One step of finding, setting up or commanding the device.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Step {
    /// Probe rate `rate`: stop any stream.
    ProbeStop { rate: usize, before: Heard },
    /// Probe rate `rate`: the status.
    ProbeStatus {
        rate: usize,
        stopped: bool,
        before: Heard,
    },
    /// Something answered at `rate`: the status, with retries.
    ProbeConfirm { rate: usize },
    /// The device reported another rate than `rate`: the status there.
    ProbeReported { rate: usize },
    /// Ask for the session rate.
    AskBaud(Baud),
    /// Quiet before speaking at the new rate.
    Settle(Baud),
    /// The status at the new rate must report it.
    CheckBaud(Baud),
    /// The status, for the variant.
    SetupStatus,
    /// Set the variant.
    SetupVariant(Variant),
    /// Read the configuration.
    SetupConfig,
    /// Installation mode, to write `Config`.
    EnterInstallation(Config),
    /// Write the configuration.
    WriteConfig(Config),
    /// Back to request mode with the configuration written.
    LeaveInstallation(Config),
    /// A command.
    Command(Command),
}

/// What follows a step.
pub(super) enum Flow {
    Next(Step),
    Done(HostEvent),
}

impl Host {
    pub(super) fn probe_rates(&self) -> &[Baud] {
        match &self.options.baud {
            BaudChoice::Auto => &Baud::PROBE_ORDER,
            BaudChoice::Fixed(baud) => std::slice::from_ref(baud),
        }
    }

    /// The settling wait after a rate change is over.
    pub(super) fn settled(&mut self) {
        self.wait = Wait::Nothing;
        if let Some(Step::Settle(baud)) = self.step.take() {
            self.set_line_rate(baud);
            self.begin(Step::CheckBaud(baud));
        }
    }

    pub(super) fn start_queued(&mut self) {
        if let Some(command) = self.queued.pop_front() {
            if command == Command::StopStream {
                self.streaming = None;
                self.scan_deadline = None;
                self.drop_scans();
            }
            self.begin(Step::Command(command));
        }
    }

    /// The request a step sends, and its probe window if it is a probe;
    /// `None` for the settling wait.
    pub(super) fn request_of(&self, step: &Step) -> Option<(Request, Option<Duration>)> {
        let window = Some(secs(self.options.timing.probe_window_s));
        let retried = |request| Some((request, None));
        match step {
            Step::ProbeStop { .. } => Some((Request::mode(OperatingMode::OnRequest), window)),
            Step::ProbeStatus { .. } | Step::ProbeReported { .. } => {
                Some((Request::Status, window))
            }
            Step::Settle(_) => None,
            Step::ProbeConfirm { .. } | Step::CheckBaud(_) | Step::SetupStatus => {
                retried(Request::Status)
            }
            Step::AskBaud(baud) => retried(Request::baud(*baud)),
            Step::SetupVariant(variant) => retried(Request::set_variant(*variant)),
            Step::SetupConfig => retried(Request::ReadConfig),
            Step::EnterInstallation(_) => retried(Request::mode(OperatingMode::Installation)),
            Step::WriteConfig(config) => retried(Request::WriteConfig(config.clone())),
            Step::LeaveInstallation(_) => retried(Request::mode(OperatingMode::OnRequest)),
            Step::Command(command) => retried(self.command_request(*command)),
        }
    }

    pub(super) fn command_request(&self, command: Command) -> Request {
        match command {
            Command::Status => Request::Status,
            Command::Type => Request::Type,
            Command::Errors => Request::Errors,
            Command::ReadConfig => Request::ReadConfig,
            Command::StartStream => Request::mode(self.options.stream.mode()),
            Command::StopStream => Request::mode(OperatingMode::OnRequest),
        }
    }

    /// What follows `step` given its request's outcome.
    pub(super) fn after(&mut self, step: Step, outcome: Outcome) -> Result<Flow, HostError> {
        match step {
            Step::ProbeStop { rate, before } => Ok(Flow::Next(Step::ProbeStatus {
                rate,
                stopped: outcome?.is_some(),
                before,
            })),
            Step::ProbeStatus {
                rate,
                stopped,
                before,
            } => match outcome? {
                Some(Reply::Status(report)) => Ok(self.found(rate, &report)),
                // Something answered here (perhaps through a noisy line):
                // ask again with the usual retries, but a stray byte of
                // garbage that looked like an ACK must not end the probe.
                _ if stopped || self.heard != before => Ok(Flow::Next(Step::ProbeConfirm { rate })),
                _ => self.next_rate(rate),
            },
            Step::ProbeConfirm { rate } => match outcome {
                Ok(Some(Reply::Status(report))) => Ok(self.found(rate, &report)),
                Err(HostError::Timeout { .. } | HostError::Nak { .. }) | Ok(None) => {
                    self.next_rate(rate)
                }
                Ok(Some(other)) => Err(unexpected(0x31, &other)),
                Err(e) => Err(e),
            },
            Step::ProbeReported { rate } => {
                if !matches!(outcome?, Some(Reply::Status(_))) {
                    self.set_line_rate(self.probe_rates()[rate]);
                }
                Ok(Flow::Next(self.setup_start()))
            }
            Step::AskBaud(baud) => match reply(outcome, 0x20)? {
                Reply::Mode { accepted: true } => Ok(Flow::Next(Step::Settle(baud))),
                Reply::Mode { accepted: false } => Err(refused(format!("{baud} Bd"))),
                other => Err(unexpected(0x20, &other)),
            },
            Step::Settle(_) => Ok(Flow::Next(Step::SetupStatus)),
            Step::CheckBaud(baud) => {
                let status = status_of(reply(outcome, 0x31)?)?;
                if status.baud() != Some(baud) {
                    let reported = status.baud();
                    return Err(refused(format!("{baud} Bd (it reports {reported:?})")));
                }
                Ok(Flow::Next(Step::SetupStatus))
            }
            Step::SetupStatus => {
                let status = status_of(reply(outcome, 0x31)?)?;
                self.variant = status
                    .variant()
                    .ok_or_else(|| unsupported("an unknown variant"))?;
                Ok(Flow::Next(
                    match self.options.variant.filter(|&v| v != self.variant) {
                        Some(want) => Step::SetupVariant(want),
                        None => Step::SetupConfig,
                    },
                ))
            }
            Step::SetupVariant(variant) => match reply(outcome, 0x3B)? {
                Reply::Variant { accepted: true, .. } => {
                    self.variant = variant;
                    Ok(Flow::Next(Step::SetupConfig))
                }
                Reply::Variant {
                    accepted: false, ..
                } => Err(refused(format!("variant {variant}"))),
                other => Err(unexpected(0x3B, &other)),
            },
            Step::SetupConfig => match reply(outcome, 0x74)? {
                Reply::Config(config) => {
                    let wanted = self.wanted_config(&config);
                    if wanted != config {
                        Ok(Flow::Next(Step::EnterInstallation(wanted)))
                    } else {
                        self.set_up(config)
                    }
                }
                other => Err(unexpected(0x74, &other)),
            },
            Step::EnterInstallation(config) => {
                mode_accepted(OperatingMode::Installation, reply(outcome, 0x20)?)?;
                Ok(Flow::Next(Step::WriteConfig(config)))
            }
            Step::WriteConfig(_) => match reply(outcome, 0x77)? {
                Reply::ConfigWritten {
                    accepted: true,
                    config,
                } => Ok(Flow::Next(Step::LeaveInstallation(config))),
                Reply::ConfigWritten {
                    accepted: false, ..
                } => Err(refused("the configuration".to_string())),
                other => Err(unexpected(0x77, &other)),
            },
            Step::LeaveInstallation(config) => {
                mode_accepted(OperatingMode::OnRequest, reply(outcome, 0x20)?)?;
                self.set_up(config)
            }
            Step::Command(command) => self.answered(command, outcome),
        }
    }

    pub(super) fn answered(
        &mut self,
        command: Command,
        outcome: Outcome,
    ) -> Result<Flow, HostError> {
        let code = self.command_request(command).code();
        let reply = reply(outcome, code)?;
        let answer = match (command, reply) {
            (Command::Status, Reply::Status(report)) => Answer::Status(report),
            (Command::Type, Reply::Type(text)) => Answer::Type(text),
            (Command::Errors, Reply::Errors(list)) => Answer::Errors(list),
            (Command::ReadConfig, Reply::Config(config)) => Answer::Config(config),
            (Command::StartStream, reply) => {
                let kind = self.options.stream;
                mode_accepted(kind.mode(), reply)?;
                self.streaming = Some(kind);
                self.reassembler = Reassembler::new(self.variant, self.units);
                self.numbering = Numbering::default();
                self.scan_clock = ScanClock::default();
                self.drop_scans();
                Answer::StreamStarted
            }
            (Command::StopStream, reply) => {
                mode_accepted(OperatingMode::OnRequest, reply)?;
                Answer::StreamStopped
            }
            (_, other) => return Err(unexpected(code, &other)),
        };
        Ok(Flow::Done(HostEvent::Answer(answer)))
    }

    /// The device answered at probe rate `rate` with `status`.
    pub(super) fn found(&mut self, rate: usize, status: &StatusReport) -> Flow {
        match status.baud().filter(|&r| r != self.probe_rates()[rate]) {
            Some(reported) => {
                self.set_line_rate(reported);
                Flow::Next(Step::ProbeReported { rate })
            }
            None => Flow::Next(self.setup_start()),
        }
    }

    pub(super) fn next_rate(&mut self, rate: usize) -> Result<Flow, HostError> {
        let rates = self.probe_rates();
        match rates.get(rate + 1) {
            Some(&next) => {
                self.set_line_rate(next);
                Ok(Flow::Next(Step::ProbeStop {
                    rate: rate + 1,
                    before: self.heard,
                }))
            }
            None => {
                let tried: Vec<String> = rates.iter().map(Baud::to_string).collect();
                Err(HostError::NoDevice {
                    tried: tried.join(", "),
                })
            }
        }
    }

    pub(super) fn setup_start(&self) -> Step {
        match self.options.session_baud.filter(|&b| b != self.baud) {
            Some(baud) => Step::AskBaud(baud),
            None => Step::SetupStatus,
        }
    }

    pub(super) fn wanted_config(&self, config: &Config) -> Config {
        let mut wanted = config.clone();
        if let Some(units) = self.options.units {
            wanted.set_units(units);
        }
        if let Some(on) = self.options.real_time_indices {
            wanted.set_real_time_indices(on);
        }
        wanted
    }

    /// The configuration in force is `config`: the set-up is done.
    pub(super) fn set_up(&mut self, config: Config) -> Result<Flow, HostError> {
        self.units = config
            .units()
            .ok_or_else(|| unsupported("undefined units"))?;
        self.measuring_mode = config
            .measuring_mode()
            .ok_or_else(|| unsupported("an unknown measuring mode"))?;
        self.config = config;
        self.reassembler = Reassembler::new(self.variant, self.units);
        Ok(Flow::Done(HostEvent::Ready))
    }
}
