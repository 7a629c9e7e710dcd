//! Reading a recording back: every message up to the end, or up to the damage a crash left.

use std::path::Path;

use mcap::read::Options;

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedMessage {
    pub topic: String,
    pub schema_name: String,
    /// Log time [µs, pipeline clock].
    pub t_us: i64,
    pub data: Vec<u8>,
}

/// A recording's messages in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub messages: Vec<RecordedMessage>,
    /// Whether the file was finished (it ends with MCAP's footer); a crashed or killed run's
    /// recording is not, and holds what its last flush wrote.
    pub complete: bool,
    /// Why reading stopped before the end of the file (a crash's half-written chunk), if it did.
    pub damage: Option<String>,
}

/// Reads every message of an MCAP file, finished or cut short. Errors only if the file cannot be
/// read at all or is not MCAP.
pub fn read_recording(path: &Path) -> Result<Recording, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(format!("{}: not an MCAP file (it does not begin with MCAP's magic bytes)", path.display()));
    }
    let stream = mcap::MessageStream::new_with_options(&bytes, Options::IgnoreEndMagic.into())
        .map_err(|e| format!("{}: not an MCAP file: {e}", path.display()))?;
    let mut messages = Vec::new();
    let mut damage = None;
    for item in stream {
        match item {
            Ok(m) => messages.push(RecordedMessage {
                topic: m.channel.topic.clone(),
                schema_name: m
                    .channel
                    .schema
                    .as_ref()
                    .map_or(String::new(), |s| s.name.clone()),
                t_us: (m.log_time / 1000) as i64,
                data: m.data.into_owned(),
            }),
            Err(e) => {
                damage = Some(e.to_string());
                break;
            }
        }
    }
    let complete = mcap::read::footer(&bytes).is_ok();
    Ok(Recording {
        messages,
        complete,
        damage,
    })
}
