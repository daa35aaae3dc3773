"""scenarios: named, validated scenario files (TOML) and their loader.

:func:`load_scenario` takes a name (``longtrain scenarios`` lists them) or a path, with overrides by key, and
returns a :class:`Scenario` of model objects; a bad file raises :class:`ScenarioError` naming the field.
"""
from scenarios.loader import Scenario, list_scenarios, load_scenario, scenario_from_dict
from scenarios.schema import ScenarioError

__all__ = ["Scenario", "ScenarioError", "list_scenarios", "load_scenario", "scenario_from_dict"]
