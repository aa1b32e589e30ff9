//! Checkpoints: the whole state of a session in one file, to resume a run (`demlab resume`),
//! branch it into another loading (`demlab run --from`) or survive a crash.
//!
//! Layout: the magic `DEMLABCK`, the format version (u32), the payload's length (u64) and its
//! CRC-32 (u32), all little-endian, then the payload: postcard's encoding of the demlab version,
//! the specimen file (its text and where it came from) and the session's state — particles,
//! every bond with its constants and history, the frictional contacts with their springs, the
//! walls and their springs, the rig (stage, platens, servo, loading programme), the samples
//! and the orientation study so far. f64s are stored as their 8 bytes, so a resumed run is bit
//! for bit the one that was interrupted. A checkpoint is written aside and renamed into place,
//! so a crash mid-write never leaves a broken one. A distributed run writes a manifest and one
//! piece a rank instead ([`super::pieces`]), which [`read`] puts together.

use super::{Session, SessionState};
use crate::solver::digest::Fnv1a;
use std::io::{Read, Write};
use std::path::Path;

/// The version of the layout and of the state it holds; another is refused. 2: the platen
/// springs are kept per chunk for the spheres in touch only (1 held one per sphere); 3: the
/// law holds the post-failure shear reading; 4: the compression rig holds its lateral-strain
/// servo; 5: the loading programme says whether it ends at the break, and the session holds
/// its acoustic emission; 6: the world holds its bond law, the bonds a registered law's history
/// and couples, the spheres their orientations; 7: a distributed checkpoint's pieces carry their
/// contact candidates (pairs and constants: a rank holds its own spheres' alone) and the
/// spheres' places at the last contact refresh; 8: they carry their spheres' inertias, skin
/// flags, confinement areas and holds (rank 0, whose world the manifest holds, keeps its own
/// alone: issue 38).
pub const FORMAT_VERSION: u32 = 8;
const MAGIC: &[u8; 8] = b"DEMLABCK";
const HEADER: usize = 8 + 4 + 8 + 4;

/// A checkpoint that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a demlab checkpoint (it does not start with DEMLABCK)")]
    NotACheckpoint { path: String },
    #[error(
        "{path}: checkpoint format version {found}; this demlab reads version {FORMAT_VERSION} \
         (written by demlab {written})"
    )]
    Version {
        path: String,
        found: u32,
        written: String,
    },
    #[error("{path}: truncated: the payload should be {expected} bytes, the file holds {found}")]
    Truncated {
        path: String,
        expected: u64,
        found: u64,
    },
    #[error("{path}: corrupted: the payload's checksum does not match")]
    Corrupted { path: String },
    #[error("{path}: cannot decode the checkpoint: {message}")]
    Decode { path: String, message: String },
    #[error(
        "{path}: rank {rank} could not write its piece of the checkpoint (its own message says why)"
    )]
    OtherRank { path: String, rank: usize },
}

/// What a checkpoint holds, read back.
#[derive(serde::Deserialize)]
pub struct Checkpoint {
    pub demlab_version: String,
    /// Where the specimen file came from, and its text as the run used it.
    pub specimen_origin: String,
    pub specimen_text: String,
    pub state: SessionState,
}

#[derive(serde::Serialize)]
struct CheckpointRef<'a> {
    demlab_version: &'a str,
    specimen_origin: &'a str,
    specimen_text: &'a str,
    state: &'a SessionState,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Write `session`'s state to `path` (through a temporary file renamed into place); returns
/// the bytes this process wrote. A distributed world's checkpoint is a manifest and a piece a
/// rank ([`super::pieces::write`]: a collective, every rank calls it at the same step), so no
/// rank writes another's part out of date.
pub fn write(path: &Path, session: &Session) -> Result<u64, CheckpointError> {
    if session.world().rank().1 > 1 {
        return super::pieces::write(path, session);
    }
    let file = CheckpointRef {
        demlab_version: env!("CARGO_PKG_VERSION"),
        specimen_origin: session.specimen.origin(),
        specimen_text: session.specimen.text(),
        state: session.state(),
    };
    write_streamed(path, MAGIC, &file)
}

/// `value` encoded behind the header with `magic` ([`frame`]'s bytes), written into `path`
/// through a temporary file renamed into place; returns the file's size. The encoding is
/// streamed twice — once through a counter and the CRC, once into the file — so no copy of the
/// state is held (a million spheres' checkpoint is about a gigabyte: the encoded bytes and
/// their framed copy had tripled a process's memory while it wrote one).
pub(super) fn write_streamed(
    path: &Path,
    magic: &[u8; 8],
    value: &impl serde::Serialize,
) -> Result<u64, CheckpointError> {
    let encoding = |e: postcard::Error| CheckpointError::Decode {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut sum = Summing::default();
    postcard::to_io(value, &mut sum).map_err(encoding)?;
    let len = sum.len;
    let head = header(magic, len, sum.crc.finalize());
    write_atomically_with(path, |f| {
        f.write_all(&head)?;
        postcard::to_io(value, &mut *f).map_err(std::io::Error::other)?;
        Ok(())
    })?;
    Ok(HEADER as u64 + len)
}

/// The length and CRC-32 of what is written through it.
#[derive(Default)]
struct Summing {
    len: u64,
    crc: crc32fast::Hasher,
}

impl Write for Summing {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.len += bytes.len() as u64;
        self.crc.update(bytes);
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// What `write` puts into a buffered temporary file beside `path`, synced and renamed into
/// place, so a crash mid-write never leaves a broken file.
fn write_atomically_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), CheckpointError> {
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    // Beside the file, named after the whole name (pieces `x.ck.0`, `x.ck.1` of one process's
    // rank threads must not share one).
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".tmp.{}", std::process::id()));
    let tmp = path.with_file_name(name);
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(io(&tmp))?);
        write(&mut f).map_err(io(&tmp))?;
        let f = f.into_inner().map_err(|e| CheckpointError::Io {
            path: tmp.display().to_string(),
            source: e.into_error(),
        })?;
        f.sync_all().map_err(io(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// A checkpoint of `session` as the bytes [`write`] puts in its file (what a distributed
/// run's rank 0 sends the others).
pub fn to_bytes(session: &Session) -> Result<Vec<u8>, String> {
    let file = CheckpointRef {
        demlab_version: env!("CARGO_PKG_VERSION"),
        specimen_origin: session.specimen.origin(),
        specimen_text: session.specimen.text(),
        state: session.state(),
    };
    let payload = postcard::to_stdvec(&file).map_err(|e| e.to_string())?;
    Ok(frame(MAGIC, &payload))
}

/// `payload` behind the header: `magic`, the format version, the payload's length and CRC-32.
pub(super) fn frame(magic: &[u8; 8], payload: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(HEADER + payload.len());
    bytes.extend_from_slice(&header(
        magic,
        payload.len() as u64,
        crc32fast::hash(payload),
    ));
    bytes.extend_from_slice(payload);
    bytes
}

/// The header before a payload of `len` bytes with CRC-32 `crc`.
fn header(magic: &[u8; 8], len: u64, crc: u32) -> [u8; HEADER] {
    let mut h = [0u8; HEADER];
    h[..8].copy_from_slice(magic);
    h[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    h[12..20].copy_from_slice(&len.to_le_bytes());
    h[20..24].copy_from_slice(&crc.to_le_bytes());
    h
}

/// A 64-bit FNV-1a hash of `session`'s world and rig, their checkpoint encoding streamed
/// through it (no copy of the state): what the ranks of a distributed run compare to know they
/// built the same session. An encoding that fails gives this process's id, which another's
/// will not match.
pub fn fingerprint(session: &Session) -> u64 {
    let mut h = Fnv1a::default();
    let world = session.world().fingerprint_into(&mut h);
    let rig = postcard::to_io(session.rig(), &mut h).is_ok();
    if world && rig {
        h.0
    } else {
        std::process::id().into()
    }
}

/// Read and check a checkpoint: magic, version, length and checksum before decoding. A
/// distributed run's checkpoint (a manifest and one piece a rank, [`super::pieces`]) is read
/// whole, its pieces put back in rank order: it resumes on any rank count.
pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
    read_as(path, None)
}

/// [`read`] for rank `rank` of `ranks` of a distributed run: a checkpoint in pieces is read
/// with the world as that rank stores it (its own bonds only, every bond's pair beside them:
/// issue 38), to be distributed over an exchange of that rank and count; a whole checkpoint is
/// read whole (its rank then drops the others' bonds at its first step).
pub fn read_for_rank(
    path: &Path,
    rank: usize,
    ranks: usize,
) -> Result<Checkpoint, CheckpointError> {
    read_as(path, (ranks > 1).then_some((rank, ranks)))
}

fn read_as(path: &Path, part: Option<(usize, usize)>) -> Result<Checkpoint, CheckpointError> {
    let bytes = read_file(path)?;
    if bytes.starts_with(super::pieces::MANIFEST_MAGIC) {
        return super::pieces::read(path, &bytes, part);
    }
    from_bytes(&bytes, &path.display().to_string())
}

/// Decode the `T` at the start of the payload of the file at `path` (framed with `magic`),
/// streamed from the file: its header, length and CRC checked first in a pass that holds
/// nothing, then the value decoded as it is read — no copy of the file's bytes is held (a
/// piece of a million-sphere checkpoint is a few hundred MB). `T` may be a prefix of what was
/// written (the fields that come first).
pub(super) fn read_streamed<T: serde::de::DeserializeOwned>(
    path: &Path,
    magic: &[u8; 8],
) -> Result<T, CheckpointError> {
    use std::io::{BufReader, Read};
    let name = || path.display().to_string();
    let open = || {
        std::fs::File::open(path)
            .map(BufReader::new)
            .map_err(io(path))
    };
    let mut f = open()?;
    let mut header = [0u8; HEADER];
    let got = read_up_to(&mut f, &mut header).map_err(io(path))?;
    let (len, crc) = read_header(&header[..got], magic, &name())?;
    let mut sum = Summing::default();
    std::io::copy(&mut f, &mut sum).map_err(io(path))?;
    if sum.len != len {
        return Err(CheckpointError::Truncated {
            path: name(),
            expected: len,
            found: sum.len,
        });
    }
    if sum.crc.finalize() != crc {
        return Err(CheckpointError::Corrupted { path: name() });
    }
    let mut f = open()?;
    f.read_exact(&mut header).map_err(io(path))?;
    let mut scratch = [0u8; 256];
    postcard::from_io((f, &mut scratch[..]))
        .map(|(value, _)| value)
        .map_err(|e| CheckpointError::Decode {
            path: name(),
            message: e.to_string(),
        })
}

/// Fill `buf` from `r` as far as it goes; returns how much was read.
fn read_up_to(r: &mut impl std::io::Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..])? {
            0 => break,
            n => got += n,
        }
    }
    Ok(got)
}

/// A file's bytes.
pub(super) fn read_file(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(io(path))?;
    Ok(bytes)
}

/// Check and decode a checkpoint's bytes (`name` says where they came from in errors).
pub fn from_bytes(bytes: &[u8], name: &str) -> Result<Checkpoint, CheckpointError> {
    decode(unframe(bytes, MAGIC, name)?, name)
}

/// A postcard payload decoded, its errors naming `name`.
pub(super) fn decode<'a, T: serde::Deserialize<'a>>(
    payload: &'a [u8],
    name: &str,
) -> Result<T, CheckpointError> {
    postcard::from_bytes(payload).map_err(|e| CheckpointError::Decode {
        path: name.to_string(),
        message: e.to_string(),
    })
}

/// The payload's length and CRC-32 from the header at the start of `bytes`, its magic and
/// version checked (a version error names the build that wrote it if `bytes` go on into the
/// payload far enough to say).
fn read_header(bytes: &[u8], magic: &[u8; 8], name: &str) -> Result<(u64, u32), CheckpointError> {
    let name = || name.to_string();
    if bytes.len() < 8 || &bytes[..8] != magic {
        return Err(CheckpointError::NotACheckpoint { path: name() });
    }
    if bytes.len() < HEADER {
        return Err(CheckpointError::Truncated {
            path: name(),
            expected: HEADER as u64,
            found: bytes.len() as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        // Name the version that wrote it if the payload still says (a string comes first).
        let written = postcard::take_from_bytes::<String>(&bytes[HEADER..])
            .map(|(s, _)| s)
            .unwrap_or_else(|_| "unknown".into());
        return Err(CheckpointError::Version {
            path: name(),
            found: version,
            written,
        });
    }
    Ok((len, crc))
}

/// The payload behind [`frame`]'s header, checked: `magic`, the version, the length, the
/// checksum (`name` says where the bytes came from in errors).
pub(super) fn unframe<'a>(
    bytes: &'a [u8],
    magic: &[u8; 8],
    name: &str,
) -> Result<&'a [u8], CheckpointError> {
    let (len, crc) = read_header(bytes, magic, name)?;
    let name = || name.to_string();
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(CheckpointError::Truncated {
            path: name(),
            expected: len,
            found: payload.len() as u64,
        });
    }
    if crc32fast::hash(payload) != crc {
        return Err(CheckpointError::Corrupted { path: name() });
    }
    Ok(payload)
}
