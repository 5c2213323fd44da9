//! The live view: a run served to Foxglove over its WebSocket protocol
//! while it runs, on the channels a recording holds.
//!
//! A [`LiveView`] starts the `foxglove` crate's WebSocket server on
//! 127.0.0.1 and advertises the Foxglove channels of a recording — `/scan`,
//! `/tf`, `/points`, `/map` and `/world`, with the schemas and metadata of
//! [`Topic::spec`] — built by the same message builders as the recorder's
//! and due on the same schedule. Each [`LiveView::scan`] first waits until
//! the scan's end is due on the wall clock (real time × speed, or not at
//! all with speed 0), then publishes; a message is encoded only when a
//! client has subscribed to its channel. The messages' log times are the
//! scans' own clock, as in a recording.
//!
//! Foxglove connects with "Open connection → Foxglove WebSocket" and the
//! URL of [`LiveView::url`].

use std::sync::Arc;
use std::time::{Duration, Instant};

use foxglove::{Context, Encode, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};
use map::Grid;
use scan::Mount;
use world::World;

use crate::channels::Topic;
use crate::convert::{
    SceneObstacle, frame_transforms, laser_scan, nanos, point_cloud, scene_update,
};
use crate::grid::MapSnapshot;
use crate::recorder::Frame;
use crate::schedule::{SceneDue, Schedule};

/// The host the live view listens on: this machine only.
pub const LIVE_HOST: &str = "127.0.0.1";

/// The topics a live view serves: the Foxglove ones of a recording.
pub const LIVE_TOPICS: [Topic; 5] = [
    Topic::Scan,
    Topic::Tf,
    Topic::Points,
    Topic::Map,
    Topic::World,
];

/// How a live view serves a run.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveOptions {
    /// The port on 127.0.0.1 (Foxglove's default 8765; 0 picks a free one).
    pub port: u16,
    /// Seconds of the run per wall-clock second: 1 is real time, 2 twice as
    /// fast; 0 (or anything not positive and finite) as fast as the run goes.
    pub speed: f64,
    /// Seconds between two `/map` frames (as a recording's, 0.25 s).
    pub map_period_s: f64,
    /// Seconds between two full `/world` scenes (as a recording's, 1 s).
    pub scene_period_s: f64,
    /// The server's name, shown by Foxglove.
    pub name: String,
}

impl Default for LiveOptions {
    fn default() -> LiveOptions {
        let record = crate::RecordOptions::default();
        LiveOptions {
            port: 8765,
            speed: 1.0,
            map_period_s: record.map_period_s,
            scene_period_s: record.scene_period_s,
            name: "cowcatcher".into(),
        }
    }
}

/// Why a live view could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The server would not start (the port is taken, say).
    #[error("cannot serve the live view on {LIVE_HOST}:{port}: {source}")]
    Start {
        /// The port asked for.
        port: u16,
        /// Why.
        #[source]
        source: foxglove::FoxgloveError,
    },
    /// A channel could not be created.
    #[error("cannot create the live channel {topic}: {source}")]
    Channel {
        /// The topic.
        topic: &'static str,
        /// Why.
        #[source]
        source: foxglove::FoxgloveError,
    },
}

/// A run served live to Foxglove (see the module documentation).
pub struct LiveView {
    server: Option<WebSocketServerHandle>,
    /// The channels' context: dropping it closes them.
    _context: Arc<Context>,
    channels: Vec<(Topic, Arc<RawChannel>)>,
    mount: Mount,
    schedule: Schedule,
    pace: Pace,
    buf: Vec<u8>,
    published: u64,
}

impl LiveView {
    /// Starts the server on 127.0.0.1 and advertises the channels, for a
    /// scanner on `mount`.
    pub fn start(mount: Mount, options: &LiveOptions) -> Result<LiveView, LiveError> {
        let context = Context::new();
        let channels = LIVE_TOPICS
            .into_iter()
            .map(|topic| Ok((topic, channel(&context, topic)?)))
            .collect::<Result<Vec<_>, LiveError>>()?;
        let server = context
            .websocket_server()
            .name(options.name.clone())
            .bind(LIVE_HOST, options.port)
            .start_blocking()
            .map_err(|source| LiveError::Start {
                port: options.port,
                source,
            })?;
        Ok(LiveView {
            server: Some(server),
            _context: context,
            channels,
            mount,
            schedule: Schedule::new(options.map_period_s, options.scene_period_s),
            pace: Pace::new(options.speed),
            buf: Vec::with_capacity(64 * 1024),
            published: 0,
        })
    }

    /// The port the server listens on.
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, WebSocketServerHandle::port)
    }

    /// The URL to open in Foxglove, `ws://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("ws://{LIVE_HOST}:{}", self.port())
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.server
            .as_ref()
            .map_or(0, WebSocketServerHandle::client_count)
    }

    /// True when some client has subscribed to some channel.
    pub fn has_subscribers(&self) -> bool {
        self.channels.iter().any(|(_, c)| c.has_sinks())
    }

    /// Messages published so far (to at least one subscriber).
    pub fn published(&self) -> u64 {
        self.published
    }

    /// Waits until a client subscribes to a channel, or `give_up()` says
    /// to stop waiting (checked every `poll`). True if one did.
    pub fn wait_for_subscriber(&self, poll: Duration, give_up: impl Fn() -> bool) -> bool {
        while !self.has_subscribers() {
            if give_up() {
                return false;
            }
            std::thread::sleep(poll);
        }
        true
    }

    /// Waits while any client is connected, or until `give_up()` says to
    /// stop (checked every `poll`).
    pub fn wait_while_connected(&self, poll: Duration, give_up: impl Fn() -> bool) {
        while self.clients() > 0 && !give_up() {
            std::thread::sleep(poll);
        }
    }

    /// Waits until the scan's end is due on the wall clock, then publishes
    /// it (`/tf`, `/scan`, `/points`) and, when due, the world's obstacles
    /// (`/world`) and the map (`/map`).
    pub fn scan(&mut self, frame: &Frame<'_>) {
        let scan = frame.scan;
        let end_s = scan.motion.end.t_s.max(scan.t_s);
        self.pace.wait_for(end_s);
        if let Some(world) = frame.world {
            self.world(world, scan.t_s);
        }
        let (t, mount) = (scan.t_s, self.mount);
        self.publish(Topic::Tf, t, || frame_transforms(scan, &mount));
        self.publish(Topic::Scan, t, || laser_scan(scan));
        self.publish(Topic::Points, t, || point_cloud(scan, &mount));
        if let Some(grid) = frame.grid
            && self.schedule.map_due(end_s)
        {
            self.map(grid, end_s);
        }
    }

    /// Publishes the world's obstacles when due (as a recording holds them).
    pub fn world(&mut self, world: &World, t_s: f64) {
        if let Some(due) = self.schedule.scene_due(t_s) {
            let obstacles = SceneObstacle::all(world, due == SceneDue::Moving);
            if !obstacles.is_empty() {
                self.publish(Topic::World, t_s, || scene_update(&obstacles, t_s));
            }
        }
    }

    /// Publishes the map now, whatever the map period (e.g. the final map).
    pub fn map(&mut self, grid: &Grid, t_s: f64) {
        self.publish(Topic::Map, t_s, || {
            MapSnapshot::of(grid, t_s).into_message()
        });
    }

    /// Encodes and logs a message built by `build`, if anyone listens to `topic`.
    fn publish<M: Encode>(&mut self, topic: Topic, t_s: f64, build: impl FnOnce() -> M) {
        let Some((_, channel)) = self.channels.iter().find(|(t, _)| *t == topic) else {
            return;
        };
        if !channel.has_sinks() {
            return;
        }
        self.buf.clear();
        if build().encode(&mut self.buf).is_ok() {
            channel.log_with_meta(&self.buf, PartialMetadata::with_log_time(nanos(t_s)));
            self.published += 1;
        }
    }

    /// Stops the server (clients are disconnected).
    pub fn stop(mut self) {
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
    }
}

/// A live channel as [`Topic::spec`] describes it.
fn channel(context: &Arc<Context>, topic: Topic) -> Result<Arc<RawChannel>, LiveError> {
    let spec = topic.spec();
    context
        .channel_builder(spec.topic)
        .message_encoding(spec.message_encoding)
        .schema(Schema::new(
            spec.schema_name,
            spec.schema_encoding,
            spec.schema_data,
        ))
        .metadata(spec.metadata)
        .build_raw()
        .map_err(|source| LiveError::Channel {
            topic: spec.topic,
            source,
        })
}

/// Holds a run to the wall clock: run time `t` is due `(t − t₀) / speed`
/// after the first call.
#[derive(Clone, Debug)]
pub struct Pace {
    speed: f64,
    start: Option<(Instant, f64)>,
}

impl Pace {
    /// A pace of `speed` run seconds per wall-clock second (0: no waiting).
    pub fn new(speed: f64) -> Pace {
        Pace { speed, start: None }
    }

    /// The wall-clock time run time `t_s` is due, once the first call set
    /// the origin; `None` when nothing is waited for.
    pub fn due(&mut self, t_s: f64) -> Option<Instant> {
        let paced = self.speed.is_finite() && self.speed > 0.0;
        if !(paced && t_s.is_finite()) {
            return None;
        }
        let (wall0, t0) = *self.start.get_or_insert((Instant::now(), t_s));
        let ahead_s = ((t_s - t0) / self.speed).max(0.0);
        Duration::try_from_secs_f64(ahead_s)
            .ok()
            .and_then(|d| wall0.checked_add(d))
    }

    /// Sleeps until run time `t_s` is due (a run behind the clock does not wait).
    pub fn wait_for(&mut self, t_s: f64) {
        if let Some(due) = self.due(t_s) {
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twice_real_time_is_due_half_the_run_time_later() {
        let mut pace = Pace::new(2.0);
        let origin = pace.due(10.0).unwrap();
        let later = pace.due(13.0).unwrap();
        assert_eq!(later - origin, Duration::from_millis(1500));
        // Run time before the origin is due at once.
        assert_eq!(pace.due(9.0).unwrap(), origin);
    }

    #[test]
    fn speed_zero_never_waits() {
        let mut pace = Pace::new(0.0);
        assert_eq!(pace.due(0.0), None);
        assert_eq!(pace.due(100.0), None);
        assert_eq!(Pace::new(f64::NAN).due(1.0), None);
        assert_eq!(Pace::new(1.0).due(f64::INFINITY), None);
    }
}
