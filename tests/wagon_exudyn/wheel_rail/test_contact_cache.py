"""Contact tables on disk: the same table back, a new key for new inputs, a bad file rebuilt."""
import numpy as np

from wagon_exudyn.wheel_rail import contact_cache
from wagon_exudyn.wheel_rail.contact import ContactTable

OPTIONS = dict(dy=1e-3)          # a coarse table: quick to build


def test_table_from_disk_is_the_built_table(tmp_path, monkeypatch, wheel, rail):
    monkeypatch.setenv("LONGTRAIN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(contact_cache, "_memory", {})
    built = contact_cache.cached_contact_table(wheel, rail, **OPTIONS)
    files = list(tmp_path.glob("contact_table_*.pkl"))
    assert len(files) == 1
    monkeypatch.setattr(contact_cache, "_memory", {})              # as a new process: from the file
    loaded = contact_cache.cached_contact_table(wheel, rail, **OPTIONS)
    assert loaded is not built
    fresh = ContactTable(wheel, rail, **OPTIONS)
    for key in ("y", "values", "slopes"):
        assert np.array_equal(getattr(loaded, key), getattr(fresh, key)), key
    assert loaded.kernel_arguments()[2:] == fresh.kernel_arguments()[2:]


def test_key_follows_inputs(wheel, rail):
    k = contact_cache.table_key(wheel, rail, **OPTIONS)
    assert k == contact_cache.table_key(wheel, rail, **OPTIONS)
    assert k != contact_cache.table_key(wheel, rail, dy=5e-4)
    assert k != contact_cache.table_key(wheel, rail, gauge=1.437, **OPTIONS)
    other = type(rail)(rail.y, rail.z + 1e-6, rail.kind, rail.name)
    assert k != contact_cache.table_key(wheel, other, **OPTIONS)


def test_unreadable_file_is_rebuilt(tmp_path, monkeypatch, wheel, rail):
    monkeypatch.setenv("LONGTRAIN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(contact_cache, "_memory", {})
    path = tmp_path / f"contact_table_{contact_cache.table_key(wheel, rail, **OPTIONS)}.pkl"
    path.write_bytes(b"not a pickle")
    table = contact_cache.cached_contact_table(wheel, rail, **OPTIONS)
    assert isinstance(table, ContactTable)
    monkeypatch.setattr(contact_cache, "_memory", {})
    assert np.array_equal(contact_cache.cached_contact_table(wheel, rail, **OPTIONS).values, table.values)
