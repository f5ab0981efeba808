//! The map file: a fixed little-endian header (format version, robot-model hash, grid, build
//! settings and statistics, stored blocks, payload length and checksum, header checksum), then
//! the payload (see `Parts`): a slot per block, the packed direction words ([`SphereLayout`])
//! and azimuth cells of the non-empty blocks, and the azimuth interval of every block, each part
//! 8-byte aligned.
//! Written to a temporary file in the same folder and renamed; opened memory-mapped and checked
//! whole before use.

use std::fs::File;
use std::path::{Path, PathBuf};

use basepos_outfile::Links;
use bytemuck::{Pod, Zeroable};
use memmap2::Mmap;

use crate::build::{BuildSettings, BuildStats, MapData};
use crate::grid::{AZIMUTH_CELLS, Grid, MAX_DIRECTION_CELLS, SphereLayout};

/// First bytes of every map file.
pub const MAGIC: [u8; 8] = *b"BPOSMAP\0";
/// Version of the layout written here.
pub const FORMAT_VERSION: u32 = 5;

/// The header, exactly as stored.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Header {
    magic: [u8; 8],
    version: u32,
    header_bytes: u32,
    /// Hash of the robot model the map was built for.
    pub robot_hash: u64,
    cell_mm: f64,
    z_min_mm: f64,
    n_r: u32,
    n_z: u32,
    n_d: u32,
    /// Stored (non-empty) blocks.
    slots: u32,
    q1_min: f64,
    q1_max: f64,
    arm_step_deg: f64,
    wrist_step_deg: f64,
    eps_position_mm: f64,
    eps_direction: f64,
    samples: u64,
    build_seconds: f64,
    set_bits: u64,
    payload_bytes: u64,
    payload_checksum: u64,
    header_checksum: u64,
}

const HEADER_BYTES: usize = std::mem::size_of::<Header>();

/// What is wrong with a map file.
#[derive(Debug, thiserror::Error)]
pub enum MapFileError {
    /// It cannot be read or written.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// It cannot be written there (a directory, a device, a read-only file, ...).
    #[error(transparent)]
    Write(#[from] basepos_outfile::OutFileError),
    /// It is not a map, or it is damaged.
    #[error("{path}: {problem}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

fn invalid(path: &Path, problem: impl Into<String>) -> MapFileError {
    MapFileError::Invalid {
        path: path.to_path_buf(),
        problem: problem.into(),
    }
}

/// The map file at `path`, opened for reading: a regular file, not a directory.
fn open_file(path: &Path) -> Result<File, MapFileError> {
    let meta = std::fs::metadata(path).map_err(|e| io(path, e))?;
    if meta.is_dir() {
        return Err(invalid(path, "is a directory, not a map file"));
    }
    File::open(path).map_err(|e| io(path, e))
}

fn io(path: &Path, source: std::io::Error) -> MapFileError {
    MapFileError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// CRC-32 (IEEE, as in gzip and PNG) of `bytes`, computed on all cores over 1 MiB chunks and
/// combined: the same value as one sequential pass (opening a map is mostly this pass over the
/// file). It detects every error burst of up to 32 bits, so any changed byte.
pub fn checksum(bytes: &[u8]) -> u32 {
    use rayon::prelude::*;
    const CHUNK_BYTES: usize = 1 << 20;
    bytes
        .par_chunks(CHUNK_BYTES)
        .map(|c| crc32fast::Hasher::new_with_initial_len(crc32fast::hash(c), c.len() as u64))
        .collect::<Vec<_>>()
        .into_iter()
        .fold(crc32fast::Hasher::new(), |mut all, chunk| {
            all.combine(&chunk);
            all
        })
        .finalize()
}

/// The payload's parts, in order: the slot of every block (`u32`, `EMPTY` for an empty block,
/// padded to 8 bytes); the packed direction words of every slot; the azimuth cells of every
/// slot; the azimuth interval of every block. Only non-empty blocks take a slot: about half of
/// the grid lies out of reach.
#[derive(Debug, Clone, Copy)]
struct Parts {
    /// `u64` words of one slot's direction set.
    slot_words: usize,
    index: usize,
    words: usize,
    cells: usize,
    intervals: usize,
}

/// Slot of an empty block.
const EMPTY: u32 = u32::MAX;

impl Parts {
    fn new(grid: &Grid, layout: &SphereLayout, slots: usize) -> Parts {
        Parts {
            slot_words: layout.words(),
            index: (grid.blocks() * 4).div_ceil(8) * 8,
            words: slots * layout.words() * 8,
            cells: slots * AZIMUTH_CELLS * 2,
            intervals: grid.blocks() * 8,
        }
    }

    fn total(&self) -> usize {
        self.index + self.words + self.cells + self.intervals
    }
}

/// What is wrong with a map file's bytes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BadMapBytes(pub String);

/// Checks a whole map file's bytes: magic, version, header checksum, grid, sizes, payload
/// checksum, block slots and, when given, the robot model. Returns the header and the grid.
pub fn check_bytes(bytes: &[u8], robot_hash: Option<u64>) -> Result<(Header, Grid), BadMapBytes> {
    check(bytes, robot_hash)
        .map(|(header, grid, _, _)| (header, grid))
        .map_err(BadMapBytes)
}

/// [`check_bytes`], also returning the direction layout and the payload's parts.
fn check(
    bytes: &[u8],
    robot_hash: Option<u64>,
) -> Result<(Header, Grid, SphereLayout, Parts), String> {
    if bytes.len() < HEADER_BYTES {
        return Err(format!(
            "{} bytes is too short to be a map (header {HEADER_BYTES} bytes)",
            bytes.len()
        ));
    }
    let header: Header = bytemuck::pod_read_unaligned(&bytes[..HEADER_BYTES]);
    if header.magic != MAGIC {
        return Err("not a basepos map (wrong magic bytes)".into());
    }
    if header.version != FORMAT_VERSION {
        return Err(format!(
            "map format version {} (this basepos reads version {FORMAT_VERSION}); rebuild it",
            header.version
        ));
    }
    if u64::from(checksum(&bytes[..HEADER_BYTES - 8])) != header.header_checksum
        || header.header_bytes as usize != HEADER_BYTES
    {
        return Err("damaged header (checksum mismatch)".into());
    }
    let n_d = header.n_d as usize;
    let cells = (header.n_r as usize)
        .checked_mul(header.n_z as usize)
        .filter(|&c| c > 0 && c <= 1 << 24);
    if !(2..=MAX_DIRECTION_CELLS).contains(&n_d)
        || cells.is_none()
        || !(header.cell_mm > 0.0 && header.cell_mm.is_finite() && header.z_min_mm.is_finite())
    {
        return Err("header describes an impossible grid".into());
    }
    let grid = Grid {
        cell_mm: header.cell_mm,
        n_r: header.n_r as usize,
        n_z: header.n_z as usize,
        z_min_mm: header.z_min_mm,
        n_d,
    };
    let slots = header.slots as usize;
    if slots > grid.blocks() {
        return Err("header describes an impossible grid".into());
    }
    let layout = SphereLayout::new(&grid);
    let parts = Parts::new(&grid, &layout, slots);
    let payload = parts.total();
    let expected = HEADER_BYTES + payload;
    if header.payload_bytes != payload as u64 || bytes.len() != expected {
        return Err(format!(
            "{} bytes, expected {expected}: truncated or padded",
            bytes.len()
        ));
    }
    if u64::from(checksum(&bytes[HEADER_BYTES..])) != header.payload_checksum {
        return Err("damaged payload (checksum mismatch)".into());
    }
    let index = &bytes[HEADER_BYTES..HEADER_BYTES + grid.blocks() * 4];
    if index.chunks_exact(4).any(|c| {
        let slot = u32::from_le_bytes(c.try_into().expect("4 bytes"));
        slot != EMPTY && slot as usize >= slots
    }) {
        return Err("damaged payload (a block slot out of range)".into());
    }
    if let Some(h) = robot_hash
        && h != header.robot_hash
    {
        return Err(format!(
            "built for another robot model (hash {:016x}, this robot {h:016x}); rebuild it",
            header.robot_hash
        ));
    }
    Ok((header, grid, layout, parts))
}

/// Writes `map` to `path` atomically, by the rules of `basepos_outfile` (temporary file, sync,
/// rename; devices, directories and read-only files refused); a link there is followed (a
/// file the user names) or replaced (the map cache, the tool's own file) as `links` says.
pub fn write_map(map: &MapData, path: &Path, links: Links) -> Result<(), MapFileError> {
    let g = &map.grid;
    let layout = SphereLayout::new(g);
    let words = layout.words();
    let mut index = vec![EMPTY; g.blocks()];
    let mut slot_words = Vec::new();
    let mut slot_cells = Vec::new();
    for (b, slot) in index.iter_mut().enumerate() {
        let bits = &map.bits[b * words..(b + 1) * words];
        if bits.iter().any(|&w| w != 0) {
            *slot = (slot_words.len() / words) as u32;
            slot_words.extend_from_slice(bits);
            slot_cells
                .extend_from_slice(&map.azimuth_cells[b * AZIMUTH_CELLS..(b + 1) * AZIMUTH_CELLS]);
        }
    }
    let slots = slot_words.len() / words;
    let parts = Parts::new(g, &layout, slots);
    let mut payload = Vec::with_capacity(parts.total());
    payload.extend_from_slice(bytemuck::cast_slice(&index));
    payload.resize(parts.index, 0);
    payload.extend_from_slice(bytemuck::cast_slice(&slot_words));
    payload.extend_from_slice(bytemuck::cast_slice(&slot_cells));
    payload.extend_from_slice(bytemuck::cast_slice(&map.azimuth));
    debug_assert_eq!(payload.len(), parts.total());
    let g = &map.grid;
    let mut h = Header {
        magic: MAGIC,
        version: FORMAT_VERSION,
        header_bytes: HEADER_BYTES as u32,
        robot_hash: map.robot_hash,
        cell_mm: g.cell_mm,
        z_min_mm: g.z_min_mm,
        n_r: g.n_r as u32,
        n_z: g.n_z as u32,
        n_d: g.n_d as u32,
        slots: slots as u32,
        q1_min: map.q1_limits[0],
        q1_max: map.q1_limits[1],
        arm_step_deg: map.settings.arm_step_deg,
        wrist_step_deg: map.settings.wrist_step_deg,
        eps_position_mm: map.stats.eps_position_mm,
        eps_direction: map.stats.eps_direction,
        samples: map.stats.samples,
        build_seconds: map.stats.seconds,
        set_bits: map.stats.set_bits,
        payload_bytes: payload.len() as u64,
        payload_checksum: u64::from(checksum(&payload)),
        header_checksum: 0,
    };
    h.header_checksum = u64::from(checksum(&bytemuck::bytes_of(&h)[..HEADER_BYTES - 8]));
    basepos_outfile::write_atomically_with(path, links, |out| {
        out.write_all(bytemuck::bytes_of(&h))?;
        out.write_all(&payload)
    })?;
    Ok(())
}

/// A map file's bytes: read into memory, or mapped (see [`MapFile::map`]).
#[derive(Debug)]
enum Bytes {
    /// Read whole, in 8-byte words (so that the direction words are aligned), and its length.
    Read(Vec<u64>, usize),
    /// Mapped from the file.
    Mapped(Mmap),
}

impl Bytes {
    /// The file's bytes.
    fn as_slice(&self) -> &[u8] {
        match self {
            Bytes::Read(words, len) => &bytemuck::cast_slice(words)[..*len],
            Bytes::Mapped(m) => m,
        }
    }
}

/// A validated map file.
#[derive(Debug)]
pub struct MapFile {
    bytes: Bytes,
    /// The header.
    pub header: Header,
    /// The grid it describes.
    pub grid: Grid,
    layout: SphereLayout,
    parts: Parts,
}

impl MapFile {
    /// Reads and checks a map file: magic, version, header checksum, sizes, payload checksum
    /// and, when `robot_hash` is given, the robot model. The file is read whole, so that nothing
    /// another process does to it later changes the map.
    pub fn open(path: &Path, robot_hash: Option<u64>) -> Result<MapFile, MapFileError> {
        let mut file = open_file(path)?;
        let len = file.metadata().map_err(|e| io(path, e))?.len();
        let len = usize::try_from(len).map_err(|_| invalid(path, "is larger than memory"))?;
        let mut words = vec![0u64; len.div_ceil(8)];
        let buffer: &mut [u8] = bytemuck::cast_slice_mut(&mut words);
        std::io::Read::read_exact(&mut file, &mut buffer[..len]).map_err(|e| io(path, e))?;
        MapFile::checked(path, Bytes::Read(words, len), robot_hash)
    }

    /// [`MapFile::open`] without reading the file: its pages are mapped into memory and read as
    /// they are needed (a plan reads a small part of a map).
    ///
    /// # Safety
    ///
    /// No process may change the file in place (write into it or truncate it) while the map
    /// lives: the checks hold for the bytes as they were, and a truncated file ends the process
    /// with SIGBUS at the next read. Files this crate writes are never changed in place (a new
    /// map replaces the old one by rename), so a map the tool wrote and keeps in its cache
    /// fulfils this; a file from elsewhere is safer read with [`MapFile::open`].
    pub unsafe fn map(path: &Path, robot_hash: Option<u64>) -> Result<MapFile, MapFileError> {
        let file = open_file(path)?;
        // SAFETY: the caller promises that the file is not changed while the map lives.
        let mmap = unsafe { Mmap::map(&file) }.map_err(|e| io(path, e))?;
        MapFile::checked(path, Bytes::Mapped(mmap), robot_hash)
    }

    /// The map file of `bytes`, checked.
    fn checked(
        path: &Path,
        bytes: Bytes,
        robot_hash: Option<u64>,
    ) -> Result<MapFile, MapFileError> {
        let (header, grid, layout, parts) =
            check(bytes.as_slice(), robot_hash).map_err(|p| invalid(path, p))?;
        Ok(MapFile {
            bytes,
            header,
            grid,
            layout,
            parts,
        })
    }

    /// Packed direction words and azimuth cells of block `b`; `None` when it is empty.
    #[inline]
    pub fn block(&self, b: usize) -> Option<(&[u64], &[[u8; 2]])> {
        let at = HEADER_BYTES + 4 * b;
        let slot = u32::from_le_bytes(
            self.bytes.as_slice()[at..at + 4]
                .try_into()
                .expect("4 bytes"),
        );
        if slot == EMPTY {
            return None;
        }
        let slot = slot as usize;
        let words = self.parts.slot_words;
        let words_at = HEADER_BYTES + self.parts.index + slot * words * 8;
        let cells_at =
            HEADER_BYTES + self.parts.index + self.parts.words + slot * AZIMUTH_CELLS * 2;
        Some((
            bytemuck::cast_slice(&self.bytes.as_slice()[words_at..words_at + words * 8]),
            bytemuck::cast_slice(&self.bytes.as_slice()[cells_at..cells_at + AZIMUTH_CELLS * 2]),
        ))
    }

    /// Where each direction cell sits in a stored block.
    pub fn layout(&self) -> &SphereLayout {
        &self.layout
    }

    /// Azimuth intervals of all blocks.
    pub fn azimuth(&self) -> &[[f32; 2]] {
        let at = HEADER_BYTES + self.parts.index + self.parts.words + self.parts.cells;
        bytemuck::cast_slice(&self.bytes.as_slice()[at..at + self.parts.intervals])
    }

    /// Joint 1 limits the map was built with, rad.
    pub fn q1_limits(&self) -> [f64; 2] {
        [self.header.q1_min, self.header.q1_max]
    }

    /// Build settings recorded in the header.
    pub fn settings(&self) -> BuildSettings {
        BuildSettings {
            cell_mm: self.header.cell_mm,
            direction_cells: self.header.n_d as usize,
            arm_step_deg: self.header.arm_step_deg,
            wrist_step_deg: self.header.wrist_step_deg,
        }
    }

    /// Build statistics recorded in the header.
    pub fn stats(&self) -> BuildStats {
        BuildStats {
            samples: self.header.samples,
            seconds: self.header.build_seconds,
            set_bits: self.header.set_bits,
            eps_position_mm: self.header.eps_position_mm,
            eps_direction: self.header.eps_direction,
        }
    }

    /// Size of the file, bytes.
    pub fn file_bytes(&self) -> usize {
        self.bytes.as_slice().len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_is_the_crc32_of_the_whole_input() {
        assert_eq!(checksum(b"123456789"), 0xcbf4_3926);
        assert_eq!(checksum(b""), 0);
        // Several chunks and a partial one: the same as one sequential pass.
        let bytes: Vec<u8> = (0..(5usize << 19) + 77)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
            .collect();
        assert_eq!(checksum(&bytes), crc32fast::hash(&bytes));
        let mut flipped = bytes.clone();
        flipped[(2 << 20) + 5] ^= 0x04;
        assert_ne!(checksum(&flipped), checksum(&bytes));
    }
}
