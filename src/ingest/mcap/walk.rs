//! The messages of an MCAP file, read record by record so that damage costs only the
//! records it hits.
//!
//! The file's top-level records are walked here (an opcode byte, a little-endian `u64`
//! length, the body: MCAP specification, "Records"), and each chunk is decoded on its own
//! ([`chunk_records`]), its `uncompressed_crc` checked over the decompressed bytes when it is
//! non-zero (zstd, lz4 and uncompressed chunks alike). A chunk's messages
//! are kept only when the whole chunk reads and its CRC matches; the walk then goes on with
//! the next record. Schemas and channels are kept from wherever they appear (top level or
//! inside chunks), with the summary's channels as a fallback for messages whose channel
//! record was in a lost chunk.
//!
//! When the framing itself breaks (a length that runs past the end of the file or over the
//! next chunk that the summary's chunk index lists, or a record that does not parse), the
//! walk resumes at the next chunk start of that index, or, without a readable summary, at
//! the next `0x06` opcode whose length fits, whose chunk header parses and whose chunk
//! decodes. Only when neither exists is the rest of the file lost; in a truncated file
//! (no end magic) a record cut by the end is that end, as before.
//!
//! On an intact file it yields what [`mcap::MessageStream`] with `IgnoreEndMagic` yields:
//! the same messages in file order, ending at the data end record (that stream, without
//! `ValidateChunkCrcs`, also decoded a chunk whose CRC fails into garbage messages, and
//! lost the rest of the file at the first error).
//!
//! Tested through `read` in `tests/ingest_mcap.rs`: ten flipped bytes in one chunk (CRC
//! and decompression failures), a flipped chunk length with and without a summary, and a
//! truncated file.

use std::borrow::Cow;
use std::collections::{BTreeMap, VecDeque};
use std::sync::Arc;

use mcap::read::ChannelAccumulator;
use mcap::records::{MessageHeader, Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{Channel, Message, Summary};

/// Opcode and length before every record body.
const FRAME: usize = 9;

/// Most bytes a record inside a chunk may claim, whatever the chunk's header says.
const MAX_CHUNK_BYTES: usize = 1 << 30;

/// The records of one chunk, given its record's body: decompressed, with the chunk's CRC
/// checked when non-zero (what [`mcap::read::ChunkReader`] does), and a record length inside
/// it limited to the chunk's uncompressed size (at most [`MAX_CHUNK_BYTES`]), so that a
/// damaged length is an error rather than an allocation of that many bytes.
fn chunk_records(body: &[u8], uncompressed_size: u64) -> mcap::McapResult<Vec<Record<'static>>> {
    let limit = usize::try_from(uncompressed_size)
        .unwrap_or(usize::MAX)
        .min(MAX_CHUNK_BYTES)
        .max(body.len());
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(limit),
    );
    // The chunk as a file of one record.
    let len = (body.len() as u64).to_le_bytes();
    let file = [&[op::CHUNK][..], &len, body].concat();
    let mut rest = file.as_slice();
    let mut out = Vec::new();
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(n) => {
                let n = n.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => {
                out.push(mcap::parse_record(opcode, data)?.into_owned());
            }
        }
    }
    Ok(out)
}

/// What the walk could not read.
#[derive(Debug)]
pub(crate) enum Damage {
    /// Bytes skipped; the walk goes on after them.
    Skipped(Skipped),
    /// The walk ends here: nothing after `cause` can be resumed.
    Rest(String),
}

/// A skipped stretch of the file and what it held, as far as the file says.
#[derive(Debug)]
pub(crate) struct Skipped {
    /// Byte offset of the first skipped record.
    pub offset: usize,
    /// Byte offset where reading resumed.
    pub resumed_at: usize,
    /// Chunks skipped (0 for a top-level record that is not a chunk).
    pub chunks: usize,
    /// Log-time span of the skipped chunks, ns (from their headers or the chunk index).
    pub log_ns: Option<(u64, u64)>,
    /// Messages per topic in the skipped chunks, when message indexes say so.
    pub messages: Option<BTreeMap<String, u64>>,
    /// Why.
    pub cause: String,
}

impl Skipped {
    /// Messages of `topic` skipped, when message indexes say so.
    pub fn messages_of(&self, topic: &str) -> Option<u64> {
        self.messages
            .as_ref()
            .map(|m| m.get(topic).copied().unwrap_or(0))
    }

    /// One sentence naming what was skipped, for a finding about `topic`.
    pub fn describe(&self, topic: &str) -> String {
        let what = match self.chunks {
            0 => format!("the record at byte {}", self.offset),
            1 => format!("the chunk at byte {}", self.offset),
            n => format!("{n} chunks from byte {}", self.offset),
        };
        let span = self.log_ns.map_or(String::new(), |(a, b)| {
            format!(
                ", log time {:.6} s for {:.6} s",
                a as f64 * 1e-9,
                b.saturating_sub(a) as f64 * 1e-9
            )
        });
        // The cause can echo the file's bytes (a compression name), and a topic is the
        // file's: control characters escaped, so that the finding stays one line.
        let shown = crate::text::quote(topic, 200);
        let held = self.messages_of(topic).map_or_else(
            || format!("an unknown number of messages of topic {shown}"),
            |n| format!("{n} messages of topic {shown}"),
        );
        format!(
            "{what} is unreadable ({}){span}: skipped with {held}; reading resumed at byte {}",
            crate::text::quote(&self.cause, 200),
            self.resumed_at
        )
    }
}

/// The messages of an MCAP file, in file order, with each damaged stretch as one
/// [`Damage`] in their place. See the module documentation.
pub(crate) struct Messages<'a> {
    bytes: &'a [u8],
    /// Offset of the next top-level record.
    pos: usize,
    /// End of the records: before the end magic, if any.
    end: usize,
    channels: ChannelAccumulator<'static>,
    /// The summary (a file with the end magic whose summary reads).
    summary: Option<Summary>,
    /// Chunk start offsets from the summary's chunk index, increasing.
    chunk_starts: Vec<usize>,
    queue: VecDeque<Message<'static>>,
    done: bool,
}

impl<'a> Messages<'a> {
    /// Walks `bytes`, a whole file that starts with the MCAP magic.
    pub fn new(bytes: &'a [u8]) -> Self {
        let truncated = !bytes.ends_with(mcap::MAGIC) || bytes.len() < 2 * mcap::MAGIC.len();
        let summary = if truncated {
            None
        } else {
            Summary::read(bytes).ok().flatten()
        };
        let end = if truncated {
            bytes.len()
        } else {
            bytes.len() - mcap::MAGIC.len()
        };
        let mut chunk_starts: Vec<usize> = summary
            .iter()
            .flat_map(|s| &s.chunk_indexes)
            .filter_map(|c| usize::try_from(c.chunk_start_offset).ok())
            .filter(|&s| s >= mcap::MAGIC.len() && s < end)
            .collect();
        chunk_starts.sort_unstable();
        chunk_starts.dedup();
        Messages {
            bytes,
            pos: mcap::MAGIC.len().min(bytes.len()),
            end,
            channels: ChannelAccumulator::default(),
            summary,
            chunk_starts,
            queue: VecDeque::new(),
            done: false,
        }
    }

    /// The record at `pos`: opcode, body and the offset after it, when it fits the file.
    fn record_at(&self, pos: usize) -> Option<(u8, &'a [u8], usize)> {
        let head = self.bytes.get(pos..pos.checked_add(FRAME)?)?;
        let len = usize::try_from(u64::from_le_bytes(head[1..].try_into().ok()?)).ok()?;
        let next = (pos + FRAME).checked_add(len).filter(|&n| n <= self.end)?;
        Some((head[0], &self.bytes[pos + FRAME..next], next))
    }

    /// Reads one top-level record.
    fn step(&mut self) -> Result<(), Damage> {
        let pos = self.pos;
        if pos + FRAME > self.end {
            self.done = true;
            if pos < self.end {
                return Err(Damage::Rest(format!(
                    "the file ends inside the record header at byte {pos}"
                )));
            }
            return Ok(());
        }
        let Some((opcode, body, next)) = self.record_at(pos) else {
            let len = &self.bytes[pos + 1..pos + FRAME];
            let len = u64::from_le_bytes(len.try_into().unwrap_or_default());
            let cause = format!(
                "the length of the record at byte {pos} ({len}) runs past the end of the file"
            );
            return self.resume(pos, cause);
        };
        if let Some(start) = self.next_chunk_start(pos).filter(|&s| s < next) {
            let cause = format!(
                "the length of the record at byte {pos} runs over the chunk at byte {start}"
            );
            return self.resume(pos, cause);
        }
        let record = match mcap::parse_record(opcode, body) {
            Ok(r) => r,
            Err(e) if opcode == op::CHUNK => {
                self.pos = next;
                return Err(self.lost_chunk(pos, None, e.to_string()));
            }
            Err(e) => {
                let cause = format!("the record at byte {pos} (opcode {opcode:#04x}): {e}");
                return self.resume(pos, cause);
            }
        };
        self.pos = next;
        let skipped = |cause: String| {
            Damage::Skipped(Skipped {
                offset: pos,
                resumed_at: next,
                chunks: 0,
                log_ns: None,
                messages: None,
                cause,
            })
        };
        match record {
            Record::Schema { header, data } => self
                .channels
                .add_schema(header, Cow::Owned(data.into_owned()))
                .map_err(|e| skipped(e.to_string()))?,
            Record::Channel(c) => self
                .channels
                .add_channel(c)
                .map_err(|e| skipped(e.to_string()))?,
            Record::Message { header, data } => {
                let m = self.message(header, data).map_err(skipped)?;
                self.queue.push_back(m);
            }
            Record::Chunk { header, .. } => {
                let span = (header.message_start_time, header.message_end_time);
                match self.decode(body, header.uncompressed_size) {
                    Ok(messages) => self.queue.extend(messages),
                    Err(cause) => return Err(self.lost_chunk(pos, Some(span), cause)),
                }
            }
            Record::DataEnd(_) | Record::Footer(_) => self.done = true,
            _ => {}
        }
        Ok(())
    }

    /// A message linked to its channel.
    fn message(
        &self,
        header: MessageHeader,
        data: Cow<'_, [u8]>,
    ) -> Result<Message<'static>, String> {
        let channel = self.channel(header.channel_id).ok_or_else(|| {
            format!(
                "message {} refers to unknown channel {}",
                header.sequence, header.channel_id
            )
        })?;
        Ok(Message {
            channel,
            sequence: header.sequence,
            log_time: header.log_time,
            publish_time: header.publish_time,
            data: Cow::Owned(data.into_owned()),
        })
    }

    /// A channel seen so far, else the summary's.
    fn channel(&self, id: u16) -> Option<Arc<Channel<'static>>> {
        self.channels
            .get(id)
            .or_else(|| self.summary.as_ref()?.channels.get(&id).cloned())
    }

    /// The messages of one chunk (its record's `body`), or why it cannot be read
    /// (decompression, a record, its CRC). Schemas and channels in it are kept only when it
    /// reads.
    fn decode(
        &mut self,
        body: &[u8],
        uncompressed_size: u64,
    ) -> Result<Vec<Message<'static>>, String> {
        let records = chunk_records(body, uncompressed_size).map_err(|e| e.to_string())?;
        let mut out = Vec::new();
        for record in records {
            match record {
                Record::Schema { header, data } => self
                    .channels
                    .add_schema(header, Cow::Owned(data.into_owned()))
                    .map_err(|e| e.to_string())?,
                Record::Channel(c) => self.channels.add_channel(c).map_err(|e| e.to_string())?,
                Record::Message { header, data } => out.push(self.message(header, data)?),
                _ => {}
            }
        }
        Ok(out)
    }

    /// The chunk at `pos` lost: its span (from its header, else the chunk index) and its
    /// messages from the message index records that follow it, which are read past.
    fn lost_chunk(&mut self, pos: usize, span: Option<(u64, u64)>, cause: String) -> Damage {
        let (counts, after) = self.message_indexes(self.pos);
        self.pos = after;
        let span = span.or_else(|| {
            let ix = self.summary.as_ref()?.chunk_indexes.iter();
            ix.filter(|c| c.chunk_start_offset == pos as u64)
                .map(|c| (c.message_start_time, c.message_end_time))
                .next()
        });
        Damage::Skipped(Skipped {
            offset: pos,
            resumed_at: self.pos,
            chunks: 1,
            log_ns: span,
            messages: counts.map(|c| self.topics(c)),
            cause,
        })
    }

    /// Messages per channel in the message index records from `at` (`None` without one),
    /// and the offset after them.
    fn message_indexes(&self, mut at: usize) -> (Option<BTreeMap<u16, u64>>, usize) {
        let mut counts: Option<BTreeMap<u16, u64>> = None;
        while let Some((op::MESSAGE_INDEX, body, next)) = self.record_at(at) {
            let Ok(Record::MessageIndex(ix)) = mcap::parse_record(op::MESSAGE_INDEX, body) else {
                break;
            };
            *counts
                .get_or_insert_default()
                .entry(ix.channel_id)
                .or_default() += ix.records.len() as u64;
            at = next;
        }
        (counts, at)
    }

    /// Per-channel counts to per-topic counts (an unknown channel as `channel N`).
    fn topics(&self, counts: BTreeMap<u16, u64>) -> BTreeMap<String, u64> {
        let mut out = BTreeMap::new();
        for (id, n) in counts {
            let topic = self
                .channel(id)
                .map_or_else(|| format!("channel {id}"), |c| c.topic.clone());
            *out.entry(topic).or_default() += n;
        }
        out
    }

    /// The first indexed chunk start after `pos`.
    fn next_chunk_start(&self, pos: usize) -> Option<usize> {
        let i = self.chunk_starts.partition_point(|&s| s <= pos);
        self.chunk_starts.get(i).copied()
    }

    /// The framing broke at `pos`: resumes at the next indexed chunk, else at the next
    /// chunk found by scanning, else ends the walk.
    fn resume(&mut self, pos: usize, cause: String) -> Result<(), Damage> {
        let Some(at) = self
            .next_chunk_start(pos)
            .or_else(|| self.find_chunk(pos + 1))
        else {
            self.done = true;
            return Err(Damage::Rest(cause));
        };
        self.pos = at;
        // What the skipped bytes held: the indexed chunks there, else the chunk at `pos`.
        let indexed: Vec<_> = self
            .summary
            .iter()
            .flat_map(|s| &s.chunk_indexes)
            .filter(|c| (pos as u64..at as u64).contains(&c.chunk_start_offset))
            .collect();
        let (chunks, log_ns, messages) = if indexed.is_empty() {
            let header = self.bytes.get(pos + FRAME..at).and_then(|b| {
                match mcap::parse_record(op::CHUNK, b).ok()? {
                    Record::Chunk { header, .. } if self.bytes[pos] == op::CHUNK => Some(header),
                    _ => None,
                }
            });
            let span = header
                .as_ref()
                .map(|h| (h.message_start_time, h.message_end_time));
            // The chunk ends where its header says (times, sizes, CRC, compression string,
            // compressed size, then the data); its message indexes follow.
            let messages = header.and_then(|h| {
                let header_len = 8 + 8 + 8 + 4 + 4 + h.compression.len() + 8;
                let data = usize::try_from(h.compressed_size).ok()?;
                let end = (pos + FRAME + header_len).checked_add(data)?;
                Some(self.topics(self.message_indexes(end).0?))
            });
            (usize::from(span.is_some()), span, messages)
        } else {
            let span = indexed
                .iter()
                .map(|c| (c.message_start_time, c.message_end_time))
                .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
            let summary = self.summary.as_ref().expect("indexed chunks come from it");
            let mut counts = BTreeMap::new();
            let mut known = true;
            for c in &indexed {
                match summary.read_message_indexes(self.bytes, c) {
                    Ok(ix) => {
                        for (ch, entries) in ix {
                            *counts.entry(ch.topic.clone()).or_default() += entries.len() as u64;
                        }
                    }
                    Err(_) => known = false,
                }
            }
            (indexed.len(), span, known.then_some(counts))
        };
        Err(Damage::Skipped(Skipped {
            offset: pos,
            resumed_at: at,
            chunks,
            log_ns,
            messages,
            cause,
        }))
    }

    /// The first offset from `from` that holds a whole chunk record that decodes.
    fn find_chunk(&self, from: usize) -> Option<usize> {
        (from..self.end.saturating_sub(FRAME)).find(|&q| {
            if self.bytes[q] != op::CHUNK {
                return false;
            }
            let Some((_, body, _)) = self.record_at(q) else {
                return false;
            };
            let Ok(Record::Chunk { header, .. }) = mcap::parse_record(op::CHUNK, body) else {
                return false;
            };
            header.message_start_time <= header.message_end_time
                && matches!(header.compression.as_str(), "" | "zstd" | "lz4")
                && chunk_records(body, header.uncompressed_size).is_ok()
        })
    }
}

impl Iterator for Messages<'_> {
    type Item = Result<Message<'static>, Damage>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(m) = self.queue.pop_front() {
                return Some(Ok(m));
            }
            if self.done {
                return None;
            }
            if let Err(d) = self.step() {
                return Some(Err(d));
            }
        }
    }
}
