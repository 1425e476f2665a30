//! Reading a tracksim recording back with the `mcap` crate.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use tracksim_record::messages::{
    GroundMsg, HullMsg, ResultMsg, Series, StationsMsg, TOPIC_GROUND, TOPIC_HULL, TOPIC_RESULT,
    TOPIC_STATIONS,
};

use crate::ReportError;

/// The series and metadata of a recording.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The file read.
    pub path: PathBuf,
    /// Metadata records by name (`scene`, `solver`, `tracksim`, `result`).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// `/stations`, in time order.
    pub stations: Vec<StationsMsg>,
    /// `/hull`, in time order.
    pub hull: Vec<HullMsg>,
    /// `/ground`, in time order.
    pub ground: Vec<GroundMsg>,
    /// `/pad` (the instrumented pad), in time order; empty without one.
    pub pad: Vec<tracksim_record::pad::PadMsg>,
    /// `/result`, when the run was finished.
    pub result: Option<ResultMsg>,
    /// Messages per topic (all topics, the 3D ones too).
    pub message_counts: BTreeMap<String, usize>,
}

impl Recording {
    /// Read the file whole (recordings are a few MB).
    pub fn read(path: impl AsRef<Path>) -> Result<Recording, ReportError> {
        let path = path.as_ref().to_path_buf();
        let bytes = std::fs::read(&path).map_err(|source| ReportError::Io {
            file: path.clone(),
            what: "reading the recording",
            source,
        })?;
        let mcap_err = |source| ReportError::Mcap {
            file: path.clone(),
            source,
        };
        let summary = mcap::Summary::read(&bytes)
            .map_err(mcap_err)?
            .ok_or_else(|| ReportError::Content {
                file: path.clone(),
                message: "the file has no summary section (an unfinished recording?)".into(),
            })?;
        let mut rec = Recording {
            path: path.clone(),
            ..Recording::default()
        };
        for index in &summary.metadata_indexes {
            let m = mcap::read::metadata(&bytes, index).map_err(mcap_err)?;
            rec.metadata.insert(m.name, m.metadata);
        }
        for msg in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
            let msg = msg.map_err(mcap_err)?;
            let topic = msg.channel.topic.as_str();
            *rec.message_counts.entry(topic.to_string()).or_default() += 1;
            match topic {
                TOPIC_STATIONS => rec.stations.push(decode(&path, &msg)?),
                TOPIC_HULL => rec.hull.push(decode(&path, &msg)?),
                TOPIC_GROUND => rec.ground.push(decode(&path, &msg)?),
                tracksim_record::pad::TOPIC_PAD => rec.pad.push(decode(&path, &msg)?),
                TOPIC_RESULT => {
                    rec.result = Some(serde_json::from_slice(&msg.data).map_err(|e| {
                        ReportError::Content {
                            file: path.clone(),
                            message: format!("a {topic} message does not decode: {e}"),
                        }
                    })?)
                }
                _ => {}
            }
        }
        if !rec.metadata.contains_key("scene") {
            return Err(ReportError::Content {
                file: path,
                message: "no `scene` metadata record: not a tracksim recording".into(),
            });
        }
        Ok(rec)
    }

    /// A metadata value.
    pub fn meta(&self, record: &str, key: &str) -> Option<&str> {
        self.metadata.get(record)?.get(key).map(String::as_str)
    }

    /// `complete`, `interrupted`, `failed`, or `unknown`.
    pub fn status(&self) -> &str {
        self.meta("tracksim", "status").unwrap_or("unknown")
    }

    /// The scene, loaded again from the text kept in the recording.
    pub fn scene(&self) -> Result<tracksim_scene::Scene, ReportError> {
        let text = self
            .meta("scene", "text")
            .ok_or_else(|| ReportError::Content {
                file: self.path.clone(),
                message: "the `scene` metadata record has no `text`".into(),
            })?;
        let name = self.meta("scene", "path").unwrap_or("recorded-scene.toml");
        let base = Path::new(name).parent().filter(|p| p.is_dir());
        tracksim_scene::load_str(name, text, base).map_err(|source| ReportError::Scene {
            file: self.path.clone(),
            source,
        })
    }
}

/// A series message, decoded with the `prost` mirror of its type; the channel must carry the
/// type's protobuf schema (a recording of an older tracksim, with JSON series, is refused by
/// name).
fn decode<T: Series>(path: &Path, msg: &mcap::Message) -> Result<T, ReportError> {
    let content = |message: String| ReportError::Content {
        file: path.to_path_buf(),
        message,
    };
    let topic = &msg.channel.topic;
    let schema = msg
        .channel
        .schema
        .as_ref()
        .map(|s| (s.name.as_str(), s.encoding.as_str()));
    if schema != Some((T::SCHEMA_NAME, "protobuf")) || msg.channel.message_encoding != "protobuf" {
        return Err(content(format!(
            "{topic} is not a protobuf {} channel (schema {schema:?}, encoding {}): a recording \
             of an older tracksim?",
            T::SCHEMA_NAME,
            msg.channel.message_encoding
        )));
    }
    T::decode(msg.data.as_ref())
        .map_err(|e| content(format!("a {topic} message does not decode: {e}")))
}
