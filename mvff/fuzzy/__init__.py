"""Fuzzy inference: Ruspini partitions, a vectorised zero-order Sugeno engine, the paper's rule bases."""

from mvff.fuzzy.partition import Partition
from mvff.fuzzy.rulebase import RuleBase, load_rule_base, read_table1, table1_to_rules
from mvff.fuzzy.sugeno import SugenoController, TNorm

__all__ = ["Partition", "RuleBase", "SugenoController", "TNorm", "load_rule_base", "read_table1", "table1_to_rules"]
