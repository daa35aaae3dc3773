"""A sweep's manifest (``sweep.json``): what its case files are results of, so that a resume takes them only
for results of the same scenario and options.

The manifest records the scenario's name, the options of every case and a digest (SHA-256) of the
scenario's validated values and those options together, and the cases. A directory whose case files were
made with another digest (another scenario, other values in it, other options), or by a sweep that wrote no
digest, is refused; asked to rerun, the sweep deletes its case files and runs every case again. The
positions are not in the digest: a sweep of the same scenario and options over more positions resumes.
"""
from __future__ import annotations

import hashlib
import json
import pathlib

from cosim.errors import CosimError

#: Name of the manifest in a sweep's directory.
MANIFEST_NAME = "sweep.json"


def _plain(value):
    """An option as the manifest records it: a factory by its name."""
    return f"{value.__module__}.{value.__qualname__}" if callable(value) else value


def manifest_of(scenario, cases, options: dict) -> dict:
    """The manifest of a sweep of ``scenario`` (a :class:`scenarios.loader.Scenario`) over ``cases`` with
    ``options`` (the keyword arguments of every case's run)."""
    options = {k: _plain(v) for k, v in options.items()}
    text = json.dumps({"scenario": scenario.data, "options": options}, sort_keys=True, default=repr)
    return {"scenario": scenario.name, "options": options, "digest": hashlib.sha256(text.encode()).hexdigest(),
            "cases": [list(c) for c in cases]}


def read_manifest(directory) -> dict | None:
    """The manifest of the sweep in ``directory``; None if there is none, ``{}`` if it cannot be read."""
    path = pathlib.Path(directory) / MANIFEST_NAME
    if not path.exists():
        return None
    try:
        manifest = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return manifest if isinstance(manifest, dict) else {}


def write_manifest(directory, manifest: dict):
    """Write the manifest atomically (a reader sees the old one or the new one)."""
    path = pathlib.Path(directory) / MANIFEST_NAME
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(json.dumps(manifest))
    tmp.replace(path)


def case_files(directory) -> list[pathlib.Path]:
    """The files of the cases in a sweep directory: results (finished or partial), errors, wall times."""
    return [p for p in pathlib.Path(directory).glob("pos_*") if p.name.endswith((".h5", ".error.txt", ".wall.json"))]


def _differences(old: dict, new: dict) -> str:
    """What makes the sweep of manifest ``old`` another one than that of ``new``, in words."""
    diffs = []
    if old.get("scenario") != new["scenario"]:
        diffs.append(f"scenario {old.get('scenario')!r} (here {new['scenario']!r})")
    old_options = old.get("options") if isinstance(old.get("options"), dict) else {}
    diffs += [f"{k} {old_options.get(k)!r} (here {v!r})" for k, v in new["options"].items()
              if old_options.get(k) != v]
    return ", ".join(diffs) or f"other values in scenario {new['scenario']!r}"


def check_resume(directory, manifest: dict, rerun: bool = False):
    """Refuse to take the case files of ``directory`` for results of the sweep of ``manifest`` when they are
    another sweep's; with ``rerun``, delete every case file (and the summary) instead.

    Raises
    ------
    cosim.errors.CosimError
        The directory holds case files of another scenario or other options, or of a sweep without a digest.
    """
    d = pathlib.Path(directory)
    files = case_files(d)
    if rerun:
        for p in files + [d / "summary.csv"]:
            p.unlink(missing_ok=True)
        return
    if not files:
        return
    old = read_manifest(d)
    if old and old.get("digest") == manifest["digest"]:
        return
    if not old or "digest" not in old:
        what = "case files of a sweep without a record of its scenario and options"
    else:
        what = "the cases of a sweep with " + _differences(old, manifest)
    raise CosimError(f"output: {d} holds {what}; they are not results of this sweep. Give another output "
                     "directory, or rerun (--rerun) to delete them and run every case again")
