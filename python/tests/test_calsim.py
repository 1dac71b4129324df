"""The calsim Python package against the calsim CLI on the same arrays.

Run by scripts/test-python.sh on the installed wheel; the CLI is the binary named by
CALSIM_BIN (the script sets it), else the repository's target/{debug,release}/calsim.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import calsim

REPO = Path(__file__).resolve().parents[2]

# The fields compared between the CLI and Python: every computed quantity and count
# (timings and solver bookkeeping aside).
FIELDS = (
    "connected_porosity",
    "permeability_m2",
    "tortuosity_streamline",
    "tortuosity_hydraulic",
    "tortuosity_factor",
    "iterations",
    "converged",
    "cells",
)


def cli_binary():
    named = os.environ.get("CALSIM_BIN")
    candidates = [Path(named)] if named else [
        REPO / "target" / "debug" / "calsim",
        REPO / "target" / "release" / "calsim",
    ]
    for c in candidates:
        if c.is_file():
            return c
    pytest.fail(f"no calsim binary at {', '.join(map(str, candidates))}: run `cargo build` "
                "or set CALSIM_BIN")


def run_cli(*args):
    return subprocess.run([str(cli_binary()), *map(str, args)], capture_output=True, text=True)


def cli_transport(tmp_path, image, *args):
    path = tmp_path / "image.npy"
    np.save(path, image)
    done = run_cli("transport", path, "--voxel-size", "1e-6", "--json", *args)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def sc_array(n=24, solid_fraction=0.216):
    """One sphere centred in an n³ cube: the simple cubic array of Zick & Homsy."""
    r = n * (3 * solid_fraction / (4 * np.pi)) ** (1 / 3)
    c = np.arange(n) + 0.5 - n / 2
    x, y, z = np.meshgrid(c, c, c, indexing="ij")
    return (x**2 + y**2 + z**2 <= r**2).astype(np.uint8)


def overlapping_spheres(shape=(40, 36, 32), radius=4.0, porosity=0.5, seed=7):
    """PoreSpy-style random image (porespy.generators.overlapping_spheres): spheres at uniform
    random centres, periodic, as many as a Poisson process needs for the target porosity
    (ε = exp(−n V)). True = solid."""
    rng = np.random.default_rng(seed)
    shape = np.array(shape)
    count = int(round(-np.log(porosity) * shape.prod() / (4 / 3 * np.pi * radius**3)))
    grids = np.meshgrid(*(np.arange(s) + 0.5 for s in shape), indexing="ij")
    solid = np.zeros(tuple(shape), dtype=bool)
    for centre in rng.uniform(0, 1, (count, 3)) * shape:
        d2 = np.zeros(tuple(shape))
        for g, c, s in zip(grids, centre, shape):
            d = np.abs(g - c)
            d2 += np.minimum(d, s - d) ** 2
        solid |= d2 <= radius**2
    return solid


def assert_same_report(cli, py):
    assert py["shape"] == cli["shape"]
    assert py["voxel_size_m"] == cli["voxel_size_m"]
    assert py["porosity"] == cli["porosity"]
    assert py["directions"].keys() == cli["directions"].keys()
    for axis, c in cli["directions"].items():
        p = py["directions"][axis]
        for field in FIELDS:
            assert p[field] == c[field], (axis, field, p[field], c[field])
        for key in ("effective_transport_streamline", "effective_transport_factor"):
            assert p[key] == c[key], (axis, key)
        # The report has the CLI's names, all of them.
        assert p.keys() == c.keys()


def test_sc_array_equals_the_cli_to_the_last_digit(tmp_path):
    image = sc_array()
    cli = cli_transport(tmp_path, image)
    py = calsim.transport(image, 1e-6)
    assert_same_report(cli, py)
    # Zick & Homsy (1982): drag K = 2a²/(9 c k) = 7.442 at c = 0.216 (k the permeability,
    # a the sphere radius); the staircase sphere is within 3.3 % at N = 16 and 1.0 % at
    # N = 32 (docs/validation.md).
    a = 24e-6 * (3 * 0.216 / (4 * np.pi)) ** (1 / 3)
    drag = 2 * a**2 / (9 * 0.216 * py["directions"]["x"]["permeability_m2"])
    assert drag == pytest.approx(7.442, rel=0.04)
    # The cube's symmetry: the three directions agree to solver tolerance.
    ks = [py["directions"][a]["permeability_m2"] for a in "xyz"]
    assert max(ks) / min(ks) - 1 < 1e-4


def test_random_image_equals_the_cli(tmp_path):
    image = overlapping_spheres()
    cli = cli_transport(tmp_path, image, "--axes", "x,z", "--boundary", "inlet-outlet")
    py = calsim.transport(image, 1e-6, axes="xz", boundary="inlet-outlet")
    assert_same_report(cli, py)
    assert set(py["directions"]) == {"x", "z"}
    assert abs(py["porosity"] - 0.5) < 0.05


def test_fortran_order_gives_the_c_order_result(tmp_path):
    image = overlapping_spheres(seed=11).astype(np.float32)
    fortran = np.asfortranarray(image)
    assert fortran.flags.f_contiguous and not fortran.flags.c_contiguous
    py_c = calsim.transport(image, 1e-6, axes="y")
    py_f = calsim.transport(fortran, 1e-6, axes="y")
    assert_same_report(py_c, py_f)
    # np.save keeps the Fortran order (fortran_order: True); the CLI reads it as such.
    assert_same_report(cli_transport(tmp_path, fortran, "--axes", "y"), py_f)
    # A strided view is an image too.
    view = np.ascontiguousarray(np.repeat(image, 2, axis=1))[:, ::2, :]
    assert_same_report(py_c, calsim.transport(view, 1e-6, axes="y"))


def test_invert_and_bool_int_float_arrays_agree():
    image = sc_array(16)
    ref = calsim.transport(image, 1e-6, axes="x")
    variants = [
        (image.astype(bool), False),
        (image.astype(np.int64), False),
        (-image.astype(np.int16), False),
        (image * 2.5, False),
        ((1 - image).astype(np.uint16), True),
    ]
    for arr, invert in variants:
        assert_same_report(ref, calsim.transport(arr, 1e-6, axes="x", invert=invert))


def test_tortuosity_factor_is_the_clis_on_a_fully_connected_image(tmp_path):
    image = sc_array()
    cli = cli_transport(tmp_path, image, "--axes", "x")
    tf = calsim.tortuosity_factor(image, "x")
    assert tf["tau"] == cli["directions"]["x"]["tortuosity_factor"]
    assert tf["porosity"] == cli["porosity"]
    assert tf["D_eff"] == tf["porosity"] / tf["tau"]
    assert tf["converged"] and tf["iterations"] > 0
    assert calsim.tortuosity_factor(image, 0)["tau"] == tf["tau"]


def test_tortuosity_factor_counts_the_whole_pore_phase():
    # A closed pore (a solid shell in one corner) counts in ε but carries no flux.
    image = np.zeros((20, 20, 20), dtype=np.uint8)
    image[2:9, 2:9, 2:9] = 1
    image[4:7, 4:7, 4:7] = 0
    tf = calsim.tortuosity_factor(image, "z")
    assert tf["porosity"] == (8000 - 343 + 27) / 8000
    # Without the closed pore the same flux: τ_f scales with ε.
    closed = image.copy()
    closed[4:7, 4:7, 4:7] = 1
    tc = calsim.tortuosity_factor(closed, "z")
    assert tf["tau"] / tc["tau"] == pytest.approx(tf["porosity"] / tc["porosity"], rel=1e-9)


def bad_cases():
    nan = overlapping_spheres(shape=(8, 8, 8)).astype(np.float64)
    nan[1, 2, 3] = np.nan
    nan[4, 4, 4] = np.nan
    return {
        "2d": np.zeros((8, 8), dtype=np.uint8),
        "nan": nan,
        "all_solid": np.ones((6, 6, 6), dtype=bool),
        "all_pore": np.zeros((6, 6, 6), dtype=np.uint8),
    }


@pytest.mark.parametrize("case", sorted(bad_cases()))
def test_bad_arrays_raise_value_error_with_the_cli_message(tmp_path, case):
    image = bad_cases()[case]
    path = tmp_path / f"{case}.npy"
    np.save(path, image)
    done = run_cli("transport", path, "--voxel-size", "1e-6", "--json")
    assert done.returncode == 2, done.stderr
    assert done.stdout == ""
    cli_message = done.stderr.strip().removeprefix("error: ").replace(str(path), "array")
    with pytest.raises(ValueError) as raised:
        calsim.transport(image, 1e-6)
    assert str(raised.value) == cli_message
    with pytest.raises(ValueError) as raised:
        calsim.tortuosity_factor(image, "x")
    assert str(raised.value) == cli_message


def test_bad_options_raise_value_error():
    image = sc_array(8)
    with pytest.raises(ValueError, match="must be a positive length"):
        calsim.transport(image, -1.0)
    with pytest.raises(ValueError, match="is not x, y or z"):
        calsim.transport(image, 1e-6, axes="xw")
    with pytest.raises(ValueError, match="inlet-outlet"):
        calsim.transport(image, 1e-6, boundary="closed")
    with pytest.raises(TypeError):
        calsim.transport(image.astype(np.complex64), 1e-6)


def test_max_memory_refuses_with_the_estimate(tmp_path):
    image = sc_array(16)
    path = tmp_path / "sc.npy"
    np.save(path, image)
    done = run_cli("transport", path, "--voxel-size", "1e-6", "--max-memory", "1M")
    assert done.returncode == 2
    assert "needs about" in done.stderr and "--max-memory 1 MiB" in done.stderr
    with pytest.raises(ValueError) as raised:
        calsim.transport(image, 1e-6, max_memory=1 << 20)
    assert str(raised.value) == done.stderr.strip().removeprefix("error: ").replace(str(path), "array")
    # Enough memory: it runs.
    assert calsim.transport(image, 1e-6, axes="x", max_memory=1 << 30)["directions"]["x"]["permeability_m2"] > 0


def test_progress_sees_every_direction():
    seen = []
    calsim.transport(sc_array(12), 1e-6, axes="xy", progress=seen.append)
    assert seen[0] == "connectivity"
    assert "x done" in seen and "y done" in seen


def test_ctrl_c_interrupts_a_solve_and_the_next_one_runs():
    # A solve that takes tens of seconds in either build profile (random solid voxels, 88³,
    # three directions); SIGINT after 0.5 s.
    image = np.random.default_rng(3).random((88, 88, 88)) < 0.35
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            calsim.transport(image, 1e-6, threads=2)
    finally:
        timer.cancel()
    assert time.monotonic() - t0 < 5.0
    # The cancel request does not outlive the interrupted call.
    assert calsim.tortuosity_factor(sc_array(12), "x")["converged"]


def test_read_results_as_columns_and_as_a_dataframe(tmp_path, monkeypatch):
    results = tmp_path / "run" / "results"
    results.mkdir(parents=True)
    (results / "results.csv").write_text(
        "case,degree_pct,direction,permeability_m2,tortuosity_streamline\n"
        "demo,0,x,5.853e-13,1.0587\n"
        "demo,10,x,1.795e-13,\n"
    )
    try:
        import pandas
    except ImportError:
        pandas = None
    if pandas is not None:
        df = calsim.read_results(tmp_path / "run")
        assert list(df["degree_pct"]) == [0, 10]
        assert df["permeability_m2"][1] == 1.795e-13
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now fails
    cols = calsim.read_results(tmp_path / "run")
    assert cols["case"] == ["demo", "demo"]
    assert cols["degree_pct"] == [0, 10]
    assert cols["permeability_m2"] == [5.853e-13, 1.795e-13]
    assert cols["tortuosity_streamline"] == [1.0587, None]
    # A `collect -o DIR` directory is read directly; a directory without results says what to do.
    assert calsim.read_results(results)["direction"] == ["x", "x"]
    with pytest.raises(FileNotFoundError, match="calsim collect"):
        calsim.read_results(tmp_path)
