//! Requests on the line: sending, waiting for the ACK and the reply,
//! retrying after a NAK or silence, and taking telegrams off the decoder.

use std::time::Duration;

use crate::decoder::Event;
use crate::frame::Telegram;
use crate::reply::{Reply, ReplyError, Response};
use crate::request::{Baud, Request};

use super::setup::{Flow, Step};
use super::{Heard, Host, HostError, HostEvent, RECENT_ERRORS, Transmit, secs};

/// What the current step waits for.
#[derive(Clone, Debug, Default)]
pub(super) enum Wait {
    #[default]
    Nothing,
    Exchange(Exchange),
    Until(Duration),
}

/// A request in flight.
#[derive(Clone, Debug)]
pub(super) struct Exchange {
    pub(super) request: Request,
    pub(super) bytes: Vec<u8>,
    /// Probes are sent once, with this window; other requests are retried.
    pub(super) probe_window: Option<Duration>,
    pub(super) sends: u32,
    pub(super) naks: u32,
    pub(super) sent_at: Duration,
    pub(super) at_send: Heard,
    pub(super) nak_wait_until: Option<Duration>,
}

/// What became of a request: its reply, or nothing (a probe that was NAKed
/// or heard nothing).
pub(super) type Outcome = Result<Option<Reply>, HostError>;

impl Host {
    pub(super) fn set_line_rate(&mut self, baud: Baud) {
        self.transmits.push_back(Transmit::SetBaud(baud));
        self.baud = baud;
        self.decoder.reset();
        self.collect_events();
        // Whatever came at the old rate is no answer at the new one.
        self.inbox.clear();
        self.last_input = None;
    }

    /// Takes what the decoder found, then acts on the telegrams and a NAK.
    pub(super) fn drain_decoder(&mut self) {
        let naks = self.heard.naks;
        self.collect_events();
        if self.decoder.pending_len() == 0 {
            self.last_input = None;
        }
        while let Some(telegram) = self.inbox.pop_front() {
            self.dispatch(&telegram);
        }
        if self.heard.naks > naks {
            self.nakked();
        }
    }

    /// Counts ACKs and NAKs, keeps errors, and puts telegrams in the inbox.
    pub(super) fn collect_events(&mut self) {
        while let Some(event) = self.decoder.next_event() {
            match event {
                Event::Telegram(telegram) => {
                    self.heard.telegrams += 1;
                    if self.report_telegrams {
                        // A telegram that decoded frames again byte for byte.
                        if let Ok(bytes) = telegram.to_bytes() {
                            let at = self.now;
                            self.events.push_back(HostEvent::Telegram { at, bytes });
                        }
                    }
                    self.inbox.push_back(telegram);
                }
                Event::Ack => self.heard.acks += 1,
                Event::Nak => self.heard.naks += 1,
                Event::Error(error) => {
                    if self.recent_errors.len() == RECENT_ERRORS {
                        self.recent_errors.pop_front();
                    }
                    self.recent_errors.push_back(error);
                }
            }
        }
    }

    /// A telegram: the reply awaited, or a scan of the stream.
    pub(super) fn dispatch(&mut self, telegram: &Telegram) {
        if let Wait::Exchange(exchange) = &self.wait {
            let command = exchange.request.code();
            if telegram.code() == exchange.request.reply_code() {
                let outcome = Response::parse(&telegram.payload)
                    .map(|r| Some(r.reply))
                    .map_err(|source| HostError::BadReply { command, source });
                self.finish_exchange(outcome);
            } else if telegram.code() == 0x92 {
                let outcome = match exchange.probe_window {
                    Some(_) => Ok(Some(Reply::NotAllowed)),
                    None => Err(HostError::NotAllowed { command }),
                };
                self.finish_exchange(outcome);
            }
        } else if self.step.is_none()
            && self
                .streaming
                .is_some_and(|kind| kind.mode().stream_reply_code() == Some(telegram.code()))
        {
            self.take_values(telegram);
        }
    }

    pub(super) fn exchange_deadline(&self, exchange: &Exchange) -> Duration {
        if let Some(t) = exchange.nak_wait_until {
            return t;
        }
        let patience = self.patience(exchange);
        let heard = self.heard.acks > exchange.at_send.acks
            || self.heard.telegrams > exchange.at_send.telegrams;
        let wait = if heard {
            patience
        } else {
            patience.min(secs(self.options.timing.ack_timeout_s))
        };
        exchange.sent_at + wait
    }

    /// When the current step's wait ends: the settling, the NAK wait, the
    /// ACK timeout or the patience for the reply.
    pub(super) fn step_deadline(&self) -> Option<Duration> {
        match &self.wait {
            Wait::Nothing => None,
            Wait::Until(t) => Some(*t),
            Wait::Exchange(exchange) => Some(self.exchange_deadline(exchange)),
        }
    }

    pub(super) fn patience(&self, exchange: &Exchange) -> Duration {
        let timing = &self.options.timing;
        match (exchange.probe_window, &exchange.request) {
            (Some(window), _) => window,
            (None, Request::OperatingMode(_)) => secs(timing.mode_timeout_s),
            (None, _) => secs(timing.reply_timeout_s),
        }
    }

    pub(super) fn tries(&self) -> u32 {
        self.options.timing.tries.max(1)
    }

    /// A NAK came for the request in flight.
    pub(super) fn nakked(&mut self) {
        let tries = self.tries();
        let nak_wait = secs(self.options.timing.nak_wait_s);
        let now = self.now;
        let Wait::Exchange(exchange) = &mut self.wait else {
            return;
        };
        if exchange.nak_wait_until.is_some() || self.heard.naks <= exchange.at_send.naks {
            return;
        }
        if exchange.probe_window.is_some() {
            return self.finish_exchange(Ok(None));
        }
        exchange.naks += 1;
        if exchange.sends < tries {
            exchange.nak_wait_until = Some(now + nak_wait);
        } else {
            self.give_up();
        }
    }

    /// Neither an ACK nor a telegram in time, or no reply in time.
    pub(super) fn no_answer(&mut self) {
        let Wait::Exchange(exchange) = &self.wait else {
            return;
        };
        if exchange.probe_window.is_some() {
            self.finish_exchange(Ok(None));
        } else if exchange.sends < self.tries() {
            self.send_again();
        } else {
            self.give_up();
        }
    }

    pub(super) fn give_up(&mut self) {
        let tries = self.tries();
        let Wait::Exchange(exchange) = &self.wait else {
            return;
        };
        let command = exchange.request.code();
        let error = if exchange.naks == tries {
            HostError::Nak {
                command,
                tries: exchange.naks,
            }
        } else {
            HostError::Timeout {
                waiting_for: format!("reply to command {command:#04x}"),
                after_s: self.patience(exchange).as_secs_f64(),
                baud: self.baud,
            }
        };
        self.finish_exchange(Err(error));
    }

    pub(super) fn send_again(&mut self) {
        let (now, heard) = (self.now, self.heard);
        let Wait::Exchange(exchange) = &mut self.wait else {
            return;
        };
        exchange.sends += 1;
        exchange.sent_at = now;
        exchange.at_send = heard;
        exchange.nak_wait_until = None;
        self.transmits
            .push_back(Transmit::Write(exchange.bytes.clone()));
        self.stats.retries += 1;
    }

    pub(super) fn begin(&mut self, step: Step) {
        self.scan_deadline = None;
        let (request, probe_window) = match self.request_of(&step) {
            Some(request) => request,
            None => {
                self.wait = Wait::Until(self.now + secs(self.options.timing.baud_settle_s));
                self.step = Some(step);
                return;
            }
        };
        let command = request.code();
        let bytes = match request.telegram(self.options.address).to_bytes() {
            Ok(bytes) => bytes,
            Err(e) => {
                let source = ReplyError::from(e);
                return self.fail(HostError::BadReply { command, source });
            }
        };
        self.transmits.push_back(Transmit::Write(bytes.clone()));
        self.step = Some(step);
        self.wait = Wait::Exchange(Exchange {
            request,
            bytes,
            probe_window,
            sends: 1,
            naks: 0,
            sent_at: self.now,
            at_send: self.heard,
            nak_wait_until: None,
        });
    }

    pub(super) fn finish_exchange(&mut self, outcome: Outcome) {
        self.wait = Wait::Nothing;
        let Some(step) = self.step.take() else {
            return;
        };
        match self.after(step, outcome) {
            Ok(Flow::Next(step)) => self.begin(step),
            Ok(Flow::Done(event)) => {
                self.events.push_back(event);
                self.idle();
            }
            Err(error) => self.fail(error),
        }
    }

    pub(super) fn fail(&mut self, error: HostError) {
        self.step = None;
        self.wait = Wait::Nothing;
        self.events.push_back(HostEvent::Failed(error));
        self.idle();
    }

    /// A step has ended: the next command, or back to the stream.
    pub(super) fn idle(&mut self) {
        if !self.queued.is_empty() {
            return self.start_queued();
        }
        if self.streaming.is_some() {
            self.scan_deadline = Some(self.now + secs(self.scan_patience_s()));
        }
    }
}
