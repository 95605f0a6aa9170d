//! TensorBoard event files, written without TensorFlow: what SB3's `tensorboard_log` gives.
//!
//! An event file is a sequence of TFRecords (`u64` length, its masked CRC-32C, the bytes, their
//! masked CRC-32C), each an `Event` protocol buffer: the first holds `file_version =
//! "brain.Event:2"`, every other one a scalar (`wall_time`, `step`, a `Summary` with one
//! `Value { tag, simple_value }`). The few protobuf fields are encoded here by hand; the format
//! is checked by reading our files back with TensorBoard's own reader (the Python package's
//! tests) and the checksum against the published CRC-32C check value.
//!
//! The file's length is recorded in each checkpoint, and a resumed run cuts the file back to
//! it, so that a resumed run's events are those of an uninterrupted run (their wall times
//! aside, which are timing).

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as TFRecord uses.
pub fn crc32c(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0x82F6_3B78 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            table[i] = c;
            i += 1;
        }
        table
    };
    let mut crc = !0u32;
    for &b in bytes {
        crc = TABLE[((crc ^ b as u32) & 0xff) as usize] ^ (crc >> 8);
    }
    !crc
}

/// TFRecord's masked checksum: a CRC of data that holds CRCs is weak, so it is rotated and
/// offset.
fn masked(crc: u32) -> u32 {
    crc.rotate_right(15).wrapping_add(0xa282_ead8)
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A length-delimited field.
fn bytes_field(out: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    varint(out, u64::from(field << 3 | 2));
    varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

/// An `Event` with its wall time and step, before its payload field.
fn event_head(out: &mut Vec<u8>, wall_time: f64, step: u64) {
    out.push(1 << 3 | 1); // wall_time: double
    out.extend_from_slice(&wall_time.to_le_bytes());
    out.push(2 << 3); // step: int64
    varint(out, step);
}

/// Writes one event file.
pub struct EventWriter {
    file: BufWriter<File>,
    path: PathBuf,
    bytes: u64,
    event: Vec<u8>,
    value: Vec<u8>,
    summary: Vec<u8>,
}

impl EventWriter {
    /// A new file at `path` (its folder made), holding the version record.
    pub fn create(path: &Path, wall_time: f64) -> std::io::Result<EventWriter> {
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir)?;
        }
        let file = File::create(path)?;
        let mut writer = EventWriter::over(file, path, 0);
        let mut event = Vec::new();
        event_head(&mut event, wall_time, 0);
        bytes_field(&mut event, 3, b"brain.Event:2");
        writer.record(&event)?;
        Ok(writer)
    }

    /// The file at `path` cut back to its first `bytes` bytes (what a checkpoint recorded),
    /// appended to from there.
    pub fn reopen(path: &Path, bytes: u64) -> std::io::Result<EventWriter> {
        let file = OpenOptions::new().write(true).open(path)?;
        file.set_len(bytes)?;
        let file = OpenOptions::new().append(true).open(path)?;
        Ok(EventWriter::over(file, path, bytes))
    }

    fn over(file: File, path: &Path, bytes: u64) -> EventWriter {
        EventWriter {
            file: BufWriter::new(file),
            path: path.to_path_buf(),
            bytes,
            event: Vec::new(),
            value: Vec::new(),
            summary: Vec::new(),
        }
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes written so far (buffered ones included).
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// One scalar: `tag` at `step`.
    pub fn scalar(
        &mut self,
        tag: &str,
        step: u64,
        value: f32,
        wall_time: f64,
    ) -> std::io::Result<()> {
        self.value.clear();
        bytes_field(&mut self.value, 1, tag.as_bytes());
        self.value.push(2 << 3 | 5); // simple_value: float
        self.value.extend_from_slice(&value.to_le_bytes());
        self.summary.clear();
        bytes_field(&mut self.summary, 1, &self.value);
        let mut event = std::mem::take(&mut self.event);
        event.clear();
        event_head(&mut event, wall_time, step);
        bytes_field(&mut event, 5, &self.summary);
        let written = self.record(&event);
        self.event = event;
        written
    }

    fn record(&mut self, data: &[u8]) -> std::io::Result<()> {
        let len = (data.len() as u64).to_le_bytes();
        self.file.write_all(&len)?;
        self.file.write_all(&masked(crc32c(&len)).to_le_bytes())?;
        self.file.write_all(data)?;
        self.file.write_all(&masked(crc32c(data)).to_le_bytes())?;
        self.bytes += 8 + 4 + data.len() as u64 + 4;
        Ok(())
    }

    /// Writes what is buffered.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_gives_the_published_check_value() {
        // The check value of CRC-32C (RFC 3720, B.4): "123456789".
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c(b""), 0);
    }

    #[test]
    fn records_frame_their_events_and_a_reopened_file_continues_where_it_was_cut() {
        let dir = std::env::temp_dir().join(format!("srdqn-tb-{}", std::process::id()));
        let path = dir.join("events.out.tfevents.test");
        let mut w = EventWriter::create(&path, 1.5).unwrap();
        w.scalar("a/b", 7, 0.25, 2.0).unwrap();
        let cut = w.bytes();
        w.scalar("a/b", 8, 0.5, 3.0).unwrap();
        w.flush().unwrap();
        let bytes = fs::read(&path).unwrap();
        assert_eq!(bytes.len() as u64, w.bytes());
        // Walk the records: lengths and both checksums hold.
        let mut at = 0;
        let mut records = Vec::new();
        while at < bytes.len() {
            let len = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
            let len_crc = u32::from_le_bytes(bytes[at + 8..at + 12].try_into().unwrap());
            assert_eq!(len_crc, masked(crc32c(&bytes[at..at + 8])));
            let data = &bytes[at + 12..at + 12 + len];
            let data_crc =
                u32::from_le_bytes(bytes[at + 12 + len..at + 16 + len].try_into().unwrap());
            assert_eq!(data_crc, masked(crc32c(data)));
            records.push(data.to_vec());
            at += 16 + len;
        }
        assert_eq!(records.len(), 3);
        assert!(records[0].ends_with(b"brain.Event:2"));
        let tag_at = |r: &[u8]| r.windows(3).position(|w| w == b"a/b");
        assert!(tag_at(&records[1]).is_some() && records[1].ends_with(&0.25f32.to_le_bytes()));
        drop(w);
        let mut again = EventWriter::reopen(&path, cut).unwrap();
        again.scalar("a/b", 8, 0.5, 3.0).unwrap();
        again.flush().unwrap();
        assert_eq!(
            fs::read(&path).unwrap(),
            bytes,
            "the same bytes as uninterrupted"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
