"""``extends`` resolves a relative path against the extending file's directory, never the current one."""
import pytest

from scenarios.loader import load_scenario
from scenarios.schema import ScenarioError


def _base(path, t_end):
    path.write_text(f'extends = "benchmark-straight"\n[simulation]\nt_end_s = {t_end}\n')


def test_relative_extends_is_taken_from_the_extending_files_directory(tmp_path, monkeypatch):
    (tmp_path / "mine").mkdir()
    _base(tmp_path / "mine" / "base.toml", 120.0)
    (tmp_path / "mine" / "child.toml").write_text('extends = "base.toml"\n[scenario]\nname = "child"\n')
    (tmp_path / "mine" / "sub").mkdir()
    (tmp_path / "mine" / "sub" / "deep.toml").write_text('extends = "../base.toml"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    _base(elsewhere / "base.toml", 999.0)          # a decoy in the current directory
    monkeypatch.chdir(elsewhere)
    assert load_scenario(tmp_path / "mine" / "child.toml").t_end == 120.0
    assert load_scenario(tmp_path / "mine" / "sub" / "deep.toml").t_end == 120.0
    monkeypatch.chdir(tmp_path)
    assert load_scenario("mine/child.toml").t_end == 120.0      # a relative top-level path: the cwd's


def test_named_scenario_still_extends(tmp_path, monkeypatch):
    (tmp_path / "benchmark-curved.toml").write_text("not a scenario [")     # a decoy with the name
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.toml").write_text('extends = "benchmark-curved"\n')
    sc = load_scenario(tmp_path / "c.toml")
    assert sc.track.planar and sc.name == "benchmark-curved"


def test_missing_base_names_the_extending_file_and_where_it_looked(tmp_path, monkeypatch):
    (tmp_path / "d").mkdir()
    child = tmp_path / "d" / "child.toml"
    child.write_text('extends = "base.toml"\n')
    _base(tmp_path / "base.toml", 60.0)            # in the cwd, not beside the file: must not be taken
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(child)
    msg = str(exc.value)
    assert msg.startswith(f"{child}: extends: file 'base.toml' does not exist"), msg
    assert f"looked for {tmp_path / 'd' / 'base.toml'}" in msg


def test_extends_cycle_and_directory_are_refused(tmp_path):
    (tmp_path / "a.toml").write_text('extends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('extends = "a.toml"\n')
    with pytest.raises(ScenarioError, match="makes a cycle"):
        load_scenario(tmp_path / "a.toml")
    (tmp_path / "dir.toml").mkdir()
    (tmp_path / "c.toml").write_text('extends = "dir.toml"\n')
    with pytest.raises(ScenarioError, match=r"c\.toml: extends: 'dir\.toml' is not allowed; .* is a directory"):
        load_scenario(tmp_path / "c.toml")
