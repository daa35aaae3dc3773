"""Package faces that import their modules on first use, so that ``import wagon_exudyn`` stays light and
loads Exudyn only when an Exudyn-backed name (the detailed wagon, the stand-in) is asked for."""
from __future__ import annotations

import importlib


def lazy_exports(package: str, modules: dict[str, tuple[str, ...]]):
    """``__getattr__``, ``__dir__`` and ``__all__`` of the package ``package`` exporting, from each module of
    ``modules`` (module name -> its public names), those names.

    A name is imported from its module when first read (PEP 562), then kept in the package's namespace.
    """
    where = {name: module for module, names in modules.items() for name in names}

    def __getattr__(name: str):
        try:
            module = where[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module), name)
        setattr(importlib.import_module(package), name, value)
        return value

    def __dir__():
        return sorted(where)

    return __getattr__, __dir__, sorted(where)
