"""``longtrain driver``: the schedule written into a scenario file keeps the file, bad targets and flags are
refused before the drive, each as one clear line."""
import pytest

from cosim.cli import main
from scenarios.loader import load_scenario

# A short scenario (2 km at 40 km/h: a drive of a few seconds) whose comments hold brackets everywhere, its
# [driver] table on the first line.
SHORT = """[driver]   # the driver ]
remote_delay_s = 3.0   # radio delay ] [
# Notch schedule [[t_s, notch], ...] ]
schedule = [
  [0, 1], [4, 2],  # first moves ]
]
# after the schedule ]

[consist]
front_position_m = 900.0   # ]

[track]
then_mirrored = false
sections = [
  { type = "straight", length_m = 2000.0, speed_limit_kmh = 40.0 },  # short ]
]
final_sections = []

[track.gradient]
s_km = [0.0]
gradient_permille = [0.0]
"""


def test_driver_write_keeps_the_file_and_loads_back(tmp_path, capsys):
    (tmp_path / "base.toml").write_text('extends = "benchmark-straight"\n')
    p = tmp_path / "short.toml"
    p.write_text('extends = "base.toml"   # beside this file ]\n' + SHORT)
    before = p.read_text().splitlines()
    assert main(["driver", str(p), "--write", str(p)]) == 0
    assert "notch moves written to" in capsys.readouterr().out
    after = p.read_text().splitlines()
    sc = load_scenario(p)
    sched = sc.driver.schedule
    assert len(sched.times) > 4 and max(sched.notches) >= 3 and sched.notches[-1] <= 0
    # every line but the schedule's is kept, comments included
    i = before.index("schedule = [")
    j = after.index("schedule = [")
    assert after[:j] == before[:i]
    assert after[after.index("]", j) + 1:] == before[before.index("]", i) + 1:]
    assert sc.driver.remote_delay == 3.0 and sc.track.length == 2000.0


@pytest.mark.parametrize("target, what", [
    (lambda d: d / "missing.toml", "does not exist"),
    (lambda d: d, "is a directory"),
    (lambda d: (d / "n.toml").write_text("[driver\n") and d / "n.toml", "not valid TOML"),
    (lambda d: (d / "nd.toml").write_text("[scenario]\n") and d / "nd.toml", r"has no \[driver\] table"),
])
def test_bad_write_target_is_refused_before_the_drive(tmp_path, capsys, monkeypatch, target, what):
    def no_drive(*a, **k):
        raise AssertionError("the schedule was derived before the target was checked")
    monkeypatch.setattr("ltd_core.driver.derive_schedule", no_drive)
    t = target(tmp_path)
    assert main(["driver", "benchmark-straight", "--write", str(t)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"longtrain driver: error: {t}") and __import__("re").search(what, err), err
    assert len(err.splitlines()) == 1


@pytest.mark.parametrize("flags, what", [
    (["--decel", "0"], "--decel: 0 is not allowed; it must be a finite number > 0"),
    (["--decel", "-1"], "--decel: -1 is not allowed"),
    (["--margin-kmh", "nan"], "--margin-kmh: nan is not allowed"),
    (["--margin-kmh", "-3"], "--margin-kmh: -3 is not allowed"),
    (["--handle-interval-s", "0"], "--handle-interval-s: 0 is not allowed"),
    (["--handle-interval-s", "x"], "--handle-interval-s: 'x' is not a number"),
])
def test_bad_flags_are_usage_errors(capsys, flags, what):
    with pytest.raises(SystemExit) as exc:
        main(["driver", "benchmark-straight"] + flags)
    assert exc.value.code == 2
    assert what in capsys.readouterr().err


def test_margin_above_the_lowest_limit_is_refused(capsys, monkeypatch):
    monkeypatch.setattr("ltd_core.driver.derive_schedule", lambda *a, **k: pytest.fail("derived"))
    assert main(["driver", "benchmark-straight", "--margin-kmh", "60"]) == 1
    assert "--margin-kmh: 60 is not allowed; it must be below the lowest speed limit of the track (60 km/h)" \
        in capsys.readouterr().err
