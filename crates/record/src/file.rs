//! Walking an MCAP file record by record, from its start, the way a
//! damaged file can still be read: every top-level record is framed
//! (opcode, length) before its body is read, a record that runs past the
//! end of the file marks where the file was cut, and a chunk that does not
//! decode marks where it was damaged.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::MAGIC;
use mcap::records::{Record, op};

/// The largest uncompressed chunk the reader accepts, bytes. Chunks this
/// project writes hold about 1 MiB; a damaged header claiming more is
/// treated as damage rather than allocated.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Where and why a recording ends early.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Truncation {
    /// The byte offset of the first record that is missing or damaged:
    /// everything before it was read.
    pub at_byte: u64,
    /// The file's length, bytes.
    pub file_len: u64,
    /// What is wrong there.
    pub reason: String,
}

impl std::fmt::Display for Truncation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "truncated at byte {} of {}: {}",
            self.at_byte, self.file_len, self.reason
        )
    }
}

/// Why a file could not be read at all.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file cannot be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the MCAP magic.
    #[error(
        "{path} is not an MCAP file: it starts with {found} instead of the MCAP magic 89 4d 43 41 50 30 0d 0a"
    )]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// Its first bytes, in hexadecimal.
        found: String,
    },
}

/// True when the file at `path` starts with the MCAP magic (it may still be
/// cut short or damaged); false when it does not, or cannot be read.
pub fn is_mcap_file(path: &Path) -> bool {
    let mut magic = [0u8; MAGIC.len()];
    File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok_and(|()| magic == MAGIC)
}

/// A forward walk over an MCAP file's data section.
pub(crate) struct Walker {
    path: PathBuf,
    reader: BufReader<File>,
    offset: u64,
    file_len: u64,
    /// Where reading stops (the end of the valid data, once known).
    limit: u64,
    body: Vec<u8>,
    done: bool,
    truncation: Option<Truncation>,
}

impl Walker {
    /// Opens the file and checks its magic.
    pub fn open(path: &Path) -> Result<Walker, FileError> {
        let io = |source| FileError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::open(path).map_err(io)?;
        let file_len = file.metadata().map_err(io)?.len();
        let mut reader = BufReader::with_capacity(256 * 1024, file);
        let mut magic = Vec::with_capacity(MAGIC.len());
        (&mut reader)
            .take(MAGIC.len() as u64)
            .read_to_end(&mut magic)
            .map_err(io)?;
        if magic != MAGIC {
            return Err(FileError::NotMcap {
                path: path.to_path_buf(),
                found: if magic.is_empty() {
                    "nothing (the file is empty)".into()
                } else {
                    crate::records::to_hex(&magic)
                },
            });
        }
        Ok(Walker {
            path: path.to_path_buf(),
            reader,
            offset: MAGIC.len() as u64,
            file_len,
            limit: file_len,
            body: Vec::new(),
            done: false,
            truncation: None,
        })
    }

    /// Stops the walk at `limit` bytes (a truncation found earlier).
    pub fn with_limit(mut self, limit: u64) -> Walker {
        self.limit = limit.min(self.file_len);
        self
    }

    /// Why the walk stopped early, once it has.
    pub fn truncation(&self) -> Option<&Truncation> {
        self.truncation.as_ref()
    }

    fn cut(&mut self, at_byte: u64, reason: String) {
        self.truncation = Some(Truncation {
            at_byte,
            file_len: self.file_len,
            reason,
        });
        self.done = true;
    }

    /// Reads the next top-level record of the data section and hands its
    /// records (a chunk's, unpacked) to `visit`. Returns false when the data
    /// section has ended (or the file was cut or damaged: see
    /// [`Walker::truncation`]).
    pub fn next_records(&mut self, visit: &mut dyn FnMut(Record<'_>)) -> Result<bool, FileError> {
        if self.done {
            return Ok(false);
        }
        let start = self.offset;
        let remaining = self.limit.saturating_sub(start);
        if remaining == 0 {
            if self.limit == self.file_len {
                self.cut(
                    start,
                    "the file ends without its summary and footer (it was not closed)".into(),
                );
            } else {
                self.done = true;
            }
            return Ok(false);
        }
        if remaining < 9 {
            self.cut(
                start,
                format!("the last {remaining} bytes are the start of an incomplete record"),
            );
            return Ok(false);
        }
        let mut head = [0u8; 9];
        self.read_exact(&mut head)?;
        let opcode = head[0];
        let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
        if len > remaining - 9 {
            self.cut(
                start,
                format!(
                    "a record of {len} bytes (opcode 0x{opcode:02x}) runs past the end of the file, {} bytes on",
                    remaining - 9
                ),
            );
            return Ok(false);
        }
        self.body.clear();
        self.body.resize(len as usize, 0);
        let mut body = std::mem::take(&mut self.body);
        let read = self.read_exact(&mut body);
        self.offset = start + 9 + len;
        let result = read.map(|()| self.visit_record(start, opcode, &body, visit));
        self.body = body;
        result
    }

    fn visit_record(
        &mut self,
        start: u64,
        opcode: u8,
        body: &[u8],
        visit: &mut dyn FnMut(Record<'_>),
    ) -> bool {
        match opcode {
            op::DATA_END => {
                self.done = true;
                if !self.ends_with_footer() {
                    self.cut(
                        self.offset,
                        "the data section is complete but the summary and footer after it are cut short".into(),
                    );
                }
                false
            }
            op::FOOTER => {
                self.done = true;
                false
            }
            op::HEADER => true,
            _ => match mcap::parse_record(opcode, body) {
                Ok(Record::Chunk { header, data }) => {
                    if let Err(reason) = unpack_chunk(header, &data, visit) {
                        self.cut(start, format!("the chunk there does not decode ({reason})"));
                        return false;
                    }
                    true
                }
                Ok(record) => {
                    visit(record);
                    true
                }
                Err(e) => {
                    self.cut(
                        start,
                        format!("the record there (opcode 0x{opcode:02x}) does not parse ({e})"),
                    );
                    false
                }
            },
        }
    }

    /// True when the file ends with a footer record and the magic.
    fn ends_with_footer(&mut self) -> bool {
        use std::io::{Seek, SeekFrom};
        const TAIL: u64 = 1 + 8 + 20 + 8;
        if self.file_len < self.offset + TAIL {
            return false;
        }
        let mut tail = [0u8; TAIL as usize];
        let back = self.reader.stream_position().ok();
        let read = self
            .reader
            .seek(SeekFrom::Start(self.file_len - TAIL))
            .and_then(|_| self.reader.read_exact(&mut tail));
        if let Some(pos) = back {
            let _ = self.reader.seek(SeekFrom::Start(pos));
        }
        read.is_ok()
            && tail[0] == op::FOOTER
            && tail[1..9] == 20u64.to_le_bytes()
            && tail[29..] == MAGIC[..]
    }

    fn read_exact(&mut self, buf: &mut [u8]) -> Result<(), FileError> {
        self.reader.read_exact(buf).map_err(|source| FileError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// Hands every record of a chunk to `visit`, or says why the chunk does
/// not decode. Nothing is handed over from a chunk that fails anywhere.
fn unpack_chunk(
    header: mcap::records::ChunkHeader,
    data: &[u8],
    visit: &mut dyn FnMut(Record<'_>),
) -> Result<(), String> {
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "it claims {} bytes uncompressed, more than the {MAX_CHUNK_BYTES} accepted",
            header.uncompressed_size
        ));
    }
    let reader = mcap::read::ChunkReader::new(header, data).map_err(|e| e.to_string())?;
    let records: Vec<Record<'_>> = reader
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    for record in records {
        visit(record);
    }
    Ok(())
}

/// Metadata records and attachments, as found.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Extras {
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
}

impl Extras {
    /// Keeps the record if it is metadata or an attachment; true if it was.
    pub fn take(&mut self, record: &Record<'_>) -> bool {
        match record {
            Record::Metadata(m) => {
                self.metadata.insert(m.name.clone(), m.metadata.clone());
                true
            }
            Record::Attachment { header, data, .. } => {
                self.attachments.insert(header.name.clone(), data.to_vec());
                true
            }
            _ => false,
        }
    }
}
