//! The [`Recorder`]: one MCAP file per run; see the module documentation of `recording`.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;

use super::ros1::{self, FrameTransform, HapticSample};
use super::schemas::{self, MessageSchema};

/// When chunks are closed and written out.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderOptions {
    /// Close the open chunk when a message is this much later than the last flush [µs of log
    /// time] (0.5 s): at most this much of a run is lost to a crash.
    pub flush_interval_us: i64,
    /// ...or after this many messages since the last flush.
    pub flush_every_messages: u64,
    /// Compress chunks with zstd (Foxglove and the Python reader both read it).
    pub compress: bool,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        Self {
            flush_interval_us: 500_000,
            flush_every_messages: 5_000,
            compress: true,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("recording {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("recording {path}: {source}")]
    Mcap {
        path: PathBuf,
        source: mcap::McapError,
    },
    #[error("recording {path}: the name must end in .mcap")]
    BadName { path: PathBuf },
}

/// Writes one run's recording. Channels are created on first use of a topic.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    part_path: PathBuf,
    final_path: PathBuf,
    options: RecorderOptions,
    schema_ids: HashMap<&'static str, u16>,
    /// topic → (channel id, next sequence number).
    channels: HashMap<String, (u16, u32)>,
    last_flush_us: Option<i64>,
    since_flush: u64,
    written: u64,
    flushed: u64,
    scratch: Vec<u8>,
}

impl Recorder {
    /// Starts a recording that will be `path` (ending in `.mcap`) when finished; until then it is
    /// `path.part`.
    pub fn create(path: &Path, options: RecorderOptions) -> Result<Self, RecordingError> {
        if path.extension().and_then(|e| e.to_str()) != Some("mcap") {
            return Err(RecordingError::BadName {
                path: path.to_path_buf(),
            });
        }
        let part_path = PathBuf::from(format!("{}.part", path.display()));
        let io = |source| RecordingError::Io {
            path: part_path.clone(),
            source,
        };
        let file = File::create(&part_path).map_err(io)?;
        let compression = options.compress.then_some(mcap::Compression::Zstd);
        let writer = mcap::WriteOptions::new()
            .profile("ros1")
            .library(concat!("hapsuit-runtime ", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            // Chunks are closed by time and count (flush), not by size alone.
            .chunk_size(Some(4 << 20))
            .create(BufWriter::new(file))
            .map_err(|source| RecordingError::Mcap {
                path: part_path.clone(),
                source,
            })?;
        Ok(Self {
            writer,
            part_path,
            final_path: path.to_path_buf(),
            options,
            schema_ids: HashMap::new(),
            channels: HashMap::new(),
            last_flush_us: None,
            since_flush: 0,
            written: 0,
            flushed: 0,
            scratch: Vec::with_capacity(4096),
        })
    }

    /// The file being written (`NAME.mcap.part`).
    pub fn part_path(&self) -> &Path {
        &self.part_path
    }

    /// Messages written, and of them already flushed to the file (safe from a crash).
    pub fn counts(&self) -> (u64, u64) {
        (self.written, self.flushed)
    }

    fn mcap_err(&self, source: mcap::McapError) -> RecordingError {
        RecordingError::Mcap {
            path: self.part_path.clone(),
            source,
        }
    }

    fn channel(&mut self, topic: &str, schema: MessageSchema) -> Result<u16, RecordingError> {
        if let Some(&(id, _)) = self.channels.get(topic) {
            return Ok(id);
        }
        let schema_id = match self.schema_ids.get(schema.name) {
            Some(&id) => id,
            None => {
                let id = self
                    .writer
                    .add_schema(schema.name, "ros1msg", schema.definition.as_bytes())
                    .map_err(|e| self.mcap_err(e))?;
                self.schema_ids.insert(schema.name, id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(schema_id, topic, "ros1", &Default::default())
            .map_err(|e| self.mcap_err(e))?;
        self.channels.insert(topic.to_string(), (id, 0));
        Ok(id)
    }

    /// Writes the message serialised in `scratch` on `topic` at `t_us`.
    fn write_scratch(
        &mut self,
        topic: &str,
        schema: MessageSchema,
        t_us: i64,
    ) -> Result<(), RecordingError> {
        let data = std::mem::take(&mut self.scratch);
        let result = self.write_ros1(topic, schema, t_us, &data);
        self.scratch = data;
        result
    }

    /// Writes one ROS 1 message already serialised (by [`super::ros1`]) on `topic` at `t_us`,
    /// flushing when due. The channel is made on the topic's first message.
    pub fn write_ros1(
        &mut self,
        topic: &str,
        schema: MessageSchema,
        t_us: i64,
        data: &[u8],
    ) -> Result<(), RecordingError> {
        let channel_id = self.channel(topic, schema)?;
        let entry = self.channels.get_mut(topic).expect("channel just made");
        let sequence = entry.1;
        entry.1 = entry.1.wrapping_add(1);
        let time_ns = t_us.max(0) as u64 * 1000;
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.mcap_err(e))?;
        self.written += 1;
        self.since_flush += 1;
        let last = *self.last_flush_us.get_or_insert(t_us);
        if t_us - last >= self.options.flush_interval_us
            || self.since_flush >= self.options.flush_every_messages
        {
            self.flush_at(t_us)?;
        }
        Ok(())
    }

    fn flush_at(&mut self, t_us: i64) -> Result<(), RecordingError> {
        self.writer.flush().map_err(|e| self.mcap_err(e))?;
        self.last_flush_us = Some(t_us);
        self.since_flush = 0;
        self.flushed = self.written;
        Ok(())
    }

    /// Closes the open chunk and writes it to the file now.
    pub fn flush(&mut self) -> Result<(), RecordingError> {
        let t = self.last_flush_us.unwrap_or(0);
        self.flush_at(t)
    }

    /// The robot's URDF on `/robot_description` (`std_msgs/String`), where Foxglove's 3-D panel
    /// finds it.
    pub fn robot_description(&mut self, t_us: i64, urdf: &str) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::string_msg(&mut self.scratch, urdf);
        self.write_scratch("/robot_description", schemas::STRING, t_us)
    }

    /// A `sensor_msgs/JointState` (human arms, robot arms, pinch devices).
    pub fn joint_state(
        &mut self,
        topic: &str,
        t_us: i64,
        names: &[&str],
        position: &[f64],
        velocity: &[f64],
        effort: &[f64],
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::joint_state(&mut self.scratch, t_us, names, position, velocity, effort);
        self.write_scratch(topic, schemas::JOINT_STATE, t_us)
    }

    /// A `sensor_msgs/Imu` sample in the sensor's frame, with the filter's orientation if known.
    pub fn imu(
        &mut self,
        topic: &str,
        t_us: i64,
        frame_id: &str,
        q_earth_sensor_wxyz: Option<[f64; 4]>,
        gyr_rad_s: [f64; 3],
        acc_m_s2: [f64; 3],
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::imu(
            &mut self.scratch,
            t_us,
            frame_id,
            q_earth_sensor_wxyz,
            gyr_rad_s,
            acc_m_s2,
        );
        self.write_scratch(topic, schemas::IMU, t_us)
    }

    /// A `sensor_msgs/MagneticField` sample [µT in, tesla in the message].
    pub fn magnetic_field(
        &mut self,
        topic: &str,
        t_us: i64,
        frame_id: &str,
        mag_ut: [f64; 3],
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::magnetic_field(&mut self.scratch, t_us, frame_id, mag_ut);
        self.write_scratch(topic, schemas::MAGNETIC_FIELD, t_us)
    }

    /// A `tf2_msgs/TFMessage` on `/tf`: body segments and robot links at one instant.
    pub fn transforms(
        &mut self,
        t_us: i64,
        transforms: &[FrameTransform],
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::tf_message(&mut self.scratch, t_us, transforms);
        self.write_scratch("/tf", schemas::TF_MESSAGE, t_us)
    }

    /// A `hapsuit_msgs/HapticForce` on `topic`.
    pub fn haptic(
        &mut self,
        topic: &str,
        t_us: i64,
        sample: &HapticSample,
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::haptic_force(&mut self.scratch, t_us, sample);
        self.write_scratch(topic, schemas::HAPTIC_FORCE, t_us)
    }

    /// A `std_msgs/String` on `topic` (the run's parameters, operator events: JSON text).
    pub fn text(&mut self, topic: &str, t_us: i64, text: &str) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::string_msg(&mut self.scratch, text);
        self.write_scratch(topic, schemas::STRING, t_us)
    }

    /// A `geometry_msgs/PointStamped` on `topic` (a wrist position).
    pub fn point(&mut self, topic: &str, t_us: i64, frame_id: &str, p: [f64; 3]) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::point_stamped(&mut self.scratch, t_us, frame_id, p);
        self.write_scratch(topic, schemas::POINT_STAMPED, t_us)
    }

    /// A `hapsuit_msgs/Tick` on `topic`.
    pub fn tick(&mut self, topic: &str, t_us: i64, index: u64, hold: &str) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::tick(&mut self.scratch, t_us, index, hold);
        self.write_scratch(topic, schemas::TICK, t_us)
    }

    /// A datagram as received (`hapsuit_msgs/RawPacket`), for replay.
    pub fn raw_packet(
        &mut self,
        topic: &str,
        arrival_us: i64,
        source: &str,
        data: &[u8],
    ) -> Result<(), RecordingError> {
        self.scratch.clear();
        ros1::raw_packet(&mut self.scratch, arrival_us, source, data);
        self.write_scratch(topic, schemas::RAW_PACKET, arrival_us)
    }

    /// Writes the summary and footer and renames `NAME.mcap.part` to `NAME.mcap`.
    pub fn finish(mut self) -> Result<PathBuf, RecordingError> {
        self.writer.finish().map_err(|e| self.mcap_err(e))?;
        // finish() flushes the MCAP layer; the BufWriter and file are flushed when dropped, so
        // drop them before renaming.
        let Recorder {
            writer,
            part_path,
            final_path,
            ..
        } = self;
        let mut buffered = writer.into_inner();
        std::io::Write::flush(&mut buffered).map_err(|source| RecordingError::Io {
            path: part_path.clone(),
            source,
        })?;
        drop(buffered);
        std::fs::rename(&part_path, &final_path).map_err(|source| RecordingError::Io {
            path: final_path.clone(),
            source,
        })?;
        Ok(final_path)
    }
}
