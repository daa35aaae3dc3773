"""Profile files: round trips through every format, the benchmark files, and clear errors for bad files."""
import numpy as np
import pytest

from ltd_core.errors import ModelError
from wagon_exudyn.wheel_rail.profiles import read_profile, s1002, uic60, write_profile


@pytest.mark.parametrize("suffix, make", [(".prw", s1002), (".prr", uic60), (".ban", uic60)])
def test_round_trip(tmp_path, suffix, make):
    original = make()
    path = write_profile(original, tmp_path / f"profile{suffix}")
    back = read_profile(path)
    assert back.kind == original.kind
    assert back.y.shape == original.y.shape
    np.testing.assert_allclose(back.y, original.y, rtol=0, atol=1e-15)
    np.testing.assert_allclose(back.z, original.z, rtol=0, atol=1e-15)
    if original.kind == "wheel":
        assert back.flange_back_y == original.flange_back_y


def test_benchmark_formats_agree(benchmark_dir):
    """The benchmark ships the same rail as SIMPACK .prr and MiniProf .ban (mirrored in y)."""
    a = read_profile(benchmark_dir / "MBench_UIC60_v3.prr")
    b = read_profile(benchmark_dir / "MBench_UIC60_v3.ban")
    np.testing.assert_array_equal(a.y, b.y)
    np.testing.assert_array_equal(a.z, b.z)
    wheel = read_profile(benchmark_dir / "MBench_S1002_v3.prw")
    # After SIMPACK's mirror.y and inversion the flange lies at negative y, the flange tip 28 mm below.
    assert wheel.y[0] == pytest.approx(-0.0696126, abs=1e-7)
    assert wheel.z.min() == pytest.approx(-0.028, abs=1e-6)


SIMPACK_TEMPLATE = """! test file
  header.begin
    version = 1
    type = {type}
  header.end
  spline.begin
{options}
    units.len.f = +1.0e+03
    point.begin
{points}
    point.end
  spline.end
"""


def _simpack(tmp_path, y_mm, z_mm, options="", type_=1, name="w.prw"):
    points = "\n".join(f"{a:.9f} {b:.9f}" for a, b in zip(y_mm, z_mm))
    path = tmp_path / name
    path.write_text(SIMPACK_TEMPLATE.format(type=type_, options=options, points=points))
    return path


def test_simpack_processing_options(tmp_path):
    """mirror.y, inversion and shift are applied as SIMPACK numbers them (shift, mirror, inversion)."""
    ref = s1002()
    y_mm, z_mm = 1e3 * ref.y, -1e3 * ref.z
    raw_y = -(y_mm[::-1]) - 2.0             # listed mirrored, reversed and shifted by -2 mm
    path = _simpack(tmp_path, raw_y, z_mm[::-1], options="    shift.y = 2.0\n    mirror.y = 1\n    inversion = 1")
    back = read_profile(path)
    np.testing.assert_allclose(back.y, ref.y, atol=1e-11)
    np.testing.assert_allclose(back.z, ref.z, atol=1e-11)


@pytest.mark.parametrize("text, message", [
    ("  header.begin\n    type = 1\n", "not closed"),
    ("  header.begin\n    type = 1\n  header.end\n  spline.begin\n    point.begin\n    point.end\n  spline.end\n",
     "no profile points"),
    ("hello world\n", "does not look like a SIMPACK profile"),
    ("  spline.begin\n    point.begin\n1.0 2.0\nabc def\n    point.end\n  spline.end\n", "not a profile point"),
    ("  spline.end\n", "closes a section"),
])
def test_bad_simpack_files(tmp_path, text, message):
    path = tmp_path / "bad.prw"
    path.write_text(text)
    with pytest.raises(ModelError, match=message) as err:
        read_profile(path)
    assert "bad.prw" in str(err.value)


def test_simpack_type_mismatch_and_rotation(tmp_path):
    ref = s1002()
    path = _simpack(tmp_path, 1e3 * ref.y, -1e3 * ref.z, type_=0, name="w.prw")
    with pytest.raises(ModelError, match="header says it is a rail"):
        read_profile(path)
    path = _simpack(tmp_path, 1e3 * ref.y, -1e3 * ref.z, options="    rotate = 0.1", name="r.prw")
    with pytest.raises(ModelError, match="rotate = 0.1 is not supported"):
        read_profile(path)


def test_non_monotone_file(tmp_path):
    ref = s1002()
    y = 1e3 * ref.y.copy()
    y[100], y[101] = y[101], y[100]
    path = _simpack(tmp_path, y, -1e3 * ref.z)
    with pytest.raises(ModelError, match="w.prw.*not monotone"):
        read_profile(path)


def test_bad_miniprof_files(tmp_path):
    good = write_profile(uic60(), tmp_path / "good.ban").read_text()
    path = tmp_path / "count.ban"
    path.write_text(good.replace("XYPoints=", "XYPoints=1"))
    with pytest.raises(ModelError, match="truncated or corrupt"):
        read_profile(path)
    path = tmp_path / "late.ban"
    path.write_text(good + "Rail=left\n")
    with pytest.raises(ModelError, match="after the profile points"):
        read_profile(path)
    path = tmp_path / "junk.ban"
    path.write_text("ColumnDef=X,Y\n1.0 2.0\nnot a point\n")
    with pytest.raises(ModelError, match="neither a header field nor a point"):
        read_profile(path)


def test_unknown_format_and_wrong_kind(tmp_path):
    path = tmp_path / "profile.txt"
    path.write_text("1 2\n")
    with pytest.raises(ModelError, match=r"extension '.txt' is not a known profile format; allowed: .prw"):
        read_profile(path)
    with pytest.raises(ModelError, match="cannot be written as '.ban'"):
        write_profile(s1002(), tmp_path / "w.ban")
    with pytest.raises(ModelError, match="cannot be read"):
        read_profile(tmp_path / "missing.prr")
