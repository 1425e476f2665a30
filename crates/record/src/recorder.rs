//! The recorder: one MCAP file per run, written whole or not at all ([`crate::atomic`]).

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use foxglove::messages::{FrameTransforms, PointCloud, SceneUpdate};
use foxglove::{Channel, Context, McapCompression, McapWriteOptions, McapWriterHandle, RawChannel};
use nalgebra::Isometry3;
use serde::Serialize;
use tracksim_scene::{InitialPose, Scene};
use tracksim_sim::Simulation;

use crate::RecordError;
use crate::atomic::AtomicFile;
use crate::geometry;
use crate::messages::{
    self, GroundMsg, HullMsg, RESULT_SCHEMA_NAME, ResultMsg, Series, StationsMsg, TOPIC_RESULT,
    TOPIC_SCENE, TOPIC_TF, TrackMsg,
};
use crate::pad::PadMsg;

/// Metadata record with the scene file (`path`, `text`).
pub const METADATA_SCENE: &str = "scene";
/// Metadata record with the solver settings, as simulated.
pub const METADATA_SOLVER: &str = "solver";
/// Metadata record about the recording (`tracksim_version`, `status`, `end_time_s`, rates, counts).
pub const METADATA_TRACKSIM: &str = "tracksim";
/// Metadata record with the run's end: `status`, `reason`, `summary_json`.
pub const METADATA_RESULT: &str = "result";

/// The version of tracksim that wrote a recording.
pub const TRACKSIM_VERSION: &str = env!("CARGO_PKG_VERSION");

/// How a recording samples a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecorderOptions {
    /// Rate of 3D frames (`/tf`), Hz, independent of the physics step: a frame is written at the
    /// first `record` call and then whenever another `1/rate_hz` of simulated time has passed.
    pub rate_hz: f64,
    /// Rate of the plot series (`/stations`, `/hull`, `/ground`), Hz; `None`: every `record` call
    /// (every physics step), small enough not to decimate (sizes: docs/recording.md, *Measured*).
    pub series_rate_hz: Option<f64>,
    /// Rate of 3D frames of a run on its track, Hz (at most `rate_hz`): such a frame has every
    /// shoe's and connector's pose (371 bodies for the hybrid vehicle, 36 kB a frame), 85 % of a
    /// 10 m drive-over's bytes at 50 Hz; [`TRACKED_FRAME_RATE_HZ`] by default
    /// (docs/recording.md, *Rates*).
    pub tracked_rate_hz: f64,
    /// Rate of the plot series (`/stations`, `/hull`, `/ground`) of a run on its track, Hz (at
    /// most `series_rate_hz`): [`TRACKED_SERIES_RATE_HZ`] by default, every second step of the
    /// tracked scenes' 1/240 s. The instrumented pad (`/pad`) is written at every step whatever
    /// the rates.
    pub tracked_series_rate_hz: Option<f64>,
    /// Rate of the track series (`/track`), Hz: per side every pin's tension and every shoe's
    /// ground force, 6 kB a message; [`TRACK_SERIES_RATE_HZ`] by default.
    pub track_rate_hz: f64,
    /// zstd chunk size, bytes (MCAP's default: 768 KiB).
    pub chunk_size_bytes: u64,
    /// zstd level (1 = fastest … 19; 0 = zstd's default, 3). Default 1: about as small as 3 on
    /// these recordings, and cheaper. Compression runs on the recorder's writer thread (no zstd
    /// worker threads competing with the solver).
    pub zstd_level: u32,
}

/// Default rate of the 3D frames of a run on its track, Hz ([`RecorderOptions::tracked_rate_hz`]).
pub const TRACKED_FRAME_RATE_HZ: f64 = 5.0;
/// Default rate of the plot series of a run on its track, Hz
/// ([`RecorderOptions::tracked_series_rate_hz`]).
pub const TRACKED_SERIES_RATE_HZ: f64 = 120.0;
/// Default rate of the track series, Hz ([`RecorderOptions::track_rate_hz`]).
pub const TRACK_SERIES_RATE_HZ: f64 = 10.0;

impl Default for RecorderOptions {
    fn default() -> Self {
        RecorderOptions {
            rate_hz: 50.0,
            series_rate_hz: None,
            tracked_rate_hz: TRACKED_FRAME_RATE_HZ,
            tracked_series_rate_hz: Some(TRACKED_SERIES_RATE_HZ),
            track_rate_hz: TRACK_SERIES_RATE_HZ,
            chunk_size_bytes: 768 * 1024,
            zstd_level: 1,
        }
    }
}

impl RecorderOptions {
    /// The scene's `outputs.record_rate_hz` for 3D; with the track, 3D and the track series at
    /// most at their defaults ([`TRACKED_FRAME_RATE_HZ`], [`TRACK_SERIES_RATE_HZ`]); the series
    /// (and the instrumented pad) at every step.
    pub fn from_scene(scene: &Scene) -> RecorderOptions {
        let r = scene.outputs.record_rate_hz;
        RecorderOptions {
            rate_hz: r,
            tracked_rate_hz: r.min(TRACKED_FRAME_RATE_HZ),
            track_rate_hz: r.min(TRACK_SERIES_RATE_HZ),
            ..RecorderOptions::default()
        }
    }

    /// The rate of the plot series of a run, with or without its track (`None`: every step).
    pub fn series_rate(&self, track: bool) -> Option<f64> {
        match (self.series_rate_hz, self.tracked_series_rate_hz) {
            (Some(a), Some(b)) if track => Some(a.min(b)),
            (None, b) if track => b,
            (a, _) => a,
        }
    }

    /// The rate of the 3D frames of a run, with or without its track.
    pub fn frame_rate_hz(&self, track: bool) -> f64 {
        if track {
            self.rate_hz.min(self.tracked_rate_hz)
        } else {
            self.rate_hz
        }
    }
}

/// How a run ended, as written in the file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// The run finished.
    Complete,
    /// The run was stopped (Ctrl-C): the file holds what was simulated so far.
    Interrupted,
    /// The run stopped on an error (the message).
    Failed(String),
}

impl RunStatus {
    /// `complete`, `interrupted` or `failed`.
    pub fn as_str(&self) -> &'static str {
        match self {
            RunStatus::Complete => "complete",
            RunStatus::Interrupted => "interrupted",
            RunStatus::Failed(_) => "failed",
        }
    }

    fn reason(&self) -> String {
        match self {
            RunStatus::Complete => String::new(),
            RunStatus::Interrupted => {
                "interrupted by the user (Ctrl-C); the recording ends at the last step simulated"
                    .into()
            }
            RunStatus::Failed(m) => m.clone(),
        }
    }
}

/// A protobuf channel of a series type, with its descriptor ([`messages::protobuf_schema`]).
pub(crate) struct ProtoChannel<T: Series> {
    raw: Arc<RawChannel>,
    _t: PhantomData<fn(&T)>,
}

impl<T: Series> ProtoChannel<T> {
    pub(crate) fn new(ctx: &Arc<Context>, file: &Path) -> Result<ProtoChannel<T>, RecordError> {
        let raw = ctx
            .channel_builder(T::TOPIC)
            .message_encoding("protobuf")
            .schema(messages::protobuf_schema::<T>())
            .build_raw()
            .map_err(|source| RecordError::Mcap {
                file: file.to_path_buf(),
                source,
            })?;
        Ok(ProtoChannel {
            raw,
            _t: PhantomData,
        })
    }

    /// Encode `msg` into `buf` (a scratch buffer, reused) and log it at `ns`.
    pub(crate) fn log(&self, msg: &T, ns: u64, buf: &mut Vec<u8>) {
        buf.clear();
        // Encoding into a growable Vec cannot run out of room.
        foxglove::Encode::encode(msg, buf).expect("encoding into a Vec");
        self.raw
            .log_with_meta(buf, foxglove::PartialMetadata::with_log_time(ns));
    }
}

/// The `/result` channel: JSON, with [`ResultMsg::json_schema`].
struct ResultChannel {
    raw: Arc<RawChannel>,
}

impl ResultChannel {
    fn new(ctx: &Arc<Context>, file: &Path) -> Result<ResultChannel, RecordError> {
        let schema =
            serde_json::to_vec(&ResultMsg::json_schema()).map_err(|source| RecordError::Json {
                file: file.to_path_buf(),
                what: "a JSON schema",
                source,
            })?;
        let raw = ctx
            .channel_builder(TOPIC_RESULT)
            .message_encoding("json")
            .schema(foxglove::Schema::new(
                RESULT_SCHEMA_NAME,
                "jsonschema",
                schema,
            ))
            .build_raw()
            .map_err(|source| RecordError::Mcap {
                file: file.to_path_buf(),
                source,
            })?;
        Ok(ResultChannel { raw })
    }

    fn log(
        &self,
        msg: &ResultMsg,
        ns: u64,
        buf: &mut Vec<u8>,
        file: &Path,
    ) -> Result<(), RecordError> {
        buf.clear();
        serde_json::to_writer(&mut *buf, msg).map_err(|source| RecordError::Json {
            file: file.to_path_buf(),
            what: RESULT_SCHEMA_NAME,
            source,
        })?;
        self.raw
            .log_with_meta(buf, foxglove::PartialMetadata::with_log_time(ns));
        Ok(())
    }
}

/// A periodic sampler on simulated time, in ns (drift-free: targets are multiples of the period
/// from the first sample; a sample within 1 µs before a target counts as on it).
#[derive(Clone, Copy, Debug)]
struct Sampler {
    period_ns: Option<u64>,
    next_ns: Option<u64>,
}

impl Sampler {
    const SLACK_NS: u64 = 1_000;

    fn new(rate_hz: Option<f64>) -> Sampler {
        Sampler {
            period_ns: rate_hz.map(|r| (1e9 / r).round().max(1.0) as u64),
            next_ns: None,
        }
    }

    fn due(&mut self, ns: u64) -> bool {
        let Some(period) = self.period_ns else {
            return true;
        };
        match self.next_ns {
            None => {
                self.next_ns = Some(ns + period);
                true
            }
            Some(next) if ns + Self::SLACK_NS >= next => {
                let mut n = next;
                while n <= ns + Self::SLACK_NS {
                    n += period;
                }
                self.next_ns = Some(n);
                true
            }
            Some(_) => false,
        }
    }
}

/// What the stepping thread hands to the writer thread: plain data, so that encoding (JSON,
/// protobuf) and zstd compression run beside the solver, not in its way.
enum Packet {
    /// The first record: the bodies' geometry and frame tree.
    Start {
        ns: u64,
        scene: Box<SceneUpdate>,
        names: Vec<String>,
        parents: Vec<Option<usize>>,
        track: bool,
        /// The statics' load per station ([`Recorder::set_statics_loads`]).
        statics_loads_n: Option<Vec<f64>>,
    },
    /// The plot series at one time.
    Series {
        ns: u64,
        /// The stations, hull and ground, when due at the series rate.
        main: Option<Box<(StationsMsg, HullMsg, GroundMsg)>>,
        /// The instrumented pad, at every step.
        pad: Option<Box<PadMsg>>,
    },
    /// The track series at one time.
    Track { ns: u64, msg: Box<TrackMsg> },
    /// The soil's sinkage map and per-shoe series at one time.
    Soil(Box<crate::soil::SoilSample>),
    /// The bodies' world poses at one time, in the order of `names`.
    Frame { ns: u64, poses: Vec<Isometry3<f64>> },
    /// The end: the result message and the closing metadata.
    Finish {
        ns: u64,
        result: Box<ResultMsg>,
        summary_json: String,
        info: BTreeMap<String, String>,
    },
}

/// Packets handed over at once: one wake-up of the writer per batch, not per step, which would
/// cost the stepping thread more than the encoding (docs/recording.md, "The writer thread").
const BATCH_PACKETS: usize = 64;
/// Batches in flight at most; the stepping thread waits when the writer is this far behind.
const QUEUE_BATCHES: usize = 32;

/// The writing half of a recording, owned by the writer thread.
struct Sink {
    file: PathBuf,
    // Field order matters on drop: the writer before the context.
    writer: Option<McapWriterHandle<BufWriter<AtomicFile>>>,
    scene_channel: Channel<SceneUpdate>,
    tf_channel: Channel<FrameTransforms>,
    /// One point cloud per body ([`crate::points`]), made at the start.
    bodies: Vec<Channel<PointCloud>>,
    stations: ProtoChannel<StationsMsg>,
    hull: ProtoChannel<HullMsg>,
    ground: ProtoChannel<GroundMsg>,
    track: Option<ProtoChannel<TrackMsg>>,
    soil: Option<crate::soil::SoilChannels>,
    /// The instrumented pad's series ([`crate::pad`]), when the scene has one.
    pad: Option<ProtoChannel<PadMsg>>,
    result: ResultChannel,
    context: Arc<Context>,
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    /// The statics' load per station, written into every `/stations` message.
    statics_loads_n: Option<Vec<f64>>,
    buf: Vec<u8>,
}

impl Sink {
    /// Write packets until `Finish` (then close the file and rename it into place) or until the
    /// recorder is dropped (then delete it). On an error the file is deleted and the error
    /// returned.
    fn run(mut self, batches: Receiver<Vec<Packet>>) -> Result<(), RecordError> {
        let mut done = false;
        let written = (|| {
            'batches: for batch in batches.iter() {
                for packet in batch {
                    if self.write(packet)? {
                        done = true;
                        break 'batches;
                    }
                }
            }
            Ok(())
        })();
        if written.is_err() || !done {
            self.discard();
        }
        written
    }

    /// Write one packet; true once the file is closed.
    fn write(&mut self, packet: Packet) -> Result<bool, RecordError> {
        let file = &self.file;
        match packet {
            Packet::Start {
                ns,
                scene,
                names,
                parents,
                track,
                statics_loads_n,
            } => {
                self.statics_loads_n = statics_loads_n;
                if track {
                    self.track = Some(ProtoChannel::new(&self.context, file)?);
                }
                self.scene_channel.log_with_time(&*scene, ns);
                for (id, cloud) in crate::points::body_point_clouds(&scene) {
                    let channel = self
                        .context
                        .channel_builder(crate::points::topic(&id))
                        .build::<PointCloud>();
                    channel.log_with_time(&cloud, ns);
                    self.bodies.push(channel);
                }
                self.names = names;
                self.parents = parents;
            }
            Packet::Series { ns, main, pad } => {
                let buf = &mut self.buf;
                if let Some(m) = main {
                    let (mut stations, hull, ground) = *m;
                    // Filled in here, off the stepping thread.
                    if let Some(loads) = &self.statics_loads_n {
                        stations.set_statics_loads(loads);
                    }
                    self.stations.log(&stations, ns, buf);
                    self.hull.log(&hull, ns, buf);
                    self.ground.log(&ground, ns, buf);
                }
                if let (Some(channel), Some(msg)) = (&self.pad, pad) {
                    channel.log(&msg, ns, buf);
                }
            }
            Packet::Track { ns, msg } => {
                if let Some(channel) = &self.track {
                    channel.log(&msg, ns, &mut self.buf);
                }
            }
            Packet::Soil(sample) => {
                if let Some(channels) = &self.soil {
                    channels.log(&sample, &mut self.buf);
                }
            }
            Packet::Frame { ns, poses } => {
                let msg = geometry::frame_transforms(&poses, &self.parents, &self.names, ns);
                self.tf_channel.log_with_time(&msg, ns);
            }
            Packet::Finish {
                ns,
                result,
                summary_json,
                info,
            } => {
                self.result.log(&result, ns, &mut self.buf, file)?;
                self.close(&result.status, &result.reason, summary_json, info)?;
                return Ok(true);
            }
        }
        Ok(false)
    }

    fn close(
        &mut self,
        status: &str,
        reason: &str,
        summary_json: String,
        info: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let file = &self.file;
        let mcap_err = |source| RecordError::Mcap {
            file: file.clone(),
            source,
        };
        let writer = self.writer.take().expect("writer open until closed");
        writer
            .write_metadata(METADATA_TRACKSIM, info)
            .map_err(mcap_err)?;
        writer
            .write_metadata(
                METADATA_RESULT,
                BTreeMap::from([
                    ("status".to_string(), status.to_string()),
                    ("reason".to_string(), reason.to_string()),
                    ("summary_json".to_string(), summary_json),
                ]),
            )
            .map_err(mcap_err)?;
        let buffered = writer.close().map_err(mcap_err)?;
        let f = buffered.into_inner().map_err(|e| RecordError::Io {
            file: file.clone(),
            what: "flushing the recording",
            source: e.into_error(),
        })?;
        f.persist()?;
        Ok(())
    }

    /// Close the MCAP writer and drop its temporary file, which deletes it.
    fn discard(&mut self) {
        if let Some(w) = self.writer.take() {
            let _ = w.close();
        }
    }
}

/// Records one simulation to one MCAP file.
///
/// The calling thread only samples the simulation (poses, sensor values); a writer thread of
/// the recorder encodes, compresses and writes. Packets queue in order (handed over in batches of
/// 64), so log times in the file are the order of the `record` calls.
///
/// ```no_run
/// use tracksim_record::{Recorder, RecorderOptions};
/// let mut scene = tracksim_scene::load("scenes/paper-7wheel-torsion.toml")?;
/// scene.track = None;
/// let mut sim = tracksim_sim::Simulation::new(&scene, &Default::default())?;
/// let mut rec = Recorder::create("run.mcap", &scene, RecorderOptions::from_scene(&scene))?;
/// rec.record(&sim)?; // the start
/// for _ in 0..1200 {
///     sim.step()?;
///     rec.record(&sim)?;
/// }
/// let path = rec.finish(&serde_json::json!({"steps": sim.steps()}))?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Recorder {
    final_path: PathBuf,
    temp_path: PathBuf,
    options: RecorderOptions,
    packets: Option<SyncSender<Vec<Packet>>>,
    /// Packets not yet handed over (up to [`BATCH_PACKETS`]).
    pending: Vec<Packet>,
    writer_thread: Option<JoinHandle<Result<(), RecordError>>>,
    frames: Sampler,
    series: Sampler,
    track_samples: Sampler,
    soil: Option<crate::soil::SoilSampler>,
    started: bool,
    /// Whether the run has its track (known at the first record).
    has_track: bool,
    last_ns: Option<u64>,
    last_frame_ns: Option<u64>,
    last_track_ns: Option<u64>,
    last_series_ns: Option<u64>,
    last_pad_ns: Option<u64>,
    frame_count: u64,
    series_count: u64,
    run_info: BTreeMap<String, String>,
    scene_name: String,
    scene_file: String,
    /// Handed to the writer thread at the start ([`Recorder::set_statics_loads`]).
    statics_loads_n: Option<Vec<f64>>,
}

fn to_ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

impl Recorder {
    /// Start a recording of a run of `scene` that will end up at `path` (overwritten when the
    /// recording is finished). Until then it is written to a hidden temporary file beside `path`
    /// ([`crate::atomic`]), which is removed if the recorder is dropped without being finished.
    ///
    /// Writes the `scene` (file path and text) and `solver` metadata records now.
    pub fn create(
        path: impl AsRef<Path>,
        scene: &Scene,
        options: RecorderOptions,
    ) -> Result<Recorder, RecordError> {
        let final_path = path.as_ref().to_path_buf();
        let invalid = |message: String| RecordError::Invalid {
            file: final_path.clone(),
            message,
        };
        if !(options.rate_hz.is_finite() && options.rate_hz > 0.0) {
            return Err(invalid(format!(
                "the 3D record rate must be a positive number of Hz, not {}",
                options.rate_hz
            )));
        }
        if !(options.tracked_rate_hz.is_finite() && options.tracked_rate_hz > 0.0) {
            return Err(invalid(format!(
                "the tracked 3D record rate must be a positive number of Hz, not {}",
                options.tracked_rate_hz
            )));
        }
        if !(options.track_rate_hz.is_finite() && options.track_rate_hz > 0.0) {
            return Err(invalid(format!(
                "the track record rate must be a positive number of Hz, not {}",
                options.track_rate_hz
            )));
        }
        if let Some(r) = options.series_rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(invalid(format!(
                "the series record rate must be a positive number of Hz, not {r}"
            )));
        }
        if final_path.file_name().is_none() {
            return Err(invalid("the recording path names no file".into()));
        }
        let file = AtomicFile::create(&final_path)?;
        let temp_path = file.temp_path().to_path_buf();
        let sink = open_sink(&temp_path, file, scene, &options)?;
        let (packets, queue) = sync_channel(QUEUE_BATCHES);
        let writer_thread = std::thread::Builder::new()
            .name("tracksim-record".into())
            .spawn(move || sink.run(queue))
            .map_err(|source| RecordError::Io {
                file: temp_path.clone(),
                what: "starting the recording's writer thread",
                source,
            })?;
        Ok(Recorder {
            final_path,
            options,
            packets: Some(packets),
            pending: Vec::with_capacity(BATCH_PACKETS),
            writer_thread: Some(writer_thread),
            frames: Sampler::new(Some(options.rate_hz)),
            series: Sampler::new(options.series_rate_hz),
            track_samples: Sampler::new(Some(options.track_rate_hz)),
            soil: crate::soil::SoilSampler::new(scene),
            started: false,
            has_track: false,
            last_ns: None,
            last_frame_ns: None,
            last_track_ns: None,
            last_series_ns: None,
            last_pad_ns: None,
            frame_count: 0,
            series_count: 0,
            run_info: BTreeMap::new(),
            scene_name: scene.name.clone(),
            scene_file: scene.source.path.clone(),
            statics_loads_n: None,
            temp_path,
        })
    }

    /// The analytic statics' wheel load per station, N, in the scene's order (left from the
    /// front, then right), written as `statics_load_n` into every station of every `/stations`
    /// message, so that a plot shows each wheel load beside its statics. The caller solves them
    /// (this crate does not depend on the statics); without this call the field is absent.
    /// Only before the first [`Recorder::record`]: later, an error.
    pub fn set_statics_loads(&mut self, loads_n: Vec<f64>) -> Result<(), RecordError> {
        if self.started {
            return Err(RecordError::Invalid {
                file: self.temp_path.clone(),
                message: "the statics loads are set before the first record".into(),
            });
        }
        self.statics_loads_n = Some(loads_n);
        Ok(())
    }

    /// The final path of the recording.
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// The temporary file being written.
    pub fn temp_path(&self) -> &Path {
        &self.temp_path
    }

    /// The options in force.
    pub fn options(&self) -> RecorderOptions {
        self.options
    }

    /// Sample `sim` now; call it after every physics step (and once before the first, for the
    /// start). The first call writes the bodies' geometry (`/scene`). The series are written
    /// at every call (or at `series_rate_hz`), the 3D poses (`/tf`) at `rate_hz`. The log time
    /// is `sim.time_s()` in ns; it must not go back.
    pub fn record(&mut self, sim: &Simulation) -> Result<(), RecordError> {
        let ns = self.advance(sim)?;
        let main = self.series.due(ns);
        self.write_series(sim, ns, main)?;
        if self.track_samples.due(ns) {
            self.write_track(sim, ns)?;
        }
        if self.frames.due(ns) {
            self.write_frame(sim, ns)?;
        }
        self.write_soil(sim, ns, false)?;
        Ok(())
    }

    fn write_soil(&mut self, sim: &Simulation, ns: u64, force: bool) -> Result<(), RecordError> {
        let sample = match self.soil.as_mut() {
            Some(sampler) => sampler.sample(sim, ns, force),
            None => None,
        };
        match sample {
            Some(sample) => self.send(Packet::Soil(Box::new(sample))),
            None => Ok(()),
        }
    }

    /// Write a 3D frame and the series now, whatever the rates (for the last state of a run,
    /// before `finish`). Does nothing when this time was already written.
    pub fn record_now(&mut self, sim: &Simulation) -> Result<(), RecordError> {
        let ns = self.advance(sim)?;
        let main = self.last_series_ns != Some(ns);
        self.write_series(sim, ns, main)?;
        if self.last_track_ns != Some(ns) {
            self.write_track(sim, ns)?;
        }
        if self.last_frame_ns != Some(ns) {
            self.write_frame(sim, ns)?;
        }
        self.write_soil(sim, ns, true)?;
        Ok(())
    }

    /// Queue a packet for the writer thread, handing the batch over when it is full. If the writer
    /// stopped on an error, that error.
    fn send(&mut self, packet: Packet) -> Result<(), RecordError> {
        self.pending.push(packet);
        if self.pending.len() >= BATCH_PACKETS {
            self.flush()?;
        }
        Ok(())
    }

    /// Hand the pending packets to the writer thread.
    fn flush(&mut self) -> Result<(), RecordError> {
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH_PACKETS));
        let sent = match &self.packets {
            Some(tx) => tx.send(batch).is_ok(),
            None => false,
        };
        if sent {
            return Ok(());
        }
        self.packets = None;
        Err(self
            .join_writer()
            .err()
            .unwrap_or_else(|| RecordError::Invalid {
                file: self.temp_path.clone(),
                message: "the recording's writer thread has stopped".into(),
            }))
    }

    /// Wait for the writer thread to end and take its result.
    fn join_writer(&mut self) -> Result<(), RecordError> {
        match self.writer_thread.take() {
            Some(handle) => handle.join().unwrap_or_else(|_| {
                Err(RecordError::Invalid {
                    file: self.temp_path.clone(),
                    message: "the recording's writer thread panicked".into(),
                })
            }),
            None => Ok(()),
        }
    }

    fn advance(&mut self, sim: &Simulation) -> Result<u64, RecordError> {
        let ns = to_ns(sim.time_s());
        if let Some(last) = self.last_ns
            && ns < last
        {
            return Err(RecordError::TimeWentBack {
                file: self.temp_path.clone(),
                last_s: last as f64 * 1e-9,
                now_s: sim.time_s(),
            });
        }
        if !self.started {
            self.start(sim, ns)?;
        }
        self.last_ns = Some(ns);
        Ok(ns)
    }

    fn start(&mut self, sim: &Simulation, ns: u64) -> Result<(), RecordError> {
        let bodies: Vec<_> = sim.bodies().map(|b| (b.name.to_string(), b.kind)).collect();
        let names: Vec<String> = bodies.iter().map(|(n, _)| n.clone()).collect();
        let parents = bodies
            .iter()
            .map(|(n, k)| {
                let p = geometry::parent_frame(n, *k, &names);
                names.iter().position(|m| *m == p)
            })
            .collect();
        self.started = true;
        // A run on its track has hundreds of bodies: its 3D frames at their own rate (this is
        // before the first frame is due, so the sampler starts afresh).
        self.frames = Sampler::new(Some(self.options.frame_rate_hz(sim.has_track())));
        self.series = Sampler::new(self.options.series_rate(sim.has_track()));
        self.has_track = sim.has_track();
        let statics_loads_n = self.statics_loads_n.take();
        self.send(Packet::Start {
            ns,
            scene: Box::new(geometry::scene_update(sim, ns)),
            names,
            parents,
            track: sim.has_track(),
            statics_loads_n,
        })?;
        let info = &mut self.run_info;
        info.insert("start_time_s".into(), sim.time_s().to_string());
        info.insert("dt_s".into(), sim.dt_s().to_string());
        info.insert("threads".into(), sim.threads().to_string());
        info.insert("bodies".into(), sim.body_count().to_string());
        info.insert("joints".into(), sim.joint_count().to_string());
        info.insert(
            "initial_pose".into(),
            match sim.initial_pose() {
                InitialPose::Drop => "drop",
                InitialPose::Statics => "statics",
            }
            .into(),
        );
        info.insert("aids_enabled".into(), sim.aids().enabled.to_string());
        Ok(())
    }

    /// The series at `ns`: the stations, hull and ground when `main`, the pad (at every step)
    /// unless it was written at this time already.
    fn write_series(&mut self, sim: &Simulation, ns: u64, main: bool) -> Result<(), RecordError> {
        let pad = if self.last_pad_ns == Some(ns) {
            None
        } else {
            PadMsg::from_sim(sim).map(Box::new)
        };
        if !main && pad.is_none() {
            return Ok(());
        }
        if pad.is_some() {
            self.last_pad_ns = Some(ns);
        }
        let main = main.then(|| {
            Box::new((
                StationsMsg::from_sim(sim),
                HullMsg::from_sim(sim),
                GroundMsg::from_sim(sim),
            ))
        });
        if main.is_some() {
            self.series_count += 1;
            self.last_series_ns = Some(ns);
        }
        self.send(Packet::Series { ns, main, pad })
    }

    fn write_track(&mut self, sim: &Simulation, ns: u64) -> Result<(), RecordError> {
        if let Some(msg) = TrackMsg::from_sim(sim) {
            self.send(Packet::Track {
                ns,
                msg: Box::new(msg),
            })?;
            self.last_track_ns = Some(ns);
        }
        Ok(())
    }

    fn write_frame(&mut self, sim: &Simulation, ns: u64) -> Result<(), RecordError> {
        let poses = sim.bodies().map(|b| b.pose).collect();
        self.send(Packet::Frame { ns, poses })?;
        self.last_frame_ns = Some(ns);
        self.frame_count += 1;
        Ok(())
    }

    /// Finish a complete run: write `summary` (a `SettleReport`, the `settle --json` object, …)
    /// as the `/result` message and the `result` metadata, close the file and rename it to its
    /// final path, which is returned.
    pub fn finish(self, summary: &impl Serialize) -> Result<PathBuf, RecordError> {
        self.finish_with(RunStatus::Complete, summary)
    }

    /// Finish a run stopped by the user (Ctrl-C): the same as [`Recorder::finish`], but the file
    /// says `interrupted` (in `/result` and in the `tracksim` and `result` metadata). `summary`
    /// may be `&serde_json::Value::Null` (recorded as `{}`).
    pub fn finish_interrupted(self, summary: &impl Serialize) -> Result<PathBuf, RecordError> {
        self.finish_with(RunStatus::Interrupted, summary)
    }

    /// Finish with any status.
    pub fn finish_with(
        mut self,
        status: RunStatus,
        summary: &impl Serialize,
    ) -> Result<PathBuf, RecordError> {
        let file = self.temp_path.clone();
        let json_err = |source| RecordError::Json {
            file: file.clone(),
            what: "the run summary",
            source,
        };
        // The schema says object (viewers need one type): none is `{}`, anything else wrapped.
        let summary = match serde_json::to_value(summary).map_err(json_err)? {
            v @ serde_json::Value::Object(_) => v,
            serde_json::Value::Null => serde_json::json!({}),
            other => serde_json::json!({ "value": other }),
        };
        let summary_json = serde_json::to_string(&summary).map_err(json_err)?;
        let ns = self.last_ns.unwrap_or(0);
        let end_time_s = ns as f64 * 1e-9;
        let mut info = std::mem::take(&mut self.run_info);
        for (k, v) in [
            ("tracksim_version", TRACKSIM_VERSION.to_string()),
            ("scene", self.scene_name.clone()),
            ("scene_file", self.scene_file.clone()),
            ("status", status.as_str().to_string()),
            ("end_time_s", end_time_s.to_string()),
            ("record_rate_hz", self.options.rate_hz.to_string()),
            (
                "frame_rate_hz",
                self.options.frame_rate_hz(self.has_track).to_string(),
            ),
            ("track_rate_hz", self.options.track_rate_hz.to_string()),
            (
                "series_rate_hz",
                self.options
                    .series_rate(self.has_track)
                    .map_or("every step".to_string(), |r| r.to_string()),
            ),
            ("frames", self.frame_count.to_string()),
            ("series_samples", self.series_count.to_string()),
        ] {
            info.insert(k.to_string(), v);
        }
        let result = ResultMsg {
            time_s: end_time_s,
            status: status.as_str().into(),
            reason: status.reason(),
            summary,
        };
        self.send(Packet::Finish {
            ns,
            result: Box::new(result),
            summary_json,
            info,
        })?;
        self.flush()?;
        self.packets = None;
        self.join_writer()?;
        Ok(self.final_path.clone())
    }

    /// Give up the recording: close and delete the temporary file (dropping the recorder does
    /// the same).
    pub fn abandon(self) {}
}

impl Drop for Recorder {
    /// An unfinished recorder's writer sees the queue close without `Finish` and deletes the
    /// temporary file; wait for it, so the file is gone when the recorder is.
    fn drop(&mut self) {
        self.packets = None;
        let _ = self.join_writer();
    }
}

/// The MCAP writer with the `scene` and `solver` metadata written, and every channel but the
/// track's (made at the first record, when it is known whether the vehicle has its track).
fn open_sink(
    temp_path: &Path,
    file: AtomicFile,
    scene: &Scene,
    options: &RecorderOptions,
) -> Result<Sink, RecordError> {
    let context = Context::new();
    let write_options = McapWriteOptions::new()
        .compression(Some(McapCompression::Zstd))
        .chunk_size(Some(options.chunk_size_bytes))
        .compression_level(options.zstd_level)
        .compression_threads(0)
        .profile("");
    let mcap_err = |source| RecordError::Mcap {
        file: temp_path.to_path_buf(),
        source,
    };
    let writer = context
        .mcap_writer_with_options(write_options)
        .create(BufWriter::with_capacity(1 << 20, file))
        .map_err(mcap_err)?;
    let scene_channel = context.channel_builder(TOPIC_SCENE).build::<SceneUpdate>();
    let tf_channel = context.channel_builder(TOPIC_TF).build::<FrameTransforms>();
    let stations = ProtoChannel::new(&context, temp_path)?;
    let hull = ProtoChannel::new(&context, temp_path)?;
    let ground = ProtoChannel::new(&context, temp_path)?;
    let result = ResultChannel::new(&context, temp_path)?;
    let soil = crate::soil::SoilChannels::new(&context, scene, temp_path)?;
    let pad = if crate::pad::has_pad(scene) {
        Some(ProtoChannel::new(&context, temp_path)?)
    } else {
        None
    };

    let s = &scene.solver;
    let mut solver = BTreeMap::new();
    for (k, v) in [
        ("dt_s", s.dt_s.to_string()),
        ("substeps", s.substeps.to_string()),
        (
            "internal_pgs_iterations",
            s.internal_pgs_iterations.to_string(),
        ),
        ("warmstart_joints", s.warmstart_joints.to_string()),
        (
            "contact_natural_frequency_hz",
            s.contact_natural_frequency_hz.to_string(),
        ),
        ("contact_damping_ratio", s.contact_damping_ratio.to_string()),
        ("scene_threads", s.threads.to_string()),
        (
            "gravity_mps2",
            tracksim_suspension::STANDARD_GRAVITY_MPS2.to_string(),
        ),
        ("engine", "rapier3d-f64 0.36".to_string()),
    ] {
        solver.insert(k.to_string(), v);
    }
    writer
        .write_metadata(
            METADATA_SCENE,
            BTreeMap::from([
                ("name".to_string(), scene.name.clone()),
                ("path".to_string(), scene.source.path.clone()),
                ("text".to_string(), scene.source.text.clone()),
            ]),
        )
        .map_err(mcap_err)?;
    writer
        .write_metadata(METADATA_SOLVER, solver)
        .map_err(mcap_err)?;
    Ok(Sink {
        file: temp_path.to_path_buf(),
        writer: Some(writer),
        scene_channel,
        tf_channel,
        bodies: Vec::new(),
        stations,
        hull,
        ground,
        track: None,
        soil,
        pad,
        result,
        context,
        names: Vec::new(),
        parents: Vec::new(),
        statics_loads_n: None,
        buf: Vec::with_capacity(4096),
    })
}
