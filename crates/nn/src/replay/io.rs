//! Byte serialisation of a [`ReplayBuffer`], for checkpoints: a header of sizes and cursors,
//! then the rings as little-endian arrays. A buffer without state slots or tags is written as
//! it always was (`SRDQNRB1`); one with slots (`SRDQNRB2`) adds the slot count and the current
//! state before the header and the transitions' states after the rings; one with tags
//! (`SRDQNRB3`, slots or not) writes as `SRDQNRB2` does and then the tags. Decoding checks
//! every size and cursor, so bad bytes give an error, never a panic or a buffer that breaks
//! later.

use std::io::{Read, Write};

use super::{ReplayBuffer, ReplayError};

const MAGIC: &[u8; 8] = b"SRDQNRB1";
const MAGIC_SLOTS: &[u8; 8] = b"SRDQNRB2";
const MAGIC_TAGS: &[u8; 8] = b"SRDQNRB3";

fn bad(why: impl Into<String>) -> ReplayError {
    ReplayError::InvalidSize(format!("replay checkpoint: {}", why.into()))
}

impl ReplayBuffer {
    /// Writes the whole buffer (contents and cursors) to `w`.
    pub fn write_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let magic = if self.has_tags() {
            MAGIC_TAGS
        } else if self.slots > 0 {
            MAGIC_SLOTS
        } else {
            MAGIC
        };
        w.write_all(magic)?;
        if self.slots > 0 || self.has_tags() {
            w.write_all(&(self.slots as u64).to_le_bytes())?;
            w.write_all(&[self.current_state])?;
        }
        let current = self.current.map_or(u64::MAX, |c| c as u64);
        for v in [
            self.obs_len as u64,
            self.n_frames as u64,
            self.capacity as u64,
            self.write as u64,
            self.filled as u64,
            current,
            self.next_seq,
            self.lo,
        ] {
            w.write_all(&v.to_le_bytes())?;
        }
        w.write_all(&self.frames)?;
        let mut scratch = Vec::with_capacity(self.capacity * 4);
        scratch.extend(self.tr_frame.iter().flat_map(|v| v.to_le_bytes()));
        w.write_all(&scratch)?;
        scratch.clear();
        scratch.extend(self.tr_reward.iter().flat_map(|v| v.to_le_bytes()));
        w.write_all(&scratch)?;
        scratch.clear();
        scratch.extend(self.tr_action.iter().flat_map(|v| v.to_le_bytes()));
        w.write_all(&scratch)?;
        scratch.clear();
        scratch.extend(self.tr_terminated.iter().map(|&t| t as u8));
        w.write_all(&scratch)?;
        scratch.clear();
        scratch.extend(self.tr_state.iter().flatten());
        w.write_all(&scratch)?;
        w.write_all(&self.tr_tag)
    }

    /// Reads a buffer written by [`ReplayBuffer::write_to`].
    pub fn read_from(r: &mut dyn Read) -> Result<ReplayBuffer, ReplayError> {
        let mut read = |n: usize| -> Result<Vec<u8>, ReplayError> {
            let mut buf = vec![0u8; n];
            r.read_exact(&mut buf)
                .map_err(|e| bad(format!("truncated ({e})")))?;
            Ok(buf)
        };
        let magic = read(8)?;
        let tagged = magic.as_slice() == MAGIC_TAGS;
        let (slots, current_state) = if magic.as_slice() == MAGIC {
            (0, super::NO_STATE)
        } else if magic.as_slice() == MAGIC_SLOTS || tagged {
            let slots = u64::from_le_bytes(read(8)?.try_into().expect("8 bytes"));
            let state = read(1)?[0];
            if (slots == 0 && !tagged) || slots >= super::NO_STATE as u64 {
                return Err(bad(format!("{slots} state slots")));
            }
            (slots as usize, state)
        } else {
            return Err(bad("not a replay buffer (bad magic)"));
        };
        let mut header = [0u64; 8];
        for h in &mut header {
            *h = u64::from_le_bytes(read(8)?.try_into().expect("8 bytes"));
        }
        let [
            obs_len,
            n_frames,
            capacity,
            write,
            filled,
            current,
            next_seq,
            lo,
        ] = header;
        let size = |v: u64, what: &str| -> Result<usize, ReplayError> {
            usize::try_from(v).map_err(|_| bad(format!("{what} {v} too large")))
        };
        let (obs_len, n_frames, capacity) = (
            size(obs_len, "obs_len")?,
            size(n_frames, "n_frames")?,
            size(capacity, "capacity")?,
        );
        // Refuse absurd sizes before allocating (1 TiB of frames).
        if obs_len.checked_mul(n_frames).is_none_or(|b| b > 1 << 40) || capacity > 1 << 36 {
            return Err(bad("sizes out of range"));
        }
        let mut buffer = ReplayBuffer::with_state_slots(obs_len, slots, capacity, n_frames)?;
        let in_range = |s: u8| s == super::NO_STATE || (s as usize) < slots;
        if !in_range(current_state) {
            return Err(bad("current state out of range"));
        }
        let write = size(write, "write cursor")?;
        let filled = size(filled, "filled")?;
        if write >= n_frames
            || filled > n_frames
            || lo > next_seq
            || next_seq - lo > capacity as u64
        {
            return Err(bad("cursors out of range"));
        }
        let current = if current == u64::MAX {
            None
        } else {
            Some(size(current, "current frame")?).filter(|&c| c < n_frames)
        };
        if current.is_none() && header[5] != u64::MAX {
            return Err(bad("current frame out of range"));
        }
        buffer.frames = read((obs_len - slots) * n_frames)?;
        let frames: Vec<u32> = read(capacity * 4)?
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect();
        if frames.iter().any(|&f| f as usize >= n_frames) {
            return Err(bad("transition frame out of range"));
        }
        buffer.tr_frame = frames;
        buffer.tr_reward = read(capacity * 4)?
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect();
        buffer.tr_action = read(capacity * 2)?
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes(c.try_into().expect("2 bytes")))
            .collect();
        buffer.tr_terminated = read(capacity)?.into_iter().map(|b| b != 0).collect();
        if slots > 0 {
            buffer.tr_state = read(capacity * 2)?
                .chunks_exact(2)
                .map(|c| [c[0], c[1]])
                .collect();
            if buffer.tr_state.iter().flatten().any(|&s| !in_range(s)) {
                return Err(bad("transition state out of range"));
            }
            buffer.current_state = current_state;
        }
        if tagged {
            buffer.tr_tag = read(capacity)?;
        }
        buffer.write = write;
        buffer.filled = filled;
        buffer.current = current;
        buffer.next_seq = next_seq;
        buffer.lo = lo;
        Ok(buffer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filled() -> ReplayBuffer {
        let mut b = ReplayBuffer::new(3, 8).unwrap();
        for e in 0..4u8 {
            b.start_episode(&[e, 0, 0]).unwrap();
            for t in 0..3u8 {
                b.push(
                    t as usize,
                    t as f32,
                    &[e, t + 1, 9],
                    t == 2 && e % 2 == 0,
                    false,
                )
                .unwrap();
            }
        }
        b
    }

    #[test]
    fn round_trip_keeps_everything() {
        let b = filled();
        let mut bytes = Vec::new();
        b.write_to(&mut bytes).unwrap();
        let c = ReplayBuffer::read_from(&mut bytes.as_slice()).unwrap();
        assert_eq!(c.len(), b.len());
        for seq in 0..b.total_pushed() {
            assert_eq!(c.get(seq), b.get(seq), "transition {seq}");
        }
        let mut again = Vec::new();
        c.write_to(&mut again).unwrap();
        assert_eq!(again, bytes);
    }

    #[test]
    fn tags_round_trip_and_follow_their_transitions() {
        let mut b = ReplayBuffer::new(3, 5).unwrap();
        b.enable_tags();
        b.start_episode(&[0, 0, 0]).unwrap();
        for t in 0..7u8 {
            b.push(0, 0.0, &[t, 1, 2], false, false).unwrap();
            b.tag_last(t * 3 + 1);
        }
        // 7 pushed into 5: the two oldest are gone, every tag stays with its transition.
        for seq in 2..7u64 {
            assert_eq!(b.get(seq).unwrap().tag, Some(seq as u8 * 3 + 1));
        }
        let mut bytes = Vec::new();
        b.write_to(&mut bytes).unwrap();
        assert_eq!(&bytes[..8], b"SRDQNRB3");
        let c = ReplayBuffer::read_from(&mut bytes.as_slice()).unwrap();
        assert!(c.has_tags());
        for seq in 0..b.total_pushed() {
            assert_eq!(c.get(seq), b.get(seq), "transition {seq}");
        }
        assert!(ReplayBuffer::read_from(&mut &bytes[..bytes.len() - 1]).is_err());
    }

    #[test]
    fn bad_bytes_are_errors() {
        let mut bytes = Vec::new();
        filled().write_to(&mut bytes).unwrap();
        for cut in [0, 7, 8, 40, 72, bytes.len() - 1] {
            assert!(
                ReplayBuffer::read_from(&mut &bytes[..cut]).is_err(),
                "cut at {cut}"
            );
        }
        let mut wrong = bytes.clone();
        wrong[8 + 3 * 8] = 200; // write cursor beyond the frames
        assert!(ReplayBuffer::read_from(&mut wrong.as_slice()).is_err());
        let mut magic = bytes;
        magic[0] = b'X';
        assert!(ReplayBuffer::read_from(&mut magic.as_slice()).is_err());
    }
}
