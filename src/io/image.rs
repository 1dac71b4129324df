//! 3D solid/pore images for `calsim transport`, and the pore stage's `solid.npy`.
//!
//! Formats (DESIGN.md, pinned): `.npy` (bool, u8, i8, u16, f32, f64; C or
//! Fortran order), `.tif`/`.tiff` multi-page greyscale stacks, `.raw` with an
//! explicit shape and dtype. Nonzero = solid unless `invert`. Array axis 0 is x,
//! 1 is y, 2 is z (numpy C order, the PoreSpy convention); a tiff stack is read
//! as `tifffile.imread` reads it: page index = axis 0 = x, page row = y, page
//! column = z. Images are transposed on load into the x-fastest [`VoxelGrid`].
//!
//! Errors name the file and what to do: unsupported dtype, not 3D, all solid or
//! all pore, NaN voxels in a float image (counted, the first one located), or
//! content that does not match the extension.
//!
//! [`read_image`] reads a file; [`grid_from_array`] takes an array already in memory (any
//! [`ImageElement`] type) through the same checks and messages; [`read_npy_mask`] reads a
//! `.npy` mask without the content checks (all solid is a valid pore-stage image).

use super::user_file::{open_user_file, read_user_file};
use crate::model::VoxelGrid;
use crate::{Error, Result};
use ndarray::{Array3, ArrayD};
use ndarray_npy::{ReadNpyExt, WriteNpyExt};
use std::path::Path;

/// How to read an image.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImageOptions {
    /// Zero = solid instead of nonzero = solid.
    pub invert: bool,
    /// `.raw` only: NX, NY, NZ (C order, z fastest in the file).
    pub raw_shape: Option<[usize; 3]>,
    /// `.raw` only: one of bool, u8, i8, u16, f32, f64 (little endian).
    pub raw_dtype: Option<String>,
}

const DTYPES: &str = "bool, u8, i8, u16, f32, f64";

/// Read a 3D image into a grid with voxel size 1 (the caller sets the size).
pub fn read_image(path: &Path, opts: &ImageOptions) -> Result<VoxelGrid> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "raw" && (opts.raw_shape.is_some() || opts.raw_dtype.is_some()) {
        return Err(Error::Usage(format!(
            "--shape and --dtype describe a .raw file; {} carries its own shape and type \
             (leave them out, or rename a headerless file to .raw)",
            path.display()
        )));
    }
    let (shape, solid) =
        match ext.as_str() {
            "npy" => read_npy(path)?,
            "tif" | "tiff" => read_tiff(path)?,
            "raw" => read_raw(path, opts)?,
            _ => return Err(Error::input(
                path,
                "unknown image extension: use .npy, .tif/.tiff or .raw (with --shape and --dtype)",
            )),
        };
    checked_grid(path, shape, solid, opts.invert)
}

/// The shape and x-fastest solid mask of a `.npy` image, with the file checks of
/// [`read_image`] but none on its content: an all-solid or all-pore mask is returned as it
/// is (a fully compacted bed's pore image is all solid; its VTK file is still written).
pub fn read_npy_mask(path: &Path) -> Result<([usize; 3], Vec<bool>)> {
    read_npy(path)
}

/// An in-memory array (axis 0 = x, 1 = y, 2 = z, any memory order) as a grid with voxel size 1,
/// with the checks and messages of [`read_image`] (not 3D, an empty axis, NaN voxels, all
/// solid or all pore); `source` names the array in the messages. For callers that hold the
/// image already, such as the Python bindings.
pub fn grid_from_array<T: ImageElement>(
    source: &Path,
    arr: ndarray::ArrayViewD<'_, T>,
    invert: bool,
) -> Result<VoxelGrid> {
    let (shape, solid) = array_solid(source, arr)?;
    checked_grid(source, shape, solid, invert)
}

/// An element type of an image array: what counts as nonzero, and which values are NaN.
pub trait ImageElement {
    fn is_nonzero(&self) -> bool;
    fn is_nan(&self) -> bool {
        false
    }
}

macro_rules! integer_elements {
    ($($t:ty),*) => {$(
        impl ImageElement for $t {
            fn is_nonzero(&self) -> bool {
                *self != 0
            }
        }
    )*};
}
integer_elements!(u8, i8, u16, i16, u32, i32, u64, i64);

impl ImageElement for bool {
    fn is_nonzero(&self) -> bool {
        *self
    }
}

impl ImageElement for f32 {
    fn is_nonzero(&self) -> bool {
        *self != 0.0
    }
    fn is_nan(&self) -> bool {
        f32::is_nan(*self)
    }
}

impl ImageElement for f64 {
    fn is_nonzero(&self) -> bool {
        *self != 0.0
    }
    fn is_nan(&self) -> bool {
        f64::is_nan(*self)
    }
}

/// Shape and x-fastest solid mask of a 3D array view, NaN voxels refused.
fn array_solid<T: ImageElement>(
    path: &Path,
    arr: ndarray::ArrayViewD<'_, T>,
) -> Result<([usize; 3], Vec<bool>)> {
    let shape = shape3(path, arr.shape())?;
    // Logical (C) order whatever the memory order: element q is C-order element q.
    reject_nan(path, shape, arr.iter().map(ImageElement::is_nan))?;
    let arr = arr
        .into_dimensionality::<ndarray::Ix3>()
        .map_err(|e| Error::input(path, format!("cannot read the array as 3D: {e}")))?;
    let [nx, ny, _] = shape;
    let mut solid = vec![false; shape.iter().product()];
    for ((i, j, k), v) in arr.indexed_iter() {
        solid[i + nx * (j + ny * k)] = v.is_nonzero();
    }
    Ok((shape, solid))
}

/// Apply `invert` and refuse an image without pore or without solid.
fn checked_grid(
    path: &Path,
    shape: [usize; 3],
    solid: Vec<bool>,
    invert: bool,
) -> Result<VoxelGrid> {
    let solid: Vec<bool> = if invert {
        solid.into_iter().map(|s| !s).collect()
    } else {
        solid
    };
    let n_solid = solid.iter().filter(|s| **s).count();
    let hint = if invert {
        "check --invert (zero = solid with it)"
    } else {
        "nonzero voxels are solid; use --invert if zero marks the solid"
    };
    if n_solid == solid.len() {
        return Err(Error::input(
            path,
            format!("the image is all solid: no pore space to flow through ({hint})"),
        ));
    }
    if n_solid == 0 {
        return Err(Error::input(
            path,
            format!("the image is all pore: no solid phase ({hint})"),
        ));
    }
    Ok(VoxelGrid {
        shape,
        voxel_size_m: 1.0,
        origin_m: [0.0; 3],
        solid,
    })
}

/// C-order (axis 2 fastest) flat data of shape [n0, n1, n2] → x-fastest.
fn c_order_to_grid(shape: [usize; 3], c_order: impl Fn(usize) -> bool) -> Vec<bool> {
    let [nx, ny, nz] = shape;
    let mut out = vec![false; nx * ny * nz];
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                out[i + nx * (j + ny * k)] = c_order((i * ny + j) * nz + k);
            }
        }
    }
    out
}

fn shape3(path: &Path, shape: &[usize]) -> Result<[usize; 3]> {
    match shape {
        [a, b, c] if *a > 0 && *b > 0 && *c > 0 => Ok([*a, *b, *c]),
        [_, _, _] => Err(Error::input(path, format!("the image has an empty axis: shape {shape:?}"))),
        _ => Err(Error::input(
            path,
            format!(
                "expected a 3D array (x, y, z), found {}D with shape {shape:?}; stack 2D slices into a 3D array",
                shape.len()
            ),
        )),
    }
}

/// What an .npy header says: the dtype `descr`, the `shape`, and where the data start.
struct NpyHeader {
    descr: String,
    shape: Vec<usize>,
    data_offset: usize,
}

/// Parse an .npy header, checking the magic.
fn npy_header(path: &Path, bytes: &[u8]) -> Result<NpyHeader> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(Error::input(
            path,
            "not a NumPy .npy file (bad magic); save it with numpy.save",
        ));
    }
    let (len, off): (usize, usize) = if bytes[6] == 1 {
        (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10)
    } else {
        if bytes.len() < 12 {
            return Err(Error::input(path, "truncated .npy header"));
        }
        (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        )
    };
    let header = bytes
        .get(off..off.saturating_add(len))
        .map(|h| String::from_utf8_lossy(h).into_owned())
        .ok_or_else(|| Error::input(path, "truncated .npy header"))?;
    let at = header
        .find("'descr'")
        .ok_or_else(|| Error::input(path, "the .npy header has no 'descr'"))?;
    let rest = &header[at + 7..];
    let q0 = rest.find('\'').map(|p| p + 1);
    let q1 = q0.and_then(|q| rest[q..].find('\'').map(|p| p + q));
    let descr = match (q0, q1) {
        (Some(a), Some(b)) => rest[a..b].to_string(),
        _ => return Err(Error::input(path, "cannot parse the .npy dtype")),
    };
    let bad_shape = || Error::input(path, "cannot parse the .npy shape");
    let at = header.find("'shape'").ok_or_else(bad_shape)?;
    let rest = &header[at + 7..];
    let (p0, p1) = match (rest.find('('), rest.find(')')) {
        (Some(a), Some(b)) if b > a => (a, b),
        _ => return Err(bad_shape()),
    };
    let shape = rest[p0 + 1..p1]
        .split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<usize>().map_err(|_| bad_shape()))
        .collect::<Result<Vec<usize>>>()?;
    Ok(NpyHeader {
        descr,
        shape,
        data_offset: off + len,
    })
}

/// Refuse an image whose stated shape needs more data than the file holds, before any
/// allocation of that shape (a header can claim 10¹⁵ voxels in a 4 KB file).
fn check_data_size(path: &Path, shape: &[usize], item_bytes: usize, have: usize) -> Result<()> {
    let need = shape
        .iter()
        .try_fold(item_bytes, |acc, &n| acc.checked_mul(n));
    match need {
        Some(need) if need <= have => Ok(()),
        _ => Err(Error::input(
            path,
            format!(
                "the header states shape {shape:?} ({} bytes of data) but the file holds {have} \
                 bytes after it: the file is truncated or its header is wrong; save it again \
                 with numpy.save",
                need.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string()),
            ),
        )),
    }
}

/// Refuse an image with NaN voxels: "nonzero = solid" would silently call them
/// solid, but a NaN is usually a masked or failed region of a reconstruction,
/// which the user should decide about. `is_nan` yields, in C order, whether each element is NaN.
fn reject_nan(path: &Path, shape: [usize; 3], is_nan: impl Iterator<Item = bool>) -> Result<()> {
    match nan_scan(is_nan) {
        None => Ok(()),
        Some((q, count)) => {
            let first = [
                q / (shape[1] * shape[2]),
                (q / shape[2]) % shape[1],
                q % shape[2],
            ];
            Err(nan_error(path, count, first))
        }
    }
}

/// The index of the first NaN element among `is_nan` and how many there are, if any.
fn nan_scan(is_nan: impl Iterator<Item = bool>) -> Option<(usize, usize)> {
    let mut nans = is_nan.enumerate().filter(|(_, nan)| *nan);
    nans.next().map(|(first, _)| (first, 1 + nans.count()))
}

fn nan_error(path: &Path, count: usize, [x, y, z]: [usize; 3]) -> Error {
    Error::input(
        path,
        format!(
            "{count} voxel(s) are NaN (the first at x = {x}, y = {y}, z = {z}); say which \
             phase they are, e.g. numpy.nan_to_num(arr, nan=1.0) for solid"
        ),
    )
}

fn npy_typed<T>(path: &Path, bytes: &[u8]) -> Result<([usize; 3], Vec<bool>)>
where
    T: ndarray_npy::ReadableElement + ImageElement,
{
    let arr = ArrayD::<T>::read_npy(bytes)
        .map_err(|e| Error::input(path, format!("cannot read the .npy array: {e}")))?;
    array_solid(path, arr.view())
}

fn read_npy(path: &Path) -> Result<([usize; 3], Vec<bool>)> {
    let bytes = read_user_file(path, "image")?;
    let header = npy_header(path, &bytes)?;
    let item_bytes = match header.descr.as_str() {
        "<f8" | ">f8" => 8,
        "<f4" | ">f4" => 4,
        "<u2" | ">u2" => 2,
        _ => 1,
    };
    let have = bytes.len().saturating_sub(header.data_offset);
    check_data_size(path, &header.shape, item_bytes, have)?;
    match header.descr.as_str() {
        "|b1" => npy_typed::<bool>(path, &bytes),
        "|u1" => npy_typed::<u8>(path, &bytes),
        "|i1" => npy_typed::<i8>(path, &bytes),
        "<u2" | ">u2" => npy_typed::<u16>(path, &bytes),
        "<f4" | ">f4" => npy_typed::<f32>(path, &bytes),
        "<f8" | ">f8" => npy_typed::<f64>(path, &bytes),
        other => Err(Error::input(
            path,
            format!("unsupported .npy dtype '{other}'; use one of {DTYPES} (e.g. arr.astype(numpy.uint8))"),
        )),
    }
}

fn tiff_err(path: &Path, e: tiff::TiffError) -> Error {
    Error::input(path, format!("not a readable TIFF stack: {e}"))
}

fn read_tiff(path: &Path) -> Result<([usize; 3], Vec<bool>)> {
    use tiff::decoder::{Decoder, DecodingResult};
    let f = open_user_file(path, "image")?;
    let mut dec = Decoder::new(std::io::BufReader::new(f)).map_err(|e| tiff_err(path, e))?;
    let mut pages: Vec<Vec<bool>> = Vec::new();
    let mut dims = None;
    let (mut nan_count, mut first_nan) = (0, None);
    loop {
        let ct = dec.colortype().map_err(|e| tiff_err(path, e))?;
        if !matches!(ct, tiff::ColorType::Gray(_)) {
            return Err(Error::input(
                path,
                format!(
                    "page {} is {ct:?}, not greyscale; write the stack with \
                     tifffile.imwrite(path, arr, photometric='minisblack')",
                    pages.len()
                ),
            ));
        }
        let (w, h) = dec.dimensions().map_err(|e| tiff_err(path, e))?;
        if *dims.get_or_insert((w, h)) != (w, h) {
            return Err(Error::input(
                path,
                format!("page {} is {w}x{h}, unlike the first page", pages.len()),
            ));
        }
        let img = dec.read_image().map_err(|e| tiff_err(path, e))?;
        let page_nans = match &img {
            DecodingResult::F32(v) => nan_scan(v.iter().map(|x| x.is_nan())),
            DecodingResult::F64(v) => nan_scan(v.iter().map(|x| x.is_nan())),
            _ => None,
        };
        if let Some((q, count)) = page_nans {
            // Page = x, row = y, column = z (tifffile.imread's axis order).
            first_nan.get_or_insert([pages.len(), q / w as usize, q % w as usize]);
            nan_count += count;
        }
        let page: Vec<bool> = match img {
            DecodingResult::U8(v) => v.iter().map(|x| *x != 0).collect(),
            DecodingResult::U16(v) => v.iter().map(|x| *x != 0).collect(),
            DecodingResult::U32(v) => v.iter().map(|x| *x != 0).collect(),
            DecodingResult::I8(v) => v.iter().map(|x| *x != 0).collect(),
            DecodingResult::I16(v) => v.iter().map(|x| *x != 0).collect(),
            DecodingResult::F32(v) => v.iter().map(|x| *x != 0.0).collect(),
            DecodingResult::F64(v) => v.iter().map(|x| *x != 0.0).collect(),
            _ => {
                return Err(Error::input(
                    path,
                    format!("unsupported TIFF sample type; use one of {DTYPES}"),
                ))
            }
        };
        pages.push(page);
        if !dec.more_images() {
            break;
        }
        dec.next_image().map_err(|e| tiff_err(path, e))?;
    }
    if let Some(first) = first_nan {
        return Err(nan_error(path, nan_count, first));
    }
    let (w, h) = dims.unwrap_or((0, 0));
    // tifffile.imread: array[page, row, col]; rows are width-fastest.
    let shape = shape3(path, &[pages.len(), h as usize, w as usize])?;
    let per_page = shape[1] * shape[2];
    Ok((
        shape,
        c_order_to_grid(shape, |q| pages[q / per_page][q % per_page]),
    ))
}

fn read_raw(path: &Path, opts: &ImageOptions) -> Result<([usize; 3], Vec<bool>)> {
    let shape = opts.raw_shape.ok_or_else(|| {
        Error::Usage(format!(
            "{}: a .raw image needs --shape NX,NY,NZ",
            path.display()
        ))
    })?;
    let dtype = opts.raw_dtype.as_deref().ok_or_else(|| {
        Error::Usage(format!(
            "{}: a .raw image needs --dtype ({DTYPES})",
            path.display()
        ))
    })?;
    let size = match dtype {
        "bool" | "u8" | "i8" => 1,
        "u16" => 2,
        "f32" => 4,
        "f64" => 8,
        other => {
            return Err(Error::Usage(format!(
                "--dtype {other} is not supported; use one of {DTYPES}"
            )))
        }
    };
    let shape = shape3(path, &shape)?;
    // The size check comes before the read, with checked arithmetic: --shape may be huge.
    let have = open_user_file(path, "image")?
        .metadata()
        .map_err(|e| Error::io(path, e))?
        .len();
    let need = shape
        .iter()
        .try_fold(size as u64, |acc, &n| acc.checked_mul(n as u64));
    if need != Some(have) {
        return Err(Error::input(
            path,
            format!(
                "file has {have} bytes but --shape {}x{}x{} with --dtype {dtype} needs {}",
                shape[0],
                shape[1],
                shape[2],
                need.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string())
            ),
        ));
    }
    let bytes = read_user_file(path, "image")?;
    let n = shape[0] * shape[1] * shape[2];
    // Floats as f64 (exact for f32); integers only need "any byte nonzero".
    let float = |q: usize| -> Option<f64> {
        let b = &bytes[q * size..(q + 1) * size];
        match dtype {
            "f32" => Some(f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64),
            "f64" => Some(f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))),
            _ => None,
        }
    };
    reject_nan(
        path,
        shape,
        (0..n).map(|q| float(q).is_some_and(f64::is_nan)),
    )?;
    let nonzero = |q: usize| -> bool {
        match float(q) {
            Some(v) => v != 0.0,
            None => bytes[q * size..(q + 1) * size].iter().any(|x| *x != 0),
        }
    };
    Ok((shape, c_order_to_grid(shape, nonzero)))
}

/// Write the solid mask as a u8 .npy (1 = solid), C order, axis 0 = x.
pub fn write_npy_mask(grid: &VoxelGrid, path: &Path) -> Result<()> {
    let [nx, ny, nz] = grid.shape;
    let arr = Array3::from_shape_fn((nx, ny, nz), |(i, j, k)| u8::from(grid.is_solid(i, j, k)));
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    let f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    arr.write_npy(std::io::BufWriter::new(f))
        .map_err(|e| Error::io(path, std::io::Error::other(e.to_string())))?;
    Ok(())
}
