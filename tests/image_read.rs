//! Image input for `calsim transport`: .npy (every supported dtype, C and
//! Fortran order), .tif stacks, .raw; the axis convention (axis 0 = x); and the
//! errors for bad images. A cross-check with numpy-written files runs when the
//! PyBaMM venv (which has numpy) is installed.

use calsim::engine::tools;
use calsim::io::image::{read_image, write_npy_mask, ImageOptions};
use calsim::model::VoxelGrid;
use ndarray::{Array2, Array3, ShapeBuilder};
use ndarray_npy::WriteNpyExt;
use std::path::Path;

/// A test pattern with distinct extents: solid where (i + 2j + 3k) % 5 == 0.
fn pattern(i: usize, j: usize, k: usize) -> bool {
    (i + 2 * j + 3 * k) % 5 == 0
}

const SHAPE: (usize, usize, usize) = (4, 3, 5);

fn check_pattern(g: &VoxelGrid) {
    assert_eq!(g.shape, [4, 3, 5]);
    for k in 0..5 {
        for j in 0..3 {
            for i in 0..4 {
                assert_eq!(g.is_solid(i, j, k), pattern(i, j, k), "({i},{j},{k})");
            }
        }
    }
}

fn write<T: ndarray_npy::WritableElement>(path: &Path, a: &Array3<T>) {
    a.write_npy(std::fs::File::create(path).unwrap()).unwrap();
}

#[test]
fn npy_every_dtype_and_order() {
    let d = tempfile::tempdir().unwrap();
    let o = ImageOptions::default();
    let p = d.path().join("a.npy");
    write(
        &p,
        &Array3::from_shape_fn(SHAPE, |(i, j, k)| pattern(i, j, k)),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    write(
        &p,
        &Array3::from_shape_fn(SHAPE, |(i, j, k)| u8::from(pattern(i, j, k)) * 255),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    write(
        &p,
        &Array3::from_shape_fn(SHAPE, |(i, j, k)| -(i8::from(pattern(i, j, k)))),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    write(
        &p,
        &Array3::from_shape_fn(SHAPE, |(i, j, k)| u16::from(pattern(i, j, k)) * 1000),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    write(
        &p,
        &Array3::from_shape_fn(
            SHAPE,
            |(i, j, k)| if pattern(i, j, k) { 0.5f32 } else { 0.0 },
        ),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    write(
        &p,
        &Array3::from_shape_fn(
            SHAPE,
            |(i, j, k)| if pattern(i, j, k) { 1.0f64 } else { 0.0 },
        ),
    );
    check_pattern(&read_image(&p, &o).unwrap());
    // Fortran order: same logical array, column-major bytes.
    let f = Array3::from_shape_fn(SHAPE.f(), |(i, j, k)| u8::from(pattern(i, j, k)));
    write(&p, &f);
    check_pattern(&read_image(&p, &o).unwrap());
    // --invert flips solid and pore.
    let g = read_image(
        &p,
        &ImageOptions {
            invert: true,
            ..o.clone()
        },
    )
    .unwrap();
    assert_eq!(g.is_solid(0, 0, 0), !pattern(0, 0, 0));
}

#[test]
fn npy_errors_name_the_problem() {
    let d = tempfile::tempdir().unwrap();
    let o = ImageOptions::default();
    let p = d.path().join("bad.npy");
    Array2::<u8>::zeros((3, 3))
        .write_npy(std::fs::File::create(&p).unwrap())
        .unwrap();
    let e = read_image(&p, &o).unwrap_err();
    assert!(e.to_string().contains("3D") && e.exit_code() == 2, "{e}");
    write(&p, &Array3::<i64>::zeros(SHAPE));
    let e = read_image(&p, &o).unwrap_err();
    assert!(
        e.to_string().contains("dtype") && e.to_string().contains("<i8"),
        "{e}"
    );
    write(&p, &Array3::<u8>::ones(SHAPE));
    let e = read_image(&p, &o).unwrap_err();
    assert!(e.to_string().contains("all solid"), "{e}");
    write(&p, &Array3::<u8>::zeros(SHAPE));
    let e = read_image(&p, &o).unwrap_err();
    assert!(e.to_string().contains("all pore"), "{e}");
    std::fs::write(&p, b"P5 this is a PGM, not an npy").unwrap();
    let e = read_image(&p, &o).unwrap_err();
    assert!(
        e.to_string().contains("not a NumPy") && e.to_string().contains("bad.npy"),
        "{e}"
    );
    let e = read_image(&d.path().join("x.png"), &o).unwrap_err();
    assert!(e.to_string().contains("extension"), "{e}");
    // A path that does not exist, or a directory, is bad input (exit 2), not an I/O failure.
    for name in ["missing.npy", "missing.tif", "missing.raw"] {
        let opts = if name.ends_with(".raw") {
            ImageOptions {
                raw_shape: Some([3, 4, 5]),
                raw_dtype: Some("u8".into()),
                ..ImageOptions::default()
            }
        } else {
            ImageOptions::default()
        };
        let e = read_image(&d.path().join(name), &opts).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        assert!(
            e.to_string().contains(name) && e.to_string().contains("does not exist"),
            "{e}"
        );
    }
    for name in ["stack.npy", "stack.tif"] {
        let dir = d.path().join(name);
        std::fs::create_dir(&dir).unwrap();
        let e = read_image(&dir, &o).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        assert!(e.to_string().contains("is a directory"), "{e}");
    }
}

#[test]
fn tiff_stack_pages_are_x() {
    use tiff::encoder::{colortype, TiffEncoder};
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.tif");
    {
        let mut enc = TiffEncoder::new(std::fs::File::create(&p).unwrap()).unwrap();
        for i in 0..SHAPE.0 {
            // Page i: rows are y (height 3), columns are z (width 5).
            let mut px = Vec::new();
            for j in 0..SHAPE.1 {
                for k in 0..SHAPE.2 {
                    px.push(u8::from(pattern(i, j, k)));
                }
            }
            enc.write_image::<colortype::Gray8>(SHAPE.2 as u32, SHAPE.1 as u32, &px)
                .unwrap();
        }
    }
    check_pattern(&read_image(&p, &ImageOptions::default()).unwrap());
    // An RGB page is rejected with the fix.
    let q = d.path().join("rgb.tiff");
    {
        let mut enc = TiffEncoder::new(std::fs::File::create(&q).unwrap()).unwrap();
        enc.write_image::<colortype::RGB8>(2, 2, &[0u8; 12])
            .unwrap();
    }
    let e = read_image(&q, &ImageOptions::default()).unwrap_err();
    assert!(e.to_string().contains("minisblack"), "{e}");
    std::fs::write(&q, b"not a tiff at all").unwrap();
    let e = read_image(&q, &ImageOptions::default()).unwrap_err();
    assert!(e.to_string().contains("TIFF") && e.exit_code() == 2, "{e}");
}

#[test]
fn raw_needs_shape_and_dtype() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("a.raw");
    let mut bytes = Vec::new();
    for i in 0..SHAPE.0 {
        for j in 0..SHAPE.1 {
            for k in 0..SHAPE.2 {
                bytes.extend_from_slice(
                    &(if pattern(i, j, k) { 2.0f32 } else { 0.0 }).to_le_bytes(),
                );
            }
        }
    }
    std::fs::write(&p, &bytes).unwrap();
    let o = ImageOptions {
        invert: false,
        raw_shape: Some([4, 3, 5]),
        raw_dtype: Some("f32".into()),
    };
    check_pattern(&read_image(&p, &o).unwrap());
    let e = read_image(
        &p,
        &ImageOptions {
            raw_shape: Some([4, 3, 6]),
            ..o.clone()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("bytes"), "{e}");
    let e = read_image(
        &p,
        &ImageOptions {
            raw_dtype: None,
            ..o.clone()
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("--dtype") && e.exit_code() == 2,
        "{e}"
    );
    let e = read_image(
        &p,
        &ImageOptions {
            raw_dtype: Some("i64".into()),
            ..o
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("not supported"), "{e}");
}

#[test]
fn solid_mask_round_trips_and_numpy_agrees() {
    let d = tempfile::tempdir().unwrap();
    let mut g = VoxelGrid::new_pore([4, 3, 5], 1e-6);
    for k in 0..5 {
        for j in 0..3 {
            for i in 0..4 {
                let idx = g.index(i, j, k);
                g.solid[idx] = pattern(i, j, k);
            }
        }
    }
    let p = d.path().join("pore/0/solid.npy");
    write_npy_mask(&g, &p).unwrap();
    check_pattern(&read_image(&p, &ImageOptions::default()).unwrap());

    // numpy's view of the same file: shape (4, 3, 5), a[i, j, k] = pattern.
    let Some(py) = tools::require_or_skip(
        "pybamm",
        "solid_mask_round_trips_and_numpy_agrees (numpy part)",
    ) else {
        return;
    };
    let script = format!(
        "import numpy as np\n\
         a = np.load(r'{}')\n\
         i, j, k = np.indices(a.shape)\n\
         assert a.shape == (4, 3, 5) and a.dtype == np.uint8, (a.shape, a.dtype)\n\
         assert ((a == 1) == ((i + 2*j + 3*k) % 5 == 0)).all()\n\
         np.save(r'{}', ((i + 2*j + 3*k) % 5 == 0).astype(np.float64))\n",
        p.display(),
        d.path().join("np.npy").display()
    );
    let out = std::process::Command::new(py)
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    check_pattern(&read_image(&d.path().join("np.npy"), &ImageOptions::default()).unwrap());
}

/// NaN voxels are refused in every float format (they would otherwise count as solid),
/// naming how many there are and where the first one is (x = axis 0 = tiff page).
#[test]
fn nan_voxels_are_refused_with_their_position() {
    use tiff::encoder::{colortype, TiffEncoder};
    let d = tempfile::tempdir().unwrap();
    let mut a =
        Array3::<f32>::from_shape_fn(SHAPE, |(i, j, k)| f32::from(u8::from(pattern(i, j, k))));
    a[[2, 1, 4]] = f32::NAN;
    a[[3, 0, 0]] = f32::NAN;
    let expect = |e: calsim::Error| {
        assert_eq!(e.exit_code(), 2, "{e}");
        let m = e.to_string();
        assert!(
            m.contains("2 voxel(s) are NaN") && m.contains("x = 2, y = 1, z = 4"),
            "{m}"
        );
    };

    let npy = d.path().join("a.npy");
    write(&npy, &a);
    expect(read_image(&npy, &ImageOptions::default()).unwrap_err());
    write(&npy, &a.mapv(f64::from));
    expect(read_image(&npy, &ImageOptions::default()).unwrap_err());

    let raw = d.path().join("a.raw");
    let bytes: Vec<u8> = a.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(&raw, bytes).unwrap();
    let o = ImageOptions {
        invert: false,
        raw_shape: Some([4, 3, 5]),
        raw_dtype: Some("f32".into()),
    };
    expect(read_image(&raw, &o).unwrap_err());

    let tif = d.path().join("a.tif");
    {
        let mut enc = TiffEncoder::new(std::fs::File::create(&tif).unwrap()).unwrap();
        for i in 0..SHAPE.0 {
            let page: Vec<f32> = a.index_axis(ndarray::Axis(0), i).iter().copied().collect();
            enc.write_image::<colortype::Gray32Float>(SHAPE.2 as u32, SHAPE.1 as u32, &page)
                .unwrap();
        }
    }
    expect(read_image(&tif, &ImageOptions::default()).unwrap_err());

    // The same image without NaN reads as the pattern.
    a[[2, 1, 4]] = 0.0;
    a[[3, 0, 0]] = f32::from(u8::from(pattern(3, 0, 0)));
    write(&npy, &a);
    check_pattern(&read_image(&npy, &ImageOptions::default()).unwrap());
}
