//! LAS 1.0–1.4 and LAZ through the `las` crate (LASzip through its `laz` feature). The crate
//! applies each header's scale and offset; points are read in chunks so a header's point count
//! never drives an allocation by itself, and an uncompressed file shorter than its header's count
//! is refused with the byte offset where its records end. Writes LAS 1.2 (LAZ where the
//! extension says so), point format 0, at 0.1 µm resolution where the extent allows.

use super::builder::CloudBuilder;
use super::{CloudError, FormatRead, Location, ReaderSettings};
use crate::cloud::PointCloud;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// Points decoded per call, at most; the chunk is also kept under [`CHUNK_BYTES`].
const CHUNK_POINTS: u64 = 1 << 16;
/// Bytes of point records decoded per call, at most (a corrupt header can claim 64 KiB records).
const CHUNK_BYTES: u64 = 16 << 20;

fn library_error(path: &Path, e: impl std::fmt::Display) -> CloudError {
    CloudError::Library {
        path: path.to_path_buf(),
        format: "LAS/LAZ",
        message: e.to_string(),
    }
}

/// Offset to point data and record length from the public header block (LAS 1.0–1.4 layout);
/// leaves `source` at its start.
fn raw_layout(path: &Path, source: &mut (impl Read + Seek)) -> Result<(u64, u64), CloudError> {
    let mut head = [0u8; 107];
    source.read_exact(&mut head).map_err(|_| {
        CloudError::parse(
            path,
            Location::Byte(0),
            "a LAS public header block (at least 107 bytes)",
            "a shorter file",
        )
    })?;
    source
        .seek(SeekFrom::Start(0))
        .map_err(|e| CloudError::io(path, e))?;
    let file_len = source
        .seek(SeekFrom::End(0))
        .and_then(|n| source.seek(SeekFrom::Start(0)).map(|_| n))
        .map_err(|e| CloudError::io(path, e))?;
    let (major, minor) = (head[24], head[25]);
    if major != 1 || minor > 4 {
        return Err(CloudError::parse(
            path,
            Location::Byte(24),
            "LAS version 1.0 to 1.4",
            format!("version {major}.{minor} (not a LAS file, or a damaged one)"),
        ));
    }
    let header_size = u16::from_le_bytes(head[94..96].try_into().expect("2 bytes")) as u64;
    let smallest = match minor {
        0..=2 => 227,
        3 => 235,
        _ => 375,
    };
    if header_size < smallest || header_size > file_len {
        return Err(CloudError::parse(
            path,
            Location::Byte(94),
            format!("a LAS 1.{minor} header size of at least {smallest} bytes within the file's {file_len}"),
            format!("{header_size}"),
        ));
    }
    let offset = u32::from_le_bytes(head[96..100].try_into().expect("4 bytes")) as u64;
    if offset < header_size || offset > file_len {
        return Err(CloudError::parse(
            path,
            Location::Byte(96),
            format!("an offset to the point data between the header size {header_size} and the file size {file_len}"),
            format!("{offset}"),
        ));
    }
    let record_len = u16::from_le_bytes(head[105..107].try_into().expect("2 bytes")) as u64;
    Ok((offset, record_len))
}

/// Refuses a LAZ chunk table that declares more chunks than the file has bytes: the `laz` crate
/// allocates the table from that count before reading it. Leaves `source` at its start. Files
/// that are not chunked LAZ (no plausible table offset) are left to the crate.
fn check_laz_chunk_table(
    path: &Path,
    source: &mut (impl Read + Seek),
    point_data: u64,
    file_len: u64,
) -> Result<(), CloudError> {
    let mut word = [0u8; 8];
    let mut read_at = |at: u64, buf: &mut [u8]| -> bool {
        source.seek(SeekFrom::Start(at)).is_ok() && source.read_exact(buf).is_ok()
    };
    // Only compressed files: bit 7 of the point format id (byte 104).
    let mut id = [0u8; 1];
    if !read_at(104, &mut id) || id[0] & 0x80 == 0 || !read_at(point_data, &mut word) {
        source
            .seek(SeekFrom::Start(0))
            .map_err(|e| CloudError::io(path, e))?;
        return Ok(());
    }
    let mut table = i64::from_le_bytes(word);
    if table == -1 && file_len >= 8 && read_at(file_len - 8, &mut word) {
        // The writer could not seek back: the offset is in the last 8 bytes.
        table = i64::from_le_bytes(word);
    }
    if table > 0 && (table as u64).saturating_add(8) <= file_len && read_at(table as u64, &mut word)
    {
        let chunks = u32::from_le_bytes(word[4..8].try_into().expect("4 bytes")) as u64;
        if chunks > file_len {
            return Err(CloudError::parse(
                path,
                Location::Byte(table as u64 + 4),
                format!("a LAZ chunk count the file's {file_len} bytes can hold"),
                format!("{chunks} chunks"),
            ));
        }
    }
    source
        .seek(SeekFrom::Start(0))
        .map_err(|e| CloudError::io(path, e))?;
    Ok(())
}

/// Refuses LAS 1.4 extended VLRs that claim more bytes than the file holds: the `las` crate
/// allocates each record's length (a u64) before reading it. Leaves `source` at its start.
fn check_evlrs(
    path: &Path,
    source: &mut (impl Read + Seek),
    file_len: u64,
) -> Result<(), CloudError> {
    let mut head = [0u8; 247];
    let ok = source.read_exact(&mut head).is_ok();
    let result = (|| {
        let header_size = u16::from_le_bytes([head[94], head[95]]);
        if !ok || head[24] != 1 || head[25] < 4 || header_size < 247 {
            return Ok(());
        }
        let mut pos = u64::from_le_bytes(head[235..243].try_into().expect("8 bytes"));
        let count = u32::from_le_bytes(head[243..247].try_into().expect("4 bytes"));
        let mut evlr = [0u8; 60];
        for k in 0..count {
            if pos == 0 || pos.saturating_add(60) > file_len {
                return Err(CloudError::parse(
                    path,
                    Location::Byte(pos),
                    format!("extended VLR {k} of {count} within the file's {file_len} bytes"),
                    "a header past the end",
                ));
            }
            source
                .seek(SeekFrom::Start(pos))
                .map_err(|e| CloudError::io(path, e))?;
            source
                .read_exact(&mut evlr)
                .map_err(|e| CloudError::io(path, e))?;
            let len = u64::from_le_bytes(evlr[20..28].try_into().expect("8 bytes"));
            if len > file_len - pos - 60 {
                return Err(CloudError::parse(
                    path,
                    Location::Byte(pos + 20),
                    format!("an extended VLR length within the file's {file_len} bytes"),
                    format!("{len} bytes"),
                ));
            }
            pos += 60 + len;
        }
        Ok(())
    })();
    source
        .seek(SeekFrom::Start(0))
        .map_err(|e| CloudError::io(path, e))?;
    result
}

/// Refuses layered (LAS 1.4, point formats 6–10) LAZ chunks whose layer sizes do not fit the
/// chunk: the `laz` crate sizes a buffer from each u32 layer size before reading it, so a
/// corrupt size would allocate up to 4 GiB per layer. Leaves `source` at its start.
fn check_laz_layers(
    path: &Path,
    source: &mut (impl Read + Seek),
    point_data: u64,
    file_len: u64,
) -> Result<(), CloudError> {
    let rewind =
        |source: &mut dyn SeekStart| source.seek_start().map_err(|e| CloudError::io(path, e));
    let header = las::Header::new(&mut *source);
    rewind(source)?;
    let Ok(header) = header else { return Ok(()) };
    let Some(vlr) = header
        .vlrs()
        .iter()
        .find(|v| v.user_id == laz::LazVlr::USER_ID && v.record_id == laz::LazVlr::RECORD_ID)
    else {
        return Ok(());
    };
    let Ok(laz_vlr) = laz::LazVlr::read_from(vlr.data.as_slice()) else {
        return Ok(());
    };
    let layers: u64 = laz_vlr
        .items()
        .iter()
        .map(|item| match item.item_type() {
            laz::LazItemType::Point14 => 9,
            laz::LazItemType::RGB14 | laz::LazItemType::WavePacket14 => 1,
            laz::LazItemType::RGBNIR14 => 2,
            laz::LazItemType::Byte14(n) => u64::from(n),
            _ => 0,
        })
        .sum();
    if layers == 0 {
        return Ok(()); // not layered: point-wise compression has no layer sizes
    }
    let table = laz::laszip::ChunkTable::read_from(&mut *source, &laz_vlr);
    rewind(source)?;
    let mut chunk_start = point_data + 8;
    // Without a readable chunk table the decoder still reads the first chunk, which cannot
    // extend past the end of the file.
    let byte_counts: Vec<u64> = match table {
        Ok(t) => (0..t.len()).map(|k| t[k].byte_count).collect(),
        Err(_) => vec![file_len.saturating_sub(chunk_start)],
    };
    let mut word = [0u8; 4];
    for (k, &bytes) in byte_counts.iter().enumerate() {
        if chunk_start.saturating_add(bytes) > file_len {
            rewind(source)?;
            return Err(CloudError::parse(
                path,
                Location::Byte(chunk_start),
                format!("LAZ chunk {k} within the file's {file_len} bytes"),
                format!("a chunk of {bytes} bytes"),
            ));
        }
        let sizes_at = chunk_start + laz_vlr.items_size() + 4;
        if source.seek(SeekFrom::Start(sizes_at)).is_err() {
            break;
        }
        let mut sum = 0u64;
        for layer in 0..layers {
            if source.read_exact(&mut word).is_err() {
                break;
            }
            let size = u64::from(u32::from_le_bytes(word));
            sum += size;
            if size > bytes || sum > bytes || sum > file_len {
                rewind(source)?;
                return Err(CloudError::parse(
                    path,
                    Location::Byte(sizes_at + 4 * layer),
                    format!("LAZ layer sizes that fit chunk {k} ({bytes} bytes)"),
                    format!("a layer of {size} bytes ({sum} bytes so far)"),
                ));
            }
        }
        chunk_start += bytes;
    }
    rewind(source)
}

/// Seeking back to the start through a `dyn` reference (so one closure serves every exit).
trait SeekStart {
    fn seek_start(&mut self) -> std::io::Result<()>;
}

impl<T: Seek + ?Sized> SeekStart for T {
    fn seek_start(&mut self) -> std::io::Result<()> {
        self.seek(SeekFrom::Start(0)).map(|_| ())
    }
}

thread_local! {
    static IN_DECODER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// True while a third-party decoder runs under the reader's panic guard on this thread: a
/// panic hook can stay silent then, since the panic becomes an error that names the file.
pub fn in_guarded_decoder() -> bool {
    IN_DECODER.with(|g| g.get())
}

/// Runs `f` (a call into the `las`/`laz` decoders), turning a panic on corrupt data (seen under
/// fuzzing: an index out of bounds in laz's arithmetic decoder) into an error at `record`.
fn guarded<T>(path: &Path, record: u64, f: impl FnOnce() -> T) -> Result<T, CloudError> {
    IN_DECODER.with(|g| g.set(true));
    let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    IN_DECODER.with(|g| g.set(false));
    out.map_err(|payload| {
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        CloudError::parse(
            path,
            Location::Record(record),
            "LAZ data the decoder can decompress",
            format!("corrupt compressed data (the decoder failed: {msg})"),
        )
    })
}

/// Reads a LAS or LAZ file (see the module docs).
pub(crate) fn read<R: Read + Seek + Send + Sync + 'static>(
    path: &Path,
    source: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    // laz's GPS-time decoder recurses once per "sequence switch" symbol, and corrupt data can
    // chain many of them before the input runs out (seen under fuzzing). Decoding on a thread
    // with a large stack (address space only; pages are used as the recursion needs them) lets
    // such input end in the decoder's end-of-data error instead of a stack overflow.
    const DECODER_STACK_BYTES: usize = 1 << 30;
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("las-decoder".into())
            .stack_size(DECODER_STACK_BYTES)
            .spawn_scoped(scope, || {
                read_on_this_thread(path, source, file_len, settings)
            })
            .map_err(|e| CloudError::io(path, e))?
            .join()
            .unwrap_or_else(|_| {
                Err(CloudError::Library {
                    path: path.to_path_buf(),
                    format: "LAS/LAZ",
                    message: "the decoder thread failed".into(),
                })
            })
    })
}

fn read_on_this_thread<R: Read + Seek + Send + Sync + 'static>(
    path: &Path,
    mut source: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    let (offset, record_len) = raw_layout(path, &mut source)?;
    check_evlrs(path, &mut source, file_len)?;
    check_laz_chunk_table(path, &mut source, offset, file_len)?;
    check_laz_layers(path, &mut source, offset, file_len)?;
    let mut reader =
        guarded(path, 0, || las::Reader::new(source))?.map_err(|e| library_error(path, e))?;
    let header = reader.header().clone();
    let format = *header.point_format();
    let declared = header.number_of_points();
    if !format.is_compressed {
        let available = file_len.saturating_sub(offset);
        let needed = declared.checked_mul(record_len);
        if needed.is_none_or(|n| n > available) {
            let whole = available / record_len.max(1);
            return Err(CloudError::parse(
                path,
                Location::Byte(offset + whole * record_len),
                format!("{declared} point records of {record_len} bytes (the header's count)"),
                format!("the end of the file after {whole} whole records"),
            ));
        }
    }
    let mut attribute_names: Vec<String> = vec!["intensity".into(), "classification".into()];
    if format.has_gps_time {
        attribute_names.push("gps_time".into());
    }
    if format.has_color {
        attribute_names.extend(["red".into(), "green".into(), "blue".into()]);
    }
    // The capacity bound: an uncompressed file was checked above; a LAZ file compresses each
    // record to at least a byte or so, so its size bounds the count it can hold.
    let capacity = declared.min(file_len) as usize;
    let mut builder = CloudBuilder::new(
        settings.scale_to_mm,
        &attribute_names,
        settings.keep_attributes,
        capacity.min(1 << 26),
    );
    let mut data = las::PointDataBuilder::new().for_header(&header).build();
    let chunk_points = CHUNK_POINTS.min(CHUNK_BYTES / record_len.max(1)).max(1);
    let mut read_so_far = 0u64;
    while read_so_far < declared {
        let n = guarded(path, read_so_far, || {
            reader.fill_points(chunk_points, &mut data)
        })?
        .map_err(|e| {
            CloudError::parse(
                path,
                Location::Record(read_so_far),
                format!("{declared} readable point records"),
                e.to_string(),
            )
        })?;
        if n == 0 {
            return Err(CloudError::parse(
                path,
                Location::Record(read_so_far),
                format!("{declared} point records (the header's count)"),
                "no more records",
            ));
        }
        let mut gps = data.gps_time().map(|it| it.collect::<Vec<_>>().into_iter());
        let mut rgb = data.rgb().map(|it| it.collect::<Vec<_>>().into_iter());
        let xyz = data.x().zip(data.y()).zip(data.z());
        for ((((x, y), z), intensity), class) in
            xyz.zip(data.intensity()).zip(data.classification())
        {
            let mut extra = [0.0f64; 6];
            let mut k = 2;
            extra[0] = intensity as f64;
            extra[1] = class as f64;
            if let Some(g) = gps.as_mut() {
                extra[k] = g.next().unwrap_or(f64::NAN);
                k += 1;
            }
            if let Some(c) = rgb.as_mut() {
                let (r, g, b) = c.next().unwrap_or((0, 0, 0));
                extra[k..k + 3].copy_from_slice(&[r as f64, g as f64, b as f64]);
                k += 3;
            }
            builder.push(x, y, z, extra[..k].iter().copied());
        }
        read_so_far += n;
    }
    let (cloud, dropped_non_finite) = builder.finish();
    let version = header.version();
    Ok(FormatRead {
        cloud,
        flavour: format!(
            "{} {}.{}, point format {}",
            if format.is_compressed { "LAZ" } else { "LAS" },
            version.major,
            version.minor,
            format.to_u8().unwrap_or(0) & 0x3f
        ),
        declared: Some(declared),
        attribute_names,
        dropped_non_finite,
        dropped_invalid: 0,
        warnings: Vec::new(),
    })
}

/// Smallest scale from 0.1 µm upwards that keeps every coordinate within the i32 range around
/// `offset`.
fn choose_scale(half_extent_mm: f64) -> f64 {
    let mut scale = 1e-4;
    while half_extent_mm / scale > 2.0e9 {
        scale *= 10.0;
    }
    scale
}

/// Writes `cloud` as LAS 1.2 point format 0 (LAZ when the extension is `.laz`), coordinates in
/// mm; an `intensity` attribute, where present, is stored clamped to 0..65535.
/// `cloud` as LAS 1.2 point format 0, LASzip-compressed when `compressed`. Encoded in memory:
/// the `las` crate's writer panics when it is dropped after a failed write (its `Drop` calls
/// `close().expect(..)`), which a full disk would trigger; writing to memory cannot fail that way.
pub(crate) fn encode(
    path: &Path,
    cloud: &PointCloud,
    compressed: bool,
) -> Result<Vec<u8>, CloudError> {
    let err = |e: las::Error| library_error(path, e);
    let bounds = cloud.bounds();
    let mut builder = las::Builder::from((1, 2));
    builder.generating_software = "flangecal".into();
    builder.point_format = las::point::Format::new(0).map_err(err)?;
    if let Some(b) = bounds {
        let c = b.center();
        let half = b.extent() / 2.0;
        let t = |c: f64, h: f64| las::Transform {
            scale: choose_scale(h),
            offset: c.round(),
        };
        builder.transforms = las::Vector {
            x: t(c.x, half.x),
            y: t(c.y, half.y),
            z: t(c.z, half.z),
        };
    }
    builder.point_format.is_compressed = compressed;
    let header = builder.into_header().map_err(err)?;
    let mut writer = las::Writer::new(std::io::Cursor::new(Vec::new()), header).map_err(err)?;
    let intensity = cloud.attribute("intensity");
    for (i, p) in cloud.points.iter().enumerate() {
        let point = las::Point {
            x: p.x,
            y: p.y,
            z: p.z,
            intensity: intensity.map_or(0, |a| a.values[i].clamp(0.0, 65535.0) as u16),
            ..Default::default()
        };
        writer.write_point(point).map_err(err)?;
    }
    Ok(writer.into_inner().map_err(err)?.into_inner())
}
