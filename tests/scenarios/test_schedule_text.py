"""The schedule writer edits the [driver] table as TOML: comments and every other line stay, bad targets are
refused naming the file, and the written file loads back with the new schedule."""
import os

import pytest

from ltd_core.traction import NotchSchedule
from scenarios.loader import load_scenario
from scenarios.schedule_text import check_schedule_target, format_schedule, write_schedule
from scenarios.schema import ScenarioError

NEW = NotchSchedule((0.0, 5.5, 20.0, 12345.25), (3, 8, -2, 0))

# A scenario whose comments hold brackets, in and around the schedule, with a table after [driver].
TEXT = """extends = "benchmark-straight"   # the base [x]

[driver]  # the driver's table ]
remote_delay_s = 3.0   # radio delay [s] ]
# Notch schedule [[t_s, notch], ...] ]
schedule = [
  [0, 1], [4, 2],  # first moves ] [
  [8, 3],
]
# after the schedule ]

[simulation]
t_end_s = 60.0        # short ]
"""
FIRST = """[driver]
schedule = [[0, 1]]   # ]
remote_delay_s = 2.0
"""


def _schedule_lines(text):
    lines = text.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("schedule = ["))
    end = start if lines[start].rstrip().endswith("]") and lines[start].count("[") == lines[start].count("]") \
        else next(i for i in range(start, len(lines)) if lines[i] == "]")
    return lines[:start], lines[end + 1:]


def test_written_file_keeps_every_other_line_and_loads_back(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(TEXT)
    write_schedule(p, NEW)
    out = p.read_text()
    assert _schedule_lines(out) == _schedule_lines(TEXT)
    assert format_schedule(NEW) in out
    sc = load_scenario(p)
    assert sc.driver.schedule.times == NEW.times and sc.driver.schedule.notches == NEW.notches
    assert sc.driver.remote_delay == 3.0 and sc.t_end == 60.0


def test_driver_table_on_the_first_line_and_a_missing_schedule(tmp_path):
    p = tmp_path / "first.toml"
    p.write_text(FIRST)
    write_schedule(p, NEW)
    assert p.read_text().endswith("remote_delay_s = 2.0\n")
    assert p.read_text().startswith("[driver]\n" + format_schedule(NEW))
    q = tmp_path / "none.toml"
    q.write_text('extends = "benchmark-straight"\n\n[driver]\nremote_delay_s = 3.0\n\n[simulation]\nt_end_s = 60.0\n')
    write_schedule(q, NEW)
    sc = load_scenario(q)
    assert sc.driver.schedule.times == NEW.times and sc.t_end == 60.0


def test_times_are_written_exactly():
    assert "[12345.25, 0]" in format_schedule(NEW) and "[0, 3]" in format_schedule(NEW)


@pytest.mark.parametrize("make, what", [
    (lambda d: d / "missing.toml", "does not exist"),
    (lambda d: d, "is a directory"),
    (lambda d: (d / "n.toml").write_text("not toml [") and d / "n.toml", "not valid TOML"),
    (lambda d: (d / "nd.toml").write_text('[scenario]\nname = "x"\n') and d / "nd.toml", "has no \\[driver\\] table"),
    (lambda d: (d / "dv.toml").write_text('driver = 5\n') and d / "dv.toml", "has no \\[driver\\] table"),
    (lambda d: (d / "u.toml").write_bytes(b'[driver]\n# caf\xe9\n') and d / "u.toml", "is not UTF-8"),
])
def test_bad_targets_are_refused_naming_the_file(tmp_path, make, what):
    target = make(tmp_path)
    before = target.read_bytes() if target.is_file() else None
    for call in (lambda: check_schedule_target(target), lambda: write_schedule(target, NEW)):
        with pytest.raises(ScenarioError, match=f"^{target}: {what}" if what != "not valid TOML" else what) as exc:
            call()
        assert str(target) in str(exc.value)
    if before is not None:
        assert target.read_bytes() == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write any file")
def test_read_only_target_is_refused(tmp_path):
    p = tmp_path / "ro.toml"
    p.write_text(FIRST)
    p.chmod(0o444)
    with pytest.raises(ScenarioError, match="is not writable"):
        check_schedule_target(p)
