"""The command line as a user runs it: list, run, plot, errors."""
import subprocess
import sys

import h5py
import numpy as np
import pytest

from cosim.cli import main


def test_scenarios_lists_the_benchmarks(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "benchmark-straight" in out and "benchmark-curved" in out


def test_run_writes_a_file_xarray_reads_and_plot_draws(tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    out = tmp_path / "curved.h5"
    assert main(["run", "benchmark-curved", "--t-end", "60", "-o", str(out), "-q"]) == 0
    with h5py.File(out, "r") as f:
        assert f["/connections/force"].shape == (121, 51)
        assert f["/vehicles/velocity"].attrs["units"] in ("m/s", b"m/s")
        assert f.attrs["complete"]
    ds = xr.open_dataset(out, engine="h5netcdf", group="connections")
    assert ds["force"].dims == ("time", "connection")
    ds.close()
    straight = tmp_path / "straight.h5"
    assert main(["run", "benchmark-straight", "--t-end", "60", "-o", str(straight), "-q"]) == 0
    figs = tmp_path / "figs"
    assert main(["plot", str(out), str(straight), "-o", str(figs)]) == 0
    names = {p.name for p in figs.iterdir()}
    assert {"speed_profile.png", "coupler_forces.png", "peak_force_along_train.png", "difference.png"} <= names


def test_bad_scenario_exits_1_with_a_clear_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('extends = "benchmark-straight"\n[vehicle_types.wagon]\nmass_t = -5.0\n')
    assert main(["run", str(bad), "-o", str(tmp_path / "x.h5"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "vehicle_types.wagon.mass_t: -5.0 is not allowed" in err


def test_module_entry_point_runs_as_a_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "cosim.cli", "scenarios"], capture_output=True, text=True)
    assert proc.returncode == 0 and "benchmark-curved" in proc.stdout


def test_run_parallel_flag_gives_the_sequential_results(tmp_path):
    """``--parallel`` steps the wagons in their own processes; under Jacobi the results are the sequential
    run's, bit for bit; the file says how it was run."""
    files = []
    for extra in ([], ["--parallel"]):
        out = tmp_path / f"run{len(extra)}.h5"
        assert main(["run", "benchmark-curved", "--detailed", "2,26", "--wagon", "standin", "--order", "jacobi",
                     "--t-end", "1", "-q", "-o", str(out)] + extra) == 0
        with h5py.File(out) as f:
            files.append(f["connections/force"][()])
            assert bool(f.attrs["parallel"]) == bool(extra) and f.attrs["iterations"] == 0
    assert np.abs(files[0]).max() > 1e3
    np.testing.assert_array_equal(files[0], files[1])
