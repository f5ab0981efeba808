//! The map file: a fixed little-endian header (format version, robot-model hash, grid, build
//! settings and statistics, payload length and checksum, header checksum), then the payload:
//! the direction sets (`u64` words, packed by [`SphereLayout`]) and the azimuth intervals
//! (`[f32; 2]` per block) and the azimuth-cell intervals (`[u8; 2]` per block and azimuth cell),
//! each 8-byte aligned.
//! Written to a temporary file in the same folder and renamed; opened memory-mapped and checked
//! whole before use.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use bytemuck::{Pod, Zeroable};
use memmap2::Mmap;

use crate::build::{BuildSettings, BuildStats, MapData};
use crate::grid::{AZIMUTH_CELLS, Grid, MAX_DIRECTION_CELLS, SphereLayout};

/// First bytes of every map file.
pub const MAGIC: [u8; 8] = *b"BPOSMAP\0";
/// Version of the layout written here.
pub const FORMAT_VERSION: u32 = 3;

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
    reserved: u32,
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
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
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

fn io(path: &Path, source: std::io::Error) -> MapFileError {
    MapFileError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A 64-bit checksum over 8-byte words (the input is padded with zeros), in four interleaved
/// lanes for speed. Every step is a bijection of its lane's state and the lanes are combined by
/// XOR, so any single changed word changes the result.
pub fn checksum(bytes: &[u8]) -> u64 {
    const K: u64 = 0x9e37_79b9_7f4a_7c15;
    let step = |h: u64, w: u64| (h ^ w).wrapping_mul(K).rotate_left(29);
    let mut lanes = [
        0x243f_6a88_85a3_08d3u64,
        0x1319_8a2e_0370_7344,
        0xa409_3822_299f_31d0,
        0x082e_fa98_ec4e_6c89,
    ];
    let mut blocks = bytes.chunks_exact(32);
    for b in &mut blocks {
        for (i, lane) in lanes.iter_mut().enumerate() {
            *lane = step(
                *lane,
                u64::from_le_bytes(b[8 * i..8 * i + 8].try_into().expect("8 bytes")),
            );
        }
    }
    let rest = blocks.remainder();
    for (i, chunk) in rest.chunks(8).enumerate() {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        lanes[i] = step(lanes[i], u64::from_le_bytes(w));
    }
    let mut h = bytes.len() as u64;
    for (i, lane) in lanes.iter().enumerate() {
        h ^= step(*lane, i as u64).rotate_left(16 * i as u32);
    }
    h
}

/// Bytes of the three payload parts: direction words, block intervals, azimuth cells.
fn payload_layout(grid: &Grid) -> [usize; 3] {
    [
        grid.blocks() * SphereLayout::new(grid).words() * 8,
        grid.blocks() * 8,
        grid.blocks() * AZIMUTH_CELLS * 2,
    ]
}

/// Checks a whole map file's bytes: magic, version, header checksum, grid, sizes, payload
/// checksum and, when given, the robot model. Returns the header, the grid and the lengths of
/// the payload's parts (direction words, block intervals, azimuth cells).
pub fn check_bytes(
    bytes: &[u8],
    robot_hash: Option<u64>,
) -> Result<(Header, Grid, [usize; 3]), String> {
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
    if checksum(&bytes[..HEADER_BYTES - 8]) != header.header_checksum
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
    let parts = payload_layout(&grid);
    let payload: usize = parts.iter().sum();
    let expected = HEADER_BYTES + payload;
    if header.payload_bytes != payload as u64 || bytes.len() != expected {
        return Err(format!(
            "{} bytes, expected {expected}: truncated or padded",
            bytes.len()
        ));
    }
    if checksum(&bytes[HEADER_BYTES..]) != header.payload_checksum {
        return Err("damaged payload (checksum mismatch)".into());
    }
    if let Some(h) = robot_hash
        && h != header.robot_hash
    {
        return Err(format!(
            "built for another robot model (hash {:016x}, this robot {h:016x}); rebuild it",
            header.robot_hash
        ));
    }
    Ok((header, grid, parts))
}

/// Writes `map` to `path` atomically (temporary file, sync, rename).
pub fn write_map(map: &MapData, path: &Path) -> Result<(), MapFileError> {
    let [bits_len, az_len, cells_len] = payload_layout(&map.grid);
    let mut payload = vec![0u8; bits_len + az_len + cells_len];
    payload[..bits_len].copy_from_slice(bytemuck::cast_slice(&map.bits));
    payload[bits_len..bits_len + az_len].copy_from_slice(bytemuck::cast_slice(&map.azimuth));
    payload[bits_len + az_len..].copy_from_slice(bytemuck::cast_slice(&map.azimuth_cells));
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
        reserved: 0,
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
        payload_checksum: checksum(&payload),
        header_checksum: 0,
    };
    h.header_checksum = checksum(&bytemuck::bytes_of(&h)[..HEADER_BYTES - 8]);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map".into());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytemuck::bytes_of(&h))?;
        f.write_all(&payload)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(path, e));
    }
    Ok(())
}

/// A validated, memory-mapped map file.
#[derive(Debug)]
pub struct MapFile {
    mmap: Mmap,
    /// The header.
    pub header: Header,
    /// The grid it describes.
    pub grid: Grid,
    parts: [usize; 3],
}

impl MapFile {
    /// Opens and checks a map file: magic, version, header checksum, sizes, payload checksum and,
    /// when `robot_hash` is given, the robot model.
    pub fn open(path: &Path, robot_hash: Option<u64>) -> Result<MapFile, MapFileError> {
        let meta = std::fs::metadata(path).map_err(|e| io(path, e))?;
        if meta.is_dir() {
            return Err(invalid(path, "is a directory, not a map file"));
        }
        let file = File::open(path).map_err(|e| io(path, e))?;
        // SAFETY: the map is read-only and checked below; files we write are never changed in
        // place (they are replaced by rename).
        let mmap = unsafe { Mmap::map(&file) }.map_err(|e| io(path, e))?;
        let (header, grid, parts) = check_bytes(&mmap, robot_hash).map_err(|p| invalid(path, p))?;
        Ok(MapFile {
            mmap,
            header,
            grid,
            parts,
        })
    }

    /// Packed direction sets of all blocks.
    pub fn bits(&self) -> &[u64] {
        bytemuck::cast_slice(&self.mmap[HEADER_BYTES..HEADER_BYTES + self.parts[0]])
    }

    /// Azimuth intervals of all blocks.
    pub fn azimuth(&self) -> &[[f32; 2]] {
        let at = HEADER_BYTES + self.parts[0];
        bytemuck::cast_slice(&self.mmap[at..at + self.parts[1]])
    }

    /// Azimuth-cell intervals of all blocks (`grid::AZIMUTH_CELLS` per block).
    pub fn azimuth_cells(&self) -> &[[u8; 2]] {
        bytemuck::cast_slice(&self.mmap[HEADER_BYTES + self.parts[0] + self.parts[1]..])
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
        self.mmap.len()
    }
}
