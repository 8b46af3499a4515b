"""The solver's structure: fields by name, one pair helper, every model constant recorded."""
import importlib
import math
import re
from pathlib import Path

import numpy as np
import pytest

import rhodsph
from rhodsph import cases, constants, fields
from rhodsph.solver import Solver

SRC = Path(rhodsph.__file__).parent


def test_column_constants_follow_the_declaration():
    for ws in fields.WORKSPACES:
        for k, f in enumerate(ws.fields):
            assert getattr(fields, f"{ws.prefix}_{f.name.upper()}") == k
            assert f.units and f.meaning
    assert len(fields.BY_NAME) == sum(len(ws) for ws in fields.WORKSPACES)


@pytest.mark.parametrize("path", ["rhs.py", "solver.py", "terms/surface_tension.py"])
def test_no_bare_column_numbers(path):
    # a field read as a[j, 8] or A[:, 15] breaks silently when a declaration is reordered
    text = (SRC / path).read_text()
    bare = re.findall(r"\b(?:a|b|out|nrm|A|B|C|NRM|Y|K)\[(?:[a-z_]+|:), *\d+\]", text)
    bare += re.findall(r"\b(?:Y|K|Y1|self\.Y|self\.K)\[\d\]", text)
    assert bare == []


def test_every_pair_loop_starts_with_the_pair_helper():
    # the pair set-up (distance, cut-off, kernel) is written once, in kernel.pair
    for path in ("rhs.py", "terms/surface_tension.py", "renormalisation.py", "levelset.py"):
        text = (SRC / path).read_text()
        assert "r2 >= rw * rw" not in text and "if r >= rw" not in text, path


def test_solver_gives_fields_by_name_in_the_input_order():
    x, y, dx = cases.ring_disc(30)
    case = cases.from_particles(x, y, 0 * x, 0 * x, dx, We=1.0, Re=20.0)
    s = Solver(case)
    s.rhs(s.Y, 0)
    assert np.array_equal(s.field("x"), x) and np.array_equal(s.field("y"), y)
    kap, has = s.field("kappa"), s.field("has_normal")
    outer = np.hypot(x, y) > 1 - dx
    # an independent fact: the outer ring of a unit disc has curvature -1 (to the kernel error)
    assert np.median(kap[outer]) == pytest.approx(-1.0, abs=0.05)
    assert np.all(has[outer] == 1.0) and np.all(has[np.hypot(x, y) < 0.5] == 0.0)
    lam = s.field("lam")
    assert np.all(lam[np.hypot(x, y) < 0.5] > 0.9) and np.all(lam[outer] < 0.75)
    with pytest.raises(KeyError, match="kappa"):
        s.field("curvature")


def _numeric_uppercase(mod):
    return {k for k, v in vars(mod).items()
            if k.isupper() and isinstance(v, float) and not k.startswith("_")}


@pytest.mark.parametrize("name", constants.MODULES)
def test_every_float_constant_is_a_listed_model_constant(name):
    mod = importlib.import_module(f"rhodsph.{name}")
    assert _numeric_uppercase(mod) <= set(getattr(mod, "MODEL_CONSTANTS", ())), name


def test_run_dataset_records_every_model_constant():
    case = cases.static_drop(N=8, We=1.0, Re=20.0)
    run = rhodsph.simulate(case, t_end=0.01, snapshots=1, progress=False)
    consts = constants.model_constants()
    assert consts["surface_tension.BAND_LAMBDA"] == 0.95 and consts["solver.SKIN"] == 0.15
    for key, value in consts.items():
        assert run.attrs["model_" + key.replace(".", "_")] == value
    assert len(consts) >= 30 and math.isfinite(sum(float(v) for v in consts.values()))
