"""The LTD plots: files written, valid PNGs, overlay/difference only with two files, substitutes, bad input."""
import struct

import h5py
import numpy as np
import pytest
from matplotlib.image import imread

from cosim.errors import CosimError
from cosim.results.plots import plot_ltd, select_couplers, transition_spans
from cosim.results import ResultsWriter, open_results

SPEED = 20.0        # m/s, the leading vehicle's constant speed in the synthetic runs
T_END = 100.0       # s
# Crossed at 80-81.5 s (before the zoom on the last 15 %, 85-100 s) and at 90-91.5 s (inside it).
TRANSITIONS = ((1600.0, 1630.0), (1800.0, 1830.0))


def write_run(path, n_veh=6, curved=False, n_t=501):
    """A synthetic run: a train at constant speed, sinusoidal connection forces falling towards the tail."""
    n_conn = n_veh - 1
    types = ["coupler" if k % 2 == 0 else "drawbar" for k in range(n_conn)]
    labels = [f"{t} {k // 2 + 1}" for k, t in enumerate(types)]  # coupler 1, drawbar 1, coupler 2, ...
    vehicles = {"mass": np.full(n_veh, 1.0e5), "length": np.full(n_veh, 15.0),
                "type": ["locomotive"] + ["wagon"] * (n_veh - 1), "name": [f"v{i}" for i in range(n_veh)],
                "is_locomotive": np.arange(n_veh) == 0}
    connections = {"type": types, "label": labels, "front_vehicle": np.arange(n_conn),
                   "rear_vehicle": np.arange(n_conn) + 1}
    s = np.array([0.0, 1000.0, 1500.0, 2500.0])
    track = {"s": s, "speed_limit": np.array([22.2, 25.0, 16.7, 16.7]), "curvature": np.zeros(4),
             "transition_start": np.array([a for a, _ in TRANSITIONS]),
             "transition_end": np.array([b for _, b in TRANSITIONS])}
    t = np.linspace(T_END / (n_t - 1), T_END, n_t)
    lead = SPEED * t
    position = lead[:, None] - 16.0 * np.arange(n_veh)
    force = 1.0e5 * (1.0 - np.arange(n_conn) / n_conn) * np.sin(0.3 * t)[:, None]
    if curved:
        force = force + 2.0e4 * np.exp(-((t - 80.7) / 0.5) ** 2)[:, None]
    with ResultsWriter(path, scenario={"curved": curved}, vehicles=vehicles, connections=connections,
                       track=track) as w:
        for rows in np.array_split(np.arange(n_t), 3):
            k = len(rows)
            w.append(t[rows],
                     vehicles={"position": position[rows], "velocity": np.full((k, n_veh), SPEED),
                               "traction_force": np.zeros((k, n_veh)), "resistance_force": np.zeros((k, n_veh))},
                     connections={"force": force[rows], "deflection": force[rows] / 4.0e7},
                     energy={name: np.zeros(k) for name in
                             ("kinetic", "stored", "traction_work", "resistance_work", "dissipated")})
    return path


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    width, height = struct.unpack(">II", data[16:24])
    return width, height, len(data)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs")
    return write_run(d / "straight.h5"), write_run(d / "curved.h5", curved=True)


def test_two_files_give_five_valid_pngs(two_runs, tmp_path):
    written = plot_ltd(list(two_runs), tmp_path / "plots", labels=["straight", "curved"])
    names = [p.name for p in written]
    assert names == ["speed_profile.png", "coupler_forces.png", "coupler_forces_zoom.png",
                     "peak_force_along_train.png", "difference.png"]
    for path in written:
        width, height, size = png_size(path)
        assert (width, height) == (1200, 660) and size > 20_000, path
        image = imread(path)
        assert image.std() > 0.02, f"{path.name} looks blank"
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == sorted(names)


def test_difference_of_runs_with_other_output_instants(two_runs, tmp_path):
    coarse = write_run(tmp_path / "coarse.h5", curved=True, n_t=201)
    written = plot_ltd([two_runs[0], coarse], tmp_path)
    assert written[-1].name == "difference.png" and png_size(written[-1])[2] > 20_000


def test_one_file_has_no_difference_plot(two_runs, tmp_path):
    written = plot_ltd([two_runs[0]], tmp_path)
    assert [p.name for p in written] == ["speed_profile.png", "coupler_forces.png", "coupler_forces_zoom.png",
                                         "peak_force_along_train.png"]
    assert not (tmp_path / "difference.png").exists()


def test_plots_are_reproducible(two_runs, tmp_path):
    a = plot_ltd(list(two_runs), tmp_path / "a")
    b = plot_ltd(list(two_runs), tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]


def test_absent_coupler_is_replaced_by_the_nearest(two_runs):
    chosen, notes = select_couplers(open_results(two_runs[0]))
    assert chosen == [(2, "coupler 2"), (4, "coupler 3")]
    assert notes == ["coupler 14 absent: coupler 3 shown"]


def test_coupler_labels_found_in_a_long_train(tmp_path):
    chosen, notes = select_couplers(open_results(write_run(tmp_path / "long.h5", n_veh=30, n_t=20)))
    assert chosen == [(2, "coupler 2"), (26, "coupler 14")] and notes == []


def test_transition_spans_match_the_crossing_times(two_runs):
    spans = transition_spans(open_results(two_runs[0]))
    expected = [(a / SPEED, b / SPEED) for a, b in TRANSITIONS]
    assert np.allclose(spans, expected, atol=1e-9)


def test_bad_input_is_refused(two_runs, tmp_path):
    with pytest.raises(CosimError, match="does not exist"):
        plot_ltd([tmp_path / "missing.h5"], tmp_path)
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["x"] = np.zeros(3)
    with pytest.raises(CosimError, match="not a longtrain results file"):
        plot_ltd([tmp_path / "foreign.h5"], tmp_path)
    short = write_run(tmp_path / "short.h5", n_veh=4, n_t=30)
    with pytest.raises(CosimError, match="5 and 3 connections"):
        plot_ltd([two_runs[0], short], tmp_path)
    with pytest.raises(CosimError, match="2 labels for 1 files"):
        plot_ltd([two_runs[0]], tmp_path, labels=["a", "b"])
    with pytest.raises(CosimError, match="no results file"):
        plot_ltd([], tmp_path)
