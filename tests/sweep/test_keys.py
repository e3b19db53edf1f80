"""Case keys: the same inputs give the same key, any changed input (version, parameter, file bytes) a new one."""

from __future__ import annotations

from pathlib import Path

import pytest

from railnet.errors import InputError
from railnet.paths import timetables_dir
from railnet.sweep import Case, case_function, case_key, scenario_files
from railnet.sweep.keys import split_case


def f(case):
    return case


def test_key_is_stable_and_order_free():
    assert case_key(f, {"a": 1, "b": [1.5, "x"]}) == case_key(f, {"b": [1.5, "x"], "a": 1})
    assert case_key(f, {"a": 1}) != case_key(f, {"a": 2})
    assert case_key(f, {"a": 1}) != case_key(f, {"a": 1.0})  # int and float differ
    assert case_key(f, {"a": 0.1}) != case_key(f, {"a": 0.1 + 2**-56})  # float keyed exactly
    assert case_key(f, {"a": (1, 2)}) == case_key(f, {"a": [1, 2]})


def test_key_changes_with_version():
    def g(case):
        return case
    k0 = case_key(g, {"a": 1})
    case_function("2")(g)
    assert case_key(g, {"a": 1}) != k0


def test_key_follows_file_bytes(tmp_path: Path):
    p = tmp_path / "in.yaml"
    p.write_text("a: 1\n")
    k1 = case_key(f, {"a": 1}, [p])
    assert case_key(f, {"a": 1}, [str(p)]) == k1
    p.write_text("a: 2\n")
    assert case_key(f, {"a": 1}, [p]) != k1
    p.write_text("a: 1\n")
    assert case_key(f, {"a": 1}, [p]) == k1


def test_bad_inputs_are_named(tmp_path: Path):
    with pytest.raises(InputError, match=r"^sweep case: params\.a: parameter must be finite"):
        case_key(f, {"a": float("nan")})
    with pytest.raises(InputError, match="cannot be hashed"):
        case_key(f, {"a": object()})
    with pytest.raises(InputError, match="missing.yaml: input file declared by a case does not exist"):
        case_key(f, {}, [tmp_path / "missing.yaml"])


def test_case_and_dict_forms_agree(tmp_path: Path):
    p = tmp_path / "in.txt"
    p.write_text("x")
    assert split_case({"a": 1, "files": [p]}) == ({"a": 1}, (str(p),))
    assert split_case(Case({"a": 1}, (str(p),))) == ({"a": 1}, (str(p),))


def test_scenario_files_lists_topology_and_vehicles():
    files = scenario_files(timetables_dir() / "single" / "etr1000_direttissima.yaml")
    assert len(files) == 3 and all(Path(x).is_file() for x in files)
    assert Path(files[1]).stem == "direttissima" and Path(files[2]).stem == "etr1000"
