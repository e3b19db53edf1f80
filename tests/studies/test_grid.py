"""The one FROM:TO:STEP / comma-list parser of --requests, --positions and --speeds."""

from __future__ import annotations

import pytest

from railnet.commands.grid import parse_grid
from railnet.errors import InputError


def test_range_includes_its_end():
    assert parse_grid("0:1:0.3", "--positions") == [0.0, 0.3, 0.6, 0.9, 1.0]
    assert parse_grid("0.1:1.0:0.1", "--requests") == [round(0.1 * k, 10) for k in range(1, 11)]
    assert parse_grid("0:200:50", "--speeds") == [0.0, 50.0, 100.0, 150.0, 200.0]
    assert parse_grid("5", "--x") == [5.0] and parse_grid("0.5, 1.0", "--x") == [0.5, 1.0]


@pytest.mark.parametrize(("spec", "text"), [("", "empty range"), ("1:0:0.1", "TO >= FROM"), ("0:1:0", "STEP > 0"),
                                            ("0:1", "FROM:TO:STEP"), ("a,b", "comma list"), ("0,nan", "finite"),
                                            ("0,1.5", "[0, 1]"), ("0:inf:1", "FROM:TO:STEP")])
def test_bad_grids_name_the_option(spec, text):
    with pytest.raises(InputError) as exc:
        parse_grid(spec, "--positions", 0.0, 1.0)
    assert exc.value.problems[0].file == "--positions" and text in str(exc.value)
