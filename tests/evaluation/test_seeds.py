import re
from pathlib import Path

import pytest

from omnimanip_cli.evaluation.seeds import REPORTING, TUNING, reporting_seeds, seed_set


def test_seed_sets():
    assert seed_set([0, 9999]) == "tuning" and seed_set([10000, 10999]) == "reporting"
    assert seed_set([5, 10005]) == "mixed" and seed_set([11000]) == "other"
    assert reporting_seeds(3) == [10000, 10001, 10002]
    with pytest.raises(ValueError):
        reporting_seeds(5, start=10998)
    assert TUNING.stop == REPORTING.start


def test_no_test_uses_a_reporting_seed():
    # tests tune behaviour; a test pinned to a reporting seed would make that seed a tuning seed
    pattern = re.compile(r"seed[s_a-z]*\W{0,3}\s*[=:,(]?\s*\(?\[?\s*(1\d{4})\b")
    hits = [f"{p.name}: {m.group(0)}" for p in Path(__file__).resolve().parents[1].rglob("*.py")
            for m in pattern.finditer(p.read_text()) if int(m.group(1)) in REPORTING and p.name != "test_seeds.py"
            and "test_commands" not in p.name]
    assert not hits, hits
