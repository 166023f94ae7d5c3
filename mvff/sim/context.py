"""SimContext: what a simulation needs besides the scenarios (the rule bases, passed, never global)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mvff.fuzzy.rulebase import RuleBase, load_rule_base
from mvff.fuzzy.stack import RuleBaseStack
from mvff.scenario import Scenario

__all__ = ["SimContext"]


@dataclass(frozen=True)
class SimContext:
    """What a simulation needs besides the scenarios: the rule bases (passed, never global).

    `rules` serves scenarios whose navigator names no rule base; one that names a rule base gets
    it from the packaged ones, loaded once per context. A navigator that needs rule bases asks
    its context (`rules_for`); the simulator hands each navigator group `for_rows(its rows)`.

    rule_stack, rule_rows: an explicit stack of rule bases and the member of each batch row
    (rule_rows (N,)), overriding the scenarios' names: the identification experiment simulates
    many candidate reconstructions of the same scenario in one batch this way.
    """

    rules: RuleBase
    loaded: dict[str, RuleBase] = field(default_factory=dict, compare=False, repr=False)
    rule_stack: RuleBase | RuleBaseStack | None = field(default=None, compare=False, repr=False)
    rule_rows: np.ndarray | None = field(default=None, compare=False, repr=False)

    @staticmethod
    def default() -> "SimContext":
        return SimContext(rules=load_rule_base())

    def rule_base(self, name: str | None) -> RuleBase:
        if name is None or name == self.rules.name:
            return self.rules
        if name not in self.loaded:
            self.loaded[name] = load_rule_base(name)
        return self.loaded[name]

    def rule_base_of(self, scenario: Scenario) -> RuleBase:
        return self.rule_base(scenario.own_ship.navigator.rule_base)

    def for_rows(self, rows: np.ndarray) -> "SimContext":
        """The context of a navigator group made of the batch rows `rows`."""
        if self.rule_rows is None:
            return self
        return dataclasses.replace(self, rule_rows=np.asarray(self.rule_rows)[rows])

    def rules_for(self, scenarios: Sequence[Scenario]) -> tuple[RuleBase | RuleBaseStack, np.ndarray]:
        """(the rule bases of these scenarios, stacked when several, and each one's row in them)."""
        if self.rule_stack is not None:
            if any(s.view_of is not None for s in scenarios) or any(
                    ob.navigator is not None for s in scenarios for ob in s.obstacles):
                raise ValueError("an explicit rule stack (rule_stack, rule_rows) is for scenarios whose "
                                 "targets do not navigate")
            rows = np.zeros(len(scenarios), dtype=np.intp) if self.rule_rows is None else self.rule_rows
            return self.rule_stack, np.asarray(rows, dtype=np.intp)
        names = [s.own_ship.navigator.rule_base for s in scenarios]
        distinct = list(dict.fromkeys(names))
        members = [self.rule_base(name) for name in distinct]
        rules = members[0] if len(members) == 1 else RuleBaseStack.of(members)
        return rules, np.array([distinct.index(name) for name in names], dtype=np.intp)
